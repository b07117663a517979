"""Finite-rotation hinge layout of the free-floating Exudyn model (``hinge="finite"``).

Layout: the bus is an ``ObjectRigidBody`` on its own ``NodeRigidBodyRotVecLG``; every
appendage k has its **own** RotVecLG node, the origin of its floating frame P_k, placed at the
hinge point and rotating with the hinge (frames and bases: :mod:`spinevo.appendage.finite`). A
flexible appendage is an ``ObjectFFRFreducedOrder`` on that node carrying only its
fixed-interface (clamped-root) elastic modes; a rigid one an ``ObjectRigidBody`` with the point
cloud's mass properties. The appendage is joined to the bus at the hinge point by an
``ObjectJointGeneric`` between a bus marker in the joint frame J (x = first hinge axis, y =
second, fixed in the bus) and the appendage node; it locks the three relative translations and

* 1 hinge axis: the relative rotations about J's y and z (a revolute joint about x);
* 2 hinge axes: the relative rotation that would break the **Cardan sequence**
  ``R_J = Rx(theta_1) Ry(theta_2)`` — first axis fixed in the bus, second carried by the first
  rotation (Exudyn's universal-joint constraint e_x(bus) . e_y(appendage) = 0).

The hinge angles are therefore exact at any angle (|theta_2| < 90 deg: the Cardan gimbal
limit). The hinge moments (elastic k, viscous c, Bouc–Wen with the exact n = 1 increment from
the committed state of :class:`spinevo.flexible.joints.HingeBank`) act through an
``ObjectConnectorRigidBodySpringDamper`` on the same two markers whose spring-torque user
function is an ``exudyn.symbolic`` expression (the fast path; a Python callback is the
alternative): see :func:`spinevo.flexible.joints.cardan_torque_function`.

Solver. The joints are algebraic constraints, so this layout needs Exudyn's implicit
generalized-alpha solver; the explicit Lie-group RK44/RK67 (which integrate ODE2 systems without
such constraints) are refused by :func:`run_flexible` with a clear error. At ``spectral_radius`` 1 (default)
it runs as the undamped trapezoidal rule with index-2 constraints; below 1 as Chung–Hulbert generalized-alpha
with index-3 constraints, which damps the modes the step does not resolve (see "Speed").

Stiffening. With the hinge rotation exact, the centrifugal stiffening of the rigid-panel-on-hinge
motion (effective hinge stiffness k + J (w_z^2 - w_x^2) rather than the linear model's
k - J (w_x^2 + w_y^2), Kane, Ryan & Banerjee 1987) is in the kinematics. The appendage's *own*
elastic modes stay linear in P_k: no geometric stiffness of the panel's bending under the
centrifugal preload. That term changes the first elastic frequency by ~ (spin / first elastic
mode)^2 relative, so rather than adding a preload-dependent geometric stiffness (which would need
the preload of a state that changes along a tumble), the run is guarded: a run whose largest
body rate exceeds ``FINITE_SPIN_RATIO_LIMIT`` times the first clamped-root elastic frequency
gets status "validity" (:mod:`spinevo.flexible.run`). Below that limit the neglected stiffening
is < 1 % of the elastic mode's stiffness.

Sharp yielding. On the GOES-like hinge (Bouc–Wen beta = 5, gamma = -4, u_y = 1e-5 rad; hinge angles
~3e-6 rad) the finite layout's E_diss over a 600-s period is 1.5–2x the modal RK44 reference and moves
by ~30 % under round-off-level changes of the committed hinge angle (2.25e-8 J with the angle taken
from the connector output, 1.63e-8 J with the same angle computed from the node coordinates, the two
equal to 5e-16 rad). It is not Newton noise (the same E_diss at Newton tolerances 1e-8 and 1e-10 and
with full Newton): the wing's first hinge axis carries a free vibration of ~1e-10 rad rms in the
model's highest hinge mode (17 Hz with 6 modes, seen at 7.7 Hz through the trapezoidal rule's
frequency warping at dt = 0.05 s), set by the start — the quasi-static initial state lacks the finite
model's centrifugal stiffening (that angle's equilibrium sits ~3.6e-10 rad off it; a start with the
hinges' geometric stiffness, ``quasi_static_response(..., geometric=True)``, removes a third of the
offset; measured over four starts differing by <= 3e-15 rad: E_diss 1.61–2.26e-8 J, mean +74 % over the
reference, from the geometric start 1.71e-8 J +- 0.5 % (+53 %), and with the remaining 2.5e-10 rad
added to that angle (found by probing the linear-hinge model) +12 % +- 6 %) — and the n = 1 law
dissipates at *first* order in the amplitude of such a vibration: each reversal of size a moves z
toward 0 by ~2 beta (|z|/u_y) a, releasing stored hysteretic energy, so the undamped vibration persists
while it drains the tumble. (Cost: the law's kink at the committed angle takes ~2.4 modified-Newton
iterations per step over a linear hinge, 9.1 against 6.7, contraction ~0.46 on the hinge direction
whenever the kept Jacobian holds the other branch's slope; whatever the start.) Only a vibration whose
rate a w exceeds the hinge's slow (tumble-driven, ~3e-8 rad/s) rate reverses the motion, so it is the
fast hinge mode that matters: the 0.15–0.6 Hz hinge modes, started at 1–3e-10 rad too, reverse nothing.

Settled start. ``FlexibleSettings(hinge="finite", settle=n)`` (:func:`spinevo.flexible.run.settle_finite_start`)
first runs the same finite model from the given start for n whole body-rate periods with the trapezoidal
rule's Newmark gamma raised to 0.51, which damps the free vibrations (a mode with w dt >> 1 within a few
hundred steps, slower ones at the rate ~0.005 w^2 dt), while the committed Bouc–Wen law lets z settle on
the finite model's own loop, and the run starts from the end state (bus rates and attitude included:
the same tumble, |H_N| -1.9e-5 and T -3.8e-5 relative over the GOES-like period, at a phase the flexible
model sets). Measured on the GOES-like period, 6 modes, dt = 0.05 s, Newton tolerance 1e-8, from the
quasi-static start (:func:`spinevo.benchmarks.flexible.finite_start_spread`, run by ``spinevo bench
flexible``): the high-passed (4-s cubic windows) hinge vibration 1.4e-10, 3.0e-11, 5.6e-11, 2.0e-11 rad rms
-> 4.5e-12, 2.8e-12, 4.0e-12, 3.3e-12 rad; E_diss over four starts differing by <= 3e-15 rad on the first
hinge angle: 1.63–2.26e-8 J (+46..+103 %, spread 32 %) -> 1.121–1.132e-8 J (+0.3..+1.3 %, mean +0.8 %,
spread 1.0 %) against the converged reference 1.1175e-8 J; that run's status is "ok" (ledger 4.8 % of E_diss,
close under the 5 % bound: its absolute size, 5.4e-10 J against 3.5–3.6e-10 J from the quasi-static start, is
integration error of the same order, the ratio high because E_diss is the smaller).
Cost: one GOES-like body-rate period (2428 s, 48 600 steps) of pre-run, ~40–65 s wall on this machine.
Without a settled start runs with u_y < ``FINITE_MIN_YIELD`` get status "validity"
(:mod:`spinevo.flexible.run`); with it the guard is lifted (validated on the GOES-like case only); such
hinges at small angle and slow spin can also use the modal layout, whose start matches its own linear
equilibrium (free vibration ~3e-11 rad).

Speed (issue 11's bar: the GOES-like 600-s period >= 300x real time with the ledger <= 5 % of E_diss and E_diss
within 5 % of the reference). Default settings (trapezoidal rule): 155-190x measured on this shared 2-core machine,
1.4-1.7x the modal hinge's run in the same process: not met. Met with the fast settings of the bench
(``spinevo.benchmarks.flexible.FINITE_FAST``: ``spectral_radius=0.95, jacobian_epsilon=1e-12,
modified_newton_iterations=5``, settled start): 343x real time in both ``spinevo bench flexible --quick`` runs of
08:02 and 08:05 UTC, 0.96x / 1.03x the modal row's wall time, ledger 1.6 % of E_diss, E_diss -3.6 % (below). Profile of that run (settled
start, 6 modes, GA dt = 0.05 s, Newton tolerance 1e-8): 30 ODE2 coordinates (bus and two appendage nodes 3 x 6,
modal 2 x 6) and 12 algebraic equations (two ``ObjectJointGeneric`` of 6, 8 of them active); 12 000 steps,
136 788 Newton iterations (11.4 per step), 38 Jacobians. Exudyn's timers (``show.computationTime``): ODE2 right-hand
side 40 %, mass matrix 28 %, reaction forces 10 %, algebraic equations 9 %, Newton increment 5 %, Python (the
per-step hinge read, commit and saves, ~25 us per step) 4.8 %, Jacobians 0.25 %; py-spy inside the solve: the
hinge connectors 22 % (their symbolic Bouc–Wen torque 14 %), the FFRF mass matrix 17 % and right-hand side 16 %.
One iteration costs ~26-30 us of CPU, one numerical Jacobian ~280 us (~10 iterations). So the count of Newton
iterations is the lever. Exudyn's forward-difference Jacobian perturbs each coordinate by
``relativeEpsilon`` (1e-7) x max(|q|, 0.01), on the node rotations ~1e-7 rad, far beyond a step's hinge increment
(1e-11..5e-10 rad), so its columns take the loading or unloading slope (1 - |z|/u_y or 1 + 9 |z|/u_y here)
by the side their perturbation moves the hinge to, and even full Newton converges only linearly (0.43 per
iteration, 11 per step); with ``relativeEpsilon`` 1e-12 full Newton takes 3 (quadratic).

Where the iterations go (issue 11, the same settled start; CPU seconds of the 600-s solve, one process, this host
loaded 2-3x). The per-step count is bimodal: 7-9 on most steps, 16-17 on 23 % of them, all within 0-480 s, and
99.6 % of those are steps on which the wing's first hinge moves down — onto its soft Bouc–Wen branch (z ~ -0.33
u_y: tangent 1 - |z|/u_y ~ 0.67 against 1 + 9 |z|/u_y ~ 4 upwards) while the kept Jacobian holds the stiff slope,
a contraction ~0.34 per iteration. The same structure with linear hinges (k = 1700 or 5000 N m/rad, quasi-static
start) takes 6.5 per step: the floor any treatment of the Bouc–Wen branch can reach. Measured, in-step laws
(``FlexibleSettings.bouc_wen_branch``, :mod:`spinevo.flexible.joints`; Newton iterations per step, Jacobians,
E_diss against the converged reference):

* "exact" (default): 11.40, 38, -1.1 %.
* "fixed" (branch from the sign of the hinge rate at the step's start, smooth in the step): 11.25, 130, +30 %.
  The ~4e-12 rad chatter of the hinge near the turning points of its slow motion makes the start rate a poor
  predictor (on the first hinge the branch flips on 23-35 % of the steps, and 10 % of them go against it), and on
  such a step the branch's backward continuation dissipates -c_s y^2 |dv| instead of the exact law's
  +c_-s y^2 |dv|: the law error (``HingeBank.E_branch``) is 10 % of E_diss over the first 200 s. With the branch
  from the last increment instead the law runs away (z to -1.6 u_y, E_diss +231 %).
* "checked" (fixed, and a step whose converged increment went against its branch is solved again on the other
  one, through Exudyn's post-Newton iteration): exact Bouc–Wen (law error 1e-15 J), 14.6, 171 (4 922 re-solves).

So the kink is not what costs: a smooth in-step law still switches tangent between successive steps wherever the
chatter reverses the increment, and one kept Jacobian serves only one of the two slopes. What removes the 17-iteration
steps is removing the chatter: the unresolved highest hinge mode (omega dt ~ 5) that the trapezoidal rule keeps
undamped. ``spectral_radius`` < 1 (Chung–Hulbert generalized-alpha, index-3 constraints; Exudyn's index-2 path fails
with it) damps it: rho_inf 0.99 / 0.95 / 0.8 / 0.6: 9.36 / 9.38 / 9.42 / 9.55 per step, none at 16-17, E_diss -2.6 /
-3.6 / -3.6 / -3.6 %, ledger 2.9 / 3.1 / 3.7 / 6.7 % of E_diss. With the damped chatter the Jacobian step of 1e-12
(``FlexibleSettings.jacobian_epsilon``) no longer costs robustness: rho_inf 0.95 and 1e-12 (the bench's
``FINITE_FAST``): 7.0-7.2 per step, 63-68 Jacobians, E_diss -3.57..-3.59 % over four starts differing by <= 3e-15
rad (spread 0.02 %, against 1.0 % with the trapezoidal rule), ledger 1.6-1.9 % of E_diss; CPU 2.3-2.6 s against
4.0-4.1 s (1.6x) and the modal run's 2.9 s (0.8-0.9x of its time). rho_inf 0.8 with 1e-12: 6.9 per step, the
same E_diss, ledger 2.3-2.6 %. Once a fresh Jacobian is the step's own (1e-12), rebuilding it early pays
(``FlexibleSettings.modified_newton_iterations``; per step, Jacobians per 600 s, wall on a 2x-loaded host):
20: 7.02, 65, 2.27 s; 12: 7.02, 65; 8: 6.45, 117; 6: 5.46, 226, 2.28 s; 5: 5.12, 299, 1.85 s; 4: 4.43, 507, 2.18 s;
3: 3.91, 1104, 1.99 s (with 1e-7 instead, 8: 16 301 Jacobians; with the trapezoidal rule, 1e-12 and 5: 5.67 per
step but 9 400-9 500 Jacobians, 4.3-4.4 s, E_diss -0.7..+0.2 % over four perturbed starts — the chatter, undamped,
keeps tripping the contractivity test). ``FINITE_FAST`` of the bench = rho_inf 0.95, 1e-12,
5: over four perturbed settled starts 5.11-5.14 per step, 279-344 Jacobians, 1.74-1.92 s wall (313-345x), E_diss
-3.57..-3.59 %, ledger 2.2-2.5 % of E_diss; from the quasi-static start (no settling) 4.6-4.8 per step but
3 800-5 300 Jacobians, E_diss -1.7..-0.3 % (the start-up vibration decays at ~0.998 per step at omega dt ~ 5).
With 1e-12 and 5 at rho_inf 0.99 / 0.9 (two starts each): 5.0-5.1 per step, 1 300-2 100 / 260-280 Jacobians,
E_diss -3.4..-3.5 % / -3.62 %: the offset from the trapezoidal rule does not scale with the damping, it is the
chatter's removal. The same Newton settings speed the settling pre-run (Newmark gamma 0.51, which damps the
chatter too): ~7 s wall for the GOES-like body-rate period instead of ~42 s, in the two bench runs of 08:02 and
08:05 UTC.
A two-exponential form of the symbolic exact law (instead of six exponential calls) changed nothing measurable.
On a large-yield finite hinge (hub + plate, u_y = 0.2 rad, Cardan angles ~0.5 rad, dt = 0.02 s, 100 s) the fast
settings give the same E_diss to 1e-6 relative, ledger 7.7e-5 of E_diss, 5.4 iterations per step against 9.3.
Why that is not the default: E_diss sits 3.6 % below the reference (2.5 % below the
trapezoidal rule's: the chatter's shakedown dissipation, which the damping removes), and this sharply yielding case
is not converged in dt with either scheme (dt = 0.025 s from the same start: +8.0 % with rho_inf 0.95 and 1e-12,
+46 % with the trapezoidal rule, whose start is not settled for that step); from the quasi-static start (rho_inf
0.9, 1e-12, no settling) -4.4..-4.8 %, too close to the 5 % bar, so the settled start stays.

Tried, measured, not kept with the trapezoidal rule (iterations per step; E_diss against the converged reference;
ledger / E_diss):

* ``relativeEpsilon`` 1e-12: 9.7 (1.17x faster, same process); from the settled start -1.6, -0.4, +6.0, +0.6 %
  over four round-off-level perturbed starts (against +0.3..+1.3 % with 1e-7): one of four beyond the 5 % bar.
  What remains at 9.7: from ~120 to ~480 s the wings' first hinge axes sit at a turning point of their slow
  motion and the ~4e-12 rad vibration reverses their increment in ~78 % of the steps, so a kept Jacobian holds
  the other side's slope (contraction 0.46, just under Exudyn's ``modifiedNewtonContractivity`` 0.5); asking for
  a fresh one there (contractivity 0.2-0.4, ``maxModifiedNewtonIterations`` 8-12) costs more in Jacobians
  (4 000-9 000; 36 000-91 000 with 1e-7) than it saves, and a refresh on a schedule (every 5, 20, 80 steps
  through ``mbs.solverSignalJacobianUpdate``) raised the iterations (9.4, 12.1, 12.4 per step).
* Newton tolerance 1e-7 / 1e-6 (9.4 / 6.7 per step): E_diss +25 % / +99 % (with ``relativeEpsilon`` 1e-12,
  tolerance 1e-7: -0.1..+5.6 % over three starts); 1e-10: +55 %, 7 194 Jacobians. (With rho_inf 0.9: 7.5 / 5.9
  per step, ledger 19 % / 290 % of E_diss.)
* dt = 0.1 s (6000 steps): ledger 14-18 % of E_diss; GA's energy error of the tumble (~3e-9 E(0) at 0.05 s,
  ~5e-10 J, already ~5 % of this case's E_diss) grows as dt^2.
* 3, 2, 1 modes per appendage (each from its own settled start): ledger 5.0, 6.0, 5.3 %, E_diss +1.0, -2.8,
  -2.7 % (6 modes: 4.8 %, +0.3 %); 9.6 and 7.0 iterations per step with 3 and 2.
* ``lieGroupSimplifiedKinematicRelations``: 9.1 per step (with 1e-12), E_diss -3.6 %. The per-step Python
  (4.8 %) is not worth compiling further.

Left: a scheme whose E_diss converges in dt on this case (so that the fast settings can be the default), and the
cost per iteration (FFRF mass matrix and right-hand side ~45 %, the symbolic Bouc–Wen torque 14 %) toward the
issue's 1000x goal.

References
----------
.. [1] T. R. Kane, R. R. Ryan, A. K. Banerjee, "Dynamics of a cantilever beam attached to a moving
   base", J. Guidance, Control, and Dynamics 10(2), 139–151, 1987.
"""

from __future__ import annotations

import math

import exudyn as exu
import numba
import numpy as np
from exudyn.itemInterface import (
    MarkerBodyRigid,
    MarkerNodeRigid,
    NodeGenericODE2,
    ObjectConnectorRigidBodySpringDamper,
    ObjectJointGeneric,
    ObjectRigidBody,
    VObjectConnectorRigidBodySpringDamper,
    VObjectJointGeneric,
    VObjectRigidBody,
)
from exudyn.rigidBodyUtilities import GetRigidBodyNode, HomogeneousTransformation, RigidBodyInertia

from spinevo.appendage.finite import (
    FiniteSatellite,
    cardan_angles,
    cardan_matrix,
    cardan_rates,
    finite_layout,
    finite_state_invariants,
)
from spinevo.appendage.model import ReducedSatellite
from spinevo.errors import check
from spinevo.flexible.joints import HingeBank, HingeSpec, cardan_torque_function, check_bouc_wen_for_solver
from spinevo.flexible.model import add_ffrf_body

__all__ = ["FiniteExudynSystem", "build_finite_system", "FINITE_SPIN_RATIO_LIMIT", "hinge_state"]

FINITE_SPIN_RATIO_LIMIT = 0.1
"""Largest body rate / first clamped-root elastic frequency of the finite layout: the neglected
geometric (centrifugal) stiffening of the panel's own modes is ~ ratio^2 of their stiffness,
1 % at 0.1."""


def _rel_rate_J(theta: np.ndarray, thetad: np.ndarray) -> np.ndarray:
    """Relative angular velocity in J from hinge angles and rates (inverse of ``cardan_rates``)."""
    w = np.array([thetad[0], 0.0, 0.0])
    if theta.size > 1:
        w = w + cardan_matrix(theta[:1]) @ np.array([0.0, thetad[1], 0.0])
    return w


@numba.njit(cache=True)
def _rotvec_matrix(v0, v1, v2, R):
    """R = exp([v x]) (Rodrigues), written into R (3, 3)."""
    t2 = v0 * v0 + v1 * v1 + v2 * v2
    if t2 < 1e-12:
        a = 1.0 - t2 / 6.0
        b = 0.5 - t2 / 24.0
    else:
        t = math.sqrt(t2)
        a = math.sin(t) / t
        b = (1.0 - math.cos(t)) / t2
    R[0, 0] = 1.0 - b * (v1 * v1 + v2 * v2)
    R[1, 1] = 1.0 - b * (v0 * v0 + v2 * v2)
    R[2, 2] = 1.0 - b * (v0 * v0 + v1 * v1)
    R[0, 1] = -a * v2 + b * v0 * v1
    R[1, 0] = a * v2 + b * v0 * v1
    R[0, 2] = a * v1 + b * v0 * v2
    R[2, 0] = -a * v1 + b * v0 * v2
    R[1, 2] = -a * v0 + b * v1 * v2
    R[2, 1] = a * v0 + b * v1 * v2


@numba.njit(cache=True)
def _hinge_kernel(q, qd, i_bus, ref_bus, i_app, ref_app, C, nh, u, ud):
    Rb = np.empty((3, 3))
    Ra = np.empty((3, 3))
    BJ = np.empty((3, 3))
    Rr = np.empty((3, 3))
    va = np.empty(3)
    w = np.empty(3)
    _rotvec_matrix(ref_bus[3] + q[i_bus + 3], ref_bus[4] + q[i_bus + 4], ref_bus[5] + q[i_bus + 5], Rb)
    j = 0
    for k in range(i_app.shape[0]):
        i = i_app[k]
        _rotvec_matrix(ref_app[k, 3] + q[i + 3], ref_app[k, 4] + q[i + 4], ref_app[k, 5] + q[i + 5], Ra)
        for r in range(3):
            va[r] = Ra[r, 0] * qd[i + 3] + Ra[r, 1] * qd[i + 4] + Ra[r, 2] * qd[i + 5]  # appendage rate in N
            for c in range(3):
                BJ[r, c] = Rb[r, 0] * C[k, 0, c] + Rb[r, 1] * C[k, 1, c] + Rb[r, 2] * C[k, 2, c]  # J in N
        for r in range(3):
            # relative angular velocity in J: J^T w_app(N) - C^T w_bus(local)
            w[r] = (BJ[0, r] * va[0] + BJ[1, r] * va[1] + BJ[2, r] * va[2]
                    - (C[k, 0, r] * qd[i_bus + 3] + C[k, 1, r] * qd[i_bus + 4] + C[k, 2, r] * qd[i_bus + 5]))
            for c in range(3):
                Rr[r, c] = BJ[0, r] * Ra[0, c] + BJ[1, r] * Ra[1, c] + BJ[2, r] * Ra[2, c]  # J^T R_app
        # Exudyn's xyz Tait-Bryan angles of Rr (RotationMatrix2RotXYZ), as the hinge connector's rotation
        a = math.atan2(-Rr[1, 2], Rr[2, 2])
        u[j] = a
        ud[j] = w[0]
        if nh[k] == 2:
            u[j + 1] = math.atan2(Rr[0, 2], math.sqrt(Rr[1, 2] * Rr[1, 2] + Rr[2, 2] * Rr[2, 2]))
            ud[j + 1] = w[1] * math.cos(a) + w[2] * math.sin(a)
        j += nh[k]


def hinge_state(system: "FiniteExudynSystem"):
    """A function ``(q, qd, u, ud) -> None`` that writes the hinge angles and rates of ``system`` (in
    ``bank.specs`` order) into ``u``, ``ud`` from the system's ODE2 coordinate and rate vectors ``q``,
    ``qd`` (one compiled call: the node rotations exp(reference + coordinates) of the bus and each
    appendage node, their relative rotation in the joint frame and its xyz Tait–Bryan angles, as the
    hinge connector's ``Rotation`` output; the hinge rates as in
    :func:`spinevo.appendage.finite.cardan_rates`). The per-step read of the finite layout: ~1 us
    against ~6 us per connector output call."""
    mbs = system.mbs

    def node(n):
        return int(mbs.GetNodeODE2Index(n)), np.asarray(mbs.GetNodeParameter(n, "referenceCoordinates"), dtype=float)

    i_bus, ref_bus = node(system.n_bus)
    apps = [node(n) for n in system.n_app]
    i_app = np.array([i for i, _ in apps], dtype=np.int64)
    ref_app = np.array([r for _, r in apps], dtype=float).reshape(-1, 6)
    C = np.array([fa.C for fa in system.finite.appendages], dtype=float).reshape(-1, 3, 3)
    nh = np.array([fa.n_hinge for fa in system.finite.appendages], dtype=np.int64)

    def read(q, qd, u, ud):
        _hinge_kernel(q, qd, i_bus, ref_bus, i_app, ref_app, C, nh, u, ud)

    return read


class FiniteExudynSystem:
    """An assembled finite-hinge Exudyn system and the handles to read it.

    Attributes
    ----------
    SC, mbs : Exudyn system container and main system.
    finite : FiniteSatellite
    reduced : ReducedSatellite
    n_bus, o_bus : int
        Bus node and object.
    n_app, o_app : tuple of int
        Rigid node and body (FFRF or rigid) of each appendage.
    n_mod : tuple of int or None
        Elastic-coordinate node of each appendage (None for a rigid one).
    bank : HingeBank
    hinge_index : tuple of (int, int)
        (appendage, axis) of each hinge in ``bank.specs`` order.
    o_conn : tuple of int
        Hinge-moment connector of each appendage (its ``Rotation`` output: the Cardan angles).
    """

    def __init__(self, SC, mbs, finite, n_bus, o_bus, n_app, o_app, n_mod, bank, hinge_index):
        self.SC = SC
        self.mbs = mbs
        self.finite = finite
        self.reduced = finite.reduced
        self.n_bus = n_bus
        self.o_bus = o_bus
        self.n_app = tuple(n_app)
        self.o_app = tuple(o_app)
        self.n_mod = tuple(n_mod)
        self.bank = bank
        self.hinge_index = tuple(hinge_index)

    def _node(self, n):
        OV = exu.OutputVariableType
        g = self.mbs.GetNodeOutput
        return (np.asarray(g(n, OV.Position)), np.asarray(g(n, OV.RotationMatrix)).reshape(3, 3),
                np.asarray(g(n, OV.Velocity)), np.asarray(g(n, OV.AngularVelocityLocal)))

    def read_state(self):
        """(bus_state, panel_states, thetas, thetads) of the current configuration.

        ``bus_state`` = (p, R, v, w_S); ``panel_states[k]`` = (p, R, v, w_P, q, qd) with the
        elastic coordinates; ``thetas[k]``/``thetads[k]`` the hinge angles and rates.
        """
        OV = exu.OutputVariableType
        bus = self._node(self.n_bus)
        Rb, wb = bus[1], bus[3]
        panels, th, thd = [], [], []
        for fa, n, nm in zip(self.finite.appendages, self.n_app, self.n_mod):
            p, R, v, w = self._node(n)
            if nm is None:
                q = qd = np.zeros(0)
            else:
                q = np.atleast_1d(np.asarray(self.mbs.GetNodeOutput(nm, OV.Coordinates), dtype=float))
                qd = np.atleast_1d(np.asarray(self.mbs.GetNodeOutput(nm, OV.Coordinates_t), dtype=float))
            panels.append((p, R, v, w, q, qd))
            R_J = fa.C.T @ Rb.T @ R
            t = cardan_angles(R_J, fa.n_hinge)
            w_rel = fa.C.T @ (Rb.T @ (R @ w) - wb)
            th.append(t)
            thd.append(cardan_rates(t, w_rel, fa.n_hinge))
        return bus, panels, th, thd

    def invariants(self, state=None):
        """(T, H_N, reduced coordinates per appendage [theta, q], rates, hinge u, hinge u').

        ``state``: the output of :meth:`read_state` (read now if None)."""
        bus, panels, th, thd = self.read_state() if state is None else state
        T, H, _, _ = finite_state_invariants(self.finite, bus, panels)
        qs = [np.concatenate([t, ps[4]]) for t, ps in zip(th, panels)]
        qds = [np.concatenate([t, ps[5]]) for t, ps in zip(thd, panels)]
        u = np.array([th[a][j] for a, j in self.hinge_index])
        ud = np.array([thd[a][j] for a, j in self.hinge_index])
        return T, H, qs, qds, u, ud

    def elastic_energy(self, qs) -> float:
        """Modal strain energy of the elastic coordinates [J] (``qs`` as from :meth:`invariants`)."""
        return sum(0.5 * float(q[fa.n_hinge:] @ fa.K_el @ q[fa.n_hinge:])
                   for fa, q in zip(self.finite.appendages, qs))


def build_finite_system(reduced: ReducedSatellite, omega_S, R_NS, joint_callback: str = "symbolic",
                        q0=None, qd0=None, z0=None, finite: FiniteSatellite | None = None,
                        branch: str = "exact") -> FiniteExudynSystem:
    """Assemble the free-floating system with finite-rotation hinges.

    Parameters
    ----------
    reduced : ReducedSatellite
    omega_S : (3,)
        Initial angular velocity of the bus in S [rad/s]; the appendages rotate with it plus
        their initial hinge rates.
    R_NS : (3, 3)
        Initial bus attitude, ``v_N = R_NS v_S``.
    joint_callback : {"symbolic", "python"}
    q0, qd0 : sequence of ndarray, optional
        Per appendage, the same layout as the modal model's reduced coordinates: the n_h
        hinge angles (here the exact Cardan angles) [rad], then the fixed-interface modal
        coordinates; and their rates. Default 0.
    z0 : sequence of float, optional
        Initial Bouc–Wen states per hinge axis.
    finite : FiniteSatellite, optional
        :func:`spinevo.appendage.finite.finite_layout` of ``reduced`` (computed if None).
    branch : {"exact", "fixed"}
        In-step Bouc–Wen law of the hinges (:class:`spinevo.flexible.joints.HingeBank`).

    Notes
    -----
    The system's centre of mass is placed at the inertial origin and its total linear
    momentum is zero (the initial node velocities are shifted by the CoM velocity, which
    changes no angular rate and no hinge rate).
    """
    finite = finite_layout(reduced) if finite is None else finite
    structure = reduced.structure
    omega_S = np.asarray(omega_S, dtype=float)
    R_NS = np.asarray(R_NS, dtype=float)
    omega_N = R_NS @ omega_S
    n_app = len(finite.appendages)
    thetas, thetads, qe, qde = [], [], [], []
    for k, fa in enumerate(finite.appendages):
        n_r = fa.n_hinge + fa.n_el
        qk = np.zeros(n_r) if q0 is None else np.asarray(q0[k], dtype=float)
        qdk = np.zeros(n_r) if qd0 is None else np.asarray(qd0[k], dtype=float)
        check(qk.shape == (n_r,) and qdk.shape == (n_r,), f"q0/qd0[{k}]", (qk.shape, qdk.shape), f"shape ({n_r},)")
        if fa.n_hinge == 2:
            check(abs(qk[1]) < 0.5 * np.pi, f"q0[{k}][1]", float(qk[1]),
                  "a second Cardan angle with |theta_2| < 90 deg (gimbal limit)")
        thetas.append(qk[:fa.n_hinge])
        thetads.append(qdk[:fa.n_hinge])
        qe.append(qk[fa.n_hinge:])
        qde.append(qdk[fa.n_hinge:])
    # initial node states with the bus node at the origin, then shift to CoM = 0, P = 0
    R_NP = [R_NS @ fa.C @ cardan_matrix(t) for fa, t in zip(finite.appendages, thetas)]
    w_P = [Rk.T @ (omega_N + R_NS @ fa.C @ _rel_rate_J(t, td))
           for fa, t, td, Rk in zip(finite.appendages, thetas, thetads, R_NP)]
    p_P = [R_NS @ fa.hinge for fa in finite.appendages]

    def states(pb):
        bus = (pb, R_NS, np.cross(omega_N, pb), omega_S)
        panels = [(pb + p, Rk, np.cross(omega_N, pb + p), w, q, qd)
                  for p, Rk, w, q, qd in zip(p_P, R_NP, w_P, qe, qde)]
        return bus, panels

    _, _, r_cm, _ = finite_state_invariants(finite, *states(np.zeros(3)))
    pb = -r_cm
    _, _, _, v_cm = finite_state_invariants(finite, *states(pb))

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    n_bus = mbs.AddNode(GetRigidBodyNode(exu.NodeType.RotationRotationVector, position=list(pb),
                                         velocity=list(np.cross(omega_N, pb) - v_cm), rotationMatrix=R_NS,
                                         angularVelocity=list(omega_N)))
    bus = structure.bus
    rbi = RigidBodyInertia(mass=bus.mass, inertiaTensor=bus.inertia, com=bus.center, inertiaTensorAtCOM=True)
    o_bus = mbs.AddObject(ObjectRigidBody(nodeNumber=n_bus, mass=bus.mass, inertia=list(rbi.GetInertia6D()),
                                          centerOfMass=list(bus.center), visualization=VObjectRigidBody(show=False)))
    specs, index, nodes, objs, mods, app_hinges = [], [], [], [], [], []
    for k, (app, fa) in enumerate(zip(structure.appendages, finite.appendages)):
        pk = pb + p_P[k]
        nk = mbs.AddNode(GetRigidBodyNode(exu.NodeType.RotationRotationVector, position=list(pk),
                                          velocity=list(np.cross(omega_N, pk) - v_cm), rotationMatrix=R_NP[k],
                                          angularVelocity=list(R_NP[k] @ w_P[k])))
        if fa.n_el == 0:
            rbi = RigidBodyInertia(mass=fa.mass, inertiaTensor=fa.inertia_about_com(), com=fa.center_of_mass,
                                   inertiaTensorAtCOM=True)
            ok = mbs.AddObject(ObjectRigidBody(nodeNumber=nk, mass=fa.mass, inertia=list(rbi.GetInertia6D()),
                                               centerOfMass=list(fa.center_of_mass),
                                               visualization=VObjectRigidBody(show=False)))
            nm = None
        else:
            nm = mbs.AddNode(NodeGenericODE2(numberOfODE2Coordinates=fa.n_el, referenceCoordinates=[0.0] * fa.n_el,
                                             initialCoordinates=list(qe[k]), initialCoordinates_t=list(qde[k])))
            ok = add_ffrf_body(mbs, nk, nm, fa.positions, fa.masses, fa.Psi, fa.M_el, fa.K_el)
        nodes.append(nk)
        objs.append(ok)
        mods.append(nm)
        bw = app.joint.bouc_wen
        if bw is not None:
            check_bouc_wen_for_solver(bw, f"appendages[{k}].joint")
        hs = []
        for j in range(fa.n_hinge):
            hs.append(len(specs))
            specs.append(HingeSpec(appendage=k, axis=j, node=nk, k_el=app.joint.elastic_stiffness,
                                   c=app.joint.c, bw=bw))
            index.append((k, j))
        app_hinges.append(hs)
    bank = HingeBank(specs, z0=z0, branch=branch)
    bank.set_initial(np.array([thetas[a][j] for a, j in index]), np.array([thetads[a][j] for a, j in index]))
    o_conn, conns = [], []
    for k, fa in enumerate(finite.appendages):
        m_bus = mbs.AddMarker(MarkerBodyRigid(bodyNumber=o_bus, localHT=HomogeneousTransformation(fa.C, fa.hinge)))
        m_app = mbs.AddMarker(MarkerNodeRigid(nodeNumber=nodes[k]))
        locked = [1, 1, 1, 0, 1, 1] if fa.n_hinge == 1 else [1, 1, 1, 0, 0, 1]
        mbs.AddObject(ObjectJointGeneric(markerNumbers=[m_bus, m_app], constrainedAxes=locked,
                                         visualization=VObjectJointGeneric(show=False)))
        uf = cardan_torque_function(bank, mbs, app_hinges[k], joint_callback)
        conns.append(uf)
        o_conn.append(mbs.AddObject(ObjectConnectorRigidBodySpringDamper(
            markerNumbers=[m_bus, m_app], springForceTorqueUserFunction=uf,
            visualization=VObjectConnectorRigidBodySpringDamper(show=False))))
    mbs.Assemble()
    sysobj = FiniteExudynSystem(SC, mbs, finite, n_bus, o_bus, nodes, objs, mods, bank, index)
    sysobj.o_conn = tuple(o_conn)
    sysobj._user_functions = conns  # keep the user functions alive with the system
    check(n_app == len(nodes), "appendages", n_app, "one node per appendage")
    return sysobj

"""Solve a free-floating flexible satellite; invariants, energy ledger and run status.

Every run reports, at its save times: the bus angular velocity and attitude in the
principal frame B of the undeformed satellite, the total angular momentum H_N of bus +
appendages about the system centre of mass, the total mechanical energy E (rigid and
elastic kinetic, modal strain energy, joint spring and recoverable hysteretic energy),
the cumulated hysteretic dissipation E_diss and viscous dissipation E_visc, and the
ledger E(0) - E(t) - E_diss(t) - E_visc(t), which must stay within
``settings.ledger_tolerance * E(0)`` and, for a model with a dissipative joint, within
``settings.dissipation_tolerance`` of the energy dissipated in the run (plus a round-off
floor ``settings.ledger_floor * E(0)``); otherwise the run's status is "ledger" and the
message names the bound that failed.

H_N and the kinetic energy are computed from the state through the same point cloud that
defines the FFRF bodies (sum of m_i r_i x v_i), so they are the model's exact invariants;
Exudyn's own ``KineticEnergy`` output is an independent check (tests). Recording: at a save the
post-step function only copies the system's ODE2 vectors and the hinge accounts into preallocated
rows; the invariants of all saves are computed after the solve, at once
(:mod:`spinevo.flexible.recording`), so a 0.1-s save cadence costs a few percent of the
integration instead of several times it. Both hinge layouts
(``FlexibleSettings.hinge``: "modal", :mod:`spinevo.flexible.model`; "finite",
:mod:`spinevo.flexible.finite`) report the same quantities with the same meaning: in the finite
layout they come from every appendage node's state, the hinge angles are the exact (Cardan)
joint angles and ``modal[k]`` lists the hinge angles then the fixed-interface coordinates, as in
the modal layout. The kinematic-tree layout ("tree", :mod:`spinevo.flexible.tree`: rigid appendages,
linear hinges, explicit RK) reports the same quantities, computed after the solve from the minimal
coordinates its Exudyn sensors stored at every step (no Python inside the solver loop).

Guards. A run whose kinetic energy drops below |H_N|^2 / (2 I_max) (I_max of the instantaneous
configuration) fails with status "energy". A run outside its layout's validity range gets status
"validity" with a message naming the limit and the remedy: the modal hinge beyond
``MODAL_ANGLE_LIMIT`` or ``MODAL_SPIN_RATIO_LIMIT`` (use ``hinge="finite"``), the finite layout
beyond ``spinevo.flexible.finite.FINITE_SPIN_RATIO_LIMIT`` (spin / first clamped-root elastic
mode) or ``CARDAN_ANGLE_LIMIT``, the tree layout beyond ``CARDAN_ANGLE_LIMIT`` or
``spinevo.flexible.tree.TREE_ANGLE_LIMIT`` (its hub's Tait–Bryan base angles). The finite layout's
Bouc–Wen yield-scale limit ``FINITE_MIN_YIELD`` does not apply to a run from a settled start
(``FlexibleSettings.settle``, :func:`settle_finite_start`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import exudyn as exu
import numpy as np
import scipy.interpolate

from spinevo.appendage.model import ReducedSatellite
from spinevo.errors import check
from spinevo.flexible.finite import FINITE_SPIN_RATIO_LIMIT, build_finite_system, hinge_state
from spinevo.flexible.model import ExudynSystem, build_system
from spinevo.flexible.settings import FlexibleSettings
from spinevo.flexible.tree import TREE_ANGLE_LIMIT, build_tree_system, solve_tree, tree_invariants, tree_kinematics
from spinevo.flexible.recording import SaveBuffer, cloud_moments, combine, floor_ok, node_states, rigid_moments
from spinevo.flexible.tree_record import tree_record
from spinevo.rotations import from_exudyn_rotation_matrix, to_exudyn_rotation_matrix

__all__ = ["FlexibleRun", "run_flexible", "mechanical_energy", "ledger_status", "energy_floor_status",
           "validity_status", "FINITE_MIN_YIELD", "SettledStart", "settle_finite_start", "FINITE_SETTLE_GAMMA",
           "MODAL_ANGLE_LIMIT", "MODAL_SPIN_RATIO_LIMIT", "CARDAN_ANGLE_LIMIT"]


@dataclass(frozen=True, eq=False)
class FlexibleRun:
    """Result of :func:`run_flexible` (arrays over the n save times).

    Attributes
    ----------
    t : (n,) [s]
    omega_B : (n, 3) bus angular velocity in B [rad/s]
    q_BN : (n, 4) scalar-first attitude of B
    H_N : (n, 3) total angular momentum about the system CoM, inertial [N m s]
    energy : (n,) total mechanical energy [J]
    kinetic, elastic, joint : (n,) its parts [J] (joint includes the recoverable
        hysteretic energy (1-a) k z^2 / 2A)
    E_diss : (n,) cumulated hysteretic dissipation [J] (non-decreasing)
    E_visc : (n,) cumulated viscous joint dissipation [J]
    W_h : (n,) cumulated absorbed hysteretic work (1-a) k int z du [J] (seed eq. 15)
    ledger : (n,) E(0) - E(t) - E_diss(t) - E_visc(t) [J]
    hinge_angles : (n, n_hinge) [rad] (Craig–Bampton hinge coordinates in the modal layout, the
        exact Cardan joint angles in the finite and tree ones); z : (n, n_hinge) Bouc–Wen states
        [rad] (zero in the tree layout, which has no Bouc–Wen hinge)
    modal : tuple of (n, n_r) reduced coordinates per appendage (hinge angles, then the
        fixed-interface modal coordinates, in the modal and finite layouts; the hinge angles only
        in the tree layout, whose appendages are rigid)
    status : "ok" | "ledger" | "momentum" | "solver" (bounds: :func:`ledger_status`) | "energy"
        (kinetic energy below |H_N|^2/2 I_max: :func:`energy_floor_status`) | "validity" (outside
        the hinge layout's range: :func:`validity_status`)
    message : str (names the failed bound)
    wall_time : float [s]; steps : int
    newton_iterations, jacobians : int
        Exudyn's Newton iterations and Jacobian computations over the run (implicit solver; 0 for the
        explicit ones and the tree layout).
    """

    t: np.ndarray
    omega_B: np.ndarray
    q_BN: np.ndarray
    H_N: np.ndarray
    energy: np.ndarray
    kinetic: np.ndarray
    elastic: np.ndarray
    joint: np.ndarray
    E_diss: np.ndarray
    E_visc: np.ndarray
    W_h: np.ndarray
    ledger: np.ndarray
    hinge_angles: np.ndarray
    z: np.ndarray
    modal: tuple
    status: str
    message: str
    wall_time: float
    steps: int
    settings: FlexibleSettings = field(default_factory=FlexibleSettings)
    newton_iterations: int = 0
    jacobians: int = 0

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def momentum_drift(self) -> float:
        """max_t |H_N(t) - H_N(0)| / |H_N(0)|."""
        return float(np.max(np.linalg.norm(self.H_N - self.H_N[0], axis=1)) / np.linalg.norm(self.H_N[0]))

    @property
    def dynamic_inertia(self) -> np.ndarray:
        """I_d = |H_N|^2 / (2 T) with the total kinetic energy, (n,) [kg m^2].

        It relaxes toward the (deformed) major moment as the joints dissipate; note that a
        centrifugally deflected structure can have I_d slightly above the undeformed I_max.
        """
        return np.einsum("ij,ij->i", self.H_N, self.H_N) / (2.0 * self.kinetic)

    def ledger_drift(self) -> float:
        """max_t |ledger(t)| / E(0)."""
        return float(np.max(np.abs(self.ledger)) / abs(self.energy[0]))

    def ledger_over_dissipation(self) -> float:
        """max_t |ledger(t)| / (E_diss + E_visc)(t_end) (inf if nothing was dissipated)."""
        loss = float(self.E_diss[-1] + self.E_visc[-1])
        L = float(np.max(np.abs(self.ledger)))
        return L / loss if loss > 0 else (0.0 if L == 0 else float("inf"))


def mechanical_energy(system: ExudynSystem, qs, T: float):
    """(E, elastic, joint) from the kinetic energy and the reduced coordinates."""
    el = sum(0.5 * float(q @ am.K_red @ q) for am, q in zip(system.reduced.appendages, qs))
    u = np.array([qs[a][j] for a, j in system.hinge_index])
    jt = system.bank.joint_potential(u, system.bank.z)
    return T + el + jt, el, jt


def _max_eigen_inertia(bus, rc, J_bus_N, clouds) -> float:
    """Largest principal moment about the CoM of bus + point clouds (inertial axes) [kg m^2]."""
    m = bus.mass + sum(float(mk.sum()) for _, mk in clouds)
    c = (bus.mass * rc + sum(mk @ r for r, mk in clouds)) / m
    d = rc - c
    J = J_bus_N + bus.mass * (d @ d * np.eye(3) - np.outer(d, d))
    for r, mk in clouds:
        x = r - c
        J = J + np.einsum("p,pij->ij", mk, np.einsum("pk,pk->p", x, x)[:, None, None] * np.eye(3)
                          - x[:, :, None] * x[:, None, :])
    return float(np.linalg.eigvalsh(0.5 * (J + J.T))[-1])


def modal_max_inertia(reduced: ReducedSatellite, qs) -> float:
    """I_max of the instantaneous deformed configuration of the modal layout [kg m^2]."""
    bus = reduced.structure.bus
    clouds = [(am.cloud.positions + (am.Psi @ q).reshape(-1, 3), am.cloud.masses)
              for am, q in zip(reduced.appendages, qs)]
    return _max_eigen_inertia(bus, bus.center, bus.inertia, clouds)


def finite_max_inertia(finite, bus_state, panels) -> float:
    """I_max of the instantaneous configuration of the finite layout, from the nodes' states [kg m^2]."""
    bus = finite.structure.bus
    p, R = bus_state[0], bus_state[1]
    clouds = []
    for fa, (pk, Rk, _, _, q, _) in zip(finite.appendages, panels):
        x = fa.positions if fa.n_el == 0 else fa.positions + (fa.Psi @ q).reshape(-1, 3)
        clouds.append((pk + x @ Rk.T, fa.masses))
    return _max_eigen_inertia(bus, p + R @ bus.center, R @ bus.inertia @ R.T, clouds)


def _simulation_settings(settings: FlexibleSettings, t_end: float, n_steps: int):
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.startTime = 0.0
    ti.endTime = t_end
    ti.numberOfSteps = n_steps
    ti.automaticStepSize = False
    # fixed step; optionally halve it (down to dt/64) where Newton fails, e.g. at a sharp
    # Bouc-Wen reversal with a tiny yield scale, instead of failing the run
    ti.adaptiveStep = bool(settings.step_reduction)
    ti.minimumStepSize = settings.dt / 64.0
    ti.verboseMode = 0
    ti.generalizedAlpha.spectralRadius = settings.spectral_radius
    ti.newton.relativeTolerance = settings.newton_tolerance
    ti.newton.absoluteTolerance = 1e-14
    ti.newton.maxIterations = 25
    ss.solution.file.write = False
    ss.show.statistics = False
    ss.show.computationTime = False
    ss.parallel.numberOfThreads = 1
    return ss


_SOLVER_TYPES = {"GA": exu.DynamicSolverType.GeneralizedAlpha, "RK44": exu.DynamicSolverType.RK44,
                 "RK67": exu.DynamicSolverType.RK67}


def _attitude_S(structure, q_BN):
    """dcm_BS and Exudyn's R_NS from the attitude of B."""
    _, dcm_BS = structure.principal_inertia()
    R_NB = to_exudyn_rotation_matrix(np.asarray(q_BN, dtype=float))
    return dcm_BS, R_NB @ dcm_BS


def run_flexible(reduced: ReducedSatellite, omega_B, q_BN=(1.0, 0.0, 0.0, 0.0), t_end: float = 600.0,
                 settings: FlexibleSettings | None = None, *, save_every: float | None = None,
                 initial=None) -> FlexibleRun:
    """Integrate the free-floating flexible satellite (torque-free, no gravity).

    Parameters
    ----------
    reduced : ReducedSatellite
        The reduced satellite (:func:`spinevo.appendage.model.reduce_satellite`; reuse it
        across runs of the same structure).
    omega_B : array_like, shape (3,)
        Initial angular velocity of the undeformed assembly in B [rad/s].
    q_BN : array_like, shape (4,)
        Initial attitude (scalar-first, N -> B).
    t_end : float
        Simulated time [s].
    settings : FlexibleSettings
    save_every : float, optional
        Save interval [s] (rounded to whole steps); default ~200 saves. Long runs (hours of
        simulated time, e.g. the loop-closure regime) only need a coarse ``save_every``:
        the energy accounts are committed every step, saving is decimated, memory grows
        with the number of saves only.
    initial : dict, optional
        ``{"q": [q_k], "qd": [qd_k], "z": [z_j]}`` initial reduced coordinates/rates per
        appendage and Bouc–Wen states per hinge (default: undeformed, z = 0); see
        :func:`spinevo.appendage.quasistatic.quasi_static_initial`.

    Returns
    -------
    FlexibleRun
    """
    settings = FlexibleSettings() if settings is None else settings
    omega_B = np.asarray(omega_B, dtype=float)
    check(omega_B.shape == (3,) and np.all(np.isfinite(omega_B)), "omega_B", omega_B, "a finite 3-vector [rad/s]")
    check(isinstance(t_end, (int, float)) and np.isfinite(t_end) and t_end > 0, "t_end", t_end, "a time > 0 s")
    n_steps = max(1, int(round(t_end / settings.dt)))
    dt = t_end / n_steps
    stride = max(1, n_steps // 200) if save_every is None else max(1, int(round(save_every / dt)))
    dcm_BS, R_NS = _attitude_S(reduced.structure, q_BN)
    initial = {} if initial is None else initial
    if settings.hinge == "tree":
        return _run_tree(reduced, dcm_BS, R_NS, dcm_BS.T @ omega_B, float(t_end), n_steps, stride, settings, initial)
    settle = None
    if settings.hinge == "finite" and settings.settle > 0:
        settle = settle_finite_start(reduced, omega_B, q_BN, initial, settings)
        if settle.status in ("solver", "energy"):
            return replace(settle.run, message=f"settling pre-run of the finite layout: {settle.run.message}")
        omega_B, initial = settle.omega_B, settle.initial
        dcm_BS, R_NS = _attitude_S(reduced.structure, settle.q_BN)
    run, _ = _solve(reduced, dcm_BS, R_NS, omega_B, float(t_end), n_steps, dt, stride, settings, initial,
                    settled=settle)
    return run


FINITE_SETTLE_GAMMA = 0.51
"""Newmark gamma of the finite layout's settling pre-run (``FlexibleSettings.settle``; beta = (gamma + 1/2)^2 / 4).
Above 1/2 the trapezoidal rule damps a mode of frequency w at the rate ~ (gamma - 1/2) w^2 dt / 2 (and one with
w dt >> 1 by 100x within ~260 steps: per-step factor 0.983 at w dt = 5.3, the GOES-like 17-Hz mode) while it
shifts a slow quasi-static response by only ~ (gamma - 1/2) dt times its rate: 0.01 keeps that shift ~1e-11 rad
on the GOES-like hinge (rates ~3e-8 rad/s at dt = 0.05 s)."""


@dataclass(frozen=True, eq=False)
class SettledStart:
    """The state a finite-layout run starts from after its settling pre-run (:func:`settle_finite_start`).

    Attributes
    ----------
    omega_B : (3,) bus angular velocity in B at the end of the pre-run [rad/s]
    q_BN : (4,) attitude of B then (scalar-first)
    initial : dict
        ``{"q", "qd", "z"}``: hinge angles and elastic coordinates, their rates, Bouc–Wen states then.
    t_settle : float
        Simulated length of the pre-run [s].
    wall_time : float [s]
    status : str
        The pre-run's :class:`FlexibleRun` status ("ledger" is possible: the numerical damping drains
        energy outside the accounts; after "solver" or "energy" the state is not a start).
    run : FlexibleRun
        The pre-run itself.
    """

    omega_B: np.ndarray
    q_BN: np.ndarray
    initial: dict
    t_settle: float
    wall_time: float
    status: str
    run: FlexibleRun


def settle_finite_start(reduced: ReducedSatellite, omega_B, q_BN=(1.0, 0.0, 0.0, 0.0), initial=None,
                        settings: FlexibleSettings | None = None, periods: int | None = None) -> SettledStart:
    """Settle a finite-layout start onto the finite model's own steady motion (``FlexibleSettings.settle``).

    A start taken from another model — e.g. :func:`spinevo.appendage.quasistatic.quasi_static_initial`,
    which lacks the finite hinge's centrifugal stiffening — sits slightly off the finite model's
    equilibrium (on the GOES-like wing hinge by ~4e-10 rad) and so starts free vibrations of its hinge
    and elastic modes that nothing damps (rho_inf = 1); a sharply yielding Bouc–Wen hinge dissipates at
    first order in their amplitude (:mod:`spinevo.flexible.finite`, "Sharp yielding"). This runs the same
    finite model from that start for ``periods`` body-rate periods with the committed Bouc–Wen law and
    the trapezoidal rule's Newmark gamma raised to :data:`FINITE_SETTLE_GAMMA`, which damps those
    vibrations (and lets z settle on the finite model's own hysteresis loop), and returns the state at
    its end — bus rates and attitude included: the same tumble to within the momentum bound of a run
    (the damped step does not conserve H_N exactly: over one GOES-like period |H_N| drops by 1.9e-5 and
    T by 3.8e-5 relative with 6 modes per appendage, 2.1e-5 and 4.2e-5 with 1), at a phase the flexible
    model sets (its tumble period differs from the rigid body's: omega_B ends ~1e-4 relative from where it
    started).

    Parameters
    ----------
    reduced, omega_B, q_BN, initial : as :func:`run_flexible`
    settings : FlexibleSettings
        The run's settings (``hinge="finite"``); its ``dt``, Newton settings and callback are used.
    periods : int, optional
        Length of the pre-run in whole body-rate periods (:func:`spinevo.appendage.quasistatic.body_rate_period`),
        so that it ends near the phase it started from; default ``settings.settle``.

    Returns
    -------
    SettledStart
    """
    from spinevo.appendage.quasistatic import body_rate_period

    settings = FlexibleSettings(hinge="finite") if settings is None else settings
    check(settings.hinge == "finite", "settings.hinge", settings.hinge, "'finite' (the settling pre-run is "
          "the finite layout's start)")
    periods = settings.settle if periods is None else periods
    check(isinstance(periods, int) and periods >= 1, "periods", periods, "a whole number of body-rate periods >= 1")
    omega_B = np.asarray(omega_B, dtype=float)
    t_settle = float(periods) * body_rate_period(reduced.structure, omega_B)
    n_steps = max(1, int(round(t_settle / settings.dt)))
    dt = t_settle / n_steps
    dcm_BS, R_NS = _attitude_S(reduced.structure, q_BN)
    run, system = _solve(reduced, dcm_BS, R_NS, omega_B, t_settle, n_steps, dt, n_steps, settings,
                         {} if initial is None else initial, newmark_gamma=FINITE_SETTLE_GAMMA)
    bus, panels, th, thd = system.read_state()
    start = {"q": [np.concatenate([t, p[4]]) for t, p in zip(th, panels)],
             "qd": [np.concatenate([t, p[5]]) for t, p in zip(thd, panels)], "z": list(system.bank.z)}
    return SettledStart(omega_B=dcm_BS @ bus[3], q_BN=from_exudyn_rotation_matrix(bus[1] @ dcm_BS.T),
                        initial=start, t_settle=t_settle, wall_time=run.wall_time, status=run.status,
                        run=run)


def _solve(reduced, dcm_BS, R_NS, omega_B, t_end, n_steps, dt, stride, settings, initial, *, newmark_gamma=None,
           settled=None):
    """The Exudyn solve of :func:`run_flexible` (modal and finite layouts): (FlexibleRun, system).
    ``newmark_gamma``: the finite layout's Newmark gamma (settling pre-run; default 1/2, the trapezoidal
    rule); ``settled``: the :class:`SettledStart` the run starts from, if any (for the validity guard)."""
    finite = settings.hinge == "finite"
    if finite:
        system = build_finite_system(reduced, dcm_BS.T @ omega_B, R_NS, settings.joint_callback,
                                     q0=initial.get("q"), qd0=initial.get("qd"), z0=initial.get("z"),
                                     branch=settings.branch)
    else:
        system = build_system(reduced, dcm_BS.T @ omega_B, R_NS, settings.joint_callback,
                              q0=initial.get("q"), qd0=initial.get("qd"), z0=initial.get("z"),
                              branch=settings.branch)
    mbs, bank = system.mbs, system.bank
    # per save: the system's ODE2 vectors and the hinge bank's accounts copied into preallocated rows;
    # the invariants are computed over all saves after the solve
    slices = _node_slices(system, finite)
    buf = SaveBuffer(n_steps // stride + 3, len(system.hinge_index), mbs.systemData.ODE2Size())

    counter = [0]
    last = {}
    clock = {"t_prev": 0.0, "next": stride * dt}
    n_mod = system.n_mod
    hidx = system.hinge_index
    sd = mbs.systemData

    if finite:
        # hinge angles and relative rates from the system's ODE2 vectors (one compiled call: the
        # connectors' Rotation / AngularVelocityLocal outputs computed from the node coordinates, ~1 us
        # against ~6 us per output call); the vectors are reused by a save at this step
        read = hinge_state(system)
        n_h = len(hidx)
        u_buf, ud_buf = np.zeros(n_h), np.zeros(n_h)

        def hinge_now():
            q_all, qd_all = sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t()
            last["q"], last["qd"] = q_all, qd_all
            read(q_all, qd_all, u_buf, ud_buf)
            return u_buf, ud_buf
    else:
        # global ODE2 indices of the hinge coordinates: one vector read per step instead of one
        # call per node (the post-step runs every step)
        gidx = np.array([mbs.GetNodeODE2Index(n_mod[a]) + j for a, j in hidx], dtype=int)

        def hinge_now():
            q_all, qd_all = sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t()
            last["q"], last["qd"] = q_all, qd_all  # reused by a save at this step
            return q_all[gidx], qd_all[gidx]

    def post_step(mbs_, t):
        # the actual step: with settings.step_reduction a failed step is retried at dt/2, dt/4, ...
        h = t - clock["t_prev"]
        clock["t_prev"] = t
        u_now, ud_now = hinge_now()
        bank.commit(u_now, ud_now, h)
        counter[0] += h > 0.0  # Exudyn also calls the post-step once at t = 0 (h = 0): not a step
        if t >= clock["next"] - 1e-6 * dt or t >= t_end - 1e-6 * dt:
            if buf.n < buf.t.size:
                buf.add(t, bank, u_now, last["q"], last["qd"])
            while clock["next"] <= t + 1e-6 * dt:
                clock["next"] += stride * dt
        return True

    buf.add(0.0, bank, hinge_now()[0], sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t())
    mbs.SetPostStepUserFunction(post_step)
    ss = _simulation_settings(settings, float(t_end), n_steps)
    if settings.bouc_wen_branch == "checked" and any(sp.bw is not None for sp in bank.specs):
        bank.install_branch_check(mbs, ss, lambda: hinge_now()[0])
    if finite:
        ga = ss.timeIntegration.generalizedAlpha
        if newmark_gamma is not None or settings.spectral_radius == 1.0:
            # the trapezoidal rule (or the settling pre-run's damped Newmark) with index-2 constraints
            ga.useNewmark = True
            ga.useIndex2Constraints = True
            if newmark_gamma is not None:
                ga.newmarkGamma = newmark_gamma
                ga.newmarkBeta = 0.25 * (newmark_gamma + 0.5) ** 2
        else:
            # rho_inf < 1: Chung-Hulbert generalized-alpha with index-3 constraints (Exudyn's index-2 path
            # fails with it: "DYNAMIC SOLVER FAILED" on the GOES-like period)
            ga.useNewmark = False
            ga.useIndex2Constraints = False
        # modified Newton (Jacobian reused across steps): 4x cheaper per step on the hub + plate
        # case (92 vs 352 us) with the same converged state (energies agree to 1e-9 relative)
        ss.timeIntegration.newton.useModifiedNewton = True
        if any(sp.bw is not None for sp in bank.specs):
            # with a Bouc-Wen hinge a step may take up to FINITE_MODIFIED_NEWTON_ITERATIONS iterations on the
            # old Jacobian before it is rebuilt (Exudyn's default 8): the GOES-like period needs ~9 per step
            # at the law's kink, which a fresh Jacobian does not lower, so the default rebuilt it on every
            # other step (6350 numerical Jacobians in 12 000 steps, 35 % of the run) for nothing; with 20:
            # 36. Smooth hinges keep the default: there a rebuilt Jacobian does help (hub + plate, linear
            # hinge swinging 30 deg: 7.7 iterations and 1200 Jacobians per 600 s with 8, 13.1 and 290 with
            # 20, 1.5x slower)
            ss.timeIntegration.newton.maxModifiedNewtonIterations = FINITE_MODIFIED_NEWTON_ITERATIONS
    if settings.modified_newton_iterations is not None:
        ss.timeIntegration.newton.maxModifiedNewtonIterations = settings.modified_newton_iterations
    if settings.jacobian_epsilon is not None:
        ss.timeIntegration.newton.numericalDifferentiation.relativeEpsilon = settings.jacobian_epsilon
    status, message = "ok", ""
    wall = time.perf_counter()
    try:
        mbs.SolveDynamic(ss, solverType=_SOLVER_TYPES[settings.solver])
    except Exception as exc:  # Exudyn raises plain RuntimeError/ValueError on Newton failure
        status, message = "solver", f"Exudyn solver failed after {counter[0]} steps: {exc}"
    solver_it = mbs.sys["dynamicSolver"].it if "dynamicSolver" in mbs.sys else None
    newton = (0, 0) if solver_it is None else (int(solver_it.newtonStepsCount), int(solver_it.newtonJacobiCount))
    if (clock["t_prev"] < t_end - 1e-6 * dt) and status == "ok":
        status, message = "solver", f"solver stopped at t = {clock['t_prev']:.6g} s of {t_end:.6g} s"
    ns = buf.n
    out = _saved_invariants(system, finite, slices, buf.Q[:ns], buf.QD[:ns])
    wall = time.perf_counter() - wall
    t_s = buf.t[:ns]
    Ed, Ev, Wh = (buf.acc[:ns, j] for j in range(3))
    u_s, z_s = buf.u[:ns], buf.z[:ns]
    jt = _joint_potential(bank, u_s, z_s)
    E = out["T"] + out["elastic"] + jt
    ledger = E[0] - E - Ed - Ev
    H = out["H"]
    dcm_BN = dcm_BS[None] @ np.swapaxes(out["R"], 1, 2)
    if np.all(np.isfinite(dcm_BN)):
        q_out = from_exudyn_rotation_matrix(np.swapaxes(dcm_BN, 1, 2))
    else:  # a diverged explicit run: report it through the status, not a conversion error
        q_out = np.full((dcm_BN.shape[0], 4), np.nan)
        if status == "ok":
            status, message = "solver", f"non-finite attitude: the integration diverged (dt = {dt:.3g} s)"
    if finite:
        cols = np.cumsum([0] + [fa.n_hinge for fa in system.finite.appendages])
        modal = tuple(np.column_stack([u_s[:, cols[k]:cols[k + 1]], qe])
                      for k, qe in enumerate(out["q"]))
    else:
        modal = tuple(out["q"])
    run = dict(t=t_s, omega_B=out["w"] @ dcm_BS.T, q_BN=q_out, H_N=H, energy=E, kinetic=out["T"],
               elastic=out["elastic"], joint=jt, E_diss=Ed, E_visc=Ev, W_h=Wh, ledger=ledger,
               hinge_angles=u_s, z=z_s, modal=modal, wall_time=wall, steps=counter[0], settings=settings,
               newton_iterations=newton[0], jacobians=newton[1])
    if status == "ok":
        status, message = ledger_status(ledger, E, Ed[-1] + Ev[-1], H, settings, dt,
                                        dissipative=bank_is_dissipative(bank))
    if status != "solver" and not np.all(floor_ok(out["T"], H, out["J"])):  # flagged: name it with I_max
        floor = energy_floor_status(out["T"], H, np.linalg.eigvalsh(out["J"])[:, -1])
        if floor is not None:
            status, message = floor
    if status in ("ok", "ledger", "momentum"):
        # outside its validity range a model's ledger or momentum failure is a symptom: name the limit
        first_elastic = system.finite.first_elastic_frequency if finite else None
        yields = [s.bw.u_y for s in bank.specs if s.bw is not None]
        guard = validity_status(settings.hinge, run["omega_B"], run["hinge_angles"],
                                reduced.first_appendage_frequency, first_elastic,
                                [fa.n_hinge for fa in system.finite.appendages] if finite else None,
                                min_yield=min(yields) if yields else None,
                                settled=settled is not None)
        if guard is not None:
            status, message = guard[0], guard[1] + ("" if status == "ok" else f" (also: {message})")
    if settled is not None:
        message += (f" (started after a {settled.t_settle:.6g}-s settling pre-run, {settled.wall_time:.3g} s wall, "
                    f"not in wall_time)")
    return FlexibleRun(status=status, message=message, **run), system


def _node_slices(system, finite: bool) -> dict:
    """Where each node the saves need sits in the system's ODE2 vectors: the rigid nodes (bus; in the
    finite layout also each appendage's) as (node, first index, reference coordinates), the modal
    nodes as {node: (first index, count)}."""
    mbs = system.mbs
    rigid = (system.n_bus,) + (tuple(system.n_app) if finite else ())
    return {"rigid": [(n, mbs.GetNodeODE2Index(n), np.asarray(mbs.GetNodeParameter(n, "referenceCoordinates"),
                                                                dtype=float)) for n in rigid],
            "modal": {n: (mbs.GetNodeODE2Index(n), int(mbs.GetNodeParameter(n, "numberOfODE2Coordinates")))
                      for n in system.n_mod if n is not None}}


def _saved_invariants(system, finite: bool, slices, Q, QD) -> dict:
    """Invariants of the saved ODE2 rows ``Q``, ``QD`` (n_saves, n_ode2) (:mod:`spinevo.flexible.recording`):
    T, H (about the CoM), J (inertia about the CoM), R, w of the bus node (in S), the elastic energy
    and the coordinates q per appendage (elastic ones in the finite layout, all reduced ones in the
    modal layout)."""
    st = {n: node_states(Q[:, i:i + 6], QD[:, i:i + 6], ref) for n, i, ref in slices["rigid"]}

    def modal_rows(nm, n_rows):
        if nm is None:
            return np.zeros((n_rows, 0)), np.zeros((n_rows, 0))
        i, k = slices["modal"][nm]
        return Q[:, i:i + k], QD[:, i:i + k]

    bus = system.reduced.structure.bus
    p, R, v, w = st[system.n_bus]
    n = p.shape[0]
    parts = [rigid_moments(p, R, v, w, bus.mass, bus.center, bus.inertia)]
    qs, elastic = [], np.zeros(n)
    if finite:
        for fa, na, nm in zip(system.finite.appendages, system.n_app, system.n_mod):
            q, qd = modal_rows(nm, n)
            parts.append(cloud_moments(*st[na], fa.positions, fa.masses, fa.Psi if fa.n_el else None, q, qd))
            if fa.n_el:
                elastic += 0.5 * np.einsum("ni,ij,nj->n", q, fa.K_el, q)
            qs.append(q)
    else:
        for am, nm in zip(system.reduced.appendages, system.n_mod):
            q, qd = modal_rows(nm, n)
            parts.append(cloud_moments(p, R, v, w, am.cloud.positions, am.cloud.masses, am.Psi, q, qd))
            elastic += 0.5 * np.einsum("ni,ij,nj->n", q, am.K_red, q)
            qs.append(q)
    T, H, J = combine(parts)
    return dict(T=T, H=H, J=J, R=R, w=w, elastic=elastic, q=qs)


def _joint_potential(bank, u, z):
    """Elastic + recoverable hysteretic joint energy per save [J] (:meth:`HingeBank.joint_potential`
    over the rows of ``u``, ``z``)."""
    V = np.zeros(u.shape[0])
    for i, s in enumerate(bank.specs):
        V += 0.5 * s.k_el * u[:, i] ** 2
        if s.bw is not None:
            V += (1.0 - s.bw.a) * s.bw.k * z[:, i] ** 2 / (2.0 * s.bw.A)
    return V


def _run_tree(reduced, dcm_BS, R_NS, omega_S, t_end, n_steps, stride, settings, initial) -> FlexibleRun:
    """``run_flexible`` for ``hinge="tree"`` (:mod:`spinevo.flexible.tree`): no Python in the solver
    loop; q and q' stored at every step by Exudyn sensors, everything else computed afterwards over
    the saves by one compiled kernel (:mod:`spinevo.flexible.tree_record`; the wall time is the solve
    plus that post-processing; building excluded, as in the other layouts)."""
    check(initial.get("z") is None, "initial['z']", initial.get("z"),
          "None with hinge='tree' (its hinges carry no Bouc-Wen state)")
    system = build_tree_system(reduced, omega_S, R_NS, q0=initial.get("q"), qd0=initial.get("qd"))
    status, message, wall = solve_tree(system, settings.solver, t_end, n_steps)
    return tree_outputs(system, dcm_BS, t_end, n_steps, stride, settings, status, message, wall)


def tree_outputs(system, dcm_BS, t_end, n_steps, stride, settings, status="ok", message="", wall=0.0) -> FlexibleRun:
    """The :class:`FlexibleRun` of a solved tree system (:func:`spinevo.flexible.tree.solve_tree` with
    ``record=True``) saving every ``stride`` steps: the recording work of the tree layout, separate
    from the solve so that it can be timed alone (``wall``: the solve's wall time, to which this
    post-processing's is added; ``status``/``message``: the solve's)."""
    reduced = system.reduced
    dt = t_end / n_steps
    post = time.perf_counter()
    Q = np.asarray(system.mbs.GetSensorStoredData(system.s_q), dtype=float)
    QD = np.asarray(system.mbs.GetSensorStoredData(system.s_qd), dtype=float)
    n_rows = min(Q.shape[0], QD.shape[0])
    good = np.all(np.isfinite(Q[:n_rows]), axis=1) & np.all(np.isfinite(QD[:n_rows]), axis=1)
    n_ok = n_rows if good.all() else int(np.argmin(good))  # rows before the first non-finite one
    if n_ok < n_rows and status == "ok":
        status, message = "solver", (f"non-finite state at t = {Q[n_ok, 0]:.6g} s: the integration diverged "
                                     f"(dt = {dt:.3g} s)")
    n_ok = max(n_ok, 1)
    steps = n_ok - 1
    if status == "ok" and (steps != n_steps or abs(Q[steps, 0] - t_end) > 1e-6 * dt):
        status, message = "solver", f"solver stopped at t = {Q[steps, 0]:.6g} s of {t_end:.6g} s"
    t_all, q, qd = Q[:n_ok, 0], Q[:n_ok, 1:], QD[:n_ok, 1:]
    idx = np.arange(0, steps + 1, stride)
    if idx[-1] != steps:
        idx = np.append(idx, steps)
    if steps >= 2:
        # viscous account int sum c theta'^2 dt: cubic-spline quadrature over the steps (4th order)
        P_visc = (system.c * qd[:, 6:] ** 2).sum(axis=1)
        E_visc = scipy.interpolate.CubicSpline(t_all, P_visc).antiderivative()(t_all[idx])
    else:
        E_visc = np.zeros(idx.size)
    E_visc = E_visc - E_visc[0]
    R_L, w_L, T, H, floor_ok = tree_record(system, q[idx], qd[idx])
    u = q[idx, 6:]
    jt = 0.5 * (system.k * u**2).sum(axis=1)
    E = T + jt
    ledger = E[0] - E - E_visc
    C_LB = system.G.T @ dcm_BS.T  # B axes in L: R_NB = R_NL C_LB, omega_B = C_LB^T omega_L
    wall += time.perf_counter() - post
    q_out = from_exudyn_rotation_matrix(R_L @ C_LB)
    n_h = system.n_hinge
    cols = np.cumsum((0,) + n_h)
    zero = np.zeros(idx.size)
    run = dict(t=t_all[idx], omega_B=w_L @ C_LB, q_BN=q_out, H_N=H, energy=E, kinetic=T,
               elastic=zero, joint=jt, E_diss=zero.copy(), E_visc=E_visc, W_h=zero.copy(), ledger=ledger,
               hinge_angles=u, z=np.zeros_like(u), modal=tuple(u[:, a:b] for a, b in zip(cols[:-1], cols[1:])),
               wall_time=wall, steps=steps, settings=settings)
    if status == "ok":
        status, message = ledger_status(ledger, E, float(E_visc[-1]), H, settings, dt,
                                        dissipative=bool(np.any(system.c > 0)))
    if status != "solver" and not floor_ok.all():  # the compiled test flagged a save: name it with I_max
        _, _, I_max = tree_invariants(tree_kinematics(system, q[idx], qd[idx]))
        floor = energy_floor_status(T, H, I_max)
        if floor is not None:
            status, message = floor
    b_max = float(np.max(np.abs(q[:, 4])))
    if status in ("ok", "ledger", "momentum") or b_max > TREE_ANGLE_LIMIT:
        # a run that diverged near the base's gimbal lock failed because of it: name the limit
        if b_max > TREE_ANGLE_LIMIT:
            t_x = float(t_all[int(np.argmax(np.abs(q[:, 4]) > TREE_ANGLE_LIMIT))])
            guard = ("validity", f"the hub's middle Tait-Bryan base angle |b| passed the tree layout's limit "
                                 f"{np.rad2deg(TREE_ANGLE_LIMIT):.0f} deg at t = {t_x:.6g} s (its base joints lock at "
                                 f"90 deg: the hub turned too far from its initial angular-momentum axis): use "
                                 f"FlexibleSettings(hinge='finite')")
        else:
            guard = validity_status("finite", run["omega_B"], u, reduced.first_appendage_frequency, None, n_h)
        if guard is not None:
            status, message = guard[0], guard[1] + ("" if status == "ok" else f" (also: {message})")
    return FlexibleRun(status=status, message=message, **run)


FINITE_MODIFIED_NEWTON_ITERATIONS = 20
"""Modified-Newton iterations of one step of the finite layout with a Bouc–Wen hinge before its Jacobian is
rebuilt (Exudyn's default 8 otherwise; must stay below ``newton.maxIterations`` = 25, so that a step that
does not converge still gets a fresh Jacobian)."""

MODAL_ANGLE_LIMIT = 0.1
"""Largest hinge angle of the modal (linearised) hinge [rad]. Its static mode moves a point at r
from the hinge axis to |r| sqrt(1 + theta^2) instead of along the circle, so the panel's moment of
inertia about the hinge — and its kinetic energy — is off by theta^2: 1 % at 0.1 rad (5.7 deg)."""

MODAL_SPIN_RATIO_LIMIT = 0.3
"""Largest max_t |omega| / (lowest appendage-on-hinge frequency) of the modal hinge. The linear
floating-frame hinge lacks the centrifugal stiffening J omega^2 of a hinge stiffness ~ J w_h^2
(Kane, Ryan & Banerjee 1987), so the response it drives is off by ~ ratio^2: measured, the direct
P_d of the loop-closure structure (max |omega| / hinge frequency = 0.251; |H|/I_max over it 0.2)
is 6.5 % above the finite hinge's (``spinevo validate flexible``, section 6), which scales to
~9 % at this limit; near ratio 1 the model goes unstable. Inside the limit the error is not
zero: a run at ratio r carries ~6.5 % (r / 0.251)^2 in its dissipated power."""

CARDAN_ANGLE_LIMIT = np.deg2rad(80.0)
"""Largest |theta_2| of a two-axis (Cardan) finite hinge: at 90 deg the sequence is singular
(gimbal lock) and the hinge moments of the second axis become ill-defined."""


def energy_floor_status(kinetic, H_N, I_max, rtol: float = 1e-9):
    """Failure ("energy") if the kinetic energy drops below |H_N|^2 / (2 I_max) anywhere.

    For any system of masses, T = H^T I^-1 H / 2 + T_rel >= |H|^2 / (2 I_max) with I the
    inertia tensor of the *instantaneous* configuration about the CoM (the rigid-rotation part
    minimises T at fixed H), so a run below it is numerically broken. ``rtol`` covers round-off.

    Returns
    -------
    None or (status, message)
    """
    T = np.asarray(kinetic, dtype=float)
    floor = np.einsum("ij,ij->i", H_N, H_N) / (2.0 * np.asarray(I_max, dtype=float))
    short = (floor - T) / floor
    i = int(np.argmax(short))
    if not np.all(np.isfinite(short)) or short[i] > rtol:
        return "energy", (f"kinetic energy {T[i]:.6e} J at save {i} is below |H_N|^2/(2 I_max) = {floor[i]:.6e} J "
                          f"(I_max {I_max[i]:.6e} kg m^2 of the instantaneous configuration): impossible for "
                          f"that |H_N|; the integration is broken (reduce dt, or use hinge='finite')")
    return None


FINITE_MIN_YIELD = 1e-3
"""Smallest Bouc–Wen yield scale u_y [rad] validated with the finite hinge layout. On the GOES-like hinge
(u_y = 1e-5 rad, angles ~5e-6 rad) its E_diss is 1.5-3.4x the step-converged modal RK44 reference and
sensitive to round-off (30 % between two equivalent formulas for the committed angle): a ~1e-10 rad
free vibration of the wing's hinge, excited by the quasi-static start (which lacks the finite model's
centrifugal stiffening), drives first-order Bouc–Wen shakedown (:mod:`spinevo.flexible.finite`, "Sharp
yielding"). Checked fine at u_y = 0.2 rad (symbolic = Python force, ledger 1e-4 of E_diss); not characterised
in between, so the limit is set well above the failing case. A run from a settled start (``FlexibleSettings.settle``)
is exempt: there the GOES-like E_diss is within 1.3 % of the reference over round-off-level perturbed starts."""


def validity_status(hinge: str, omega_B, hinge_angles, hinge_frequency: float,
                    first_elastic: float | None = None, n_hinge=None, min_yield: float | None = None,
                    settled: bool = False):
    """Status "validity" (with the limit and the remedy) for a run outside its model's range.

    Parameters
    ----------
    hinge : {"modal", "finite"}
    omega_B : (n, 3) bus angular velocity [rad/s]
    hinge_angles : (n, n_h) [rad]
    hinge_frequency : float
        Lowest appendage-on-hinge frequency [rad/s] (``ReducedSatellite.first_appendage_frequency``).
    first_elastic : float, optional
        Lowest clamped-root elastic frequency of the finite layout [rad/s] (inf: all rigid).
    n_hinge : sequence of int, optional
        Hinge axes per appendage (finite layout), to find the second Cardan angles.
    min_yield : float, optional
        Smallest Bouc–Wen yield scale u_y of the run's hinges [rad] (None: no hysteresis).
    settled : bool
        Whether the run started after a settling pre-run (``FlexibleSettings.settle``).

    Returns
    -------
    None or ("validity", message)

    Notes
    -----
    modal: max |theta| <= MODAL_ANGLE_LIMIT and max |omega| / hinge_frequency <= MODAL_SPIN_RATIO_LIMIT;
    finite: max |omega| / first_elastic <= FINITE_SPIN_RATIO_LIMIT (the panel's own modes carry no
    geometric stiffness), |theta_2| <= CARDAN_ANGLE_LIMIT and u_y >= FINITE_MIN_YIELD unless the run
    started from a settled state.
    """
    w = float(np.max(np.linalg.norm(np.asarray(omega_B, dtype=float), axis=1)))
    u = np.asarray(hinge_angles, dtype=float)
    umax = float(np.max(np.abs(u))) if u.size else 0.0
    if hinge == "modal":
        if umax > MODAL_ANGLE_LIMIT:
            return "validity", (f"hinge angle max |theta| = {umax:.3g} rad exceeds the modal (linearised) hinge's "
                                f"limit {MODAL_ANGLE_LIMIT} rad (its kinematics err by theta^2 > 1 % in energy): "
                                f"use FlexibleSettings(hinge='finite')")
        ratio = w / hinge_frequency
        if ratio > MODAL_SPIN_RATIO_LIMIT:
            return "validity", (f"spin / hinge frequency = {w:.4g} / {hinge_frequency:.4g} rad/s = {ratio:.3g} exceeds "
                                f"the modal hinge's limit {MODAL_SPIN_RATIO_LIMIT} (no centrifugal stiffening: "
                                f"the hinge stiffness is off by ~ratio^2): use FlexibleSettings(hinge='finite')")
        return None
    if min_yield is not None and min_yield < FINITE_MIN_YIELD and not settled:
        return "validity", (f"Bouc–Wen yield scale u_y = {min_yield:.3g} rad is below the finite hinge layout's "
                            f"validated limit {FINITE_MIN_YIELD:g} rad without a settled start (a start-up free "
                            f"vibration of the hinge drives Bouc-Wen shakedown, E_diss off by up to 3x): use "
                            f"FlexibleSettings(hinge='finite', settle=1), or hinge='modal' for sharply yielding "
                            f"hinges at small angle and slow spin")
    if first_elastic is not None and np.isfinite(first_elastic):
        ratio = w / first_elastic
        if ratio > FINITE_SPIN_RATIO_LIMIT:
            return "validity", (f"spin / first elastic mode = {w:.4g} / {first_elastic:.4g} rad/s = {ratio:.3g} "
                                f"exceeds the finite hinge layout's limit {FINITE_SPIN_RATIO_LIMIT} (the appendages' "
                                f"elastic modes carry no geometric stiffening, error ~ratio^2): stiffen or keep more "
                                f"of the structure rigid, or lower the spin")
    if n_hinge is not None and u.size:
        cols, c = [], 0
        for n in n_hinge:
            if n == 2:
                cols.append(c + 1)
            c += n
        if cols:
            t2 = float(np.max(np.abs(u[:, cols])))
            if t2 > CARDAN_ANGLE_LIMIT:
                return "validity", (f"second Cardan hinge angle max |theta_2| = {np.rad2deg(t2):.1f} deg exceeds "
                                    f"{np.rad2deg(CARDAN_ANGLE_LIMIT):.0f} deg (gimbal lock at 90 deg): the two-axis "
                                    f"hinge sequence is singular there")
    return None


def bank_is_dissipative(bank) -> bool:
    """True if any hinge carries a Bouc–Wen part or a viscous damper."""
    return any(s.bw is not None or s.c > 0.0 for s in bank.specs)


def ledger_status(ledger, energy, E_loss: float, H_N, settings: FlexibleSettings, dt: float,
                  dissipative: bool = True) -> tuple[str, str]:
    """Status and message of a finished run from its ledger and momentum.

    Parameters
    ----------
    ledger, energy : (n,) [J]
    E_loss : float
        Energy dissipated over the run, (E_diss + E_visc)(t_end) [J].
    H_N : (n, 3) [N m s]
    settings : FlexibleSettings
    dt : float
        Step of the run [s] (for the message).
    dissipative : bool
        Whether the model has a dissipative joint (then the ledger is also bounded
        relative to E_loss).

    Returns
    -------
    (status, message) : status "ok" | "ledger" | "momentum" | "solver".

    Notes
    -----
    Bounds (all max over the saves):

        |L| <= ledger_tolerance E(0)                                   always
        |L| <= dissipation_tolerance E_loss + ledger_floor E(0)        dissipative models
        |H_N(t) - H_N(0)| <= momentum_tolerance |H_N(0)|
    """
    ledger = np.asarray(ledger, dtype=float)
    energy = np.asarray(energy, dtype=float)
    H_N = np.asarray(H_N, dtype=float)
    if not (np.all(np.isfinite(energy)) and np.all(np.isfinite(ledger)) and np.isfinite(E_loss)):
        return "solver", "non-finite energy: the integration diverged"
    E0 = abs(float(energy[0]))
    L = float(np.max(np.abs(ledger)))
    led = L / E0 if E0 > 0 else (0.0 if L == 0 else np.inf)
    rel = L / E_loss if E_loss > 0 else (0.0 if L == 0 else np.inf)
    dH = float(np.max(np.linalg.norm(H_N - H_N[0], axis=1)) / max(np.linalg.norm(H_N[0]), 1e-300))
    bound_d = settings.dissipation_tolerance * E_loss + settings.ledger_floor * E0
    hint = f"the step (dt = {dt:.3g} s) does not resolve the motion, or the hysteresis is broken"
    if led > settings.ledger_tolerance:
        return "ledger", (f"energy ledger drifted to {led:.3e} E(0) > tolerance {settings.ledger_tolerance:.1e} E(0): "
                          f"{hint}")
    if dissipative and L > bound_d:
        return "ledger", (f"energy ledger max|L| = {L:.3e} J = {rel:.3g} of the dissipated energy "
                          f"E_diss + E_visc = {E_loss:.3e} J > bound dissipation_tolerance "
                          f"{settings.dissipation_tolerance:.3g} x E_loss + ledger_floor "
                          f"{settings.ledger_floor:.1e} x E(0) = {bound_d:.3e} J: the run does not resolve its own "
                          f"dissipation; {hint}")
    if dH > settings.momentum_tolerance:
        return "momentum", f"|H_N| drift {dH:.3e} > tolerance {settings.momentum_tolerance:.1e}"
    tail = f", {rel:.2e} of E_diss + E_visc" if dissipative and E_loss > 0 else ""
    return "ok", f"ledger {led:.2e} E(0){tail}, |dH_N|/|H_N| {dH:.2e}"

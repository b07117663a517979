"""Hinge joints with Bouc–Wen hysteresis inside the Exudyn solver.

Each hinge axis is an ``ObjectConnectorCoordinateSpringDamper`` on one modal coordinate
of the appendage (the Craig–Bampton hinge angle u). Its moment is

    M = k u + c u' + a k_bw u + (1 - a) k_bw z(u),

where z(u) is the *exact* n = 1 Bouc–Wen increment from the state (z_p, u_p) committed at
the start of the step: inside Newton iterations and Runge–Kutta stages the force is a
function of the current u only (its numerical Jacobian sees the hysteretic tangent), and
after every accepted step :meth:`HingeBank.commit` advances (z_p, u_p) and the energy
accounts once. Rejected steps never touch the committed state.

Energy bookkeeping per step (exact for the monotonic increment du = u - u_p):

    W_h = (1 - a) k_bw int z du                       (absorbed work, seed eq. 15)
    V_z = (1 - a) k_bw z^2 / (2 A)                    (recoverable hysteretic energy)
    dE_diss = W_h - [V_z(z) - V_z(z_p)] >= 0

so dE_diss/dt = (1-a) k_bw u_y/A |z/u_y|^2 (beta |u'| + gamma u' sign z) >= 0 for
beta >= |gamma|, and over a closed cycle E_diss equals the loop area.

In-step laws (``HingeBank(branch=...)``, ``FlexibleSettings.bouc_wen_branch``). "exact" (default) is the
above: the branch (loading or unloading) follows the sign of u - u_p, so the force has a kink at the committed
angle. "fixed" chooses the branch direction s once per step, from the sign of the hinge rate at the step's start
(committed like z_p and u_p, as a symbolic variable), and keeps it inside the step: with v = s (u - u_p) / u_y and
y = s z / u_y, y follows dy/dv = A - (beta + gamma) y (y >= 0) or A - (beta - gamma) y (y < 0) for v of either sign
(:func:`increment_fixed`), smooth in u. It is *not* exact Bouc–Wen on a step whose increment goes against s:
there the branch's backward continuation dissipates (1-a) k_bw u_y^2 c_s y^2 dv / A < 0 instead of the reversed
branch's positive amount, a first-order error in that step's backward increment (``HingeBank.E_branch`` sums it
against the exact law of the same increment). The backward continuation stops at
c |v| = :data:`FIXED_BRANCH_REACH`; a step that reverses further continues on the exact law from there. The commit
uses the same law, and since z is a function of u alone inside the step the committed work int z du is the work
the in-step force did, so force and energy account agree whatever path u takes within the step. "checked" (run
level) is "fixed" with a post-Newton test: a hinge whose converged increment went against its branch flips it
and the step is solved again, so every accepted step is on its own branch and the law is exact Bouc–Wen.
Measured on the GOES-like period neither is faster than "exact" (:mod:`spinevo.flexible.finite`, "Speed").

Two implementations of the in-step force: a Python callback (calls the compiled
:func:`spinevo.hysteresis.boucwen.increment_n1`) and an ``exudyn.symbolic`` expression (the same
closed form as an expression tree evaluated in C++; checked against ``increment_n1`` in
the tests). The symbolic one is the fast path.

References
----------
.. [1] Y.-K. Wen, "Method for random vibration of hysteretic systems", J. Eng. Mech. Div.
   ASCE 102(2), 249–263, 1976.
.. [2] T. T. Baber, Y.-K. Wen, "Random vibration of hysteretic, degrading systems",
   J. Eng. Mech. Div. ASCE 107(6), 1981 (energy split into stored and dissipated parts).
"""

from __future__ import annotations

import uuid
from dataclasses import dataclass

import exudyn as exu
import numba
import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction

from spinevo.errors import check
from spinevo.hysteresis.boucwen import admissibility_violation
from spinevo.hysteresis.n1 import branch_state, branch_work, branch_crossing, increment_n1, work_n1

__all__ = ["HingeSpec", "HingeBank", "symbolic_increment", "symbolic_fixed_increment", "increment_fixed",
           "work_fixed", "cardan_torque_function", "BRANCHES", "FIXED_BRANCH_REACH"]

BRANCHES = ("exact", "fixed")
"""In-step Bouc–Wen laws: "exact" picks the loading/unloading branch by the sign of the step's increment
(exact n = 1 Bouc–Wen, a kink at du = 0); "fixed" keeps the branch chosen at the step's start (smooth in du;
module docstring)."""

FIXED_BRANCH_REACH = 0.25
"""How far the fixed-branch law follows its branch backwards: while max(beta + gamma, beta - gamma, 1) |v|
<= this (v = s du / u_y, the scaled increment against the chosen direction s), i.e. while the branch's tangent
A - c y has moved by <= e^0.25 - 1 = 28 % of its start value; a step that reverses further continues on the exact law
from there (so an unresolved reversal cannot run z off the loop; :func:`increment_fixed`)."""


def _branch_sym(esym, y0, v, A, c):
    """Symbolic y(v) on dy/dv = A - c y (c a Python constant)."""
    if c == 0.0:
        return y0 + A * v
    return y0 * esym.exp(-c * v) + (A / c) * (1.0 - esym.exp(-c * v))


def symbolic_increment(esym, z0, du, A: float, beta: float, gamma: float, u_y: float):
    """Symbolic exact n = 1 increment: the closed form of :func:`increment_n1`.

    ``z0`` and ``du`` are symbolic expressions; the parameters are constants, so the
    branch formulas for c = 0 are chosen here. Both sides of each ``IfThenElse`` stay
    finite for every input (the crossing uses min(y0, 0)).
    """
    R = esym.Real
    s = esym.IfThenElse(du >= R(0.0), R(1.0), R(-1.0))
    v = esym.abs(du) * (1.0 / u_y)
    y0 = s * z0 * (1.0 / u_y)
    # the exact law is the fixed-branch one with the branch taken from the increment itself (v >= 0)
    return s * _fixed_y_sym(esym, y0, v, A, beta + gamma, beta - gamma) * u_y


def _reach(beta: float, gamma: float) -> float:
    """Scaled backward reach v_b of the fixed-branch law (:data:`FIXED_BRANCH_REACH`)."""
    return FIXED_BRANCH_REACH / max(beta + gamma, beta - gamma, 1.0)


def _fixed_y_sym(esym, y0, v, A, c1, c2):
    """Symbolic y(v) on the branch fixed by the step's direction (y0 >= 0: c1; y0 < 0: c2 up to the
    crossing of 0, then c1), for v of either sign."""
    R = esym.Real
    y_neg = esym.min(y0, R(0.0))
    if c2 == 0.0:
        vstar = -y_neg * (1.0 / A)
    else:
        vstar = esym.log(1.0 - y_neg * (c2 / A)) * (1.0 / c2)
    pos = _branch_sym(esym, y0, v, A, c1)
    neg = esym.IfThenElse(v <= vstar, _branch_sym(esym, y0, v, A, c2),
                          _branch_sym(esym, R(0.0), esym.max(v - vstar, R(0.0)), A, c1))
    return esym.IfThenElse(y0 >= R(0.0), pos, neg)


def symbolic_fixed_increment(esym, z0, du, s, A: float, beta: float, gamma: float, u_y: float):
    """Symbolic fixed-branch n = 1 increment: the closed form of :func:`increment_fixed`.

    ``z0``, ``du`` and the branch direction ``s`` (+-1) are symbolic expressions. Smooth in ``du`` for
    s du / u_y >= -v_b (:data:`FIXED_BRANCH_REACH`); beyond, the exact law (:func:`symbolic_increment`)
    from the state at -v_b. Every ``IfThenElse`` side stays finite (arguments clipped to their side's
    range).
    """
    R = esym.Real
    c1, c2 = beta + gamma, beta - gamma
    vb = _reach(beta, gamma)
    v = s * du * (1.0 / u_y)
    y0 = s * z0 * (1.0 / u_y)
    z_in = s * _fixed_y_sym(esym, y0, esym.max(v, R(-vb)), A, c1, c2) * u_y
    z_cap = s * _fixed_y_sym(esym, y0, R(-vb), A, c1, c2) * u_y
    z_out = symbolic_increment(esym, z_cap, s * esym.min(v + vb, R(0.0)) * u_y, A, beta, gamma, u_y)
    return esym.IfThenElse(v >= R(-vb), z_in, z_out)


@numba.njit(cache=True)
def _fixed_y(y0, v, A, c1, c2):
    """y(v) on the branch fixed by the direction (v of either sign)."""
    if y0 >= 0.0:
        return branch_state(y0, v, A, c1)
    vstar = branch_crossing(y0, A, c2)
    if v <= vstar:
        return branch_state(y0, v, A, c2)
    return branch_state(0.0, v - vstar, A, c1)


@numba.njit(cache=True)
def _fixed_w(y0, v, A, c1, c2):
    """Integral of y over [0, v] along :func:`_fixed_y` (v of either sign)."""
    if y0 >= 0.0:
        return branch_work(y0, v, A, c1)
    vstar = branch_crossing(y0, A, c2)
    if v <= vstar:
        return branch_work(y0, v, A, c2)
    return branch_work(y0, vstar, A, c2) + branch_work(0.0, v - vstar, A, c1)


@numba.njit(cache=True)
def increment_fixed(z0, du, s, A, beta, gamma, u_y):
    """z after a change ``du`` of u on the Bouc–Wen branch of direction ``s`` (+-1), n = 1 (scalar, compiled).

    The fixed-branch law: with v = s du / u_y and y = s z / u_y, y follows dy/dv = A - (beta + gamma) y
    (y >= 0) or A - (beta - gamma) y (y < 0) in closed form for either sign of v — the exact law
    (:func:`spinevo.hysteresis.n1.increment_n1`) when sign(du) = s, its smooth continuation
    backwards otherwise, as far as v = -v_b (v_b = FIXED_BRANCH_REACH / max(beta + gamma, beta - gamma, 1));
    beyond that, the exact law from the state at -v_b. Parameters as :func:`increment_n1`.
    """
    c1 = beta + gamma
    c2 = beta - gamma
    vb = FIXED_BRANCH_REACH / max(c1, c2, 1.0)
    v = s * du / u_y
    y0 = s * z0 / u_y
    if v >= -vb:
        return s * u_y * _fixed_y(y0, v, A, c1, c2)
    z_cap = s * u_y * _fixed_y(y0, -vb, A, c1, c2)
    return increment_n1(z_cap, du + s * vb * u_y, A, beta, gamma, u_y)


@numba.njit(cache=True)
def work_fixed(z0, du, s, A, beta, gamma, u_y):
    """Integral of z du along :func:`increment_fixed` (units of u^2): the absorbed work of the
    fixed-branch law is ``(1 - a) k work_fixed(...)``. z is a function of u alone within the step, so
    the integral is that of the in-step force whatever path u takes inside the step."""
    c1 = beta + gamma
    c2 = beta - gamma
    vb = FIXED_BRANCH_REACH / max(c1, c2, 1.0)
    v = s * du / u_y
    y0 = s * z0 / u_y
    if v >= -vb:
        return u_y * u_y * _fixed_w(y0, v, A, c1, c2)
    z_cap = s * u_y * _fixed_y(y0, -vb, A, c1, c2)
    return u_y * u_y * _fixed_w(y0, -vb, A, c1, c2) + work_n1(z_cap, du + s * vb * u_y, A, beta, gamma, u_y)


@dataclass(frozen=True)
class HingeSpec:
    """One hinge axis in the assembled system (indices into Exudyn and the state)."""

    appendage: int
    axis: int
    node: int          # NodeGenericODE2 of the appendage
    k_el: float        # k + a k_bw [N m/rad]
    c: float           # viscous [N m s/rad]
    bw: object | None  # BoucWen or None


@numba.njit(cache=True)
def _commit_kernel(z, u_p, ud_p, sb, u, ud, dt, has_bw, A, beta, gamma, u_y, kh, c, fixed):
    """One accepted step of all hinges: advances z, u_p, ud_p (and the branch directions sb) in place;
    returns (dW_h, dE_diss, dE_visc, dE_branch).

    Per hinge the same sums as :func:`spinevo.hysteresis.n1.dissipated_increment` (``fixed`` False: the
    exact n = 1 increment; True: :func:`increment_fixed` / :func:`work_fixed` on the branch sb[i] the step
    was solved with, then sb[i] = sign of the rate at the step's end, the next step's branch) and the
    trapezoidal viscous account 1/2 c (u'_p^2 + u'^2) dt. dE_branch: on the fixed-branch steps whose
    increment went against their branch, |dE_diss - the exact law's dE_diss of the same increment|."""
    dW = 0.0
    dE = 0.0
    dV = 0.0
    dX = 0.0
    for i in range(z.shape[0]):
        if has_bw[i]:
            z0 = z[i]
            du = u[i] - u_p[i]
            if fixed:
                si = sb[i]
                z1 = increment_fixed(z0, du, si, A[i], beta[i], gamma[i], u_y[i])
                w = kh[i] * work_fixed(z0, du, si, A[i], beta[i], gamma[i], u_y[i])
                if si * du < 0.0:
                    ze = increment_n1(z0, du, A[i], beta[i], gamma[i], u_y[i])
                    we = kh[i] * work_n1(z0, du, A[i], beta[i], gamma[i], u_y[i])
                    dX += abs(w - we - kh[i] * (z1 * z1 - ze * ze) / (2.0 * A[i]))
                sb[i] = 1.0 if ud[i] >= 0.0 else -1.0
            else:
                z1 = increment_n1(z0, du, A[i], beta[i], gamma[i], u_y[i])
                w = kh[i] * work_n1(z0, du, A[i], beta[i], gamma[i], u_y[i])
            z[i] = z1
            dW += w
            dE += w - kh[i] * (z1 * z1 - z0 * z0) / (2.0 * A[i])
        if c[i] > 0.0:
            dV += 0.5 * c[i] * (ud_p[i] * ud_p[i] + ud[i] * ud[i]) * dt
        u_p[i] = u[i]
        ud_p[i] = ud[i]
    return dW, dE, dV, dX


class HingeBank:
    """Committed Bouc–Wen states and energy accounts of all hinges of one run.

    Mutable by design (it *is* the solver's path-dependent state); one per run, never
    shared between runs.

    Parameters
    ----------
    specs : sequence of HingeSpec
    z0 : sequence of float, optional
        Initial Bouc–Wen states [rad] (default 0).
    branch : {"exact", "fixed"}
        In-step law (:data:`BRANCHES`): the exact n = 1 increment, or the fixed-branch one (branch
        direction per hinge chosen from the sign of its rate at the start of each step; the forces and
        :meth:`commit` use the same one). ``E_branch`` [J] sums, over the fixed-branch steps whose
        increment went against their branch, |dE_diss - the exact law's dE_diss of that increment|
        (0 with "exact").
    """

    def __init__(self, specs, z0=None, branch: str = "exact"):
        check(branch in BRANCHES, "branch", branch, f"one of {BRANCHES}")
        self.specs = tuple(specs)
        self.branch = branch
        n = len(self.specs)
        self.z = np.zeros(n) if z0 is None else np.array(z0, dtype=float)
        self.u = np.zeros(n)
        self.udot = np.zeros(n)
        self.s = np.ones(n)  # branch direction of the next step (fixed-branch law)
        self.W_h = 0.0
        self.E_diss = 0.0
        self.E_visc = 0.0
        self.E_branch = 0.0
        self.n_flips = 0
        self._flipped = np.zeros(n, dtype=np.bool_)
        self._tag = uuid.uuid4().hex[:10]
        self._sym_refs = []
        # per-hinge law parameters as arrays for the compiled commit (one call per step for all hinges)
        bws = [s.bw for s in self.specs]
        self._has_bw = np.array([b is not None for b in bws], dtype=np.bool_)
        self._law = tuple(np.array([getattr(b, name) if b is not None else 1.0 for b in bws], dtype=float)
                          for name in ("A", "beta", "gamma", "u_y"))
        self._kh = np.array([(1.0 - b.a) * b.k if b is not None else 0.0 for b in bws], dtype=float)
        self._c = np.array([s.c for s in self.specs], dtype=float)
        self._sym_names = ()  # (hinge, z name, u name, s name) of the symbolic variables, once created

    # ------------------------------------------------------------------ energy
    def joint_potential(self, u: np.ndarray, z: np.ndarray) -> float:
        """Elastic + recoverable hysteretic joint energy [J]."""
        V = 0.0
        for s, ui, zi in zip(self.specs, u, z):
            V += 0.5 * s.k_el * ui * ui
            if s.bw is not None:
                V += (1.0 - s.bw.a) * s.bw.k * zi * zi / (2.0 * s.bw.A)
        return V

    def set_initial(self, u: np.ndarray, udot: np.ndarray) -> None:
        """Committed hinge angles and rates at the start (and the first step's branch directions)."""
        self.u = np.array(u, dtype=float)
        self.udot = np.array(udot, dtype=float)
        self.s = np.where(self.udot >= 0.0, 1.0, -1.0)
        self._set_symbolic()

    def commit(self, u: np.ndarray, udot: np.ndarray, dt: float) -> None:
        """Advance committed states and energy accounts over one accepted step (one compiled call for all
        hinges, then the symbolic forces' committed (z, u, s) variables)."""
        A, beta, gamma, u_y = self._law
        dW, dE, dV, dX = _commit_kernel(self.z, self.u, self.udot, self.s, np.asarray(u, dtype=float),
                                        np.asarray(udot, dtype=float), float(dt), self._has_bw, A, beta, gamma,
                                        u_y, self._kh, self._c, self.branch == "fixed")
        self.W_h += dW
        self.E_diss += dE
        self.E_visc += dV
        self.E_branch += dX
        self._flipped[:] = False
        self._set_symbolic()

    def check_branch(self, u: np.ndarray) -> int:
        """After Newton converged on a step (fixed-branch law): flip the branch of every Bouc–Wen hinge whose
        increment u - u_p went against it (once per hinge and step) and return how many flipped (0: the step
        is consistent, its law the exact one; > 0: solve the step again)."""
        bad = self._has_bw & ~self._flipped & (self.s * (np.asarray(u, dtype=float) - self.u) < 0.0)
        n = int(np.count_nonzero(bad))
        if n:
            self.s[bad] = -self.s[bad]
            self._flipped |= bad
            self.n_flips += n
            self._set_symbolic()
        return n

    def install_branch_check(self, mbs, simulation_settings, angles) -> None:
        """The "checked" law (:class:`spinevo.flexible.settings.FlexibleSettings`): after Newton converged on
        a step, :meth:`check_branch` at the hinge angles ``angles()`` and, when a branch flipped, the step
        solved again (Exudyn's discontinuous iteration: error 2 > tolerance 1, at most 3 solves)."""
        def post_newton(mbs_, t):
            return [2.0 if self.check_branch(angles()) else 0.0, -1.0]

        mbs.SetPostNewtonUserFunction(post_newton)
        simulation_settings.timeIntegration.discontinuous.iterationTolerance = 1.0
        simulation_settings.timeIntegration.discontinuous.maxIterations = 3

    def _set_symbolic(self) -> None:
        if self._sym_names:
            Set = exu.symbolic.variables.Set
            z, up, sb = self.z, self.u, self.s
            fixed = self.branch == "fixed"  # only the fixed-branch law reads s (a set costs ~1 us per step)
            for i, zn, un, sn in self._sym_names:
                Set(zn, float(z[i]))
                Set(un, float(up[i]))
                if fixed:
                    Set(sn, float(sb[i]))

    # ------------------------------------------------------------------ force laws
    def _var(self, i: int, what: str) -> str:
        return f"spinevo_{self._tag}_{what}{i}"

    def symbolic_variables(self, i: int) -> tuple[str, str, str]:
        """Names of hinge ``i``'s committed (z, u, s) as exudyn.symbolic variables (s: the branch direction
        of the fixed-branch law), created or set to the bank's current values (the symbolic forces read
        them; :meth:`commit` updates them)."""
        esym = exu.symbolic
        names = []
        for what, val in (("z", self.z[i]), ("u", self.u[i]), ("s", self.s[i])):
            name = self._var(i, what)
            if esym.variables.Exists(name):
                esym.variables.Set(name, float(val))
            else:
                esym.variables.Add(name, float(val))
            names.append(name)
        if all(j != i for j, _, _, _ in self._sym_names):
            self._sym_names = self._sym_names + ((i, names[0], names[1], names[2]),)
        return names[0], names[1], names[2]

    def z_now(self, i: int, u: float) -> float:
        """Hinge ``i``'s in-step z at angle ``u`` from the committed state (the bank's law; compiled)."""
        bw = self.specs[i].bw
        if self.branch == "fixed":
            return increment_fixed(self.z[i], u - self.u[i], self.s[i], bw.A, bw.beta, bw.gamma, bw.u_y)
        return increment_n1(self.z[i], u - self.u[i], bw.A, bw.beta, bw.gamma, bw.u_y)

    def z_symbolic(self, i: int, u):
        """Hinge ``i``'s in-step z at the symbolic angle ``u`` from the committed variables (the bank's law)."""
        esym = exu.symbolic
        bw = self.specs[i].bw
        zn, un, sn = self.symbolic_variables(i)
        du = u - esym.variables[un]
        if self.branch == "fixed":
            return symbolic_fixed_increment(esym, esym.variables[zn], du, esym.variables[sn], bw.A, bw.beta,
                                            bw.gamma, bw.u_y)
        return symbolic_increment(esym, esym.variables[zn], du, bw.A, bw.beta, bw.gamma, bw.u_y)

    def python_force(self, i: int):
        """Python spring-force callback of hinge ``i`` (reads the committed state)."""
        bw = self.specs[i].bw
        kh = (1.0 - bw.a) * bw.k

        def force(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
            return stiffness * displacement + damping * velocity + kh * self.z_now(i, displacement)

        return force

    def symbolic_force(self, mbs, i: int):
        """Symbolic spring-force user function of hinge ``i`` (kept alive by the bank)."""
        bw = self.specs[i].bw
        kh = (1.0 - bw.a) * bw.k

        def make():
            def force(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
                return stiffness * displacement + damping * velocity + kh * self.z_symbolic(i, displacement)
            return force

        f = CreateSymbolicUserFunction(mbs, make(), "springForceUserFunction",
                                       itemTypeName="ObjectConnectorCoordinateSpringDamper")
        self._sym_refs.append(f)
        return f


def check_bouc_wen_for_solver(bw, where: str) -> None:
    """The in-solver law needs n = 1 (exact increment) and an admissible set."""
    check(float(bw.n) == 1.0, f"{where}.bouc_wen.n", bw.n,
          "n = 1 (the in-solver hysteresis uses the exact n = 1 increment)")
    check(admissibility_violation(bw.beta, bw.gamma) is None and bw.A > 0, f"{where}.bouc_wen",
          (bw.beta, bw.gamma, bw.A), "an admissible set: A > 0, beta + gamma > 0, beta >= gamma")


def _hinge_moment(s, u, ud, z):
    """Moment k_el u + c u' + (1 - a) k_bw z of one hinge axis (numbers or symbolic expressions)."""
    M = s.k_el * u + s.c * ud
    if s.bw is not None:
        M = M + (1.0 - s.bw.a) * s.bw.k * z
    return M


def cardan_torque_function(bank: HingeBank, mbs, hinges, callback: str = "symbolic"):
    """Spring-force/torque user function of one appendage's finite-rotation hinge.

    For an ``ObjectConnectorRigidBodySpringDamper`` between the bus-side joint marker (frame J:
    x = first hinge axis, y = second) and the appendage's node, whose relative rotation is kept to
    the Cardan form ``Rx(theta_1) Ry(theta_2)`` by an ``ObjectJointGeneric``. The connector's
    ``rotation`` argument is Exudyn's xyz Tait–Bryan angle triple of that relative rotation, so
    ``rotation[0] = theta_1`` and ``rotation[1] = theta_2`` exactly; its ``angularVelocity`` is the
    relative angular velocity in J, ``w = e_x theta_1' + Rx(theta_1) e_y theta_2'``.

    The returned torque (in J, restoring, as Exudyn's connector convention) is

        tau = M_1 e_x + M_2 Rx(theta_1) e_y,     M_j = k_el theta_j + c theta_j' + (1-a) k_bw z_j,

    whose power on the relative motion is M_1 theta_1' + M_2 theta_2' exactly: the generalised
    forces of the hinge angles (the remaining component is a constraint torque). z_j is the exact
    n = 1 increment from the committed state, as in the modal layout.

    Parameters
    ----------
    bank : HingeBank
    mbs : exudyn MainSystem
    hinges : sequence of int
        Indices into ``bank.specs`` of this appendage's hinge axes (1 or 2, in axis order).
    callback : {"symbolic", "python"}
    """
    hinges = tuple(int(i) for i in hinges)
    specs = [bank.specs[i] for i in hinges]
    two = len(hinges) == 2
    if callback == "python":
        def torque(mbs_, t, itemNumber, displacement, rotation, velocity, angularVelocity, stiffness,
                   damping, rotJ0, rotJ1, offset):
            th1 = rotation[0]
            w = angularVelocity
            zs = [0.0 if s.bw is None else bank.z_now(i, th) for i, s, th in zip(hinges, specs, rotation[:2])]
            M1 = _hinge_moment(specs[0], th1, w[0], zs[0])
            if not two:
                return [0.0, 0.0, 0.0, M1, 0.0, 0.0]
            c1, s1 = np.cos(th1), np.sin(th1)
            M2 = _hinge_moment(specs[1], rotation[1], w[1] * c1 + w[2] * s1, zs[1])
            return [0.0, 0.0, 0.0, M1, M2 * c1, M2 * s1]
        return torque

    esym = exu.symbolic

    def make():
        def torque(mbs_, t, itemNumber, displacement, rotation, velocity, angularVelocity, stiffness, damping,
                   rotJ0, rotJ1, offset):
            R = esym.Real
            th = [rotation[0], rotation[1]]
            zs = [R(0.0) if s.bw is None else bank.z_symbolic(i, thj) for i, s, thj in zip(hinges, specs, th)]
            M1 = _hinge_moment(specs[0], th[0], angularVelocity[0], zs[0])
            if not two:
                return [R(0.0), R(0.0), R(0.0), M1, R(0.0), R(0.0)]
            c1, s1 = esym.cos(th[0]), esym.sin(th[0])
            M2 = _hinge_moment(specs[1], th[1], angularVelocity[1] * c1 + angularVelocity[2] * s1, zs[1])
            return [R(0.0), R(0.0), R(0.0), M1, M2 * c1, M2 * s1]
        return torque

    f = CreateSymbolicUserFunction(mbs, make(), "springForceTorqueUserFunction",
                                   itemTypeName="ObjectConnectorRigidBodySpringDamper")
    bank._sym_refs.append(f)
    return f

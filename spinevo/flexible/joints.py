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
from spinevo.hysteresis.n1 import increment_n1, work_n1

__all__ = ["HingeSpec", "HingeBank", "symbolic_increment", "cardan_torque_function"]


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
    c1, c2 = beta + gamma, beta - gamma
    s = esym.IfThenElse(du >= R(0.0), R(1.0), R(-1.0))
    v = esym.abs(du) * (1.0 / u_y)
    y0 = s * z0 * (1.0 / u_y)
    y_neg = esym.min(y0, R(0.0))
    if c2 == 0.0:
        vstar = -y_neg * (1.0 / A)
    else:
        vstar = esym.log(1.0 - y_neg * (c2 / A)) * (1.0 / c2)
    pos = _branch_sym(esym, y0, v, A, c1)
    neg = esym.IfThenElse(v <= vstar, _branch_sym(esym, y0, v, A, c2),
                          _branch_sym(esym, R(0.0), esym.max(v - vstar, R(0.0)), A, c1))
    y = esym.IfThenElse(y0 >= R(0.0), pos, neg)
    return s * y * u_y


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
def _commit_kernel(z, u_p, ud_p, u, ud, dt, has_bw, A, beta, gamma, u_y, kh, c):
    """One accepted step of all hinges: advances z, u_p, ud_p in place; returns (dW_h, dE_diss, dE_visc).

    Per hinge the same sums as :func:`spinevo.hysteresis.n1.dissipated_increment` (the exact n = 1
    increment) and the trapezoidal viscous account 1/2 c (u'_p^2 + u'^2) dt."""
    dW = 0.0
    dE = 0.0
    dV = 0.0
    for i in range(z.shape[0]):
        if has_bw[i]:
            z0 = z[i]
            du = u[i] - u_p[i]
            z1 = increment_n1(z0, du, A[i], beta[i], gamma[i], u_y[i])
            w = kh[i] * work_n1(z0, du, A[i], beta[i], gamma[i], u_y[i])
            z[i] = z1
            dW += w
            dE += w - kh[i] * (z1 * z1 - z0 * z0) / (2.0 * A[i])
        if c[i] > 0.0:
            dV += 0.5 * c[i] * (ud_p[i] * ud_p[i] + ud[i] * ud[i]) * dt
        u_p[i] = u[i]
        ud_p[i] = ud[i]
    return dW, dE, dV


class HingeBank:
    """Committed Bouc–Wen states and energy accounts of all hinges of one run.

    Mutable by design (it *is* the solver's path-dependent state); one per run, never
    shared between runs.
    """

    def __init__(self, specs, z0=None):
        self.specs = tuple(specs)
        n = len(self.specs)
        self.z = np.zeros(n) if z0 is None else np.array(z0, dtype=float)
        self.u = np.zeros(n)
        self.udot = np.zeros(n)
        self.W_h = 0.0
        self.E_diss = 0.0
        self.E_visc = 0.0
        self._tag = uuid.uuid4().hex[:10]
        self._sym_refs = []
        # per-hinge law parameters as arrays for the compiled commit (one call per step for all hinges)
        bws = [s.bw for s in self.specs]
        self._has_bw = np.array([b is not None for b in bws], dtype=np.bool_)
        self._law = tuple(np.array([getattr(b, name) if b is not None else 1.0 for b in bws], dtype=float)
                          for name in ("A", "beta", "gamma", "u_y"))
        self._kh = np.array([(1.0 - b.a) * b.k if b is not None else 0.0 for b in bws], dtype=float)
        self._c = np.array([s.c for s in self.specs], dtype=float)
        self._sym_names = ()  # (hinge, z name, u name) of the symbolic variables, once created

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
        self.u = np.array(u, dtype=float)
        self.udot = np.array(udot, dtype=float)

    def commit(self, u: np.ndarray, udot: np.ndarray, dt: float) -> None:
        """Advance committed states and energy accounts over one accepted step (one compiled call for all
        hinges, then the symbolic forces' committed (z, u) variables)."""
        A, beta, gamma, u_y = self._law
        dW, dE, dV = _commit_kernel(self.z, self.u, self.udot, np.asarray(u, dtype=float),
                                    np.asarray(udot, dtype=float), float(dt), self._has_bw, A, beta, gamma, u_y,
                                    self._kh, self._c)
        self.W_h += dW
        self.E_diss += dE
        self.E_visc += dV
        if self._sym_names:
            Set = exu.symbolic.variables.Set
            z, up = self.z, self.u
            for i, zn, un in self._sym_names:
                Set(zn, float(z[i]))
                Set(un, float(up[i]))

    # ------------------------------------------------------------------ force laws
    def _var(self, i: int, what: str) -> str:
        return f"spinevo_{self._tag}_{what}{i}"

    def symbolic_variables(self, i: int) -> tuple[str, str]:
        """Names of hinge ``i``'s committed (z, u) as exudyn.symbolic variables, created or set to
        the bank's current values (the symbolic forces read them; :meth:`commit` updates them)."""
        esym = exu.symbolic
        names = []
        for what, val in (("z", self.z[i]), ("u", self.u[i])):
            name = self._var(i, what)
            if esym.variables.Exists(name):
                esym.variables.Set(name, float(val))
            else:
                esym.variables.Add(name, float(val))
            names.append(name)
        if all(j != i for j, _, _ in self._sym_names):
            self._sym_names = self._sym_names + ((i, names[0], names[1]),)
        return names[0], names[1]

    def python_force(self, i: int):
        """Python spring-force callback of hinge ``i`` (reads the committed state)."""
        s = self.specs[i]
        bw = s.bw
        kh = (1.0 - bw.a) * bw.k
        A, beta, gamma, u_y = bw.A, bw.beta, bw.gamma, bw.u_y

        def force(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
            z = increment_n1(self.z[i], displacement - self.u[i], A, beta, gamma, u_y)
            return stiffness * displacement + damping * velocity + kh * z

        return force

    def symbolic_force(self, mbs, i: int):
        """Symbolic spring-force user function of hinge ``i`` (kept alive by the bank)."""
        esym = exu.symbolic
        s = self.specs[i]
        bw = s.bw
        kh = (1.0 - bw.a) * bw.k
        zname, uname = self.symbolic_variables(i)
        A, beta, gamma, u_y = bw.A, bw.beta, bw.gamma, bw.u_y

        def make():
            def force(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
                z = symbolic_increment(esym, esym.variables[zname],
                                       displacement - esym.variables[uname], A, beta, gamma, u_y)
                return stiffness * displacement + damping * velocity + kh * z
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
            zs = []
            for i, s, th in zip(hinges, specs, (rotation[0], rotation[1])):
                zs.append(0.0 if s.bw is None else increment_n1(bank.z[i], th - bank.u[i], s.bw.A, s.bw.beta,
                                                                  s.bw.gamma, s.bw.u_y))
            M1 = _hinge_moment(specs[0], th1, w[0], zs[0])
            if not two:
                return [0.0, 0.0, 0.0, M1, 0.0, 0.0]
            c1, s1 = np.cos(th1), np.sin(th1)
            M2 = _hinge_moment(specs[1], rotation[1], w[1] * c1 + w[2] * s1, zs[1])
            return [0.0, 0.0, 0.0, M1, M2 * c1, M2 * s1]
        return torque

    esym = exu.symbolic
    names = []
    for i, s in zip(hinges, specs):
        if s.bw is None:
            names.append(None)
            continue
        names.append(bank.symbolic_variables(i))

    def make():
        def torque(mbs_, t, itemNumber, displacement, rotation, velocity, angularVelocity, stiffness, damping,
                   rotJ0, rotJ1, offset):
            R = esym.Real
            th = [rotation[0], rotation[1]]
            zs = []
            for s, nm, thj in zip(specs, names, th):
                if nm is None:
                    zs.append(R(0.0))
                else:
                    zs.append(symbolic_increment(esym, esym.variables[nm[0]], thj - esym.variables[nm[1]],
                                                 s.bw.A, s.bw.beta, s.bw.gamma, s.bw.u_y))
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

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
import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction

from spinevo.errors import check
from spinevo.hysteresis.boucwen import admissibility_violation
from spinevo.hysteresis.n1 import dissipated_increment, increment_n1

__all__ = ["HingeSpec", "HingeBank", "symbolic_increment"]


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
        """Advance committed states and energy accounts over one accepted step."""
        for i, s in enumerate(self.specs):
            if s.bw is not None:
                z1, w, d = dissipated_increment(s.bw, self.z[i], u[i] - self.u[i])
                self.z[i] = z1
                self.W_h += w
                self.E_diss += d
            if s.c > 0.0:
                self.E_visc += 0.5 * s.c * (self.udot[i] ** 2 + udot[i] ** 2) * dt
        self.u[:] = u
        self.udot[:] = udot
        if self._sym_refs:
            V = exu.symbolic.variables
            for i, s in enumerate(self.specs):
                if s.bw is not None:
                    V.Set(self._var(i, "z"), float(self.z[i]))
                    V.Set(self._var(i, "u"), float(self.u[i]))

    # ------------------------------------------------------------------ force laws
    def _var(self, i: int, what: str) -> str:
        return f"spinevo_{self._tag}_{what}{i}"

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
        for what, val in (("z", self.z[i]), ("u", self.u[i])):
            name = self._var(i, what)
            if esym.variables.Exists(name):
                esym.variables.Set(name, float(val))
            else:
                esym.variables.Add(name, float(val))
        zname, uname = self._var(i, "z"), self._var(i, "u")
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

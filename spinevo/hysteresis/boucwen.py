r"""Bouc–Wen hysteresis with an explicit yield scale, integrated along the displacement path.

The model (seed eqs. 11–13, written with a yield displacement :math:`u_y`)

.. math::

    \dot z = A\,\dot u - \beta\,|\dot u|\,|\bar z|^{n-1}\,\bar z
             - \gamma\,\dot u\,|\bar z|^{n},\qquad \bar z = z/u_y,

    F = a\,k\,u + (1-a)\,k\,z .

Equivalently, in the dimensionless variables :math:`\bar u = u/u_y` and :math:`\bar z = z/u_y`,
:math:`\dot{\bar z} = A\dot{\bar u} - \beta|\dot{\bar u}||\bar z|^{n-1}\bar z - \gamma\dot{\bar u}|\bar z|^n`,
which is the seed's eq. 11.  ``z`` therefore carries the units of ``u`` (m, or rad for a joint
rotation) and saturates at

.. math:: z_{max} = u_y\,\bigl(A/(\beta+\gamma)\bigr)^{1/n}.

The seed's normalisation (eq. 14, Table 3: :math:`A = 1`, :math:`\beta+\gamma = 1`, :math:`n = 1`,
:math:`a = 0.5`, :math:`\beta \in \{1, 5, 10, 20\}`, :math:`\gamma = 1-\beta`) only fixes the shape;
it makes z saturate at 1 *in the units of u*, so a physical model needs the yield scale
:math:`u_y`.  :meth:`BoucWen.seed` with ``u_y = 1`` is the seed case.

Admissibility: two conditions, for two uses.  Write :math:`z_{max}` as above and, for
:math:`\gamma > \beta`, :math:`z_1 = u_y\,\bigl(A/(\gamma-\beta)\bigr)^{1/n}`.

*Bounded z* (what a force history needs).  On a monotone run (below) y obeys
:math:`dy/dv = A - (\beta+\gamma)y^n` for y ≥ 0 and :math:`A + (\beta-\gamma)|y|^n` for y < 0.
With :math:`\beta+\gamma > 0` the positive branch decays to its fixed point
:math:`(A/(\beta+\gamma))^{1/n}`.  The negative branch has :math:`dy/dv > 0` everywhere when
:math:`\beta \ge \gamma`; when :math:`\gamma > \beta` it has a repelling point at
:math:`-z_1/u_y`: from :math:`|z| < z_1` y still rises through 0 to the positive fixed point,
from :math:`|z| > z_1` it runs away.  :math:`z_1 \ge z_{max}` holds iff :math:`\beta \ge 0`.
So, for A > 0, z stays bounded for every input, with :math:`|z(t)| \le \max(|z(0)|, z_{max})`,
if and only if :math:`\beta+\gamma > 0`, :math:`\beta \ge 0` and (when :math:`\gamma > \beta`)
:math:`|z(0)| \le z_1` (cf. the bounded-input bounded-output classes of Ikhouane, Mañosa & Rodellar 2007).  A pair
with :math:`\beta < \gamma`, e.g. β = 0.25, γ = 0.75, therefore has bounded z
(:math:`|z| \le z_{max}` from a virgin start).

*Non-negative dissipation* (what energy accounting needs).  The hysteretic spring stores
:math:`\psi(z) = (1-a)\,k\,z^2/(2A)` (the elastic limit :math:`\dot z = A\dot u` makes
:math:`(1-a)kz\dot u = \dot\psi`), and the rest of the absorbed power is dissipated:

.. math::

    D = (1-a)\,k\,z\,\dot u - \dot\psi = \frac{(1-a)\,k}{A}\,z\,(A\dot u - \dot z)
      = \frac{(1-a)\,k\,u_y}{A}\,|\dot u|\,|\bar z|^{n+1}
        \bigl(\beta + \gamma\,\operatorname{sign}(\dot u z)\bigr).

D ≥ 0 for every motion iff :math:`\beta+\gamma \ge 0` (loading, :math:`\dot u z > 0`) and
:math:`\beta-\gamma \ge 0` (unloading, :math:`\dot u z < 0`), i.e. :math:`\beta \ge |\gamma|`
(Erlicher & Point 2004).  With :math:`\gamma > \beta` every unloading from :math:`z \ne 0` has
D < 0: the law gives back more energy than its spring stored, so a hinge or a dissipation table
built on it would count negative dissipation.  :func:`admissibility_violation` states both
rules; :class:`BoucWen` (a force law) needs only the first, the hinges
(:func:`spinevo.flexible.joints.check_bouc_wen_for_solver`, the scenario check) and the
dissipation tables (:func:`spinevo.dissipation.table.build_table`) need both.  The seed's sets
have :math:`\beta + \gamma = 1` and :math:`\beta - \gamma = 2\beta - 1 \ge 1`: admissible for
both.

Rate independence.  :math:`\dot z` is homogeneous of degree one in :math:`\dot u`, so along a
monotone piece of path with direction :math:`s = \operatorname{sign}(\dot u)` the state obeys an
autonomous ODE in :math:`v = |\bar u - \bar u_0|`.  With :math:`y = s\bar z`,

.. math::

    \frac{dy}{dv} = g(y) = A - \beta\,|y|^{n-1}y - \gamma\,|y|^{n}
    = \begin{cases} A - (\beta+\gamma)\,y^n, & y \ge 0,\\
                    A + (\beta-\gamma)\,|y|^n, & y < 0. \end{cases}

y moves monotonically toward its fixed point :math:`(A/(\beta+\gamma))^{1/n}` and crosses
:math:`y = 0` at most once.  Paths are therefore split at velocity reversals (where the
right-hand side is non-smooth); time never enters.

Exact increment for n = 1.  Each branch is linear, :math:`dy/dv = A - c\,y` with
:math:`c = \beta+\gamma` (y ≥ 0) or :math:`c = \beta-\gamma` (y < 0), so

.. math::

    y(v) = y_0 e^{-cv} + A\,v\,h(cv),\qquad h(x) = (1 - e^{-x})/x,

    v^* = \ln\!\bigl(1 - y_0 (\beta-\gamma)/A\bigr)/(\beta-\gamma)
    \quad (\text{crossing of } y = 0 \text{ from } y_0 < 0),

and the work integral on a branch is
:math:`\int_0^v y\,dv' = y_0 v\,h(cv) + A v^2 q(cv)`, :math:`q(x) = (x - 1 + e^{-x})/x^2`.
Since :math:`z = u_y s y` and :math:`du = u_y s\,dv`, :math:`\int z\,du = u_y^2 \int y\,dv`.
The limits :math:`c \to 0` are taken analytically (:math:`h \to 1`, :math:`q \to 1/2`).

Absorbed energy (seed eq. 15): :math:`\varepsilon(t) = (1-a)\,k\int z\,du`.  Over a closed cycle
the elastic part of F integrates to zero, so :math:`\oint F\,du = (1-a)k\oint z\,du`, the loop
area.  For a small amplitude X the steady loop area is, to leading order,
:math:`\oint z\,du \simeq u_y^2\,\tfrac{4\beta A^n}{n+2}\,(X/u_y)^{n+2}` (linearise z about
:math:`A u`: the two branches separate at rate :math:`2\beta A^n|u|^n`), so pure Bouc–Wen
damping vanishes faster than viscous damping (∝ X²) at small deflection.

References
----------
.. [1] Bouc R. (1967), Forced vibration of mechanical systems with hysteresis, Proc. 4th Conf.
   on Nonlinear Oscillation, Prague.
.. [2] Wen Y.-K. (1976), Method for random vibration of hysteretic systems, J. Eng. Mech. Div.
   ASCE 102(2), 249–263.
.. [3] Ikhouane F., Mañosa V., Rodellar J. (2007), Dynamic properties of the hysteretic
   Bouc–Wen model, Systems & Control Letters 56(3), 197–205.
.. [4] Ismail M., Ikhouane F., Rodellar J. (2009), The hysteresis Bouc–Wen model, a survey,
   Arch. Comput. Methods Eng. 16, 161–188.
.. [5] Erlicher S., Point N. (2004), Thermodynamic admissibility of Bouc–Wen type hysteresis
   models, Comptes Rendus Mécanique 332(1), 51–57.
.. [6] Seed paper (AMOS 2019 conference paper on FEM + Bouc–Wen energy dissipation in defunct
   satellites), eqs. 11–15, Tables 2–3.
"""

from __future__ import annotations

import math
from dataclasses import KW_ONLY, dataclass

import numpy as np
from scipy.optimize import brentq

from spinevo.errors import check
from spinevo.hysteresis.general import _g, _run_general
from spinevo.hysteresis.n1 import (
    _response_n1,
    _work_n1_flat,
    dissipated_increment,
    increment_n1,
    increment_n1_array,
    work_n1,
)

__all__ = [
    "BoucWen",
    "ADMISSIBILITY_RULES",
    "admissibility_violation",
    "admissibility_message",
    "loop_area",
    "increment_n1",
    "work_n1",
    "dissipated_increment",
]

#: Tolerance on A/(beta+gamma) == 1 when ``normalised=True`` (seed eq. 14).
NORMALISATION_TOL = 1e-12



#: The condition behind each quantity :func:`admissibility_violation` can return, and why it is needed.
ADMISSIBILITY_RULES = {
    "beta + gamma": ("beta + gamma > 0", "for bounded z: otherwise z has no saturation value and grows "
                     "without bound on loading"),
    "beta": ("beta >= 0", "for bounded z: with beta < 0 the unloading branch's repelling point "
             "u_y (A/(gamma - beta))^(1/n) lies inside the saturation value z_max, and an unloading "
             "from saturation runs away"),
    "beta - gamma": ("beta - gamma >= 0, i.e. beta >= |gamma|", "for a non-negative dissipation rate: "
                     "z stays bounded for beta < gamma too, but every unloading step then dissipates "
                     "D = (1 - a) k u_y |du/dt| |z/u_y|^(n+1) (beta - gamma)/A < 0 (Erlicher & Point "
                     "2004), and energy accounting (hinges, dissipation tables) would count negative "
                     "dissipation"),
}


def admissibility_violation(beta: float, gamma: float, *, energy: bool = True) -> tuple[str, float] | None:
    """The first admissibility condition that (beta, gamma) violate, else None.

    Parameters
    ----------
    beta, gamma : float
        Bouc–Wen shape parameters (A > 0 is checked separately).
    energy : bool
        True (default): the conditions of energy accounting — hinges, dissipation tables —
        beta + gamma > 0 and beta - gamma >= 0 (bounded z from any start and a dissipation
        rate >= 0 for every motion, Erlicher & Point 2004). False: the conditions of a force
        history alone (:class:`BoucWen`), beta + gamma > 0 and beta >= 0 (bounded z from
        |z0| <= :attr:`BoucWen.z_bound`); see the module docstring for both derivations.

    Returns
    -------
    (quantity, value) or None
        e.g. ``("beta - gamma", -0.5)``; the quantity is a key of :data:`ADMISSIBILITY_RULES`
        (condition and reason), for the caller to word in its own context. NaN violates.
    """
    if not beta + gamma > 0.0:
        return "beta + gamma", beta + gamma
    if energy:
        if not beta - gamma >= 0.0:
            return "beta - gamma", beta - gamma
    elif not beta >= 0.0:
        return "beta", beta
    return None


def admissibility_message(beta: float, gamma: float, *, energy: bool = True) -> tuple[str, float, str] | None:
    """``(quantity, value, expected)`` for :func:`spinevo.errors.check` if (beta, gamma) violate
    the rules of ``energy`` (see :func:`admissibility_violation`), else None.

    ``expected`` names the condition, why it is needed and the pair, e.g. "beta - gamma >= 0, i.e.
    beta >= |gamma|, for a non-negative dissipation rate: ... (beta = 0.25, gamma = 0.75)".
    """
    violated = admissibility_violation(beta, gamma, energy=energy)
    if violated is None:
        return None
    quantity, value = violated
    condition, reason = ADMISSIBILITY_RULES[quantity]
    return quantity, value, f"{condition} {reason} (beta = {beta!r}, gamma = {gamma!r})"


def _as_float_array(x, name):
    arr = np.asarray(x, dtype=float)
    check(bool(np.all(np.isfinite(arr))), name, x, "finite values")
    return arr


@dataclass(frozen=True)
class BoucWen:
    r"""Bouc–Wen hysteretic spring with explicit yield scale (validated, immutable).

    Parameters
    ----------
    k : float
        Pre-yield stiffness, > 0 (N/m, or N·m/rad for a rotational joint).
    beta, gamma : float
        Shape parameters: beta + gamma > 0 and beta >= 0 (bounded z). beta < gamma is accepted
        here (a force history), but its dissipation rate goes negative on unloading, so hinges and
        dissipation tables refuse it (:attr:`energy_admissible`, module docstring).
    a : float, keyword-only
        Ratio of post- to pre-yield stiffness, 0 < a < 1 (seed: 0.5).
    A : float, keyword-only
        Initial tangent of z(u), > 0 (seed: 1).
    n : float, keyword-only
        Sharpness of yield, >= 1 (seed: 1).
    u_y : float, keyword-only
        Yield scale, > 0, in the units of u (seed case: 1).
    normalised : bool, keyword-only
        If True, additionally require A/(beta+gamma) == 1 (seed eq. 14) within 1e-12.

    Notes
    -----
    :math:`\dot z = A\dot u - \beta|\dot u||\bar z|^{n-1}\bar z - \gamma\dot u|\bar z|^n`,
    :math:`\bar z = z/u_y`,
    and :math:`F = a k u + (1-a) k z`; see the module docstring for the scaling, the
    admissibility conditions and the exact n = 1 increments.

    Raises
    ------
    spinevo.errors.ParameterError
        If a parameter is non-finite or outside its admissible range.

    References
    ----------
    Ikhouane, Mañosa & Rodellar (2007), Syst. Control Lett. 56, 197–205; Ismail, Ikhouane &
    Rodellar (2009), Arch. Comput. Methods Eng. 16, 161–188; seed eqs. 11–15, Tables 2–3.
    """

    k: float
    beta: float
    gamma: float
    _: KW_ONLY
    a: float = 0.5
    A: float = 1.0
    n: float = 1.0
    u_y: float = 1.0
    normalised: bool = False

    def __post_init__(self):
        for name in ("k", "beta", "gamma", "a", "A", "n", "u_y"):
            value = getattr(self, name)
            ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
                value, bool) and math.isfinite(float(value))
            check(ok, name, value, "a finite real number")
            object.__setattr__(self, name, float(value))
        check(self.k > 0.0, "k", self.k, "k > 0 (stiffness)")
        check(0.0 < self.a < 1.0, "a", self.a, "0 < a < 1 (post-/pre-yield stiffness ratio)")
        check(self.A > 0.0, "A", self.A, "A > 0")
        check(self.n >= 1.0, "n", self.n, "n >= 1 (sharpness of yield)")
        check(self.u_y > 0.0, "u_y", self.u_y, "u_y > 0 (yield scale in units of u)")
        # a force law needs bounded z only; energy accounting (hinges, tables) checks beta >= |gamma|
        refused = admissibility_message(self.beta, self.gamma, energy=False)
        if refused is not None:
            check(False, *refused)
        check(isinstance(self.normalised, (bool, np.bool_)), "normalised", self.normalised,
              "True or False")
        if self.normalised:
            ratio = self.A / (self.beta + self.gamma)
            check(abs(ratio - 1.0) <= NORMALISATION_TOL, "A/(beta + gamma)", ratio,
                  f"1 within {NORMALISATION_TOL} when normalised=True (seed eq. 14)")

    # ---------------------------------------------------------------- construction helpers
    @classmethod
    def seed(cls, beta: float, *, k: float = 1.0, u_y: float = 1.0) -> "BoucWen":
        """The seed paper's normalised model (Table 3): A = 1, gamma = 1 - beta, n = 1, a = 0.5.

        Parameters
        ----------
        beta : float
            Seed values 1, 5, 10, 20.
        k : float
            Stiffness (seed's units; default 1).
        u_y : float
            Yield scale in units of u; u_y = 1 is the seed case.
        """
        check(isinstance(beta, (int, float, np.integer, np.floating)) and math.isfinite(beta),
              "beta", beta, "a finite real number")
        return cls(k, float(beta), 1.0 - float(beta), a=0.5, A=1.0, n=1.0, u_y=u_y,
                   normalised=True)

    # ---------------------------------------------------------------- point-wise quantities
    @property
    def z_max(self) -> float:
        """Saturation value of |z| in units of u: u_y (A/(beta+gamma))**(1/n); |z(t)| <= z_max from
        |z(0)| <= z_max."""
        return self.u_y * (self.A / (self.beta + self.gamma)) ** (1.0 / self.n)

    @property
    def z_bound(self) -> float:
        """Largest |z(0)| from which z stays bounded, units of u: inf for beta >= gamma, else the
        unloading branch's repelling point u_y (A/(gamma - beta))**(1/n) (>= z_max)."""
        if self.beta >= self.gamma:
            return math.inf
        return self.u_y * (self.A / (self.gamma - self.beta)) ** (1.0 / self.n)

    @property
    def energy_admissible(self) -> bool:
        """True iff beta >= |gamma|: the dissipation rate (:meth:`dissipation_rate`) is >= 0 for
        every motion, as energy accounting (hinges, dissipation tables) requires."""
        return admissibility_violation(self.beta, self.gamma, energy=True) is None

    def stored_energy(self, z):
        """Energy stored in the hysteretic spring, psi = (1 - a) k z**2 / (2 A) (J), vectorised.

        Parameters
        ----------
        z : array_like
            Hysteretic state, units of u.
        """
        z = np.asarray(z, dtype=float)
        return (1.0 - self.a) * self.k * z * z / (2.0 * self.A)

    def dissipation_rate(self, u_dot, z):
        """Dissipated power D = (1 - a) k z u_dot - d psi/dt = (1 - a) (k/A) z (A u_dot - dz/dt), W.

        Parameters
        ----------
        u_dot : array_like
            du/dt, units of u per s.
        z : array_like
            Hysteretic state, units of u.

        Returns
        -------
        numpy.ndarray
            D (W, or N·m·rad/s) = (1 - a) k u_y |u_dot| |zb|^(n+1) (beta + gamma sign(u_dot z))/A;
            >= 0 everywhere iff beta >= |gamma| (module docstring).
        """
        u_dot = np.asarray(u_dot, dtype=float)
        z = np.asarray(z, dtype=float)
        return (1.0 - self.a) * self.k / self.A * z * (self.A * u_dot - self.z_rate(u_dot, z))

    def z_rate(self, u_dot, z):
        """Time derivative of z (vectorised with numpy broadcasting).

        Parameters
        ----------
        u_dot : array_like
            du/dt, units of u per s.
        z : array_like
            Hysteretic state, units of u.

        Returns
        -------
        numpy.ndarray
            dz/dt, units of u per s: A u_dot - beta |u_dot| |zb|^(n-1) zb - gamma u_dot |zb|^n
            with zb = z/u_y.
        """
        u_dot = np.asarray(u_dot, dtype=float)
        zb = np.asarray(z, dtype=float) / self.u_y
        azb = np.abs(zb)
        return (self.A * u_dot - self.beta * np.abs(u_dot) * azb ** (self.n - 1.0) * zb
                - self.gamma * u_dot * azb**self.n)

    def dz_du(self, z, direction):
        """Slope dz/du along a path moving in ``direction`` (sign of du), vectorised.

        Parameters
        ----------
        z : array_like
            Hysteretic state, units of u.
        direction : array_like
            +1 for increasing u, -1 for decreasing u.
        """
        s = np.sign(np.asarray(direction, dtype=float))
        y = s * np.asarray(z, dtype=float) / self.u_y
        return _g(y, self.A, self.beta, self.gamma, self.n)

    def force(self, u, z):
        """Restoring force F = a k u + (1 - a) k z (seed eq. 13), vectorised.

        Parameters
        ----------
        u, z : array_like
            Displacement and hysteretic state, units of u.

        Returns
        -------
        numpy.ndarray
            Force (N, or N·m for a rotational joint).
        """
        u = np.asarray(u, dtype=float)
        z = np.asarray(z, dtype=float)
        return self.a * self.k * u + (1.0 - self.a) * self.k * z

    # ---------------------------------------------------------------- path integration
    def increment(self, z0, du):
        """z after a monotonic change ``du`` of u from ``z0`` (vectorised, broadcasting).

        Exact closed form for n == 1; for n != 1 the ODE dy/dv = g(y) is integrated per
        element (DOP853, rtol 1e-12, split at y = 0).

        Parameters
        ----------
        z0, du : array_like
            Start state and monotonic displacement change, units of u.

        Returns
        -------
        numpy.ndarray
            z after the increment, broadcast shape of (z0, du).
        """
        return self._monotone(z0, du, work=False)

    def increment_work(self, z0, du):
        """Integral of z du over a monotonic change ``du`` from ``z0`` (vectorised), units u².

        Exact for n == 1; ODE quadrature (rtol 1e-12) for n != 1.
        """
        return self._monotone(z0, du, work=True)

    def _monotone(self, z0, du, *, work: bool):
        """z after (work=False) or ∫ z du over (work=True) monotonic changes ``du`` from ``z0``."""
        z0 = self._check_start(_as_float_array(z0, "z0"))
        du = _as_float_array(du, "du")
        z0b, dub = np.broadcast_arrays(z0, du)
        shape = z0b.shape
        zf, df = np.ascontiguousarray(z0b).ravel(), np.ascontiguousarray(dub).ravel()
        if self.n == 1.0:
            kernel = _work_n1_flat if work else increment_n1_array
            return kernel(zf, df, self.A, self.beta, self.gamma, self.u_y).reshape(shape)
        out = np.empty(zf.shape)
        for i in range(zf.size):
            s = 1.0 if df[i] >= 0.0 else -1.0
            run = _run_general(s * zf[i] / self.u_y, abs(df[i]) / self.u_y, self.A,
                               self.beta, self.gamma, self.n)
            out[i] = self.u_y**2 * run.work if work else s * run.y[-1] * self.u_y
        return out.reshape(shape)

    def response(self, u, z0=0.0):
        """Follow a sampled displacement path: z at every sample.

        The path is taken piecewise linear between samples; the result is exact for n == 1
        (chained closed-form increments) and tolerance-controlled (DOP853, rtol 1e-12) for
        n != 1, where each monotone run between reversals is one ODE solve in the path
        variable and the samples are read off its dense output (agreement with independent
        time-domain solutions ~1e-10 of z_max).  Time does not enter (rate independence).

        Parameters
        ----------
        u : array_like, shape (N,)
            Displacement samples, units of u.
        z0 : float
            State at ``u[0]``, units of u.

        Returns
        -------
        numpy.ndarray, shape (N,)
            z at the samples, units of u.
        """
        u = _as_float_array(u, "u")
        check(u.ndim == 1 and u.size >= 1, "u", f"array of shape {u.shape}", "a 1-D array")
        z0 = float(self._check_start(_as_float_array(z0, "z0")))
        if self.n == 1.0:
            return _response_n1(np.ascontiguousarray(u), z0, self.A, self.beta, self.gamma,
                                self.u_y)
        z = np.empty(u.shape)
        z[0] = z0
        for i0, i1, s in _monotone_runs(u):
            v = np.cumsum(np.abs(np.diff(u[i0:i1 + 1]))) / self.u_y
            run = _run_general(s * z[i0] / self.u_y, v, self.A, self.beta, self.gamma, self.n)
            z[i0 + 1:i1 + 1] = s * run.y * self.u_y
        return z

    def absorbed_energy(self, u, z):
        """Cumulative absorbed hysteretic energy eps = (1 - a) k int z du (seed eq. 15).

        Parameters
        ----------
        u, z : array_like, shape (N,)
            Displacement samples and the model's state at them (e.g. from :meth:`response`),
            units of u.

        Returns
        -------
        numpy.ndarray, shape (N,)
            eps at each sample, eps[0] = 0 (J, or N·m·rad for a rotational joint).

        Notes
        -----
        n == 1: each segment is integrated exactly from z[i] and du = u[i+1] - u[i]
        (so only z[:-1] is used, and it must be the model's state).  n != 1: trapezoid with the
        Euler–Maclaurin end correction du**2 (z'_i - z'_{i+1})/12, using the model's slope
        dz/du along the segment direction (fourth order in the sampling step on smooth pieces).
        """
        u = _as_float_array(u, "u")
        z = _as_float_array(z, "z")
        check(u.ndim == 1 and u.shape == z.shape, "z", f"array of shape {z.shape}",
              f"a 1-D array of the shape of u {u.shape}")
        du = np.diff(u)
        if self.n == 1.0:
            seg = _work_n1_flat(np.ascontiguousarray(z[:-1]), np.ascontiguousarray(du),
                                self.A, self.beta, self.gamma, self.u_y)
        else:
            s = np.sign(du)
            d0 = self.dz_du(z[:-1], s)
            d1 = self.dz_du(z[1:], s)
            seg = 0.5 * (z[:-1] + z[1:]) * du + du**2 * (d0 - d1) / 12.0
        out = np.zeros(u.shape)
        out[1:] = np.cumsum(seg)
        return (1.0 - self.a) * self.k * out

    def dissipated_energy(self, u, z):
        """Cumulative dissipated energy eps(t) - (psi(z) - psi(z[0])) along a sampled path (J).

        Parameters and sampling as :meth:`absorbed_energy`; the stored energy psi is
        :meth:`stored_energy`. Non-decreasing along every path iff :attr:`energy_admissible`
        (for n == 1 both terms are exact, so a decrease is the law's, not the quadrature's).
        """
        z = _as_float_array(z, "z")
        return self.absorbed_energy(u, z) - (self.stored_energy(z) - self.stored_energy(z[0]))

    # ---------------------------------------------------------------- steady cycles
    def steady_amplitude(self, amplitude):
        """z at u = +X on the steady cycle of u = X sin(w t) (the loop's tip), units of u.

        The steady loop is point-symmetric, z(-X) = -z(+X) = -Z, so Z solves
        Z = increment(-Z, 2X); the map is decreasing in Z, so the root in [0, z_max] is
        unique and is found by Brent's method (for n != 1 on delta = A X - Z, which keeps
        full relative accuracy at small X).
        """
        X = self._check_amplitude(amplitude)
        if X == 0.0:
            return 0.0
        if self.n != 1.0:
            return self.u_y * self._steady_general(X / self.u_y)[0]
        xtol = 1e-15 * min(X, self.z_max)

        def residual(Z):
            return float(self.increment(-Z, 2.0 * X)) - Z

        if residual(self.z_max) >= 0.0:  # fully saturated loop: the tip is z_max to rounding
            return self.z_max
        return brentq(residual, 0.0, self.z_max, xtol=xtol, rtol=4.0 * np.finfo(float).eps,
                      maxiter=200)

    def _steady_general(self, xb):
        """Dimensionless steady tip Z and ascending-branch work int y dv for n != 1."""
        A, beta, gamma, n = self.A, self.beta, self.gamma, self.n
        y_bound = (A / (beta + gamma)) ** (1.0 / n)

        def run(delta):
            return _run_general(-(A * xb - delta), 2.0 * xb, A, beta, gamma, n)

        def residual(delta):  # (T(Z) - Z)/2 with Z = A xb - delta, free of cancellation
            return delta + 0.5 * run(delta).dev

        lo, hi = A * xb - y_bound, A * xb
        if residual(lo) >= 0.0:
            delta = lo
        else:
            xtol = 1e-16 * (beta + abs(gamma)) * (A * xb) ** (n + 1.0) + 1e-300
            delta = brentq(residual, lo, hi, xtol=xtol, rtol=4.0 * np.finfo(float).eps,
                           maxiter=200)
        return A * xb - delta, 2.0 * xb * delta + run(delta).dev_work

    def steady_loop(self, amplitude, n_points=401):
        """The steady hysteresis loop of u = X sin(w t) as a closed sampled path.

        Parameters
        ----------
        amplitude : float
            X >= 0, units of u.
        n_points : int
            Samples of the closed path (first == last).

        Returns
        -------
        u, z : numpy.ndarray, shape (n_points,)
            u = -X cos(theta), theta in [0, 2 pi], starting at the loop's lower tip.
        """
        X = self._check_amplitude(amplitude)
        check(isinstance(n_points, (int, np.integer)) and n_points >= 5, "n_points", n_points,
              "an integer >= 5")
        theta = np.linspace(0.0, 2.0 * np.pi, n_points)
        u = -X * np.cos(theta)
        # exact tips so the sampled path reverses exactly at +-X
        u[0] = u[-1] = -X
        if n_points % 2 == 1:
            u[n_points // 2] = X
        return u, self.response(u, -self.steady_amplitude(X))

    def cycle_energy(self, amplitude, n_per_cycle=None):
        """Energy dissipated per steady cycle of u = X sin(w t) (independent of w).

        Parameters
        ----------
        amplitude : float or array_like
            X >= 0, units of u.
        n_per_cycle : int or None
            None (default): exact steady loop — closed form for n == 1, tight ODE quadrature
            otherwise.  An integer N >= 4: the loop is sampled at N points per cycle
            (u_j = -X cos(2 pi j/N) from the exact steady state) and integrated with
            :func:`loop_area` on F, i.e. what a time-sampled simulation with trapezoidal
            post-processing measures (for step-size studies).

        Returns
        -------
        float or numpy.ndarray
            (1 - a) k oint z du (J, or N·m·rad), same shape as ``amplitude``.

        Notes
        -----
        By the loop's point symmetry oint z du = 2 int_{-X}^{X} z_up du, with z_up the ascending
        branch from -Z.  Small X: ~ (1-a) k u_y**2 4 beta A**n (X/u_y)**(n+2)/(n+2).
        """
        amps = np.asarray(amplitude, dtype=float)
        out = np.empty(amps.shape)
        for idx, X in np.ndenumerate(amps):
            out[idx] = self._cycle_energy_scalar(X, n_per_cycle)
        return float(out) if out.ndim == 0 else out

    def _cycle_energy_scalar(self, X, n_per_cycle):
        X = self._check_amplitude(X)
        if X == 0.0:
            return 0.0
        if n_per_cycle is not None:
            Z = self.steady_amplitude(X)
            check(isinstance(n_per_cycle, (int, np.integer)) and n_per_cycle >= 4,
                  "n_per_cycle", n_per_cycle, "None or an integer >= 4")
            u = -X * np.cos(2.0 * np.pi * np.arange(n_per_cycle + 1) / n_per_cycle)
            z = self.response(u, -Z)
            return loop_area(u, self.force(u, z))
        if self.n == 1.0:
            Z = self.steady_amplitude(X)
            w_up = work_n1(-Z, 2.0 * X, self.A, self.beta, self.gamma, self.u_y)
        else:
            w_up = self.u_y**2 * self._steady_general(X / self.u_y)[1]
        return 2.0 * (1.0 - self.a) * self.k * w_up

    def _check_start(self, z0):
        """z0 itself, refused where z would run away (beta < gamma and |z0| > z_bound)."""
        bound = self.z_bound
        if bound < math.inf:
            check(bool(np.all(np.abs(z0) <= bound)), "z0", np.asarray(z0).tolist(),
                  f"|z0| <= {bound!r} = u_y (A/(gamma - beta))^(1/n): beyond it z runs away on "
                  f"unloading (beta = {self.beta!r} < gamma = {self.gamma!r})")
        return z0

    def _check_amplitude(self, amplitude):
        X = float(np.asarray(amplitude, dtype=float))
        check(math.isfinite(X) and X >= 0.0, "amplitude", amplitude,
              "a finite amplitude >= 0 (units of u)")
        return X


def _monotone_runs(u):
    """Split sample indices into monotone runs: list of (i_start, i_end, direction).

    Zero-length steps join the current run (z is unchanged along them).
    """
    du = np.diff(u)
    runs = []
    i0, s = 0, 0.0
    for i, d in enumerate(du):
        sd = np.sign(d)
        if sd == 0.0:
            continue
        if s == 0.0:
            s = sd
        elif sd != s:
            runs.append((i0, i, s))
            i0, s = i, sd
    if du.size:
        runs.append((i0, du.size, s if s != 0.0 else 1.0))
    return runs


def loop_area(u, F):
    """Work of F around a closed loop, oint F du, by the trapezoid (shoelace) rule.

    Parameters
    ----------
    u : array_like, shape (N,)
        Displacement samples around the loop, units of u.
    F : array_like, shape (N,)
        Force at the samples.  The loop is closed (last point joined to the first) if the
        first and last samples differ.

    Returns
    -------
    float
        oint F du; positive for a loop traversed clockwise in the (u, F) plane, i.e. energy
        absorbed by the spring (J for N and m).

    Notes
    -----
    sum_i (F_i + F_{i+1})/2 (u_{i+1} - u_i), the shoelace area of the polygon (u_i, F_i).
    """
    u = _as_float_array(u, "u")
    F = _as_float_array(F, "F")
    check(u.ndim == 1 and u.shape == F.shape and u.size >= 3, "F", f"array of shape {F.shape}",
          f"a 1-D array of the shape of u {u.shape}, at least 3 samples")
    if u[0] != u[-1] or F[0] != F[-1]:
        u = np.append(u, u[0])
        F = np.append(F, F[0])
    return float(np.sum(0.5 * (F[:-1] + F[1:]) * np.diff(u)))



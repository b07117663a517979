"""A fuel-slosh energy sink: residual propellant as a viscously coupled spherical slug.

Model (the classic fuel-ball / viscous nutation damper idealisation of residual propellant): a
spherical slug of inertia J (any axis) in a spherical cavity, coupled to the tank wall by a
viscous torque c (omega - omega_s), omega and omega_s the body's and the slug's inertial angular
velocities. The slug exerts -c (omega - omega_s) on the body, the total angular momentum is
conserved, and the energy dissipation rate is c |omega - omega_s|^2.

**Weak coupling** (this law): when the slug's relaxation rate c/J is small against the frequencies
at which the body rate moves in inertial space, the slug cannot follow those motions and spins at
the long-time mean of omega_N. On a torque-free orbit omega . h = 2T/|H| at every instant
(h = H/|H|) and the part of omega normal to H turns about H with the precession, averaging to zero
(away from resonances). So omega_s = (2T/|H|) h and

    P_d = c |omega - (omega . h) h|^2 = c (|omega|^2 - (2T/|H|)^2) = c |omega_perp|^2,

a function of the body rates alone, zero at principal-axis spin, never negative. For an
axisymmetric body in SAM the normal part is one vector turning at the precession rate
phi_dot = |H|/I_t, the slug is a first-order low-pass filter, and the exact steady power is
c |omega_perp|^2 phi_dot^2 / (phi_dot^2 + (c/J)^2): the weak-coupling law is its limit, wrong by
the factor 1 / (1 + r^2), r = (c/J)/phi_dot (r = 0.1: -1 %). The tests check both against an
explicit slug simulation.

**Validity** (:meth:`SloshLaw.coupling_ratio`): r = (c/J) / omega_min with omega_min the slowest
angular frequency of the torque-free motion (2 pi over the larger of the precession and body-rate
periods P_phi, P_psi) must be small (<= 0.1 for <= 1 % error); J much smaller than the body's
smallest principal inertia (the slug's own momentum, J (2T/|H|), is left out of H); and the slug
must keep up with the slow evolution (J/c much shorter than the relaxation time). Near the
separatrix P_psi grows without bound, so r > 0.1 there for any c: the law overestimates the power
during the crossing (the slug follows the slow saddle passages). Documented, not corrected.

Parameters come from the propellant left in the tanks: J = (2/5) m_f R^2 for a slug of mass m_f
in a tank of radius R (a solid-body slug; a liquid's effective J is smaller), c from the fluid's
viscosity and the wall layer (c is the free "dissipation scale" a calibration sweeps).

References: the viscous fuel-ball nutation damper and the spherical-pendulum/rotor slosh
equivalents are textbook (e.g. Hughes, *Spacecraft Attitude Dynamics*, 1986, ch. 7-8, energy-sink
analysis; Kaplan, *Modern Spacecraft Dynamics and Control*, 1976). The weak-coupling reduction to
|omega_perp|^2 above is derived here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from spinevo.dissipation.laws import (KIND_PLUS_SLOSH, KIND_SLOSH, LawSpec, _EMPTY1, _EMPTY2, _power_from_spec)
from spinevo.errors import check

__all__ = ["SloshLaw", "WithSlosh", "slosh_cycle_average", "RATIO_LIMIT"]

#: coupling ratio r = (c/J)/omega_min above which the weak-coupling law errs by more than ~1 %
RATIO_LIMIT = 0.1


def slosh_cycle_average(coupling: float, H: float, I_d: float, I_B) -> float:
    """<P_d> (W) of the weak-coupling slug over one torque-free cycle, in closed form.

    <|omega|^2> over the Jacobi-elliptic motion from the complete elliptic integrals K(m), E(m)
    (``scipy.special.ellipk/ellipe``): in SAM omega = (a1 cn, a2 sn, a3 dn) in the (min, int, max)
    axes, and <sn^2> = (K - E)/(m K), <cn^2> = 1 - <sn^2>, <dn^2> = E/K; in LAM the roles of cn and
    dn swap. Then <P_d> = c (<|omega|^2> - (2T/|H|)^2) with 2T/|H| = |H|/I_d. An independent path
    to the compiled quadrature of the integrators (the tests compare them).
    """
    from scipy.special import ellipe, ellipk

    I1, I2, I3 = np.sort(np.asarray(I_B, float))
    check(H > 0 and I1 < I_d < I3, "(H, I_d)", (H, I_d), f"|H| > 0 and I_min < I_d < I_max ({I1:g}, {I3:g})")
    H2 = H * H
    if I_d >= I2:
        a1s = H2 * (I3 - I_d) / (I_d * I1 * (I3 - I1))
        a2s = H2 * (I3 - I_d) / (I_d * I2 * (I3 - I2)) if I3 > I2 else 0.0
        a3s = H2 * (I_d - I1) / (I_d * I3 * (I3 - I1))
        m = (I2 - I1) * (I3 - I_d) / ((I3 - I2) * (I_d - I1)) if I3 > I2 else 0.0
    else:
        a1s = H2 * (I3 - I_d) / (I_d * I1 * (I3 - I1))
        a2s = H2 * (I_d - I1) / (I_d * I2 * (I2 - I1))
        a3s = H2 * (I_d - I1) / (I_d * I3 * (I3 - I1))
        m = (I3 - I2) * (I_d - I1) / ((I2 - I1) * (I3 - I_d))
    if m >= 1.0:  # the separatrix: the cycle sits at the intermediate-axis saddles
        w2 = H2 / (I2 * I2)
        return float(coupling * (w2 - H2 / (I_d * I_d)))
    K, E = float(ellipk(m)), float(ellipe(m))
    sn2 = (K - E) / (m * K) if m > 1e-12 else 0.5  # m -> 0: sn -> sin, <sin^2> = 1/2
    dn2 = E / K
    cn2 = 1.0 - sn2
    if I_d >= I2:
        mean_w2 = a1s * cn2 + a2s * sn2 + a3s * dn2
    else:
        mean_w2 = a1s * dn2 + a2s * sn2 + a3s * cn2
    return float(coupling * max(mean_w2 - H2 / (I_d * I_d), 0.0))


@dataclass(frozen=True)
class SloshLaw:
    """Weak-coupling viscous fuel slug: P_d = c |omega_perp|^2 (see the module docstring).

    Parameters
    ----------
    coupling : float
        Viscous coupling c between slug and tank [N m s] (>= 0).
    slug_inertia : float
        Slug inertia J [kg m^2] (> 0): only enters the validity check (:meth:`coupling_ratio`).
    """

    coupling: float
    slug_inertia: float
    is_cycle_average: bool = field(default=False, init=False)

    def __post_init__(self):
        check(math.isfinite(self.coupling) and self.coupling >= 0, "slosh coupling", self.coupling,
              "a finite viscous coupling c >= 0 N m s")
        check(math.isfinite(self.slug_inertia) and self.slug_inertia > 0, "slosh slug_inertia",
              self.slug_inertia, "a finite slug inertia J > 0 kg m^2")

    def power(self, omega_B, I_B) -> np.ndarray:
        """P_d in W at omega_B (..., 3) rad/s for principal inertias I_B (3,) kg m^2; shape (...)."""
        return _power_from_spec(self.numba_spec(), omega_B, I_B)

    def numba_spec(self) -> LawSpec:
        return LawSpec(KIND_SLOSH, np.array([float(self.coupling)]), _EMPTY1, _EMPTY1, _EMPTY2)

    def coupling_ratio(self, periods_s) -> float:
        """r = (c/J) / omega_min for the motion's periods (P_psi, P_phi) [s] (NaN/inf entries
        ignored; a uniform rotator's single period is enough). r <= :data:`RATIO_LIMIT`: the law
        holds to ~1 %."""
        p = np.asarray(periods_s, float)
        p = p[np.isfinite(p) & (p > 0)]
        check(p.size > 0, "periods_s", periods_s, "at least one finite period > 0 s")
        return float(self.coupling / self.slug_inertia / (2.0 * math.pi / p.max()))


@dataclass(frozen=True)
class WithSlosh:
    """A dissipation law plus the fuel-slosh sink: P_d = P_base + c |omega_perp|^2.

    The compiled kernel sees the base law's spec with its kind raised by ``KIND_PLUS_SLOSH`` and
    the coupling appended to its parameters; the averaged integrator averages the sum over the
    torque-free cycle (a table base is constant along the cycle, so its value is unchanged).
    """

    base: object
    slosh: SloshLaw
    is_cycle_average: bool = field(default=False, init=False)

    def __post_init__(self):
        check(hasattr(self.base, "numba_spec"), "base law", type(self.base).__name__,
              "a compiled law (viscous, constant-Q or table) to add the slosh sink to")
        check(not isinstance(self.base, WithSlosh), "base law", "WithSlosh", "a law without a slosh sink already")

    def power(self, omega_B, I_B) -> np.ndarray:
        """P_d in W at omega_B (..., 3) rad/s for principal inertias I_B (3,) kg m^2; shape (...)."""
        return _power_from_spec(self.numba_spec(), omega_B, I_B)

    def numba_spec(self) -> LawSpec:
        b = self.base.numba_spec()
        params = np.concatenate([np.asarray(b.params, float), [float(self.slosh.coupling)]])
        return LawSpec(b.kind + KIND_PLUS_SLOSH, params, b.H_grid, b.Id_grid, b.P_table)

    def __getattr__(self, name):
        # table queries (H_grid, require_H_dependence, provenance ...) go to the base law
        if name in ("base", "slosh") or name.startswith("__"):
            raise AttributeError(name)
        return getattr(self.base, name)

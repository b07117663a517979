"""The solar radiation torque on a satellite in orbit: facets + Sun table + orbit + Earth's shadow.

:class:`SolarTorqueModel` is the one object the integrators take. At time t [s from the table's
epoch] and attitude q_BN:

    r_sun(t)  geocentric Sun (SunTable, cubic Hermite)     r(t)  satellite (KeplerOrbit, or a TLE's SGP4 table)
    d = r_sun - r,  s_N = d/|d|,  P = P_1AU (1 au/|d|)^2 nu(r, r_sun)   (nu: lit fraction, 0 in umbra)
    s_B = dcm_BN(q) s_N,  tau_B = sum over facets (spinevo.environment.srp)
    with ``shadow``: each facet's flux times its illumination fraction at s_B (spinevo.environment.shadowing)

Without an orbit the satellite sits at the Earth's centre (no parallax, no shadow); with
``fixed_sun_N`` instead of a table the Sun is fixed in N at 1 au (validation bodies). The same
evaluation exists as numpy (:meth:`torque_B`, for analysis) and compiled
(:func:`solar_torque_nb`, inside the full integrator's right-hand side; its parameters are one
flat array from :meth:`kernel_params`).

Example
-------
>>> from spinevo.structure.goes import goes_like_satellite
>>> from spinevo.environment import facets, orbit, sun, solar
>>> s = goes_like_satellite()
>>> model = solar.SolarTorqueModel(facets.facets_from_structure(s, facets.goes_layout()),
...     sun=sun.sun_table("2004-05-05T14:00:00", 86400.0 * 30), orbit=orbit.KeplerOrbit.goes8_graveyard())
>>> tau_B = model.torque_B(3600.0, [1.0, 0.0, 0.0, 0.0])          # N m, body frame
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numba
import numpy as np

from spinevo.environment.facets import FacetModel
from spinevo.environment.orbit import KeplerOrbit, TleOrbit, kepler_position_nb, shadow_fraction, shadow_fraction_nb
from spinevo.environment.shadowing import ShadowTable
from spinevo.environment.srp import (AU, P_1AU, SRP_COLS, srp_force_torque, srp_kernel_array, srp_torque_nb,
                                    srp_torque_poly_nb)
from spinevo.environment.sun import SunTable, sun_position_nb
from spinevo.errors import check
from spinevo.rotations import quat_to_dcm

__all__ = ["SolarTorqueModel", "solar_torque_nb", "solar_torque_poly_nb", "solar_torque_poly_at_nb", "solar_geometry_nb",
           "HEADER"]

#: length of the header of :meth:`SolarTorqueModel.kernel_params`
HEADER = 13
_N_ORB = 10


@dataclass(frozen=True, eq=False)
class SolarTorqueModel:
    """Solar radiation torque of a facet model along an orbit.

    Parameters
    ----------
    facets : FacetModel
        Body-frame facets (:func:`spinevo.environment.facets.facets_from_structure`).
    sun : SunTable, optional
        Geocentric Sun; required unless ``fixed_sun_N`` is given.
    orbit : KeplerOrbit or TleOrbit, optional
        Satellite orbit (Keplerian elements, or a TLE propagated by SGP4 and tabulated over the run:
        :func:`spinevo.environment.orbit.tle_orbit`); None: at the Earth's centre (no shadow, no parallax).
    eclipses : bool
        Apply Earth's shadow (needs an orbit).
    fixed_sun_N : array_like (3,), optional
        A Sun direction fixed in N, at 1 au (no table; for validation bodies).
    shadow : ShadowTable, optional
        Self-shadowing: illumination fractions of these facets over body-frame Sun directions
        (:func:`spinevo.environment.shadowing.shadow_table`); None: no facet shades another.
    """

    facets: FacetModel
    sun: SunTable | None = None
    orbit: KeplerOrbit | TleOrbit | None = None
    eclipses: bool = True
    fixed_sun_N: tuple | None = None
    shadow: ShadowTable | None = None

    def __post_init__(self) -> None:
        check(isinstance(self.facets, FacetModel), "solar.facets", type(self.facets).__name__, "a FacetModel")
        check((self.sun is None) != (self.fixed_sun_N is None), "solar.sun / solar.fixed_sun_N",
              (self.sun, self.fixed_sun_N), "exactly one of a SunTable and a fixed Sun direction")
        check(self.sun is None or isinstance(self.sun, SunTable), "solar.sun", type(self.sun).__name__, "a SunTable")
        check(self.orbit is None or isinstance(self.orbit, (KeplerOrbit, TleOrbit)), "solar.orbit",
              type(self.orbit).__name__, "a KeplerOrbit, a TleOrbit or None")
        check(self.shadow is None or (isinstance(self.shadow, ShadowTable)
                                       and self.shadow.frac.shape[2] == self.facets.n), "solar.shadow",
              type(self.shadow).__name__, f"None or a ShadowTable of these {self.facets.n} facets")
        if self.fixed_sun_N is not None:
            s = np.asarray(self.fixed_sun_N, float)
            check(s.shape == (3,) and np.linalg.norm(s) > 0, "solar.fixed_sun_N", self.fixed_sun_N, "a non-zero 3-vector")
            object.__setattr__(self, "fixed_sun_N", tuple(s / np.linalg.norm(s)))

    def shifted(self, t0: float) -> "SolarTorqueModel":
        """The same model with its clock starting at ``t0`` [s]: ``shifted(t0)`` at time t equals this
        model at t0 + t (the Sun table's nodes and the orbit's mean anomaly at t = 0 move by t0).

        A run integrated in chunks, each from t = 0 (``spinevo.run.runner``), takes the model
        shifted to the chunk's start.
        """
        t0 = float(t0)
        check(np.isfinite(t0), "t0", t0, "a finite time [s]")
        if t0 == 0.0:
            return self
        sun = self.sun
        if sun is not None:
            sun = SunTable(sun.epoch_utc, sun.t0 - t0, sun.step, sun.r_N, sun.v_N)
        orbit = self.orbit
        if isinstance(orbit, TleOrbit):
            orbit = orbit.shifted(t0)
        elif orbit is not None:
            M0 = math.fmod(orbit.M0 + orbit.mean_motion * t0, 2.0 * math.pi)
            orbit = dataclasses.replace(orbit, M0=M0)
        return SolarTorqueModel(self.facets, sun=sun, orbit=orbit, eclipses=self.eclipses,
                                fixed_sun_N=self.fixed_sun_N, shadow=self.shadow)

    def sun_N(self, t):
        """Unit Sun direction from the satellite, N frame (n, 3), and the pressure [N/m^2] (n,) at times t [s]."""
        t = np.atleast_1d(np.asarray(t, float))
        if self.sun is None:
            return np.tile(self.fixed_sun_N, (t.size, 1)), np.full(t.size, P_1AU)
        r_sun = self.sun.position(t)
        r = np.zeros_like(r_sun) if self.orbit is None else self.orbit.position(t)
        d = r_sun - r
        dn = np.linalg.norm(d, axis=1)
        P = P_1AU * (AU / dn) ** 2
        if self.orbit is not None and self.eclipses:
            P = P * shadow_fraction(r, r_sun)
        return d / dn[:, None], P

    def torque_B(self, t, q_BN) -> np.ndarray:
        """Torque about the centre of mass [N m], body frame, shape (3,) or (n, 3), at times t and attitudes q_BN (scalar first)."""
        t = np.asarray(t, float)
        q = np.atleast_2d(np.asarray(q_BN, float))
        s_N, P = self.sun_N(t)
        C = quat_to_dcm(q / np.linalg.norm(q, axis=1, keepdims=True))
        s_B = np.einsum("nij,nj->ni", np.broadcast_to(C, (s_N.shape[0], 3, 3)), s_N)
        frac = None if self.shadow is None else self.shadow.fraction(s_B)
        _, tau = srp_force_torque(self.facets, s_B, P, frac)
        return tau[0] if t.ndim == 0 and np.asarray(q_BN).ndim == 1 else tau

    def orbit_lit_fraction(self, t, n: int = 2880) -> np.ndarray:
        """Mean lit fraction of the Sun over one orbital period centred on each time ``t`` [s] (n samples).

        1 without an orbit or with eclipses off. For a period-averaged integrator: the torque
        averaged over the orbit is this fraction times the sunlit average (the attitude average
        does not depend on where on the orbit the satellite is, the Sun direction hardly does).
        """
        t = np.atleast_1d(np.asarray(t, float))
        if self.orbit is None or not self.eclipses or self.sun is None:
            return np.ones(t.size)
        P = self.orbit.period
        tt = t[:, None] + P * ((np.arange(int(n)) + 0.5) / int(n) - 0.5)
        nu = shadow_fraction(self.orbit.position(tt.reshape(-1)), self.sun.position(tt.reshape(-1)))
        return nu.reshape(tt.shape).mean(axis=1)

    def averaged_rates(self, t: float, omega_B, H_N, I_B, *, n_nodes: int = 8, n_phi: int = 64):
        """Secular solar-torque rates at time ``t`` for the torque-free orbit through ``omega_B``.

        The Sun direction (geocentric) and pressure at ``t``, scaled by :meth:`orbit_lit_fraction`,
        averaged over the torque-free motion by
        :func:`spinevo.environment.averaging.averaged_solar_rates` (with the model's self-shadowing
        table, if any, inside the average).

        Returns
        -------
        tau_N : ndarray (3,)
            dH_N/dt [N m].
        power : float
            dT/dt from the torque [W].
        """
        from spinevo.environment.averaging import averaged_solar_rates

        if self.sun is None:
            s_N, P = np.asarray(self.fixed_sun_N, float), P_1AU
        else:
            r = self.sun.position(float(t))
            s_N, P = r / np.linalg.norm(r), P_1AU * (AU / np.linalg.norm(r)) ** 2
            P *= float(self.orbit_lit_fraction(float(t))[0])
        return averaged_solar_rates(self.facets, I_B, omega_B, H_N, s_N, P, n_nodes=n_nodes, n_phi=n_phi,
                                    shadow=self.shadow)

    def kernel_params(self) -> np.ndarray:
        """One flat float array for :func:`solar_torque_nb`.

        Layout: [n_facets, sun_mode (0 fixed, 1 table), orbit_mode (0 none, 1 Kepler, 2 table), eclipses,
        offset of the orbit, offset of the Sun table, fixed s_N (3), fixed pressure, facet columns,
        shadow flag, offset of the shadow table], then the facets (:func:`spinevo.environment.srp.srp_kernel_array`,
        row-major), the orbit, the Sun table and the shadow table (:meth:`ShadowTable.kernel_array`;
        absent, i.e. of length 0 at the end of the array, without self-shadowing).
        (The column count travels in the array rather than as a global of the facets module: numba's
        on-disk cache of a caller is keyed on the caller's own file only, so it would not see that
        global change.)
        """
        fac = srp_kernel_array(self.facets).reshape(-1)
        orb = self.orbit.kernel_array() if self.orbit is not None else np.zeros(_N_ORB)
        tab = self.sun.kernel_array() if self.sun is not None else np.zeros(3)
        s = self.fixed_sun_N if self.fixed_sun_N is not None else (0.0, 0.0, 0.0)
        shd = self.shadow.kernel_array() if self.shadow is not None else np.zeros(0)
        off_orb = HEADER + fac.size
        off_sun = off_orb + orb.size
        off_shd = off_sun + tab.size
        orbit_mode = 0.0 if self.orbit is None else (2.0 if isinstance(self.orbit, TleOrbit) else 1.0)
        head = [float(self.facets.n), float(self.sun is not None), orbit_mode,
                float(bool(self.eclipses) and self.orbit is not None), float(off_orb), float(off_sun), *s, P_1AU,
                float(SRP_COLS), float(self.shadow is not None), float(off_shd)]
        return np.ascontiguousarray(np.concatenate([head, fac, orb, tab, shd]))


@numba.njit(cache=True, _nrt=False)
def solar_geometry_nb(t, p):
    """Unit Sun direction from the satellite in N, the pressure without Earth's shadow [N/m^2] and the
    lit fraction nu (1 outside Earth's shadow, 0 in umbra) at time t [s], as a tuple (s0, s1, s2, P, nu)."""
    if p[1] == 0.0:
        return p[6], p[7], p[8], p[9], 1.0
    off_sun = int(p[5])
    r0, r1, r2 = sun_position_nb(p[off_sun:], t)
    x0 = 0.0
    x1 = 0.0
    x2 = 0.0
    if p[2] == 1.0:
        off_orb = int(p[4])
        x0, x1, x2 = kepler_position_nb(p[off_orb:off_orb + _N_ORB], t)
    elif p[2] == 2.0:
        # a TLE's SGP4 positions: the same Hermite table layout and reader as the Sun's
        x0, x1, x2 = sun_position_nb(p[int(p[4]):int(p[5])], t)
    d0, d1, d2 = r0 - x0, r1 - x1, r2 - x2
    dn2 = d0 * d0 + d1 * d1 + d2 * d2
    dn = np.sqrt(dn2)
    nu = 1.0
    if p[3] != 0.0:
        nu = shadow_fraction_nb(x0, x1, x2, r0, r1, r2)
    return d0 / dn, d1 / dn, d2 / dn, p[9] * AU * AU / dn2, nu


@numba.njit(cache=True, inline="always")
def _sun_body_nb(b0, b1, b2, b3, s0, s1, s2):
    """s_B = dcm_BN(q) s_N (Schaub & Junkins eq. 3.98), for the unit quaternion along q."""
    qq = b0 * b0 + b1 * b1 + b2 * b2 + b3 * b3
    s0, s1, s2 = s0 / qq, s1 / qq, s2 / qq
    u0 = (b0 * b0 + b1 * b1 - b2 * b2 - b3 * b3) * s0 + 2.0 * (b1 * b2 + b0 * b3) * s1 + 2.0 * (b1 * b3 - b0 * b2) * s2
    u1 = 2.0 * (b1 * b2 - b0 * b3) * s0 + (b0 * b0 - b1 * b1 + b2 * b2 - b3 * b3) * s1 + 2.0 * (b2 * b3 + b0 * b1) * s2
    u2 = 2.0 * (b1 * b3 + b0 * b2) * s0 + 2.0 * (b2 * b3 - b0 * b1) * s1 + (b0 * b0 - b1 * b1 - b2 * b2 + b3 * b3) * s2
    return u0, u1, u2


@numba.njit(cache=True, _nrt=False)
def solar_torque_nb(t, b0, b1, b2, b3, p):
    """Body-frame solar torque [N m] as a tuple at time t [s], attitude q_BN = (b0..b3), parameters ``p``."""
    n = int(p[0])
    nc = int(p[10])
    fac = p[HEADER:HEADER + nc * n].reshape((n, nc))
    s0, s1, s2, P, nu = solar_geometry_nb(t, p)
    P *= nu
    if P == 0.0:
        return 0.0, 0.0, 0.0
    u0, u1, u2 = _sun_body_nb(b0, b1, b2, b3, s0, s1, s2)
    # the shadow table is the array's tail: of length 0 (every facet lit) without self-shadowing
    return srp_torque_nb(fac, u0, u1, u2, P, p[int(p[12]):])


@numba.njit(cache=True, _nrt=False)
def solar_torque_poly_nb(t, b0, b1, b2, b3, p, cf):
    """:func:`solar_torque_nb` with the facets held on the branches of the polynomial ``cf``
    (:func:`spinevo.environment.srp.srp_branch_poly_nb`; a model without self-shadowing)."""
    s0, s1, s2, P, nu = solar_geometry_nb(t, p)
    return solar_torque_poly_at_nb(b0, b1, b2, b3, cf, s0, s1, s2, P * nu)


@numba.njit(cache=True, inline="always")
def solar_torque_poly_at_nb(b0, b1, b2, b3, cf, s0, s1, s2, P):
    """:func:`solar_torque_poly_nb` for a given unit Sun direction s_N and pressure P [N/m^2] (Earth's shadow
    included): the full integrator interpolates them over a step (spinevo.evolve.full)."""
    if P == 0.0:
        return 0.0, 0.0, 0.0
    u0, u1, u2 = _sun_body_nb(b0, b1, b2, b3, s0, s1, s2)
    return srp_torque_poly_nb(cf, u0, u1, u2, P)

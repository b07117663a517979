"""The satellite's orbit (Keplerian, from elements) and Earth's shadow (conical umbra/penumbra model).

Elements are osculating-at-epoch and held fixed (two-body motion: no J2, lunisolar or radiation
perturbations — over years these turn GEO graveyard orbits' planes by degrees) in the inertial
frame N (ICRS-aligned, i.e. the J2000 equator and equinox).

From a two-line element set (:func:`tle_orbit`, :class:`TleOrbit`): the ``sgp4`` package propagates
the TLE (SGP4/SDP4: J2-J4 secular and periodic terms, and for periods above 225 min the lunisolar
deep-space terms) at nodes over the run, the TEME positions and velocities are turned into N by
astropy's TEME -> GCRS transformation (GCRS axes are ICRS-aligned; geocentric positions rotate only:
precession-nutation and the equation of the equinoxes), offline, and the satellite is then a cubic
Hermite table like the Sun's (:class:`spinevo.environment.sun.SunTable`, the same compiled reader).

GOES-8 after disposal (:meth:`KeplerOrbit.goes8_graveyard`): inclination 10.9 deg and period
1456 min as quoted in this project's solar-torque issue (issue 13), consistent with the disposal
to "about 300-350 km above GEO" of the NASA GSFC GOES-8 status page (2004); the node, argument of
perigee and phase are not in hand and default to 0 (they set the eclipse-season dates of an
inclined orbit; change them when a TLE is at hand).

Earth's shadow: the Sun and the Earth as discs of apparent radii a = asin(R_sun/|r_sun - r|) and
b = asin(R_E/|r|) seen from the satellite, centres c apart; lit fraction 1 for c >= a + b, 0 for
c <= b - a (umbra), otherwise 1 minus the overlap area of the two discs over pi a^2 (penumbra;
annular eclipse if a > b). Spherical Earth of equatorial radius (flattening ignored).

References
----------
Montenbruck, O. & Gill, E. (2000), *Satellite Orbits*, Springer, §3.4.2 eqs. (3.85)-(3.87)
(conical shadow model) and §2.2 (Kepler's equation). IAU 2015 Resolution B3: nominal solar radius
695 700 km. IERS Conventions (2010): GM_E = 3.986004418e14 m^3/s^2, R_E = 6 378 136.6 m.
Vallado, D. A., Crawford, P., Hujsak, R. & Kelso, T. S. (2006), Revisiting Spacetrack Report #3,
AIAA 2006-6753 (SGP4, the TEME frame, the TLE format and its checksum).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from spinevo.errors import ParameterError, check
from spinevo.environment.sun import SunTable, astropy_offline

__all__ = ["GM_EARTH", "R_EARTH", "R_SUN", "R_GEO", "KeplerOrbit", "TleOrbit", "parse_tle", "tle_orbit",
           "shadow_fraction", "kepler_position_nb", "shadow_fraction_nb"]

GM_EARTH = 3.986004418e14
R_EARTH = 6_378_136.6
R_SUN = 695_700_000.0
#: geostationary radius for a sidereal day, (GM T^2 / 4 pi^2)^(1/3) [m]
R_GEO = (GM_EARTH * (86164.0905 / (2 * math.pi)) ** 2) ** (1.0 / 3.0)


@dataclass(frozen=True)
class KeplerOrbit:
    """Two-body orbit about the Earth's centre, angles in rad, SI units, frame N.

    Parameters
    ----------
    a : float
        Semi-major axis [m], > R_EARTH.
    e : float
        Eccentricity, in [0, 0.9].
    i, raan, argp, M0 : float
        Inclination, right ascension of the ascending node, argument of perigee and the mean
        anomaly at t = 0 [rad].
    gm : float
        [m^3/s^2].
    """

    a: float
    e: float = 0.0
    i: float = 0.0
    raan: float = 0.0
    argp: float = 0.0
    M0: float = 0.0
    gm: float = GM_EARTH

    def __post_init__(self) -> None:
        for k in ("a", "e", "i", "raan", "argp", "M0", "gm"):
            v = getattr(self, k)
            check(isinstance(v, (int, float)) and math.isfinite(v), f"orbit.{k}", v, "a finite number")
        check(self.a > R_EARTH, "orbit.a", self.a, f"a semi-major axis > R_E = {R_EARTH:.0f} m")
        check(0 <= self.e <= 0.9, "orbit.e", self.e, "an eccentricity in [0, 0.9]")
        check(0 <= self.i <= math.pi, "orbit.i", self.i, "an inclination in [0, pi] rad")

    @classmethod
    def from_period(cls, period_s: float, *, e=0.0, i_deg=0.0, raan_deg=0.0, argp_deg=0.0, M0_deg=0.0) -> "KeplerOrbit":
        """Orbit of the given period [s] (angles in degrees)."""
        check(isinstance(period_s, (int, float)) and period_s > 0, "period_s", period_s, "a period > 0 s")
        a = (GM_EARTH * (period_s / (2 * math.pi)) ** 2) ** (1.0 / 3.0)
        return cls(a, e, math.radians(i_deg), math.radians(raan_deg), math.radians(argp_deg), math.radians(M0_deg))

    @classmethod
    def geostationary(cls, lon0_deg: float = 0.0) -> "KeplerOrbit":
        """Circular equatorial orbit of one sidereal day, at right ascension ``lon0_deg`` at t = 0."""
        return cls(R_GEO, 0.0, 0.0, 0.0, 0.0, math.radians(lon0_deg))

    @classmethod
    def goes8_graveyard(cls, *, raan_deg=0.0, argp_deg=0.0, M0_deg=0.0) -> "KeplerOrbit":
        """GOES-8's post-disposal orbit: circular, i = 10.9 deg, period 1456 min (see the module notes)."""
        return cls.from_period(1456.0 * 60.0, e=0.0, i_deg=10.9, raan_deg=raan_deg, argp_deg=argp_deg, M0_deg=M0_deg)

    @property
    def mean_motion(self) -> float:
        """[rad/s]."""
        return math.sqrt(self.gm / self.a ** 3)

    @property
    def period(self) -> float:
        """[s]."""
        return 2 * math.pi / self.mean_motion

    def _pq(self):
        cO, sO = math.cos(self.raan), math.sin(self.raan)
        cw, sw = math.cos(self.argp), math.sin(self.argp)
        ci, si = math.cos(self.i), math.sin(self.i)
        P = np.array([cO * cw - sO * sw * ci, sO * cw + cO * sw * ci, sw * si])
        Q = np.array([-cO * sw - sO * cw * ci, -sO * sw + cO * cw * ci, cw * si])
        return P, Q

    def position(self, t) -> np.ndarray:
        """Position [m], shape (3,) or (n, 3), at times ``t`` [s] (Kepler's equation by Newton)."""
        t = np.asarray(t, float)
        M = self.M0 + self.mean_motion * t
        E = M.copy() if self.e < 0.8 else np.full_like(M, math.pi)
        for _ in range(50):
            dE = (E - self.e * np.sin(E) - M) / (1 - self.e * np.cos(E))
            E = E - dE
            if np.all(np.abs(dE) < 1e-15):
                break
        x = self.a * (np.cos(E) - self.e)
        y = self.a * math.sqrt(1 - self.e ** 2) * np.sin(E)
        P, Q = self._pq()
        return x[..., None] * P + y[..., None] * Q

    def kernel_array(self) -> np.ndarray:
        """[a, e, M0, n, P (3), Q (3)] for :func:`kepler_position_nb`."""
        P, Q = self._pq()
        return np.concatenate([[self.a, self.e, self.M0, self.mean_motion], P, Q])


#: scenario key of a TLE (named by its errors)
TLE_KEY = "environment.orbit.tle"


def _tle_checksum(line: str) -> int:
    """TLE checksum: the digits of columns 1-68 plus 1 per minus sign, modulo 10."""
    return sum(int(ch) if ch.isdigit() else (1 if ch == "-" else 0) for ch in line[:68]) % 10


def parse_tle(tle, key: str = TLE_KEY):
    """The ``sgp4.api.Satrec`` of a two-line element set ``tle`` = [line1, line2], checked.

    Each line must have 69 characters, start with its line number and a blank, carry a valid
    checksum in column 69, and both the same catalogue number; ``sgp4`` must parse it and
    initialise without error. Otherwise :class:`~spinevo.errors.ParameterError` naming ``key``.
    """
    from sgp4.api import WGS72, Satrec

    check(isinstance(tle, (list, tuple)) and len(tle) == 2 and all(isinstance(x, str) for x in tle), key, tle,
          "the two lines of a TLE as two strings [line1, line2]")
    lines = tuple(x.rstrip() for x in tle)
    for i, line in enumerate(lines, 1):
        check(len(line) == 69 and line.startswith(f"{i} "), key, line,
              f"line {i} of a TLE: 69 characters starting with '{i} '")
        check(line[68].isdigit() and int(line[68]) == _tle_checksum(line), key, line,
              f"line {i} with a valid checksum in column 69 (the line's digits sum to {_tle_checksum(line)} mod 10)")
    check(lines[0][2:7] == lines[1][2:7], key, (lines[0][2:7], lines[1][2:7]),
          "the same catalogue number (columns 3-7) on both lines")
    try:
        sat = Satrec.twoline2rv(lines[0], lines[1], WGS72)
    except (ValueError, IndexError) as exc:
        raise ParameterError(f"{key} = {list(lines)!r} is invalid: expected a TLE sgp4 can read ({exc})") from None
    check(sat.error == 0 and sat.no_kozai > 0, key, list(lines),
          f"a TLE whose elements SGP4 accepts (sgp4 error code {sat.error})")
    return sat


@dataclass(frozen=True, eq=False)
class TleOrbit:
    """An orbit from a TLE: SGP4 positions tabulated in N over a run (:func:`tle_orbit`).

    Attributes
    ----------
    tle : tuple of str
        The two lines.
    table : SunTable
        Geocentric position [m] and velocity [m/s] of the satellite in N at uniform nodes, times in s
        from the run's epoch (the Sun's table type: the same cubic Hermite reader, numpy and compiled).
    mean_motion : float
        SGP4 (Kozai) mean motion of the TLE [rad/s].
    a, e : float
        SGP4's mean semi-major axis [m] and the TLE's mean eccentricity (for orbit-geometry bounds, e.g.
        the eclipse arc of :func:`spinevo.evolve.averaged.lit_fraction_table`).
    """

    tle: tuple
    table: SunTable
    mean_motion: float
    a: float
    e: float

    @property
    def period(self) -> float:
        """Mean orbital period [s] of the TLE."""
        return 2 * math.pi / self.mean_motion

    def position(self, t) -> np.ndarray:
        """Position [m], shape (3,) or (n, 3), at times ``t`` [s from the epoch] within the table."""
        return self.table.position(t)

    def shifted(self, t0: float) -> "TleOrbit":
        """The same orbit with its clock starting at ``t0`` [s] (the table's nodes move by -t0)."""
        tab = self.table
        return TleOrbit(self.tle, SunTable(tab.epoch_utc, tab.t0 - float(t0), tab.step, tab.r_N, tab.v_N),
                        self.mean_motion, self.a, self.e)

    def kernel_array(self) -> np.ndarray:
        """The table for :func:`spinevo.environment.sun.sun_position_nb` (a generic Hermite reader)."""
        return self.table.kernel_array()


def tle_orbit(tle, epoch_utc: str, duration_s: float, *, step_s: float | None = None,
              frame_step_s: float = 2 * 86400.0) -> TleOrbit:
    """Propagate a TLE with SGP4 over [0, ``duration_s``] s from ``epoch_utc`` and tabulate it in N.

    Parameters
    ----------
    tle : sequence of two str
        The TLE's lines (checked by :func:`parse_tle`).
    epoch_utc : str
        ISO UTC of t = 0 (the run's epoch; the TLE's own epoch may differ: SGP4 propagates from it,
        and its accuracy degrades by ~km per day away from it).
    duration_s : float
        Span [s]; the table extends one orbital period past both ends (orbit-mean lit fractions
        look half a period around a time).
    step_s : float, optional
        Node spacing [s]; default 1/48 of the period (Hermite error ~(2 pi/48)^4/384 ~ 8e-7 of the
        radius: ~30 m at GEO, negligible for the Sun's parallax and ~0.01 s in eclipse timing).
    frame_step_s : float
        Spacing [s] of the nodes where astropy computes the TEME -> GCRS rotation (linear in between:
        the fastest term, the 13.7-d nutation of ~1e-6 rad, is then interpolated to ~1e-7 rad).
    """
    import astropy.units as u
    from astropy.coordinates import GCRS, TEME, CartesianRepresentation
    from astropy.time import Time, TimeDelta

    sat = parse_tle(tle)
    check(isinstance(duration_s, (int, float)) and math.isfinite(duration_s) and duration_s >= 0, "duration_s",
          duration_s, "a finite span >= 0 s")
    n_rad_s = sat.no_kozai / 60.0                       # sgp4 keeps rad/min
    period = 2 * math.pi / n_rad_s
    step = period / 48.0 if step_s is None else float(step_s)
    check(0 < step <= period / 8, "step_s", step_s, f"a node spacing in (0, period/8 = {period / 8:.6g}] s")
    margin = int(math.ceil(period / step)) + 1
    n = int(math.ceil(duration_s / step)) + 2 * margin + 1
    check(n <= 5_000_000, TLE_KEY, tle, f"an orbit tabulated in <= 5e6 nodes over the run ({n} needed at "
          f"{step:.4g} s: shorten the run or split it)")
    t_rel = (np.arange(n) - margin) * step
    with astropy_offline():
        try:
            t_ep = Time(epoch_utc, scale="utc")
        except (ValueError, TypeError) as exc:
            raise ParameterError(f"epoch_utc = {epoch_utc!r} is invalid: expected an ISO 8601 UTC time ({exc})") from None
        t = (t_ep + TimeDelta(t_rel, format="sec")).utc
        err, r_km, v_kms = sat.sgp4_array(t.jd1, t.jd2)
        bad = np.nonzero(err)[0]
        if bad.size:
            raise ParameterError(f"{TLE_KEY} = {list(tle)!r} is invalid: expected a TLE SGP4 can propagate over the "
                                 f"run (error code {int(err[bad[0]])} at t = {t_rel[bad[0]]:.6g} s from {epoch_utc}; "
                                 "codes: 1-4 a degenerate or decayed orbit, 6 decayed)")
        n_f = max(2, int(math.ceil((t_rel[-1] - t_rel[0]) / frame_step_s)) + 1)
        t_f = np.linspace(t_rel[0], t_rel[-1], n_f)
        tf = t_ep + TimeDelta(np.repeat(t_f, 3), format="sec")
        scale = R_GEO                                      # any length: the transform is a rotation
        basis = np.tile(np.eye(3) * scale, (n_f, 1))
        g = TEME(CartesianRepresentation(basis.T * u.m), obstime=tf).transform_to(GCRS(obstime=tf))
        R_f = np.transpose(g.cartesian.xyz.to_value(u.m).T.reshape(n_f, 3, 3) / scale, (0, 2, 1))  # columns: images of e_i
    # the rotation at each node, linear in time between frame nodes (orthonormal to ~1e-14 for 2-d nodes)
    R = np.empty((n, 3, 3))
    for i in range(3):
        for j in range(3):
            R[:, i, j] = np.interp(t_rel, t_f, R_f[:, i, j])
    r_N = np.einsum("nij,nj->ni", R, r_km) * 1e3
    v_N = np.einsum("nij,nj->ni", R, v_kms) * 1e3
    table = SunTable(str(epoch_utc), float(t_rel[0]), float(step), np.ascontiguousarray(r_N), np.ascontiguousarray(v_N))
    return TleOrbit(tuple(x.rstrip() for x in tle), table, float(n_rad_s), float(sat.a * sat.radiusearthkm * 1e3),
                    float(sat.ecco))


def shadow_fraction(r_sat, r_sun) -> np.ndarray:
    """Lit fraction of the solar disc in [0, 1] seen from ``r_sat`` (n, 3) [m], Sun at ``r_sun`` (n, 3) [m]."""
    r = np.atleast_2d(np.asarray(r_sat, float))
    s = np.atleast_2d(np.asarray(r_sun, float))
    d = s - r
    dn = np.linalg.norm(d, axis=1)
    rn = np.linalg.norm(r, axis=1)
    a = np.arcsin(np.minimum(R_SUN / dn, 1.0))
    b = np.arcsin(np.minimum(R_EARTH / rn, 1.0))
    c = np.arccos(np.clip(np.einsum("ij,ij->i", -r, d) / (rn * dn), -1.0, 1.0))
    nu = np.ones_like(c)
    partial = (c < a + b) & (c > np.abs(a - b))
    cp, ap, bp = c[partial], a[partial], b[partial]
    x = (cp * cp + ap * ap - bp * bp) / (2 * cp)
    y = np.sqrt(np.maximum(ap * ap - x * x, 0.0))
    overlap = ap * ap * np.arccos(np.clip(x / ap, -1, 1)) + bp * bp * np.arccos(np.clip((cp - x) / bp, -1, 1)) - cp * y
    nu[partial] = 1.0 - overlap / (math.pi * ap * ap)
    inside = c <= np.abs(a - b)
    nu[inside & (b >= a)] = 0.0
    nu[inside & (b < a)] = 1.0 - (b[inside & (b < a)] / a[inside & (b < a)]) ** 2     # annular
    out = np.clip(nu, 0.0, 1.0)
    return out[0] if np.asarray(r_sat).ndim == 1 else out


@numba.njit(cache=True, _nrt=False)
def kepler_position_nb(orb, t):
    """Position [m] as a tuple at time t [s] from :meth:`KeplerOrbit.kernel_array`."""
    a, e, M0, n = orb[0], orb[1], orb[2], orb[3]
    M = M0 + n * t
    if e == 0.0:
        x = a * math.cos(M)
        y = a * math.sin(M)
        return x * orb[4] + y * orb[7], x * orb[5] + y * orb[8], x * orb[6] + y * orb[9]
    E = M if e < 0.8 else math.pi
    for _ in range(50):
        dE = (E - e * math.sin(E) - M) / (1.0 - e * math.cos(E))
        E -= dE
        if abs(dE) < 1e-15:
            break
    x = a * (math.cos(E) - e)
    y = a * math.sqrt(1.0 - e * e) * math.sin(E)
    return x * orb[4] + y * orb[7], x * orb[5] + y * orb[8], x * orb[6] + y * orb[9]


@numba.njit(cache=True)
def shadow_fraction_nb(r0, r1, r2, s0, s1, s2):
    """Lit fraction of the solar disc seen from the satellite at r, Sun at s (geocentric, m)."""
    if r0 * s0 + r1 * s1 + r2 * s2 >= 0.0:
        # sunward of the plane through the Earth's centre normal to the Sun: the penumbra cone
        # reaches there only within ~R_E (R_sun/AU)^2 ~ 0.1 m of the ground, so fully lit
        return 1.0
    d0, d1, d2 = s0 - r0, s1 - r1, s2 - r2
    dn = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    rn2 = r0 * r0 + r1 * r1 + r2 * r2
    # cheap exit (most of the night side of a GEO orbit): x behind the Earth's centre along the Sun
    # line, the penumbra cone's radius is R_E + x (R_sun + R_E)/(|s| - x) to first order in the small
    # half-angle; beyond twice that slope plus 1 % the satellite is surely fully lit
    sn = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
    x = -(r0 * s0 + r1 * s1 + r2 * s2) / sn
    rho = 1.01 * R_EARTH + 2.0 * x * (R_SUN + R_EARTH) / (sn - x)
    if rn2 - x * x > rho * rho:
        return 1.0
    rn = math.sqrt(rn2)
    a = math.asin(min(R_SUN / dn, 1.0))
    b = math.asin(min(R_EARTH / rn, 1.0))
    cc = -(r0 * d0 + r1 * d1 + r2 * d2) / (rn * dn)
    c = math.acos(max(-1.0, min(1.0, cc)))
    if c >= a + b:
        return 1.0
    if c <= abs(a - b):
        if b >= a:
            return 0.0
        return 1.0 - (b / a) ** 2
    x = (c * c + a * a - b * b) / (2.0 * c)
    y = math.sqrt(max(a * a - x * x, 0.0))
    ov = a * a * math.acos(max(-1.0, min(1.0, x / a))) + b * b * math.acos(max(-1.0, min(1.0, (c - x) / b))) - c * y
    return max(0.0, min(1.0, 1.0 - ov / (math.pi * a * a)))

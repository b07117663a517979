"""The Sun's geocentric position from astropy's built-in ephemeris, offline, tabulated once per run.

:func:`sun_table` evaluates astropy's ``builtin`` ephemeris (ERFA ``epv00``, the VSOP87-based
Earth-Sun series of Bretagnon & Francou 1988, good to a few km over 1900-2100) at nodes every
``step_s`` (default one day), storing the geocentric position and velocity of the Sun (the Sun's
barycentric minus the Earth's) in ICRS-aligned axes — the inertial frame N. Between nodes,
:meth:`SunTable.position` (numpy) and :func:`sun_position_nb` (compiled, for right-hand sides)
evaluate the same cubic Hermite interpolant; with daily nodes its error is ~1e-10 of the distance
(the Earth's yearly turn and the lunar wobble of 27.3 d are both resolved).

Nothing downloads: astropy's automatic IERS downloads and internet access are switched off while
the ephemeris runs (``astropy.utils.iers.conf.auto_download``, ``astropy.utils.data.conf
.allow_internet``); the leap-second table comes from the installed ``astropy-iers-data``. The
direction is geometric (no light-time or annual aberration: <= 21 arcsec, 1e-4 rad, irrelevant to
radiation torques and to eclipse timing at the ~1 s level).

References
----------
Bretagnon, P. & Francou, G. (1988), A&A 202:309 (VSOP87). ERFA ``epv00`` (IAU SOFA).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from spinevo.errors import check

__all__ = ["SunTable", "sun_table", "sun_position_nb", "utc_seconds"]


@dataclass(frozen=True, eq=False)
class SunTable:
    """Geocentric Sun position and velocity at uniform nodes, inertial axes N (ICRS-aligned).

    Attributes
    ----------
    epoch_utc : str
        ISO UTC of t = 0.
    t0, step : float
        First node [s from epoch] and node spacing [s].
    r_N : ndarray (m, 3)
        Sun position relative to the Earth's centre [m].
    v_N : ndarray (m, 3)
        Its rate [m/s].
    """

    epoch_utc: str
    t0: float
    step: float
    r_N: np.ndarray
    v_N: np.ndarray

    @property
    def t_end(self) -> float:
        """Last node [s]."""
        return self.t0 + self.step * (self.r_N.shape[0] - 1)

    def position(self, t) -> np.ndarray:
        """Sun position [m], shape (3,) or (n, 3), at times ``t`` [s] within the table (cubic Hermite)."""
        t = np.asarray(t, float)
        single = t.ndim == 0
        t = np.atleast_1d(t)
        check(bool(np.all((t >= self.t0 - 1e-9) & (t <= self.t_end + 1e-9))), "t", (t.min(), t.max()),
              f"times within the Sun table [{self.t0:g}, {self.t_end:g}] s (tabulate a longer span)")
        x = (t - self.t0) / self.step
        k = np.clip(np.floor(x).astype(int), 0, self.r_N.shape[0] - 2)
        u = (x - k)[:, None]
        h00 = (1 + 2 * u) * (1 - u) ** 2
        h10 = u * (1 - u) ** 2
        h01 = u * u * (3 - 2 * u)
        h11 = u * u * (u - 1)
        r = (h00 * self.r_N[k] + h10 * self.step * self.v_N[k] + h01 * self.r_N[k + 1]
             + h11 * self.step * self.v_N[k + 1])
        return r[0] if single else r

    def kernel_array(self) -> np.ndarray:
        """[t0, step, m, r (m x 3), v (m x 3)] flattened, for :func:`sun_position_nb`."""
        m = self.r_N.shape[0]
        return np.concatenate([[self.t0, self.step, float(m)], self.r_N.reshape(-1), self.v_N.reshape(-1)])


def utc_seconds(epoch_utc: str, iso_utc) -> np.ndarray:
    """Seconds from ``epoch_utc`` to the UTC time(s) ``iso_utc`` (SI seconds, leap seconds counted)."""
    from astropy.time import Time

    with astropy_offline():
        return np.asarray((Time(iso_utc, scale="utc") - Time(epoch_utc, scale="utc")).sec, float)


class astropy_offline:
    """Context: astropy may not download anything (IERS tables, leap seconds, any URL) and uses its
    bundled IERS tables whatever their age (the Earth-rotation corrections of a site's position
    stay within their bundled accuracy: no run-time download, ever)."""

    def __enter__(self):
        from astropy.utils import data, iers

        self._stack = [iers.conf.set_temp("auto_download", False), iers.conf.set_temp("auto_max_age", None),
                       data.conf.set_temp("allow_internet", False)]
        for cm in self._stack:
            cm.__enter__()
        return self

    def __exit__(self, *exc):
        for cm in reversed(self._stack):
            cm.__exit__(*exc)
        return False


def sun_table(epoch_utc: str, duration_s: float, *, step_s: float = 86400.0, margin_nodes: int = 1) -> SunTable:
    """Tabulate the geocentric Sun from ``epoch_utc`` over ``duration_s`` seconds (offline).

    Parameters
    ----------
    epoch_utc : str
        ISO 8601 UTC, e.g. ``"2004-05-05T14:00:00"``.
    duration_s : float
        Span to cover [s], >= 0 (the table extends ``margin_nodes`` nodes past both ends).
    step_s : float
        Node spacing [s], in (0, 10 days]; the interpolation error grows like step^4.

    Returns
    -------
    SunTable
    """
    from astropy.coordinates import get_body_barycentric_posvel
    from astropy.time import Time, TimeDelta

    check(isinstance(duration_s, (int, float)) and math.isfinite(duration_s) and duration_s >= 0, "duration_s",
          duration_s, "a finite span >= 0 s")
    check(isinstance(step_s, (int, float)) and 0 < step_s <= 864000.0, "step_s", step_s, "a node spacing in (0, 10 d] s")
    with astropy_offline():
        try:
            t_ep = Time(epoch_utc, scale="utc")
        except (ValueError, TypeError) as exc:
            from spinevo.errors import ParameterError

            raise ParameterError(f"epoch_utc = {epoch_utc!r} is invalid: expected an ISO 8601 UTC time ({exc})") from None
        check(1900 <= t_ep.decimalyear <= 2100, "epoch_utc", epoch_utc, "a date in 1900-2100 (the built-in ephemeris)")
        n = int(math.ceil(duration_s / step_s)) + 2 * margin_nodes + 1
        t_rel = (np.arange(n) - margin_nodes) * step_s
        t = t_ep + TimeDelta(t_rel, format="sec")
        ps, vs = get_body_barycentric_posvel("sun", t, ephemeris="builtin")
        pe, ve = get_body_barycentric_posvel("earth", t, ephemeris="builtin")
        r = (ps - pe).xyz.to_value("m").T
        v = (vs - ve).xyz.to_value("m/s").T
    return SunTable(str(t_ep.isot), float(t_rel[0]), float(step_s), np.ascontiguousarray(r), np.ascontiguousarray(v))


@numba.njit(cache=True, _nrt=False)
def sun_position_nb(tab, t):
    """Sun position [m] as a tuple at time t [s] from :meth:`SunTable.kernel_array` (clamped to the table)."""
    t0 = tab[0]
    step = tab[1]
    m = int(tab[2])
    x = (t - t0) / step
    k = int(math.floor(x))
    if k < 0:
        k = 0
    if k > m - 2:
        k = m - 2
    u = x - k
    h00 = (1.0 + 2.0 * u) * (1.0 - u) ** 2
    h10 = u * (1.0 - u) ** 2 * step
    h01 = u * u * (3.0 - 2.0 * u)
    h11 = u * u * (u - 1.0) * step
    r0 = 3 + 3 * k
    v0 = 3 + 3 * m + 3 * k
    p0 = h00 * tab[r0] + h10 * tab[v0] + h01 * tab[r0 + 3] + h11 * tab[v0 + 3]
    p1 = h00 * tab[r0 + 1] + h10 * tab[v0 + 1] + h01 * tab[r0 + 4] + h11 * tab[v0 + 4]
    p2 = h00 * tab[r0 + 2] + h10 * tab[v0 + 2] + h01 * tab[r0 + 5] + h11 * tab[v0 + 5]
    return p0, p1, p2

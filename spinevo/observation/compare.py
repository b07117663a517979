"""Compare a run with observed spin states and light-curve periods (``spinevo compare``).

The comparison treats simulation and observation the same way: at each observed epoch and site
the light curve is simulated from the result (``simulate``, by default L's
:func:`spinevo.observation.lightcurve.light_curve_at`), its periods are extracted with
:func:`spinevo.observation.periods.analyze_periods`, and these are set against the observed
state and periods: residuals in σ where numbers exist, regime agreement where only states exist.
A window that holds at least :data:`AUTO_DETREND_CYCLES` cycles of the longest period in play has
its night's ln-flux trend divided out first, as observers reduce a night (``compare(detrend=...)``).

Observation table (CSV, one header line; lines starting with ``#`` are comments)
--------------------------------------------------------------------------------
=================  ========  =================================================================
column             required  meaning
=================  ========  =================================================================
``epoch``          yes       UTC: ``2014-03-05T06:30Z``, ``2014-03-05``, ``2014-03``, ``2014``
                             (a date names its whole day, month or year) or an interval
                             ``start/end`` of these. Alias: ``epoch_iso``.
``state``          yes       a spin state of :data:`SPIN_STATES`, or a state that is carried but
                             not compared (:data:`CARRIED_STATES`, or ending in ``_controlled``
                             or ``_not_retrieved``)
``site``           no        a name of :data:`SITES` or ``lat_deg;lon_deg;height_m``;
                             default :data:`DEFAULT_SITE`
``period1_s``      no        a period, s (its kind in ``period_kind``)
``period1_err_s``  no        its 1-σ error, s (default: 1 % of the period)
``period2_s``      no        the second period of a tumbler, s
``period2_err_s``  no        its 1-σ error, s (default: 1 % of the period)
``period_kind``    if a      which period ``period1_s`` is (:data:`PERIOD_KINDS`): see below
                   period
``duration_s``     no        light-curve length to simulate, s (default: see :func:`compare`)
``cadence_s``      no        sampling interval, s (default: see :func:`compare`)
``source``         no        citation, carried to the output
``note``           no        free text, carried to the output
=================  ========  =================================================================

``period_kind``: ``synodic_rotation`` (period1 is the apparent rotation period of a uniform
rotator, after the double-peaked rule), ``lightcurve_dominant`` (period1 is the strongest
single-harmonic line; when the simulated light curve's strongest line is a trend, fewer than two
cycles in the window or below the rotation's harmonics, the strongest periodic line is compared,
and the output's ``sim_dominant`` says ``trend (harmonic 0)``), ``P1`` (period1, period2 are a
two-period Fourier solution P1, P2; each is
compared with the small-integer combination |n1 f1 + n2 f2|, |n| <= 2, of the simulated solution
nearest to it, since a two-period solution is defined up to such a change of basis, Pravec et
al. 2005), ``P_phi`` / ``P_psi`` (period1 is the precession / rotation period, period2 the other
one). For these the simulated light curve's two fundamentals (f1, f2) are related to the run's own
dynamics at that epoch by an integer basis, f_i = a_i/P_φ + b_i/P_ψ (a torque-free tumbler's light
curve is periodic in both phases; observers state their solutions so, Pravec et al. 2005): the
simplest matrix [[a1, b1], [a2, b2]], det ≠ 0, |a|, |b| <= 4, with both fundamentals within 3σ of
the run's lattice is identified, and (P_φ, P_ψ) are solved from the fitted (f1, f2) through its
inverse with the errors propagated (:func:`spinevo.observation.periods.basis_match`; e.g. the
GOES-like body's four glints per turn give f1 = 4/P_φ + 4/P_ψ, f2 = 2/P_φ, so 1/P_ψ = f1/4 − f2/2).
The light curve gives the lattice, the dynamics picks the basis, as an observer's physical model
does. No basis within 3σ, or one that unrelated frequencies with these errors would match with a
chance above 1 % (:func:`spinevo.observation.periods.basis_chance`, a look-elsewhere estimate), gives
no simulated periods and no residuals; the output's ``sim_basis`` says which basis was used, its
chance, or why none. The fundamentals are apparent frequencies: the run's dynamics are sidereal,
so a synodic drift of the lines beyond 3σ (a geometry turning through the window) also leaves the
basis unidentified.

Epochs: a single instant is compared there; an interval (or a date naming a day, month or year)
is compared at its midpoint, except the interval states ``uniform_to_tumbling_transition``,
``tumbling_to_uniform_transition`` and ``alternating_tumbling_and_uniform``, which are sampled at
:data:`INTERVAL_SAMPLES` epochs evenly spread inside it (at (i + ½)/n of the interval). Such a
sample (from a date or an interval, not an instant) is then moved, as an observer picks a night
of that date, to the start of the longest visible stretch (site dark, object above the horizon
limit; the nearest among equally long ones) within half the spacing of the row's samples (half a day for a date; at most
:data:`NIGHT_SEARCH_S`, half the longitude drift cycle of GOES-8's graveyard orbit); the
compared epoch is in the output. A compared epoch must lie inside the run; carried rows may lie
anywhere.

The shipped GOES-8 timeline (``spinevo/data/goes8/timeline.csv``, columns ``epoch_iso, state,
period1_s, period2_s, source, note``) is read as it is: no site (the default), no periods. It is
the default observation set of runs whose scenario is named ``goes8*`` (:func:`default_observations`).
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field
from datetime import datetime, timedelta, timezone
from pathlib import Path

import numpy as np

from spinevo.observation import geometry as _geometry
from spinevo.errors import SpinevoError

__all__ = ["ObservationRow", "read_observations", "compare", "summarize", "run_compare",
           "default_observations", "CompareRow", "SPIN_STATES", "CARRIED_STATES", "PERIOD_KINDS", "SITES",
           "DEFAULT_SITE", "INTERVAL_SAMPLES", "GOES8_TIMELINE", "EXAMPLE_OBSERVATIONS", "NIGHT_SEARCH_S",
           "NIGHT_SEARCH_CADENCE_S", "AUTO_DETREND_CYCLES"]

#: Spin states that are compared with the simulation.
SPIN_STATES = ("uniform", "tumbling", "SAM", "LAM", "uniform_to_tumbling_transition",
               "tumbling_to_uniform_transition", "alternating_tumbling_and_uniform")
#: States carried to the output but not compared (besides any ending in ``_controlled`` or ``_not_retrieved``).
CARRIED_STATES = ("launch_three_axis_controlled", "operational_three_axis_controlled",
                  "standby_three_axis_controlled", "safe_hold", "decommissioned_boosted_supersynchronous",
                  "observation_campaign_state_not_retrieved", "unknown")
#: What ``period1_s`` (and ``period2_s``) are.
PERIOD_KINDS = ("synodic_rotation", "lightcurve_dominant", "P1", "P_phi", "P_psi")
#: Observing sites a table can name: the photometry's registry (:data:`spinevo.observation.geometry.SITES`).
SITES = _geometry.SITES
#: Site used when the table has no ``site`` column or an empty cell.
DEFAULT_SITE = "lowell_anderson_mesa"
#: Epochs sampled inside an interval of an interval state.
INTERVAL_SAMPLES = 5
_MIN_VISIBLE = 20  # samples a light curve needs for a period analysis
_INTERVAL_STATES = ("uniform_to_tumbling_transition", "tumbling_to_uniform_transition",
                    "alternating_tumbling_and_uniform")
_DATA = Path(__file__).resolve().parent.parent / "data"
#: The shipped GOES-8 timeline (engineer S's copy of the shared source, see its SOURCE.md).
GOES8_TIMELINE = _DATA / "goes8" / "timeline.csv"
#: An example observation table in the full format.
EXAMPLE_OBSERVATIONS = _DATA / "observations_example.csv"
_REQUIRED = ("epoch", "state")
_KNOWN_COLUMNS = ("epoch", "epoch_iso", "state", "site", "period1_s", "period1_err_s", "period2_s",
                  "period2_err_s", "period_kind", "duration_s", "cadence_s", "source", "note")


@dataclass(frozen=True)
class ObservationRow:
    """One row of an observation table (times as timezone-aware UTC datetimes)."""

    row: int                    # 1-based data row number (the header is row 0)
    epoch_text: str
    start: datetime
    end: datetime
    state: str
    site: str
    location: tuple | None      # (lat_deg, lon_deg, height_m) of a custom site; None for a named one
    period1: float = math.nan
    period1_err: float = math.nan
    period2: float = math.nan
    period2_err: float = math.nan
    period_kind: str = ""
    duration_s: float = math.nan
    cadence_s: float = math.nan
    source: str = ""
    note: str = ""

    @property
    def compared(self) -> bool:
        """True for a spin state (compared with the simulation)."""
        return self.state in SPIN_STATES

    def epochs(self) -> list[datetime]:
        """The compared epochs: the instant, the midpoint, or :data:`INTERVAL_SAMPLES` samples."""
        if self.start == self.end:
            return [self.start]
        span = self.end - self.start
        if self.state in _INTERVAL_STATES:
            return [self.start + span * ((i + 0.5) / INTERVAL_SAMPLES) for i in range(INTERVAL_SAMPLES)]
        return [self.start + span / 2]


# ----------------------------------------------------------------------------- reading
def _fail(path, row, column, value, expected):
    where = f"{path}, row {row}" + (f", column {column!r}" if column else "")
    raise SpinevoError(f"observation table {where}: {value!r} is invalid: expected {expected}")


def _parse_instant(text: str, path, row, column):
    """(start, end) of a UTC instant or of the day/month/year a date names."""
    s = text.strip()
    m = re.fullmatch(r"(\d{4})(?:-(\d{2}))?", s)
    if m:
        y, mo = int(m.group(1)), m.group(2)
        if mo is None:
            return datetime(y, 1, 1, tzinfo=timezone.utc), datetime(y + 1, 1, 1, tzinfo=timezone.utc)
        mo = int(mo)
        if not 1 <= mo <= 12:
            _fail(path, row, column, text, "a month 01..12")
        start = datetime(y, mo, 1, tzinfo=timezone.utc)
        return start, (datetime(y + 1, 1, 1, tzinfo=timezone.utc) if mo == 12
                       else datetime(y, mo + 1, 1, tzinfo=timezone.utc))
    try:
        d = datetime.fromisoformat(s.replace("Z", "+00:00").replace("z", "+00:00"))
    except ValueError:
        _fail(path, row, column, text, "a UTC epoch YYYY, YYYY-MM, YYYY-MM-DD or YYYY-MM-DDTHH:MM[:SS][Z], "
              "or an interval start/end of these")
    d = d.replace(tzinfo=timezone.utc) if d.tzinfo is None else d.astimezone(timezone.utc)
    if len(s) == 10:  # a date: its whole day
        return d, d + timedelta(days=1)
    return d, d


def _parse_epoch(text: str, path, row, column):
    parts = text.split("/")
    if len(parts) == 1:
        start, end = _parse_instant(parts[0], path, row, column)
        return start, (start if start == end else end)
    if len(parts) != 2 or not all(p.strip() for p in parts):
        _fail(path, row, column, text, "an interval start/end with one '/'")
    s0, _ = _parse_instant(parts[0], path, row, column)
    _, e1 = _parse_instant(parts[1], path, row, column)
    if e1 <= s0:
        _fail(path, row, column, text, "an interval whose end is after its start")
    return s0, e1


def _number(cells, name, path, row, positive=True):
    text = (cells.get(name) or "").strip()
    if text == "":
        return math.nan
    try:
        v = float(text)
    except ValueError:
        _fail(path, row, name, text, "a number in s")
    if not math.isfinite(v) or (positive and v <= 0):
        _fail(path, row, name, text, "a positive finite number in s")
    return v


def _site(text, path, row):
    s = (text or "").strip()
    if s == "":
        return DEFAULT_SITE, None
    if s in SITES:
        return s, None
    parts = s.split(";")
    if len(parts) == 3:
        try:
            lat, lon, h = (float(p) for p in parts)
        except ValueError:
            lat = math.nan
        if -90 <= lat <= 90 and -180 <= lon <= 360 and -500 <= h <= 9000:
            return s, (lat, lon, h)
    _fail(path, row, "site", s, f"one of {', '.join(SITES)} or 'lat_deg;lon_deg;height_m'")


def read_observations(path) -> list[ObservationRow]:
    """Read an observation table (format in the module docstring).

    Raises
    ------
    SpinevoError
        Naming the file, the row and the column of the first problem.
    """
    path = Path(path)
    if not path.is_file():
        raise SpinevoError(f"observation table {path} does not exist")
    text = path.read_text(encoding="utf-8-sig")
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise SpinevoError(f"observation table {path} is empty: expected a header line with the columns "
                           f"{', '.join(_REQUIRED)}")
    reader = csv.DictReader(lines)
    header = [h.strip() for h in (reader.fieldnames or [])]
    reader.fieldnames = header
    if "epoch" not in header and "epoch_iso" in header:
        header = ["epoch" if h == "epoch_iso" else h for h in header]
        reader.fieldnames = header
    missing = [c for c in _REQUIRED if c not in header]
    if missing:
        raise SpinevoError(f"observation table {path}, header: missing required column(s) {', '.join(missing)}; "
                           f"the columns are {', '.join(_KNOWN_COLUMNS)} (see spinevo.observation.compare)")
    unknown = [c for c in header if c not in _KNOWN_COLUMNS]
    if unknown:
        raise SpinevoError(f"observation table {path}, header: unknown column(s) {', '.join(unknown)}; "
                           f"expected columns among {', '.join(_KNOWN_COLUMNS)}")
    rows = []
    for i, cells in enumerate(reader, start=1):
        if None in cells:
            _fail(path, i, None, ",".join(cells[None]), f"at most {len(header)} cells (quote cells holding commas)")
        epoch = (cells.get("epoch") or "").strip()
        if not epoch:
            _fail(path, i, "epoch", epoch, "a UTC epoch or interval")
        start, end = _parse_epoch(epoch, path, i, "epoch")
        state = (cells.get("state") or "").strip()
        if not (state in SPIN_STATES or state in CARRIED_STATES or state.endswith(("_controlled", "_not_retrieved"))):
            _fail(path, i, "state", state, f"a spin state ({', '.join(SPIN_STATES)}) or a carried state "
                  f"({', '.join(CARRIED_STATES)}, or any ending in _controlled or _not_retrieved)")
        site, loc = _site(cells.get("site"), path, i)
        p1, p2 = _number(cells, "period1_s", path, i), _number(cells, "period2_s", path, i)
        e1, e2 = _number(cells, "period1_err_s", path, i), _number(cells, "period2_err_s", path, i)
        kind = (cells.get("period_kind") or "").strip()
        if (math.isfinite(p1) or math.isfinite(p2)) and kind not in PERIOD_KINDS:
            _fail(path, i, "period_kind", kind, f"which period period1_s is: one of {', '.join(PERIOD_KINDS)}")
        if kind and kind not in PERIOD_KINDS:
            _fail(path, i, "period_kind", kind, f"one of {', '.join(PERIOD_KINDS)}")
        if math.isfinite(p2) and not math.isfinite(p1):
            _fail(path, i, "period1_s", "", "period1_s when period2_s is given")
        if math.isfinite(p2) and kind in ("synodic_rotation", "lightcurve_dominant"):
            _fail(path, i, "period2_s", cells.get("period2_s"), f"no second period for period_kind = {kind}")
        rows.append(ObservationRow(
            row=i, epoch_text=epoch, start=start, end=end, state=state, site=site, location=loc,
            period1=p1, period1_err=(0.01 * p1 if math.isfinite(p1) and not math.isfinite(e1) else e1),
            period2=p2, period2_err=(0.01 * p2 if math.isfinite(p2) and not math.isfinite(e2) else e2),
            period_kind=kind, duration_s=_number(cells, "duration_s", path, i),
            cadence_s=_number(cells, "cadence_s", path, i),
            source=(cells.get("source") or "").strip(), note=(cells.get("note") or "").strip()))
    return rows


# ----------------------------------------------------------------------------- comparing
@dataclass(frozen=True)
class CompareRow:
    """One output row of :func:`compare` (a compared epoch, or a carried row)."""

    obs: ObservationRow
    epoch: datetime
    compared: bool
    reason: str = ""
    sim_state: str = ""
    sim_regime: str = ""
    sim_period1: float = math.nan
    sim_period1_err: float = math.nan
    sim_period2: float = math.nan
    sim_period2_err: float = math.nan
    residual1_sigma: float = math.nan
    residual2_sigma: float = math.nan
    agreement: str = "n/a"
    status: str = ""
    analysis: object = field(default=None, repr=False)
    basis: object = None  # DynamicalPeriods of a P_phi / P_psi row (the fundamentals' basis), else None


def _default_simulate():
    try:
        from spinevo.observation.lightcurve import light_curve_at
    except ImportError:
        raise SpinevoError("the photometry (spinevo.observation.lightcurve.light_curve_at) is not available in "
                           "this installation: pass simulate= to spinevo.observation.compare.compare") from None
    return light_curve_at


def _run_epoch(result):
    from spinevo.result import Result

    ds = result.dataset if isinstance(result, Result) else result
    prov = result.provenance if isinstance(result, Result) else {}
    epoch = prov.get("epoch_utc") or ds.attrs.get("epoch_utc")
    if not epoch:
        raise SpinevoError("the result has no epoch_utc (a scenario epoch is needed to place observations in time)")
    d = datetime.fromisoformat(str(epoch).replace("Z", "+00:00"))
    d = d.replace(tzinfo=timezone.utc) if d.tzinfo is None else d.astimezone(timezone.utc)
    t = np.asarray(ds["time"].values, dtype=float)
    return ds, d, float(t.min()), float(t.max())


#: cycles of the longest period in play from which :func:`compare` divides out the night's trend by
#: default (a degree-2 fit in ln flux then takes at most ~1/N of the amplitude of an N-cycle line: 2 % at 50)
AUTO_DETREND_CYCLES = 50

#: longest half-width [s] of the search for a date's night (half the 73-d longitude drift cycle of
#: GOES-8's graveyard orbit: any site sees it within that), and the search's sampling [s]
NIGHT_SEARCH_S, NIGHT_SEARCH_CADENCE_S = 36.5 * 86400.0, 900.0


def _night_of(simulate, default, result, obs, e, loc, run_start, run_end, seed):
    """The start of the longest visible stretch (the nearest to ``e`` among equally long ones) within
    ±W of ``e`` and inside the run, W = half the spacing of the row's samples (half a day for a date, at most
    :data:`NIGHT_SEARCH_S`): the site dark and the object above its elevation limit. With the default
    photometry the visibility is the geometry's alone (orbit, Sun, site: no attitude, cheap); with
    another ``simulate`` it is its light curve's ``visible`` over ±12 h at most. ``e`` itself when
    nothing is visible, or everything (e.g. the geocentre)."""
    n = len(obs.epochs())
    half = min(NIGHT_SEARCH_S, 0.5 * (obs.end - obs.start).total_seconds() / n)
    if not default:
        half = min(half, 12 * 3600.0)
    lo = max(e - timedelta(seconds=half), run_start)
    hi = min(e + timedelta(seconds=half), run_end)
    span = (hi - lo).total_seconds()
    if span < 2 * NIGHT_SEARCH_CADENCE_S:
        return e
    if default:
        t, vis = _geometric_visibility(result, lo, span, loc)
    else:
        lc = simulate(result, lo.strftime("%Y-%m-%dT%H:%M:%S"), site=loc, duration_s=span,
                      cadence_s=NIGHT_SEARCH_CADENCE_S, exposure_s=0.0, noise=None, seed=seed)
        if "visible" not in lc:
            return e
        t = np.asarray(lc["time"].values, dtype=float)
        t, vis = t - t[0], np.asarray(lc["visible"].values, dtype=bool)
    if vis.all() or not vis.any():
        return e
    edges = np.diff(np.concatenate([[0], vis.astype(int), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    # the longest stretch (the best night), the nearest to e among equally long ones
    length = np.round((t[stops] - t[starts]) / NIGHT_SEARCH_CADENCE_S)
    dist = np.abs(0.5 * (t[starts] + t[stops]) - (e - lo).total_seconds())
    k = int(np.lexsort((dist, -length))[0])
    return lo + timedelta(seconds=round(float(t[starts[k]])))


def _geometric_visibility(result, lo, span, loc):
    """Times [s after ``lo``] and visibility (site dark, object above 10 deg: the photometry's
    defaults) of the run's orbit (:func:`spinevo.observation.lightcurve.observation_orbit`)."""
    from spinevo.environment.sun import sun_table, utc_seconds
    from spinevo.observation.lightcurve import _result_scenario, observation_orbit

    run_epoch = str(result.provenance.get("epoch_utc"))
    orbit = observation_orbit(_result_scenario(result))
    lo_iso = lo.strftime("%Y-%m-%dT%H:%M:%S")
    t = np.arange(0.0, span + 1e-9, NIGHT_SEARCH_CADENCE_S)
    t_run = float(utc_seconds(run_epoch, lo_iso)) + t
    r_sun = sun_table(lo_iso, float(t[-1])).position(t)
    topo = _geometry.topocentric(loc, run_epoch, t_run, orbit.position(t_run), r_sun)
    return t, topo.visible()


def _run_end_note(result) -> str:
    """``"; the run ended with status 'x': message"`` for a result whose status is not ok, else ''."""
    status = getattr(result, "status", "ok")
    if status == "ok":
        return ""
    msg = str(getattr(result, "message", "") or "").strip()
    return f"; the run ended with status {status!r}" + (f": {msg}" if msg else "")


def summarize(rows: list[CompareRow]) -> str:
    """One paragraph for people: how many rows and epochs were compared, the verdicts, and the rows
    carried with their reasons (not a spin state; outside the run, with its span and end status)."""
    done = [r for r in rows if r.compared]
    n_rows = len({r.obs.row for r in done})
    verdicts = {k: len({r.obs.row for r in done if r.agreement == k}) for k in ("yes", "no", "undetermined")}
    carried = [r for r in rows if not r.compared]
    not_state = [r.obs.row for r in carried if r.reason == "not a spin state"]
    outside = [r for r in carried if r.reason.startswith("outside the run")]
    parts = [f"compared {len(done)} epochs of {n_rows} rows (regime agreement: {verdicts['yes']} yes, "
             f"{verdicts['no']} no, {verdicts['undetermined']} undetermined)"]
    with_p = [r for r in done if math.isfinite(r.residual1_sigma)]
    if with_p:
        z = max(max(abs(r.residual1_sigma), abs(r.residual2_sigma) if math.isfinite(r.residual2_sigma) else 0.0)
                for r in with_p)
        parts.append(f"{len(with_p)} epochs with period residuals (largest |residual| {z:.3g} sigma)")
    parts.append(f"carried {len(carried)} rows: {len(not_state)} not spin states"
                 + (f" (rows {_ranges(not_state)})" if not_state else "")
                 + f", {len(outside)} outside the run"
                 + (f" (rows {_ranges([r.obs.row for r in outside])}; {outside[0].reason[len('outside the run ('):-1]})"
                    if outside else ""))
    if not done and outside:
        parts.append("NOTHING COMPARED: every spin-state row lies outside the run; run a scenario that "
                     "covers their epochs")
    return "; ".join(parts)


def _ranges(nums) -> str:
    return ", ".join(str(n) for n in sorted(set(nums)))


def _dynamics_at(ds, t):
    """The run's regime name and dynamical (P_φ, P_ψ) at time t [s] (nearest saved sample)."""
    from spinevo.result import REGIME_CODES

    i = int(np.argmin(np.abs(np.asarray(ds["time"].values, dtype=float) - t)))
    names = {v: k for k, v in REGIME_CODES.items()}
    reg = names.get(int(ds["regime"].values[i]), "?") if "regime" in ds else "?"
    P_phi = float(ds["period_precession"].values[i]) if "period_precession" in ds else math.nan
    P_psi = float(ds["period_omega"].values[i]) if "period_omega" in ds else math.nan
    return reg, P_phi, P_psi


def _nearest_combination(f_target, f1, f2, n_max=2):
    """|n1 f1 + n2 f2| (|n| <= n_max, not both 0) nearest to f_target, as (f, n1, n2)."""
    best = None
    for n1 in range(-n_max, n_max + 1):
        for n2 in range(-n_max, n_max + 1):
            f = abs(n1 * f1 + n2 * f2)
            if f > 0 and (best is None or abs(f - f_target) < abs(best[0] - f_target)):
                best = (f, n1, n2)
    return best


def _sim_periods(obs: ObservationRow, a, P_phi_dyn, P_psi_dyn):
    """Simulated (period1, err1, period2, err2) of the kind the observation reports, and the basis
    (:class:`spinevo.observation.periods.DynamicalPeriods`) of a P_phi / P_psi row (None otherwise)."""
    nan = math.nan
    kind = obs.period_kind
    if kind == "lightcurve_dominant":
        if a.dominant_kind != "trend":
            return (a.dominant_period, a.dominant_period_err, nan, nan), None
        ln = a.strongest_periodic_line()  # an observer reports a period, not the night's trend
        return ((nan, nan, nan, nan) if ln is None else (1 / ln.frequency, ln.frequency_err / ln.frequency ** 2,
                                                         nan, nan)), None
    if kind == "synodic_rotation":
        return ((a.period, a.period_err, nan, nan) if a.period_kind == "rotation" else (nan, nan, nan, nan)), None
    if kind in ("P_phi", "P_psi"):
        if not (math.isfinite(P_phi_dyn) and math.isfinite(P_psi_dyn) and P_phi_dyn > 0 and P_psi_dyn > 0):
            return (nan, nan, nan, nan), None
        d = a.dynamical_periods(P_phi_dyn, P_psi_dyn)
        if d.status != "ok":
            return (nan, nan, nan, nan), d
        phi, psi = (d.P_phi, d.P_phi_err), (d.P_psi, d.P_psi_err)
        return ((*phi, *psi) if kind == "P_phi" else (*psi, *phi)), d
    if a.period_kind != "P1":
        return (nan, nan, nan, nan), None
    (P1, P2), (E1, E2) = a.periods, a.periods_err
    f1, f2 = 1 / P1, 1 / P2
    out = []
    for ft in (1 / obs.period1, 1 / obs.period2 if math.isfinite(obs.period2) else nan):
        if not math.isfinite(ft):
            out += [nan, nan]
            continue
        f, n1, n2 = _nearest_combination(ft, f1, f2)
        ef = math.hypot(n1 * E1 * f1 ** 2, n2 * E2 * f2 ** 2)  # σ_f of each basis frequency is σ_P f²
        out += [1 / f, ef / f ** 2]
    return tuple(out), None


def _agreement(state, sim_states, sim_regimes):
    if state == "uniform":
        return sim_states == ["uniform"]
    if state == "tumbling":
        return sim_states == ["tumbling"]
    if state in ("SAM", "LAM"):
        return sim_states == ["tumbling"] and sim_regimes == [state]
    if state == "uniform_to_tumbling_transition":
        return sim_states[0] == "uniform" and sim_states[-1] == "tumbling"
    if state == "tumbling_to_uniform_transition":
        return sim_states[0] == "tumbling" and sim_states[-1] == "uniform"
    if state == "alternating_tumbling_and_uniform":
        return "uniform" in sim_states and "tumbling" in sim_states
    raise AssertionError(state)


def _residual(sim, sim_err, obs, obs_err):
    if not (math.isfinite(sim) and math.isfinite(obs)):
        return math.nan
    return (sim - obs) / math.sqrt(obs_err ** 2 + (sim_err if math.isfinite(sim_err) else 0.0) ** 2)


def compare(result, observations, *, simulate=None, duration_s: float | None = None,
            cadence_s: float | None = None, seed: int = 0, outside: str = "error",
            detrend: int | None = None) -> list[CompareRow]:
    """Simulate the light curve at each observed epoch and site, extract its periods, compare.

    Parameters
    ----------
    result : spinevo.result.Result
        A run with ``epoch_utc`` in its provenance.
    observations : path or list of ObservationRow
        The observation table (:func:`read_observations`).
    simulate : callable, optional
        ``simulate(result, epoch_utc, *, site, duration_s, cadence_s, exposure_s=0.0, noise=None,
        seed=0) -> xarray.Dataset`` with ``flux``, ``sigma``, ``visible`` on ``time`` [s after
        the epoch]; ``epoch_utc`` is an ISO string, ``site`` a :class:`spinevo.observation.geometry.Site`.
        Default :func:`spinevo.observation.lightcurve.light_curve_at`.
    duration_s, cadence_s : float, optional
        Light-curve length and sampling [s] for rows without their own. Defaults: the length
        holds 4 cycles of the longest period in play (observed, or the run's P_φ, P_ψ at the
        epoch), at least 4 h; the sampling is 1/40 of the shortest, at most 10 s.
    seed : int
        Noise seed passed to ``simulate``.
    outside : {"error", "carry"}
        A compared epoch outside the run: a SpinevoError naming row and column (default), or the
        row carried with the reason "outside the run" and the run's span, status and message (a
        run that ended early, e.g. with a validity status, compared on what it covers;
        :func:`summarize` counts them).
    detrend : int, optional
        Degree of the ln-flux trend divided out of each simulated light curve before the period
        analysis (``analyze_periods(..., detrend=detrend)``): the nightly phase-angle trend of a
        ground site, which observers remove the same way. Default (None): degree 2 for a light curve
        that holds at least :data:`AUTO_DETREND_CYCLES` cycles of the longest period in play (the
        one that sizes the window: observed, or the run's P_φ, P_ψ at the epoch), 0 (the flux as it
        is) below: the trend is fitted before the analysis, not with it, and over a few cycles it
        takes part of the signal (see :func:`spinevo.observation.periods.analyze_periods`), while
        over many the night's trend left in is read as a slow line, which the two-period model
        takes as the beat of a second period (the GOES-8 history's 2016 and 2017 nights, 370 and 530
        cycles of P_ψ in 4 h, came out tumbling with f1 = 3 f2 + 0.76/span, f1 = 2 f2 + 1.0/span).

    Returns
    -------
    list of CompareRow
        One per compared epoch (interval states: several) and one per carried row. An epoch whose
        simulated light curve has fewer than 20 visible samples (object below the horizon, site in
        daylight, object in Earth's shadow) gets status ``not_visible`` and its row the agreement
        ``undetermined``: give that row an epoch in the site's night, or another site. A period
        analysis whose status is not ``"ok"`` (``short_span``, ``poor_fit``, ``no_signal``) gives no verdict either:
        its row's agreement is ``undetermined`` (the status says why).
    """
    rows = observations if isinstance(observations, list) else read_observations(observations)
    src = "" if isinstance(observations, list) else str(observations)
    ds, t0, t_min, t_max = _run_epoch(result)
    default = simulate is None
    simulate = simulate or _default_simulate()
    start, end = t0 + timedelta(seconds=t_min), t0 + timedelta(seconds=t_max)
    if outside not in ("error", "carry"):
        raise SpinevoError(f"outside = {outside!r}: expected 'error' or 'carry'")
    beyond = set()
    for obs in rows:  # every compared epoch inside the run, checked before any simulation
        if obs.compared:
            for e in obs.epochs():
                if not start <= e <= end:
                    if outside == "carry":
                        beyond.add(obs.row)
                        continue
                    raise SpinevoError(
                        f"observation table {src}, row {obs.row}, column 'epoch': {obs.epoch_text!r} "
                        f"({e.isoformat()}) is outside the run ({start.isoformat()} to {end.isoformat()}): "
                        "run a scenario that covers it, mark the row with a carried state, or carry such rows "
                        "(compare(..., outside='carry'), spinevo compare --carry-outside)" + _run_end_note(result))
    from spinevo.observation.periods import analyze_periods

    span_note = f"{start:%Y-%m-%d} to {end:%Y-%m-%d}" + _run_end_note(result)
    out = []
    for obs in rows:
        if not obs.compared or obs.row in beyond:
            reason = "not a spin state" if not obs.compared else f"outside the run ({span_note})"
            out.append(CompareRow(obs=obs, epoch=obs.start + (obs.end - obs.start) / 2, compared=False,
                                  reason=reason))
            continue
        loc = (_geometry.get_site(obs.site) if obs.location is None else
               _geometry.Site.from_geodetic(obs.site, obs.location[1], obs.location[0], obs.location[2],
                                            "observation table"))
        cells = []
        for e in obs.epochs():
            if obs.start != obs.end:  # a date or an interval: the night of that sample, as an observer picks
                e = _night_of(simulate, default, result, obs, e, loc, start, end, seed)
            ts = (e - t0).total_seconds()
            reg, P_phi, P_psi = _dynamics_at(ds, ts)
            periods = [p for p in (obs.period1, obs.period2, P_phi, P_psi) if math.isfinite(p) and p > 0]
            longest, shortest = (max(periods), min(periods)) if periods else (3600.0, 60.0)
            dur = obs.duration_s if math.isfinite(obs.duration_s) else (duration_s or max(4 * 3600.0, 4 * longest))
            cad = obs.cadence_s if math.isfinite(obs.cadence_s) else (cadence_s or min(10.0, shortest / 40))
            lc = simulate(result, e.strftime("%Y-%m-%dT%H:%M:%S"), site=loc, duration_s=float(dur),
                          cadence_s=float(cad), exposure_s=0.0, noise=None, seed=seed)
            flux = np.asarray(lc["flux"].values, dtype=float)
            keep = np.isfinite(flux)
            if "visible" in lc:
                keep &= np.asarray(lc["visible"].values, dtype=bool)
            sig = np.asarray(lc["sigma"].values, dtype=float)[keep] if "sigma" in lc else None
            if sig is not None and not np.all(sig > 0):
                sig = None  # a noise-free light curve: the analysis takes its errors from the residuals
            if int(keep.sum()) < _MIN_VISIBLE:  # below the horizon, in daylight or in Earth's shadow
                cells.append((e, None, reg, (math.nan,) * 4, None, f"not_visible ({int(keep.sum())} samples)"))
                continue
            deg = detrend if detrend is not None else (2 if dur >= AUTO_DETREND_CYCLES * longest else 0)
            a = analyze_periods(np.asarray(lc["time"].values, dtype=float)[keep], flux[keep], sig, detrend=deg)
            cells.append((e, a, reg, *_sim_periods(obs, a, P_phi, P_psi), a.status))
        seen = [c for c in cells if c[1] is not None and c[1].status == "ok"]
        if len(seen) < len(cells):  # an epoch without a usable light curve: no verdict on the row
            agree = "undetermined"
        else:
            agree = "yes" if _agreement(obs.state, [c[1].classification for c in seen],
                                        [c[2] for c in seen]) else "no"
        for e, a, reg, sp, basis, status in cells:
            out.append(CompareRow(
                obs=obs, epoch=e, compared=True, sim_state=a.classification if a is not None else "",
                sim_regime=reg, sim_period1=sp[0], sim_period1_err=sp[1], sim_period2=sp[2], sim_period2_err=sp[3],
                residual1_sigma=_residual(sp[0], sp[1], obs.period1, obs.period1_err),
                residual2_sigma=_residual(sp[2], sp[3], obs.period2, obs.period2_err),
                agreement=agree, status=status, analysis=a, basis=basis))
    return out


# ----------------------------------------------------------------------------- writing
_CSV_COLUMNS = ("row", "epoch", "epoch_compared_utc", "observed_state", "compared", "sim_state", "sim_regime",
                "period_kind", "sim_dominant", "sim_basis", "obs_period1_s", "obs_period1_err_s", "sim_period1_s",
                "sim_period1_err_s",
                "residual1_sigma", "obs_period2_s", "obs_period2_err_s", "sim_period2_s", "sim_period2_err_s",
                "residual2_sigma", "regime_agreement", "analysis_status", "site", "source", "note")


def _num(x):
    return "" if not math.isfinite(x) else f"{x:.8g}"


def write_table(rows: list[CompareRow], path) -> Path:
    """Write ``compare.csv`` (columns :data:`_CSV_COLUMNS`; empty cells where nothing applies)."""
    path = Path(path)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(_CSV_COLUMNS)
        for r in rows:
            o = r.obs
            w.writerow([o.row, o.epoch_text, r.epoch.strftime("%Y-%m-%dT%H:%M:%SZ"), o.state,
                        "yes" if r.compared else f"no ({r.reason})", r.sim_state, r.sim_regime, o.period_kind,
                        r.analysis.dominant_label() if r.analysis is not None else "",
                        r.basis.label() if r.basis is not None else "", _num(o.period1),
                        _num(o.period1_err), _num(r.sim_period1), _num(r.sim_period1_err),
                        _num(r.residual1_sigma), _num(o.period2), _num(o.period2_err), _num(r.sim_period2),
                        _num(r.sim_period2_err), _num(r.residual2_sigma), r.agreement, r.status, o.site,
                        o.source, o.note])
    return path


def plot(rows: list[CompareRow], path, run_span=None) -> Path:
    """``compare.png``: periods (top) and states (bottom), observed and simulated, on one time axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_p, ax_s) = plt.subplots(2, 1, sharex=True, figsize=(10, 6), height_ratios=[2, 1])
    levels = {"uniform": 0, "tumbling": 1}
    obs_level = {"uniform": [0], "tumbling": [1], "SAM": [1], "LAM": [1], "uniform_to_tumbling_transition": [0, 1],
                 "tumbling_to_uniform_transition": [0, 1], "alternating_tumbling_and_uniform": [0, 1]}
    any_period = False
    seen = set()
    for r in rows:
        o = r.obs
        x = r.epoch.replace(tzinfo=None)
        if r.compared:
            for k, (P, E, S, SE) in enumerate(((o.period1, o.period1_err, r.sim_period1, r.sim_period1_err),
                                               (o.period2, o.period2_err, r.sim_period2, r.sim_period2_err))):
                if math.isfinite(P):
                    ax_p.errorbar([x], [P], yerr=[E], fmt="o", color="k", mfc="none",
                                  label="observed" if "po" not in seen else None)
                    seen.add("po")
                    any_period = True
                if math.isfinite(S):
                    ax_p.errorbar([x], [S], yerr=[SE if math.isfinite(SE) else 0], fmt="x", color="C1",
                                  label="simulated" if "ps" not in seen else None)
                    seen.add("ps")
                    any_period = True
            if r.sim_state in levels:
                ax_s.plot([x], [levels[r.sim_state] + 0.1], "x", color="C1",
                          label="simulated (light curve)" if "ss" not in seen else None)
                seen.add("ss")
        if o.state in obs_level and (o.row, "obs") not in seen:
            seen.add((o.row, "obs"))
            for lev in obs_level[o.state]:
                x0, x1 = o.start.replace(tzinfo=None), o.end.replace(tzinfo=None)
                if x0 == x1:
                    ax_s.plot([x0], [lev - 0.1], "o", color="k", mfc="none",
                              label="observed" if "so" not in seen else None)
                else:
                    ax_s.plot([x0, x1], [lev - 0.1] * 2, "-", color="k", lw=3,
                              label="observed" if "so" not in seen else None)
                seen.add("so")
        elif not r.compared:
            ax_s.axvline(x, color="0.8", lw=0.8)
    if run_span is not None:
        for ax in (ax_p, ax_s):
            ax.axvspan(run_span[0].replace(tzinfo=None), run_span[1].replace(tzinfo=None), color="C0", alpha=0.06)
    ax_s.set_yticks([0, 1], ["uniform", "tumbling"])
    ax_s.set_ylim(-0.6, 1.6)
    ax_s.set_xlabel("epoch (UTC); grey lines: carried rows (not spin states); shaded: the run")
    ax_p.set_ylabel("period [s]")
    if any_period:
        ax_p.set_yscale("log")
        ax_p.legend(loc="best", fontsize=8)
    else:
        ax_p.text(0.5, 0.5, "no numerical periods in the observation table", ha="center", va="center",
                  transform=ax_p.transAxes, color="0.4")
    ax_s.legend(loc="best", fontsize=8)
    ax_p.set_title("simulated vs observed light-curve periods and spin states")
    fig.autofmt_xdate()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def default_observations(result) -> Path:
    """The observation set of a run without one: the GOES-8 timeline for a scenario named ``goes8*``."""
    name = str(result.provenance.get("scenario_name") or "")
    if name.lower().startswith("goes8"):
        return GOES8_TIMELINE
    raise SpinevoError(f"no observation table given and the run's scenario ({name or 'unnamed'}) has no default "
                       "(the GOES-8 timeline is the default for scenarios named goes8*): give OBSERVATIONS.csv")


def run_compare(result_path, observations_path=None, out_dir=None, *, simulate=None,
                outside: str = "error", detrend: int | None = None) -> tuple[Path, Path, list]:
    """What ``spinevo compare`` does: load, :func:`compare`, write ``compare.csv`` and ``compare.png``.

    ``observations_path`` defaults to :func:`default_observations` (the GOES-8 timeline for the
    GOES-8 scenarios); ``out_dir`` to the folder of ``result_path``; ``outside`` and ``detrend`` as in
    :func:`compare`. Returns the two paths and the rows (:func:`summarize` tells what was compared).
    """
    from spinevo.result import Result

    if observations_path is not None:
        read_observations(observations_path)  # a bad table fails before the result is loaded
    result = Result.load(result_path)
    if observations_path is None:
        observations_path = default_observations(result)
    out = Path(out_dir) if out_dir is not None else Path(result_path).resolve().parent
    out.mkdir(parents=True, exist_ok=True)
    res_rows = compare(result, observations_path, simulate=simulate, outside=outside, detrend=detrend)
    _, t0, t_min, t_max = _run_epoch(result)
    csv_path = write_table(res_rows, out / "compare.csv")
    png_path = plot(res_rows, out / "compare.png", (t0 + timedelta(seconds=t_min), t0 + timedelta(seconds=t_max)))
    return csv_path, png_path, res_rows

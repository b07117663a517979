"""A run's spin history on the calendar, beside GOES-8's documented timeline.

:func:`goes8_timeline` reads the shipped ``spinevo/data/goes8/timeline.csv`` (sources in
``SOURCE.md`` next to it) into :class:`TimelineEntry` rows with a start and an end date
(reduced-precision epochs such as ``2013`` span their whole year or month; ``a/b`` is an interval).
:func:`plot_goes8_history` draws, on one calendar axis, the simulated torque-free periods, the
simulated regime band (uniform / SAM tumbling / LAM tumbling) and the observed states; it is
written by :func:`spinevo.view.plots.write_standard_plots` for a GOES-like run whose epoch and
span overlap the timeline (:func:`overlaps_timeline`).

The timeline carries states, not numbers (its period columns are empty: see SOURCE.md), so the
figure compares regimes and epochs; no agreement is computed here.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from importlib import resources

import numpy as np

__all__ = ["TimelineEntry", "goes8_timeline", "overlaps_timeline", "simulated_regimes", "plot_goes8_history",
           "UNIFORM_NUTATION_DEG", "TIMELINE_COLUMNS"]

#: Columns of the shipped timeline, in order.
TIMELINE_COLUMNS = ("epoch_iso", "state", "period1_s", "period2_s", "source", "note")

#: A short-axis mode whose largest angle between H and the major axis over its torque-free cycle
#: is below this [deg] is drawn as uniform rotation (its light curve is that of a uniform spin up
#: to a wobble of a few per cent). The cycle's largest angle, not the saved instantaneous one: with
#: I_int close to I_max a SAM 1 deg off in the major-minor plane swings to ~15 deg in the
#: major-intermediate plane.
UNIFORM_NUTATION_DEG = 5.0

_S_PER_DAY = 86400.0


@dataclass(frozen=True)
class TimelineEntry:
    """One row of the GOES-8 timeline: [start, end) dates, state label, periods [s] (NaN: none), source, note."""

    start: np.datetime64
    end: np.datetime64
    state: str
    period1_s: float
    period2_s: float
    source: str
    note: str


def _date(text: str, *, end: bool) -> np.datetime64:
    """A reduced-precision ISO date as datetime64[s]; with ``end``, the end of its year/month/day/minute."""
    text = text.strip().rstrip("Z")
    d = np.datetime64(text)
    if end:
        d = d + np.timedelta64(1, np.datetime_data(d.dtype)[0])
    return d.astype("datetime64[s]")


def goes8_timeline() -> list[TimelineEntry]:
    """The shipped GOES-8 timeline (``spinevo/data/goes8/timeline.csv``) as entries in file order."""
    text = resources.files("spinevo.data").joinpath("goes8/timeline.csv").read_text(encoding="utf-8")
    rows = list(csv.DictReader(text.splitlines()))
    out = []
    for r in rows:
        a, _, b = r["epoch_iso"].partition("/")
        out.append(TimelineEntry(_date(a, end=False), _date(b or a, end=True), r["state"],
                                 float(r["period1_s"]) if r["period1_s"] else float("nan"),
                                 float(r["period2_s"]) if r["period2_s"] else float("nan"), r["source"], r["note"]))
    return out


def _dates(ds) -> np.ndarray:
    epoch = np.datetime64(str(ds.attrs["epoch_utc"]).rstrip("Z")).astype("datetime64[ms]")
    return epoch + (np.asarray(ds["time"].values, float) * 1000.0).astype("timedelta64[ms]")


def overlaps_timeline(ds, timeline=None) -> bool:
    """True for a GOES-like run (``ds.attrs["satellite_model"]``, set by the runner) with an
    ``epoch_utc`` whose span [epoch, epoch + t_end] meets a spin-state entry of the timeline (from
    the 2004 retirement on: the rows before are controlled attitude)."""
    if not ds.attrs.get("epoch_utc") or ds.attrs.get("satellite_model") != "goes-like":
        return False
    d = _dates(ds)
    rows = [e for e in (timeline or goes8_timeline()) if not e.state.endswith("three_axis_controlled")
            and e.state != "safe_hold"]
    return any(e.start <= d[-1] and d[0] < e.end for e in rows)


def simulated_regimes(ds) -> np.ndarray:
    """Per saved state: ``"uniform"`` (principal, or a SAM whose cycle stays within
    :data:`UNIFORM_NUTATION_DEG` of the major axis), ``"SAM"``, ``"LAM"`` or ``"separatrix"``.

    The regime codes are the result's; a SAM's largest angle theta_max between H and the major axis
    over its torque-free cycle is reached with H in the major-intermediate plane, where energy and
    momentum give sin^2 theta_max = (1/I_d - 1/I_max) / (1/I_int - 1/I_max).
    """
    from spinevo.result import REGIME_CODES

    names = {v: k for k, v in REGIME_CODES.items()}
    reg = np.array([names.get(int(c), "?") for c in ds["regime"].values], dtype=object)
    I = np.sort(np.asarray(ds["I_B"].values, float))
    I_d = np.asarray(ds["I_d"].values, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        s2 = (1.0 / I_d - 1.0 / I[2]) / (1.0 / I[1] - 1.0 / I[2])
    small = np.sqrt(np.clip(s2, 0.0, 1.0)) < np.sin(np.radians(UNIFORM_NUTATION_DEG))
    reg[(reg == "principal") | ((reg == "SAM") & small)] = "uniform"
    return reg.astype(str)


_REGIME_COLOURS = {"uniform": "tab:green", "SAM": "tab:orange", "LAM": "tab:red", "separatrix": "black"}
_OBSERVED = {  # state label -> (colour, short text)
    "decommissioned_boosted_supersynchronous": ("tab:gray", "retired, boosted"),
    "uniform": ("tab:green", "uniform spin, period drifting (YORP)"),
    "uniform_to_tumbling_transition": ("tab:purple", "rapid spin-down, tumbling begins"),
    "alternating_tumbling_and_uniform": ("tab:olive", "switching: slow tumbling / fast uniform"),
    "observation_campaign_state_not_retrieved": ("lightgray", "light-curve campaign (state not retrieved)"),
}


def _spans(dates: np.ndarray, labels: np.ndarray):
    """(label, start, end) runs of equal consecutive labels."""
    cut = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    starts = np.concatenate([[0], cut])
    ends = np.concatenate([cut, [labels.size - 1]])
    return [(labels[a], dates[a], dates[b]) for a, b in zip(starts, ends)]


def plot_goes8_history(ds, timeline=None):
    """Simulated spin periods and regime band beside GOES-8's observed states, on one calendar axis.

    Top: the spin period 2 pi/|omega| (the period of a uniform rotation's light curve, up to the
    half-period ambiguity) and the torque-free periods P_phi (precession about H) and P_psi
    (body-frame omega) [min], log scale. Middle: the simulated regime (:func:`simulated_regimes`).
    Bottom: one lane per timeline entry from the retirement on, each its interval [start, end)
    (a year-precision row spans its year), labelled with its state. Needs ``ds.attrs["epoch_utc"]``.
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    timeline = [e for e in (timeline or goes8_timeline()) if e.start >= np.datetime64("2004-01-01")]
    d = _dates(ds)
    fig, (ax, axs, axo) = plt.subplots(3, 1, figsize=(10, 7), sharex=True, constrained_layout=True,
                                       gridspec_kw={"height_ratios": [3, 0.5, 0.3 * max(len(timeline), 1)]})
    rate = np.linalg.norm(ds["omega_BN_B"].values, axis=1)
    p_spin = 2.0 * np.pi / np.where(rate > 0, rate, np.nan) / 60.0
    p_psi = ds["period_omega"].values / 60.0
    p_phi = ds["period_precession"].values / 60.0
    ax.plot(d, p_spin, color="tab:blue", lw=1.8, label="simulated spin period 2π/|ω|")
    ax.plot(d, p_phi, color="tab:cyan", ls="--", label="simulated P_φ (precession about H)")
    ax.plot(d, p_psi, color="tab:gray", ls=":", label="simulated P_ψ (body-frame ω; nutation for a near-uniform spin)")
    finite = np.concatenate([v[np.isfinite(v)] for v in (p_spin, p_psi, p_phi)])
    if finite.size and np.all(finite > 0):
        ax.set_yscale("log")
    ax.set_ylabel("period [min]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(loc="upper right", fontsize=8)
    name = ds.attrs.get("scenario_name", "")
    ax.set_title(f"Spin history{' — ' + name if name else ''}: simulated beside GOES-8's documented states "
                 "(no observed periods available)", fontsize=10)
    for lab, a, b in _spans(d, simulated_regimes(ds)):
        axs.axvspan(a, b, color=_REGIME_COLOURS.get(lab, "white"), lw=0)
    axs.set_yticks([0.5], ["simulated\nregime"])
    axs.set_ylim(0, 1)
    axs.legend(handles=[Patch(color=c, label=k) for k, c in _REGIME_COLOURS.items() if k != "separatrix"],
               loc="center right", ncol=3, fontsize=7)
    n = len(timeline)
    labels = []
    for row, e in enumerate(timeline):
        y0 = n - 1 - row
        colour, text = _OBSERVED.get(e.state, ("lightgray", e.state.replace("_", " ")))
        end = max(e.end, e.start + np.timedelta64(20, "D"))  # one-day rows stay visible on a 16-yr axis
        axo.fill_between([e.start, end], y0 + 0.15, y0 + 0.85, color=colour, alpha=0.7, lw=0)
        label = text + (f" ({e.start.astype('datetime64[D]')})" if e.end - e.start <= np.timedelta64(1, "D") else "")
        labels.append((e.start, end, y0 + 0.5, label))
    lo = min(d[0], min(e.start for e in timeline)) if timeline else d[0]
    hi = max(d[-1], max(e.end for e in timeline)) if timeline else d[-1]
    for a, b, y, label in labels:  # text right of the bar, or left of it in the last third of the axis
        late = (a - lo) > 0.65 * (hi - lo)
        axo.text(a if late else b, y, label + " " if late else " " + label, va="center",
                 ha="right" if late else "left", fontsize=7)
    axo.set_ylim(0, max(n, 1))
    axo.set_yticks([max(n, 1) / 2], ["observed\n(timeline.csv)"])
    axo.set_xlim(lo, hi)
    axo.set_xlabel("date (UTC)")
    return fig

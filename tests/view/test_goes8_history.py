"""The shipped GOES-8 timeline and the history figure drawn beside a run on the calendar."""

from __future__ import annotations

import csv
import tomllib
from importlib import resources
from pathlib import Path

import matplotlib
import numpy as np
import pytest

from spinevo.result import REGIME_CODES, derived_dataset
from spinevo.view import history
from spinevo.view.plots import STANDARD_PLOTS, write_standard_plots

matplotlib.use("Agg")
ROOT = Path(__file__).resolve().parents[2]
I_B = np.array([770.0, 3346.0, 3395.0])  # GOES-like principal inertias [kg m^2]


def test_shipped_timeline_parses_with_its_columns_and_rows():
    """The package data file has the documented columns and 9 rows; every epoch parses to start < end;
    the period columns are empty (nothing was guessed) and every row names a source."""
    text = resources.files("spinevo.data").joinpath("goes8/timeline.csv").read_text(encoding="utf-8")
    reader = csv.DictReader(text.splitlines())
    assert tuple(reader.fieldnames) == history.TIMELINE_COLUMNS
    rows = list(reader)
    assert len(rows) == 9
    entries = history.goes8_timeline()
    assert [e.state for e in entries] == [r["state"] for r in rows]
    assert all(e.start < e.end for e in entries)
    assert all(np.isnan(e.period1_s) and np.isnan(e.period2_s) and e.source for e in entries)
    by_state = {e.state: e for e in entries}
    retired = by_state["decommissioned_boosted_supersynchronous"]
    assert retired.start == np.datetime64("2004-05-05T00:00:00") and retired.end == np.datetime64("2004-05-06T00:00:00")
    alt = by_state["alternating_tumbling_and_uniform"]  # "2014/2018": the years 2014 through 2018
    assert alt.start == np.datetime64("2014-01-01T00:00:00") and alt.end == np.datetime64("2019-01-01T00:00:00")
    assert (resources.files("spinevo.data") / "goes8" / "SOURCE.md").is_file()


def test_timeline_ships_as_package_data():
    """pyproject.toml lists the timeline and its source note as package data of spinevo.data."""
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    pats = cfg["tool"]["setuptools"]["package-data"]["spinevo.data"]
    assert "goes8/*.csv" in pats and "goes8/*.md" in pats


def _ds(epoch, days, omega):
    t = np.linspace(0.0, days * 86400.0, omega.shape[0])
    q = np.tile([1.0, 0.0, 0.0, 0.0], (t.size, 1))
    ds = derived_dataset(t, omega, q, np.zeros(t.size), np.zeros(t.size), omega * I_B, I_B)
    if epoch:
        ds.attrs["epoch_utc"] = epoch
    ds.attrs["scenario_name"] = "test"
    ds.attrs["satellite_model"] = "goes-like"
    return ds


def _omega(n, nutation_deg):
    """Body rates with H at ``nutation_deg`` from the major axis in the major-minor plane, |H| = 12."""
    th = np.radians(np.broadcast_to(nutation_deg, (n,)))
    H_B = 12.0 * np.column_stack([np.sin(th), np.zeros(n), np.cos(th)])
    return H_B / I_B


def test_simulated_regimes_use_the_cycle_amplitude():
    """A SAM 0.2 deg off in the major-minor plane swings to ~3 deg (uniform); 1 deg swings to ~15 deg (SAM);
    a state beyond the separatrix (3.8 deg here) is LAM."""
    ds = _ds(None, 1.0, _omega(3, [0.2, 1.0, 30.0]))
    assert [REGIME_CODES[c] for c in ("SAM", "SAM", "LAM")] == list(ds["regime"].values)
    assert list(history.simulated_regimes(ds)) == ["uniform", "SAM", "LAM"]


def test_history_plot_only_for_runs_overlapping_the_timeline(tmp_path):
    """A GOES-like 2004 run gets goes8_history.png besides the standard figures; a 2030, epoch-less or
    non-GOES run does not."""
    om = _omega(50, np.linspace(0.2, 30.0, 50))
    assert history.overlaps_timeline(_ds("2004-05-05T14:00:00Z", 30.0, om))
    assert not history.overlaps_timeline(_ds("2004-05-05T14:00:00Z", 30.0, om).assign_attrs(satellite_model="rigid"))
    assert not history.overlaps_timeline(_ds("2030-01-01T00:00:00Z", 30.0, om))
    assert not history.overlaps_timeline(_ds(None, 30.0, om))
    assert not history.overlaps_timeline(_ds("1998-01-01T00:00:00Z", 30.0, om))  # controlled phase only
    paths = write_standard_plots(_ds("2004-05-05T14:00:00Z", 30.0, om), tmp_path / "a", dpi=30)
    assert [p.stem for p in paths] == list(STANDARD_PLOTS) + ["goes8_history"]
    assert paths[-1].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("days", [30.0, 16 * 365.25])
def test_history_axis_spans_run_and_timeline(days):
    """The calendar axis covers the run and the timeline from 2004 to 2018."""
    import matplotlib.dates as mdates
    import matplotlib.pyplot as plt

    fig = history.plot_goes8_history(_ds("2004-05-05T14:00:00Z", days, _omega(40, 0.2)))
    lo, hi = (mdates.num2date(x).year for x in fig.axes[1].get_xlim())
    plt.close(fig)
    assert lo == 2004 and hi >= 2019 and hi >= 2004 + int(days / 365.25)

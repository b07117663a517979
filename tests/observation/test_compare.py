"""Observation tables and `spinevo compare` (spinevo.observation.compare).

The round trips use synthetic simulate functions with a known truth in place of the photometry:
a uniform rotator whose period drifts with the epoch, and the ellipsoid along the run's own
torque-free motion (whose P_φ, P_ψ the result holds).
"""

import csv
import math
from datetime import datetime, timezone

import numpy as np
import pytest
import xarray as xr

from spinevo.cli import main
from spinevo.errors import SpinevoError
from spinevo.observation import compare as cmp
from spinevo.result import Result, derived_dataset
from spinevo.rigid.torquefree import TorqueFreeMotion
from spinevo.rotations import quat_to_dcm

EPOCH = "2010-01-01T00:00:00"
AXES = np.array([3.0, 2.0, 1.0])
I_B = np.array([AXES[1] ** 2 + AXES[2] ** 2, AXES[0] ** 2 + AXES[2] ** 2, AXES[0] ** 2 + AXES[1] ** 2]) / 5


def _result(omega_B, days=400.0):
    t = np.linspace(0.0, days * 86400.0, 9)
    w = np.tile(np.asarray(omega_B, float), (t.size, 1))
    q = np.tile([1.0, 0.0, 0.0, 0.0], (t.size, 1))
    H = np.tile(I_B * np.asarray(omega_B), (t.size, 1))
    ds = derived_dataset(t, w, q, np.zeros(t.size), np.zeros(t.size), H, I_B)
    return Result(ds, "ok", "", {"epoch_utc": EPOCH})


def _seconds(epoch_utc):
    d = datetime.fromisoformat(epoch_utc).replace(tzinfo=timezone.utc)
    return (d - datetime.fromisoformat(EPOCH).replace(tzinfo=timezone.utc)).total_seconds()


def uniform_period(epoch_utc):
    """Truth of the uniform simulate: 1500 s plus 0.1 s per day since the run's epoch."""
    return 1500.0 + 0.1 * _seconds(epoch_utc) / 86400.0


def simulate_uniform(result, epoch_utc, *, site, duration_s, cadence_s, exposure_s=0.0, noise=None, seed=0):
    t = np.arange(0.0, duration_s, cadence_s)
    ang = 2 * np.pi * t / uniform_period(epoch_utc)
    u = np.stack([0.87 * np.cos(ang), -0.87 * np.sin(ang), np.full_like(t, 0.5)], axis=1)
    u[:, 1] += 0.3  # an off-centre observer direction breaks the P/2 symmetry (halves differ)
    u /= np.linalg.norm(u, axis=1)[:, None]
    flux = np.sqrt(np.sum((u / AXES) ** 2, axis=1)) + 0.3 * np.clip(u[:, 1], 0, None) ** 2
    sigma = np.full_like(flux, 0.005)
    flux = flux + sigma * np.random.default_rng(seed).normal(size=t.size)
    return xr.Dataset({"flux": ("time", flux), "sigma": ("time", sigma), "visible": ("time", np.ones(t.size, bool))},
                      coords={"time": t})


def simulate_tumbler(result, epoch_utc, *, site, duration_s, cadence_s, exposure_s=0.0, noise=None, seed=0):
    """The ellipsoid along the run's torque-free motion at the epoch (noise-free)."""
    ds = result.dataset
    i = int(np.argmin(np.abs(ds.time.values - _seconds(epoch_utc))))
    m = TorqueFreeMotion.from_state(ds.omega_BN_B.values[i], I_B)
    t = np.arange(0.0, duration_s, cadence_s)
    u_N = np.array([0.3, 0.5, 0.81]) / np.linalg.norm([0.3, 0.5, 0.81])
    u = np.einsum("nij,j->ni", quat_to_dcm(m.attitude(t, np.array([1.0, 0, 0, 0]))), u_N)
    flux = np.sqrt(np.sum((u / AXES) ** 2, axis=1))
    return xr.Dataset({"flux": ("time", flux), "sigma": ("time", np.zeros(t.size))}, coords={"time": t})


def _table(tmp_path, text, name="obs.csv"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


# ----------------------------------------------------------------------------- reading
def test_the_shipped_goes8_timeline_parses_as_it_is():
    rows = cmp.read_observations(cmp.GOES8_TIMELINE)
    assert len(rows) == 9
    by_state = {r.state: r for r in rows}
    assert [r.state for r in rows if r.compared] == ["uniform", "uniform_to_tumbling_transition",
                                                     "alternating_tumbling_and_uniform"]
    assert by_state["launch_three_axis_controlled"].start == datetime(1994, 4, 13, 6, 4, tzinfo=timezone.utc)
    year = by_state["uniform"]
    assert (year.start, year.end) == (datetime(2013, 1, 1, tzinfo=timezone.utc), datetime(2014, 1, 1, tzinfo=timezone.utc))
    assert year.epochs() == [datetime(2013, 7, 2, 12, tzinfo=timezone.utc)]  # the midpoint of 2013
    alt = by_state["alternating_tumbling_and_uniform"]
    assert alt.end == datetime(2019, 1, 1, tzinfo=timezone.utc) and len(alt.epochs()) == cmp.INTERVAL_SAMPLES
    assert all(r.site == cmp.DEFAULT_SITE and math.isnan(r.period1) for r in rows)


def test_the_example_table_parses():
    rows = cmp.read_observations(cmp.EXAMPLE_OBSERVATIONS)
    assert len(rows) == 6
    sam = next(r for r in rows if r.state == "SAM")
    assert (sam.period1, sam.period2, sam.period_kind, sam.location) == (2400.0, 5100.0, "P_phi", (35.2, -111.6, 2200.0))
    assert next(r for r in rows if r.state == "tumbling").period_kind == ""


@pytest.mark.parametrize("text, row, column", [
    ("epoch,site\n2010-01-01,lowell_anderson_mesa\n", "header", "state"),
    ("epoch,state,site\n2010-01-01,uniform,lowell_anderson_mesa\n2010-01-02,uniform,mars_base\n", "row 2", "site"),
    ("epoch,state\n2010-13,uniform\n", "row 1", "epoch"),
    ("epoch,state\nyesterday,uniform\n", "row 1", "epoch"),
    ("epoch,state\n2010-02/2010-01,uniform\n", "row 1", "epoch"),
    ("epoch,state\n2010-01-01,spinning\n", "row 1", "state"),
    ("epoch,state,period1_s\n2010-01-01,uniform,1500\n", "row 1", "period_kind"),
    ("epoch,state,period1_s,period_kind\n2010-01-01,uniform,-3,synodic_rotation\n", "row 1", "period1_s"),
    ("epoch,state,colour\n2010-01-01,uniform,red\n", "header", "colour"),
    ("state,site\nuniform,lowell_anderson_mesa\n", "header", "epoch"),
    ("epoch,state\n2010-01-01,uniform\n2010-01-02,\n", "row 2", "state"),
    ("epoch,state\n,uniform\n", "row 1", "epoch"),
    ("epoch,state,site\n2010-01-01,uniform,91;0;0\n", "row 1", "site"),
    ("epoch,state,site\n2010-01-01,uniform,35;-111;abc\n", "row 1", "site"),
    ("epoch,state,duration_s\n2010-01-01,uniform,two hours\n", "row 1", "duration_s"),
    ("epoch,state,period2_s,period_kind\n2010-01-01,SAM,3000,P_phi\n", "row 1", "period1_s"),
    ("epoch,state,period1_s,period2_s,period_kind\n2010-01-01,uniform,900,1800,synodic_rotation\n", "row 1",
     "period2_s"),
    ("epoch,state,period_kind\n2010-01-01,uniform,sidereal\n", "row 1", "period_kind"),
])
def test_bad_tables_name_the_file_row_and_column(tmp_path, text, row, column):
    p = _table(tmp_path, text)
    with pytest.raises(SpinevoError) as err:
        cmp.read_observations(p)
    msg = str(err.value)
    assert str(p) in msg and row in msg and column in msg


def test_an_epoch_outside_the_run_names_row_and_column(tmp_path):
    p = _table(tmp_path, "epoch,state\n2009-12-31T12:00Z,safe_hold\n2010-02-01,uniform\n2012-01-01,uniform\n")
    with pytest.raises(SpinevoError, match=r"row 3, column 'epoch'.*outside the run"):
        cmp.compare(_result([0.0, 0.0, 2 * np.pi / 1500]), p, simulate=simulate_uniform)


def test_an_epoch_outside_the_run_is_a_one_line_cli_error(tmp_path, capsys):
    res = tmp_path / "result.nc"
    _result([0.0, 0.0, 2 * np.pi / 1500]).save(res)
    obs = _table(tmp_path, "epoch,state\n2010-02-01,uniform\n2014,uniform\n")
    assert main(["compare", str(res), str(obs)]) == 2
    err = capsys.readouterr().err
    assert "row 2, column 'epoch'" in err and "outside the run" in err and "--carry-outside" in err
    assert "Traceback" not in err


def test_summary_counts_rows_outside_a_run_that_ended_early(tmp_path):
    """A run that stopped at a validity limit: the rows past its end are carried and the summary
    says how many, which, the run's span and why it ended; a run covering nothing says so."""
    r = _result([0.0, 0.0, 2 * np.pi / 1500])
    early = Result(r.dataset, "validity", "left the dissipation table's range at t = 400 d", {"epoch_utc": EPOCH})
    p = _table(tmp_path, "epoch,state,duration_s,cadence_s\n2003-10,safe_hold,,\n2010-02-01,uniform,7200,15\n"
                         "2013,uniform,,\n2014-01-01/2019-01-01,alternating_tumbling_and_uniform,,\n")
    rows = cmp.compare(early, p, simulate=simulate_uniform, outside="carry")
    text = cmp.summarize(rows)
    assert "compared 1 epochs of 1 rows (regime agreement: 1 yes, 0 no, 0 undetermined)" in text, text
    assert "carried 3 rows: 1 not spin states (rows 1), 2 outside the run (rows 3, 4; 2010-01-01 to 2011-02-05" in text
    assert "status 'validity': left the dissipation table's range" in text, text
    p2 = _table(tmp_path, "epoch,state\n2013,uniform\n", name="late.csv")
    assert "NOTHING COMPARED" in cmp.summarize(cmp.compare(early, p2, simulate=simulate_uniform, outside="carry"))


def test_an_analysis_outside_its_validity_gives_no_verdict(tmp_path):
    """A simulated light curve holding 1.2 rotations (status short_span): the row's agreement is
    'undetermined', not a verdict on a period the light curve cannot hold."""
    p = _table(tmp_path, "epoch,state,duration_s,cadence_s\n2010-03-01T00:00Z,tumbling,1800,5\n")
    (row,) = cmp.compare(_result([0.0, 0.0, 2 * np.pi / 1500]), p, simulate=simulate_uniform)
    assert row.status == "short_span" and row.agreement == "undetermined", (row.status, row.agreement)


def test_an_epoch_outside_the_run_can_be_carried_instead(tmp_path):
    p = _table(tmp_path, "epoch,state\n2009-12-31T12:00Z,safe_hold\n2010-02-01,uniform\n2012-01-01,uniform\n")
    rows = cmp.compare(_result([0.0, 0.0, 2 * np.pi / 1500]), p, simulate=simulate_uniform, outside="carry")
    by_row = {r.obs.row: r for r in rows}
    assert by_row[2].compared and by_row[2].agreement == "yes"
    assert not by_row[3].compared and by_row[3].reason.startswith("outside the run")


# ----------------------------------------------------------------------------- round trips
def test_round_trip_uniform_residuals_are_consistent_with_zero(tmp_path):
    """Observed = the simulate function's truth (rotation and dominant line): residuals within 4σ
    (4σ: a false failure below 1e-4 per residual), regime agreement everywhere."""
    epochs = ["2010-02-01T00:00Z", "2010-11-15T12:00Z"]
    lines = ["epoch,state,period1_s,period1_err_s,period_kind,duration_s,cadence_s"]
    for e in epochs:
        P = uniform_period(e.replace("Z", ":00"))
        lines.append(f"{e},uniform,{P:.6f},0.05,synodic_rotation,10800,15")
        lines.append(f"{e},uniform,{P / 2:.6f},0.05,lightcurve_dominant,10800,15")
    rows = cmp.compare(_result([0.0, 0.0, 2 * np.pi / 1500]), _table(tmp_path, "\n".join(lines) + "\n"),
                       simulate=simulate_uniform)
    assert len(rows) == 4 and all(r.compared and r.agreement == "yes" and r.status == "ok" for r in rows)
    z = np.array([r.residual1_sigma for r in rows])
    assert np.all(np.abs(z) < 4), z


def test_round_trip_tumbler_P_phi_P_psi_and_P1_P2(tmp_path):
    """The run tumbles (SAM); the observer reports the dynamics' (P_φ, P_ψ) and the simulated light
    curve's own (P1, P2): residuals within 4σ (observed σ = 1e-3 of the period), SAM agreement."""
    w = np.array([0.5, 0.3, 1.0])
    w = w * TorqueFreeMotion.from_state(w, I_B).P_psi / 1500.0
    res = _result(w)
    P_phi, P_psi = float(res.dataset.period_precession[0]), float(res.dataset.period_omega[0])
    lc = simulate_tumbler(res, "2010-03-01T00:00:00", site=None, duration_s=4 * 3600.0, cadence_s=10.0)
    from spinevo.observation.periods import analyze_periods

    a = analyze_periods(lc.time.values, lc.flux.values)
    P1, P2 = a.periods
    text = ("epoch,state,period1_s,period1_err_s,period2_s,period2_err_s,period_kind,duration_s,cadence_s\n"
            f"2010-03-01T00:00:00Z,SAM,{P_phi:.6f},{1e-3 * P_phi:.6f},{P_psi:.6f},{1e-3 * P_psi:.6f},P_phi,14400,10\n"
            f"2010-03-01T00:00:00Z,tumbling,{P1:.6f},{1e-3 * P1:.6f},{P2:.6f},{1e-3 * P2:.6f},P1,14400,10\n")
    rows = cmp.compare(res, _table(tmp_path, text), simulate=simulate_tumbler)
    for r in rows:
        assert r.agreement == "yes" and r.sim_state == "tumbling", r
        assert abs(r.residual1_sigma) < 4 and abs(r.residual2_sigma) < 4, (r.residual1_sigma, r.residual2_sigma)
    assert rows[0].sim_regime == "SAM"


def simulate_glint_basis(result, epoch_utc, *, site, duration_s, cadence_s, exposure_s=0.0, noise=None, seed=0):
    """A tumbler light curve whose fundamentals are f1 = 4/P_φ + 4/P_ψ and f2 = 2/P_φ of the run's dynamics
    (the GOES-like body's basis, four glints per turn): a two-period Fourier series in (f1, f2), 1 % noise."""
    ds = result.dataset
    i = int(np.argmin(np.abs(ds.time.values - _seconds(epoch_utc))))
    f_phi, f_psi = 1 / float(ds.period_precession.values[i]), 1 / float(ds.period_omega.values[i])
    f1, f2 = 4 * f_phi + 4 * f_psi, 2 * f_phi
    t = np.arange(0.0, duration_s, cadence_s)
    flux = (3 + np.cos(2 * np.pi * f1 * t) + 0.5 * np.cos(4 * np.pi * f1 * t + 0.4) + 0.6 * np.cos(2 * np.pi * f2 * t)
            + 0.4 * np.cos(2 * np.pi * (f1 + f2) * t + 1.0) + 0.3 * np.cos(2 * np.pi * (f1 - f2) * t + 2.0))
    sigma = np.full_like(t, 0.03)
    flux = flux + sigma * np.random.default_rng(seed).normal(size=t.size)
    return xr.Dataset({"flux": ("time", flux), "sigma": ("time", sigma)}, coords={"time": t})


@pytest.mark.parametrize("kind", ["P_phi", "P_psi"])
def test_a_tumbler_whose_basis_is_not_unimodular_is_compared_in_it(tmp_path, kind):
    """Fundamentals (4, 4), (2, 0) in (1/P_φ, 1/P_ψ) (det −8): 1/P_ψ = f1/4 − f2/2 lies outside the former
    |n1 f1 + n2 f2| / d (|n|, d <= 2). compare identifies the basis at the run's dynamics, solves (P_φ, P_ψ)
    from the fitted fundamentals and meets the table's (P_φ, P_ψ) within 3σ (observed σ 0.1 %); the
    basis is written in words."""
    w = np.array([0.5, 0.3, 1.0])
    w = w * TorqueFreeMotion.from_state(w, I_B).P_psi / 1500.0
    res = _result(w)
    P_phi, P_psi = float(res.dataset.period_precession[0]), float(res.dataset.period_omega[0])
    obs = (P_phi, P_psi) if kind == "P_phi" else (P_psi, P_phi)
    text = ("epoch,state,period1_s,period1_err_s,period2_s,period2_err_s,period_kind,duration_s,cadence_s\n"
            f"2010-03-01T00:00:00Z,tumbling,{obs[0]:.6f},{1e-3 * obs[0]:.6f},{obs[1]:.6f},{1e-3 * obs[1]:.6f},"
            f"{kind},14400,5\n")
    (row,) = cmp.compare(res, _table(tmp_path, text), simulate=simulate_glint_basis)
    assert row.sim_state == "tumbling" and row.agreement == "yes", row.analysis.summary()
    assert row.basis.matrix == ((4, 4), (2, 0)), row.basis
    assert abs(row.residual1_sigma) <= 3 and abs(row.residual2_sigma) <= 3, (row.residual1_sigma, row.residual2_sigma)
    cmp.write_table([row], tmp_path / "cmp.csv")
    with open(tmp_path / "cmp.csv", newline="") as fh:
        assert next(csv.DictReader(fh))["sim_basis"].startswith("f1 = 4/P_phi + 4/P_psi, f2 = 2/P_phi (chance")


def test_a_light_curve_of_another_tumbler_gets_no_dynamical_periods(tmp_path):
    """The same light curve compared with a run whose dynamics are 7 % slower: no basis of order 4
    matches, the row's periods and residuals are empty (not a spurious member), the basis says why."""
    w = np.array([0.5, 0.3, 1.0])
    w = w * TorqueFreeMotion.from_state(w, I_B).P_psi / 1500.0
    res = _result(w)

    def other(result, epoch_utc, **kw):
        return simulate_glint_basis(_result(w * 1.07), epoch_utc, **kw)

    text = ("epoch,state,period1_s,period2_s,period_kind,duration_s,cadence_s\n"
            "2010-03-01T00:00:00Z,tumbling,600,1500,P_phi,14400,5\n")
    (row,) = cmp.compare(res, _table(tmp_path, text), simulate=other)
    assert row.sim_state == "tumbling" and row.basis.status == "no_match", row.basis
    assert math.isnan(row.sim_period1) and math.isnan(row.residual1_sigma) and math.isnan(row.residual2_sigma)


def test_regime_disagreement_is_reported(tmp_path):
    p = _table(tmp_path, "epoch,state,duration_s,cadence_s\n2010-03-01T00:00Z,tumbling,14400,10\n")
    (row,) = cmp.compare(_result([0.0, 0.0, 2 * np.pi / 1500]), p, simulate=simulate_uniform)
    assert row.sim_state == "uniform" and row.agreement == "no" and math.isnan(row.residual1_sigma)


def test_cli_writes_table_and_figure(tmp_path, monkeypatch, capsys):
    res = tmp_path / "run" / "result.nc"
    _result([0.0, 0.0, 2 * np.pi / 1500]).save(res)
    obs = _table(tmp_path, "epoch,state,period1_s,period1_err_s,period_kind,duration_s,cadence_s\n"
                           "2010-02-01,uniform,1503.1,0.1,synodic_rotation,10800,20\n"
                           "2003-10,safe_hold,,,,,\n")
    monkeypatch.setattr(cmp, "_default_simulate", lambda: simulate_uniform)
    assert main(["compare", str(res), str(obs), "-o", str(tmp_path / "cmp")]) == 0
    out = capsys.readouterr().out
    assert "compared 1 epochs of 1 rows (regime agreement: 1 yes, 0 no, 0 undetermined)" in out
    assert "carried 1 rows: 1 not spin states (rows 2), 0 outside the run" in out
    assert "1 epochs with period residuals (largest |residual|" in out
    with open(tmp_path / "cmp" / "compare.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    assert [r["compared"] for r in table] == ["yes", "no (not a spin state)"]
    assert table[0]["regime_agreement"] == "yes" and table[0]["residual1_sigma"] != ""
    assert (tmp_path / "cmp" / "compare.png").stat().st_size > 10_000


def test_cli_bad_table_is_one_line_error(tmp_path, capsys):
    obs = _table(tmp_path, "epoch\n2010-01-01\n")
    assert main(["compare", str(tmp_path / "missing.nc"), str(obs)]) == 2
    err = capsys.readouterr().err
    assert "missing required column(s) state" in err and "Traceback" not in err


def test_an_invisible_epoch_is_undetermined_not_an_error(tmp_path):
    """A light curve with no visible sample (below the horizon, daylight) gives status not_visible
    and the row's agreement 'undetermined'."""
    def dark(result, epoch_utc, **kw):
        lc = simulate_uniform(result, epoch_utc, **kw)
        return lc.assign(visible=("time", np.zeros(lc.time.size, bool)))

    p = _table(tmp_path, "epoch,state,duration_s,cadence_s\n2010-03-01T00:00Z,uniform,3600,10\n")
    (row,) = cmp.compare(_result([0.0, 0.0, 2 * np.pi / 1500]), p, simulate=dark)
    assert row.status.startswith("not_visible") and row.agreement == "undetermined" and row.sim_state == ""


def test_goes8_runs_default_to_the_shipped_timeline(tmp_path):
    r = _result([0.0, 0.0, 2 * np.pi / 1500])
    goes = Result(r.dataset, "ok", "", {"epoch_utc": EPOCH, "scenario_name": "goes8_history"})
    assert cmp.default_observations(goes) == cmp.GOES8_TIMELINE
    with pytest.raises(SpinevoError, match="give OBSERVATIONS.csv"):
        cmp.default_observations(r)


def simulate_nightly(result, epoch_utc, *, site, duration_s, cadence_s, exposure_s=0.0, noise=None, seed=0):
    """simulate_uniform seen only between 20:00 and 04:00 UTC (a site's night)."""
    lc = simulate_uniform(result, epoch_utc, site=site, duration_s=duration_s, cadence_s=cadence_s)
    hour = ((_seconds(epoch_utc) + lc.time.values) % 86400.0) / 3600.0
    return lc.assign(visible=("time", (hour >= 20.0) | (hour < 4.0)))


def test_a_date_is_compared_in_its_night(tmp_path):
    """A date names its day; its midpoint (12:00) is daylight here. The compared epoch moves to the
    start of one of the day's two visible stretches (00:00-04:00 or 20:00-24:00, 4 h each, within
    ±12 h of the midpoint) and the light curve is analysed; an instant stays where it is (and is
    not visible)."""
    p = _table(tmp_path, "epoch,state,duration_s,cadence_s\n2010-03-01,uniform,10800,15\n"
                         "2010-03-01T12:00Z,uniform,10800,15\n")
    rows = cmp.compare(_result([0.0, 0.0, 2 * np.pi / 1500]), p, simulate=simulate_nightly)
    assert rows[0].epoch in (datetime(2010, 3, 1, 0, 0, tzinfo=timezone.utc),
                             datetime(2010, 3, 1, 20, 0, tzinfo=timezone.utc)), rows[0].epoch
    assert rows[0].status == "ok" and rows[0].agreement == "yes"
    assert rows[1].epoch == datetime(2010, 3, 1, 12, 0, tzinfo=timezone.utc) and rows[1].status.startswith("not_visible")


def simulate_fast_with_night_trend(result, epoch_utc, *, site, duration_s, cadence_s, exposure_s=0.0, noise=None,
                                   seed=0):
    """A 43-s uniform rotator (lines at P and P/2) whose flux a night's phase function multiplies: ten times
    fainter towards both ends of the window (exp of a quadratic in t), 0.5 % noise."""
    t = np.arange(0.0, duration_s, cadence_s)
    T = float(duration_s)
    flux = ((1 + 0.05 * np.cos(2 * np.pi * t / 43.0) + 0.3 * np.cos(4 * np.pi * t / 43.0 + 0.3))
            * 10 ** (-((t - T / 2) / (T / 2)) ** 2))
    sigma = 0.005 * flux
    flux = flux + sigma * np.random.default_rng(seed).normal(size=t.size)
    return xr.Dataset({"flux": ("time", flux), "sigma": ("time", sigma), "visible": ("time", np.ones(t.size, bool))},
                      coords={"time": t})


def test_the_night_trend_of_a_many_cycle_window_is_divided_out_by_default(tmp_path):
    """335 cycles of a 43-s rotation in 4 h (>= AUTO_DETREND_CYCLES of the longest period in play): by
    default the ln-flux trend is divided out and the rotation is recovered within 4σ (4σ: a 6e-5 chance
    of a false failure); with the flux as it is (detrend=0) the trend is read as a line of about one cycle
    per span and the row gets no verdict."""
    tab = _table(tmp_path, "epoch,state,period1_s,period1_err_s,period_kind,duration_s,cadence_s\n"
                           "2010-02-01T00:00Z,uniform,43.0,0.01,synodic_rotation,14400,1\n")
    res = _result([0.0, 0.0, 2 * np.pi / 43.0])
    row = cmp.compare(res, tab, simulate=simulate_fast_with_night_trend)[0]
    assert (row.status, row.sim_state, row.agreement, row.analysis.detrend) == ("ok", "uniform", "yes", 2)
    assert abs(row.residual1_sigma) < 4, row.analysis.summary()
    raw = cmp.compare(res, tab, simulate=simulate_fast_with_night_trend, detrend=0)[0]
    assert raw.agreement == "undetermined" and raw.status != "ok", raw.analysis.summary()


def test_a_trend_as_the_strongest_line_says_harmonic_0_in_the_table(tmp_path):
    """The same night read as is: its strongest line is the trend (about one cycle per span), which the
    table's sim_dominant says ("trend (harmonic 0)") instead of a harmonic number, and a
    lightcurve_dominant row is compared with the strongest periodic line (the 21.5-s harmonic 2, the
    stronger of the two; within 4 sigma of the 0.01-s error bar: a 6e-5 chance of a false failure),
    not with the trend; divided out by default, the row says "harmonic 2"."""
    tab = _table(tmp_path, "epoch,state,period1_s,period1_err_s,period_kind,duration_s,cadence_s\n"
                           "2010-02-01T00:00Z,uniform,21.5,0.01,lightcurve_dominant,14400,1\n")
    res = _result([0.0, 0.0, 2 * np.pi / 43.0])
    raw = cmp.compare(res, tab, simulate=simulate_fast_with_night_trend, detrend=0)
    assert (raw[0].analysis.dominant_kind, raw[0].analysis.harmonic) == ("trend", 0), raw[0].analysis.summary()
    assert abs(raw[0].residual1_sigma) < 4, raw[0].analysis.summary()
    cmp.write_table(raw, tmp_path / "raw.csv")
    with open(tmp_path / "raw.csv", newline="") as fh:
        assert next(csv.DictReader(fh))["sim_dominant"].startswith("trend (harmonic 0)")
    cmp.write_table(cmp.compare(res, tab, simulate=simulate_fast_with_night_trend), tmp_path / "cmp.csv")
    with open(tmp_path / "cmp.csv", newline="") as fh:
        assert next(csv.DictReader(fh))["sim_dominant"].endswith("(harmonic 2)")

"""A scenario run with the solar torque: wiring, momentum budget, chunk clock, facets, table rows.

The scenarios are the shipped GOES-like viscous one moved to GOES-8's retirement epoch with
``[environment.solar] enabled`` and the full method, over a day (96 rotations of 15 min).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.rotations import quat_to_dcm
from spinevo.run import assembly
from spinevo.run.runner import run_scenario
from spinevo.scenario import load_scenario

REPO = Path(__file__).resolve().parents[2]
SOLAR = {"epoch_utc": "2004-05-05T00:00:00Z", "environment.solar.enabled": True,
         "solver.method": "full", "solver.rtol": 1e-12, "solver.horizon": 86400.0, "solver.save_every": 3600.0}


def _scn(**over):
    return load_scenario(REPO / "scenarios" / "goes8_detumble_viscous.toml").with_overrides({**SOLAR, **over})


def _run(scn, out, **kw):
    kw.setdefault("saves_per_chunk", 8)
    return run_scenario(scn, out, progress=False, summary=False, plots=False, overwrite=True, **kw)


@pytest.fixture(scope="module")
def solar_run(tmp_path_factory):
    scn = _scn()
    return scn, _run(scn, tmp_path_factory.mktemp("solar"))


def test_momentum_budget_closes(solar_run):
    """H_N(t) - H_N(0) = int_0^t tau_N dt (impulse_N, accumulated over 3 chunks) to 1e-9 |H|, while the
    torque turns H_N by ~0.6 |H| in the day (GOES-like sail on a 10 m boom, 15-min spin): the
    integrated impulse is the whole change of H_N.

    Precondition: internal dissipation conserves H_N (the sink's attitude correction), so only the
    torque changes it. Tolerance: DOP853 at rtol 1e-12 over ~1e4 steps; the impulse states are not
    in the error control, so the budget is the spin state's accumulated error (measured 3.3e-10).
    """
    _, res = solar_run
    ds = res.dataset
    assert res.status == "ok" and res.provenance["n_chunks"] == 3
    H = ds["H_N"].values
    J = ds["impulse_N"].values
    H0 = np.linalg.norm(H[0])
    assert_allclose(J[0], 0.0, atol=0.0)
    assert np.linalg.norm(H[-1] - H[0]) / H0 > 0.1  # the torque is at work
    assert np.abs(H - H[0] - J).max() / H0 < 1e-9


def test_enabled_false_is_todays_run(tmp_path):
    """[environment.solar] enabled = false gives bit-for-bit the run of the scenario without the table."""
    plain = load_scenario(REPO / "scenarios" / "goes8_detumble_viscous.toml").with_overrides(
        {k: v for k, v in SOLAR.items() if not k.startswith("environment")} | {"solver.horizon": 4 * 3600.0})
    off = plain.with_overrides({"environment.solar.enabled": False})
    a, b = _run(plain, tmp_path / "a"), _run(off, tmp_path / "b")
    assert "impulse_N" not in b.dataset
    for name in ("omega_BN_B", "q_BN", "H_N", "E_diss"):
        np.testing.assert_array_equal(a.dataset[name].values, b.dataset[name].values)
    H = b.dataset["H_N"].values
    assert np.abs(H - H[0]).max() / np.linalg.norm(H[0]) < 1e-12  # no torque: H_N conserved (projection)


def test_chunk_clock_follows_the_epoch(tmp_path):
    """Each chunk integrates from t = 0 with the model shifted to its start: the torque's
    impulse over 2 h of saves every 10 s (two chunks) equals an independent trapezoid quadrature of
    the numpy torque model along the saved attitudes, measured from the epoch.

    Tolerance 1e-4 of the largest impulse: the trapezoid rule at 90 samples per rotation on a torque
    with kinks (facets crossing the terminator) is 3e-5 off (measured); a second chunk run without
    the shift (the first chunk's Sun and orbit phase again) is 4.4e-4 off (measured).
    """
    scn = _scn(**{"solver.horizon": 7200.0, "solver.save_every": 10.0})
    res = _run(scn, tmp_path, saves_per_chunk=360)
    assert res.provenance["n_chunks"] == 2
    ds = res.dataset
    model = assembly.solar_torque_model(scn)
    t, q = ds["time"].values, ds["q_BN"].values
    tau_B = model.torque_B(t, q)
    tau_N = np.einsum("nji,nj->ni", quat_to_dcm(q), tau_B)
    J_ref = np.concatenate([np.zeros((1, 3)), np.cumsum(0.5 * (tau_N[1:] + tau_N[:-1]) * np.diff(t)[:, None], axis=0)])
    J = ds["impulse_N"].values
    assert np.linalg.norm(J[-1]) > 0
    assert np.abs(J - J_ref).max() < 1e-4 * np.abs(J_ref).max()


def test_shifted_model_is_the_model_later():
    """model.shifted(t0) at t is the model at t0 + t (Sun table and orbit phase), to rounding."""
    scn = _scn(**{"solver.horizon": 3 * 86400.0})
    model = assembly.solar_torque_model(scn)
    rng = np.random.default_rng(1)
    q = rng.normal(size=(20, 4))
    t = rng.uniform(0.0, 86400.0, 20)
    t0 = 1.5 * 86400.0 + 123.4
    late = model.shifted(t0)
    # relative 1e-9: t0 + t and the shifted node times differ in the last bits of ~1e5 s
    assert_allclose(late.torque_B(t, q), model.torque_B(t0 + t, q), rtol=1e-9,
                    atol=1e-9 * np.abs(model.torque_B(t0 + t, q)).max())
    assert_allclose(late.orbit.position(t), model.orbit.position(t0 + t), rtol=1e-9)


def test_averaged_scenario_run_turns_H_like_the_full_run(solar_run, tmp_path):
    """method = 'averaged' with the torque on: the day's change of H_N (the torque turns it by
    ~0.6 |H|) matches the full run's. Tolerance 2 % of the change: the averaged torque table's
    ~1e-3 interpolation error and the average's O(rotation / torque time scale) error (96 rotations
    in the day; measured 0.6 %)."""
    scn, full = solar_run
    avg = _run(scn.with_overrides({"solver.method": "averaged"}), tmp_path / "avg")
    assert avg.status == "ok", avg.message
    Hf, Ha = full.dataset["H_N"].values, avg.dataset["H_N"].values
    change = np.linalg.norm(Hf[-1] - Hf[0])
    assert change > 0.1 * np.linalg.norm(Hf[0])
    assert np.linalg.norm(Ha[-1] - Hf[-1]) < 0.02 * change


def test_facet_model_takes_the_scenario_optics_and_layout():
    """GOES-like: sail area and boom prism from [environment.solar], part materials from [satellite.optics];
    seed model: panels from the beam nodes with the array materials."""
    scn = _scn(**{"environment.solar.sail_area": 8.0, "environment.solar.boom_sides": 6,
                  "satellite.optics.bus": "absorber", "satellite.optics.array_front": "white_sail",
                  "satellite.optics.white_sail.rho_d": 0.6})
    f = assembly.facet_model(scn)
    lab = np.array(f.labels)
    sail = np.array(["panel" in s and "solar_sail" in s for s in lab])
    boom = np.array([".side" in s for s in lab])
    bus = np.array([s.startswith("bus") for s in lab])
    arr = np.array([s.startswith("solar_array") for s in lab])
    assert_allclose(f.area[sail], 8.0, rtol=1e-15)  # front and back facet of the flat sail
    assert boom.sum() == 6 and bus.sum() == 6 and arr.sum() == 2
    assert np.all(f.rho_s[bus] == 0.0) and np.all(f.rho_d[bus] == 0.0)  # absorber
    front = arr & (np.char.find(lab, "front") >= 0)
    assert f.rho_d[front][0] == 0.6 and f.rho_s[front][0] == 0.1  # white_sail with rho_d overridden
    seed = load_scenario(REPO / "tests" / "scenario" / "solar_cases" / "base_solar.toml").with_overrides(
        {"satellite.optics.array_back": "absorber"})
    g = assembly.facet_model(seed)
    back = np.char.find(np.array(g.labels), "back") >= 0
    assert back.sum() == 2 and np.all(g.rho_d[back] == 0.0)


def test_solar_table_rows_and_extrapolation_status():
    """A Bouc-Wen scenario with the torque gets >= 2 |H| rows over [H0/f, H0 f]; one without, one row;
    |H| beyond a multi-row table is reported as 'extrapolated', never silently accepted."""
    from spinevo.dissipation.laws import TabulatedLaw

    bw = load_scenario(REPO / "scenarios" / "goes8_detumble.toml").with_overrides(
        {"epoch_utc": "2004-05-05T00:00:00Z", "environment.solar.enabled": True, "environment.solar.H_factor": 5.0})
    lo, hi = assembly.solar_H_range(bw)
    assert_allclose(hi / lo, 25.0, rtol=1e-14)
    rows = assembly.table_H_grid(np.sqrt(lo * hi), (lo, hi), assembly.SOLAR_H_ROWS)
    assert rows.size == assembly.SOLAR_H_ROWS == 3 and rows[0] == lo and rows[-1] == hi
    assert_allclose(rows[1], np.sqrt(lo * hi), rtol=1e-14)  # the initial |H|, the middle row
    assert assembly.solar_H_range(bw.with_overrides({"environment.solar.enabled": False})) is None
    I_B = np.array([1.0, 2.0, 3.0])
    law = TabulatedLaw([1.0, 2.0], [1.5, 2.5], np.ones((2, 2)), I_B)
    assert assembly.table_range_status(law, [1.0, 1.7, 2.0]) is None
    status, msg = assembly.table_range_status(law, [0.9, 1.5])
    assert status == "extrapolated" and "environment.solar.H_factor" in msg and "[0.9, 1.5]" in msg
    one_row = TabulatedLaw([1.0], [1.5, 2.5], np.ones((1, 2)), I_B)
    assert assembly.table_range_status(one_row, [5.0]) is None  # |H| conserved: nothing to extrapolate

"""Flexible windows in `spinevo run`: files, invariants, hand-over of the state, resume, Rerun view.

One real run (project integrator + Exudyn flexible model) of a shortened ``demo_window`` scenario
is shared by most tests: 1.5 h of long-horizon evolution saved every minute, one 60 s window
starting at 30.5 min, i.e. between two save times and inside the fourth of nine chunks.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
import xarray as xr
from conftest import FakeScenario, _quat_rate
from numpy.testing import assert_allclose
from rerun.chunk import RrdReader

import spinevo.run.runner as runner
from spinevo.errors import SpinevoError
from spinevo.run import assembly
from spinevo.result import Result
from spinevo.run.progress import ChunkProgress
from spinevo.run.windows import DISPLAY_FRACTION, extract_windows, load_window
from spinevo.scenario import ScenarioError, load_scenario
from spinevo.view.stream import stream_result

REPO = Path(__file__).resolve().parents[2]
T_W = 1830.0     # s, window start: between the save times 1800 s and 1860 s
DURATION = 60.0  # s
SPC = 10         # saves per chunk: 90 saves -> 9 chunks, the window in chunk 3 (1800 s, 2400 s]


def _scenario_file(folder: Path) -> Path:
    path = folder / "short_window.toml"
    path.write_text(f'extends = "{(REPO / "scenarios" / "demo_window.toml").as_posix()}"\n'
                    'name = "short_window"\n[solver]\nhorizon_h = 1.5\n'
                    f'[[flexible_window]]\nstart = {T_W}\nduration = {DURATION}\n')
    return path


def _run(path, out, **kw):
    kw.setdefault("progress", False)
    kw.setdefault("summary", False)
    kw.setdefault("plots", False)
    return runner.run_scenario(path, out, saves_per_chunk=SPC, **kw)


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    root = tmp_path_factory.mktemp("windows")
    path = _scenario_file(root)
    out = root / "full"
    result = _run(path, out, rrd=out / "run.rrd")
    return path, out, result


@pytest.fixture(scope="module")
def window(setup):
    return load_window(setup[1] / "windows" / "window_0.nc")


def test_window_file_is_written_and_ok(window):
    """windows/window_0.nc holds the 60 s flexible run starting at the window start."""
    assert window.attrs["status"] == "ok"
    t = window["time"].values
    assert_allclose([t[0], t[-1]], [T_W, T_W + DURATION], rtol=1e-12)  # times shifted, whole steps


def test_window_conserves_angular_momentum(window):
    """Torque-free: H_N stays within the flexible model's stated momentum tolerance."""
    H = window["H_N"].values
    drift = np.max(np.linalg.norm(H - H[0], axis=1)) / np.linalg.norm(H[0])
    assert drift <= window.attrs["momentum_tolerance"]  # the flexible layer's own pass criterion (1e-4)
    assert_allclose(drift, window.attrs["momentum_drift"], rtol=1e-12)  # reported figure is the measured one


def test_window_ledger_closes(window):
    """E(0) − E(t) = E_diss(t) + E_visc(t) within the stated ledger tolerance, with real dissipation."""
    E0 = window["energy"].values[0]
    led = np.abs(window["ledger"].values)
    assert np.max(led) <= window.attrs["ledger_tolerance"] * E0  # the flexible layer's pass criterion (1e-5)
    assert window["E_diss"].values[-1] > 10.0 * np.max(led)  # precondition: the hinge really yields


def _sink_rhs(t, y, I_B, law):
    """Euler + kinematics + the energy sink (T lowered at fixed H_N) with the scenario law's P_d (plain numpy)."""
    omega, q = y[:3], y[3:7]
    H_B = I_B * omega
    H2 = H_B @ H_B
    P = float(law.power(omega, I_B))
    denom = (omega @ omega) * H2 - (H_B @ omega) ** 2
    tau = -(P / denom) * (omega * H2 - H_B * (H_B @ omega))
    delta = np.cross(tau, H_B) / H2
    return np.concatenate([(np.cross(H_B, omega) + tau) / I_B, _quat_rate(q, omega + delta)])


def test_window_starts_from_the_long_horizon_state(setup, window):
    """The handed-over state is the long-horizon state at t_w (independent scipy integration to t_w)."""
    from scipy.integrate import solve_ivp

    path, _, result = setup
    sc = load_scenario(path)
    ds = result.dataset
    i = int(np.searchsorted(ds["time"].values, 1800.0))
    assert ds["time"].values[i] == 1800.0 and ds["regime"].values[i] == 1  # precondition: LAM, t_w off-grid
    y0 = np.concatenate([ds["omega_BN_B"].values[i], ds["q_BN"].values[i]])
    sol = solve_ivp(_sink_rhs, (1800.0, T_W), y0, method="DOP853", rtol=1e-12, atol=1e-14,
                    args=(sc.I_B, assembly.dissipation_law(sc)))
    # 30 s (half a spin period) at the project's rtol 1e-9 against DOP853 at 1e-12: 1e-8 covers
    # the accumulated local errors of both
    assert_allclose(window.attrs["omega_BN_B_long"], sol.y[:3, -1], rtol=1e-8, atol=1e-10)
    assert_allclose(window.attrs["q_BN_long"], sol.y[3:, -1] / np.linalg.norm(sol.y[3:, -1]), atol=1e-8)


def test_window_uses_the_same_principal_frame(window):
    """Flexible ω_B(0), q_BN(0) are the long-horizon ones; H_N and I_d agree up to the deformation."""
    omega_long = window.attrs["omega_BN_B_long"]
    I_B = window.attrs["I_B"]
    # handed over unchanged through dcm_BS and back: round-off only
    assert_allclose(window["omega_BN_B"].values[0], omega_long, rtol=1e-12, atol=1e-15)
    q0, q_long = window["q_BN"].values[0], window.attrs["q_BN_long"]
    # same rotation: q and -q are one attitude (the flexible layer returns w >= 0)
    assert_allclose(q0 * np.sign(q0 @ q_long), q_long, atol=1e-12)
    H_flex = window["H_N"].values[0]
    H_long = window.attrs["H_N_long"]
    phi = np.max(np.abs(window["hinge_angle"].values[0]))  # quasi-static hinge angles at t_w
    assert 0 < phi < 1e-3  # precondition: small deflection, where the first-order bound holds
    # H from the deformed point cloud vs I_B ω: a panel turned by φ changes the inertia tensor by at
    # most 2φ I_panel ≤ 2φ I_max, and its deflection rate (~φ ω) adds ~φ I_panel ω: 3φ |H| in all
    assert_allclose(H_flex, H_long, atol=3.0 * phi * np.linalg.norm(H_long))
    Id_long = (I_B * omega_long) @ (I_B * omega_long) / (omega_long @ (I_B * omega_long))
    assert_allclose(np.linalg.norm(H_flex), np.linalg.norm(H_long), rtol=3.0 * phi)  # same bound
    assert_allclose(window["I_d"].values[0], Id_long, rtol=3.0 * phi)  # same bound


def test_long_horizon_run_is_unchanged_by_the_window(setup, tmp_path):
    """A window is a diagnostic zoom: the long-horizon series equal a run without it, bit for bit."""
    path, _, result = setup
    plain = tmp_path / "plain.toml"
    plain.write_text(f'extends = "{(REPO / "scenarios" / "demo_window.toml").as_posix()}"\n'
                     'name = "short_window"\nflexible_window = []\n[solver]\nhorizon_h = 1.5\n')
    without = _run(plain, tmp_path / "plain").dataset
    assert "flexible_windows" not in without.attrs  # precondition: really no window
    mine = result.dataset[list(without.data_vars)]
    xr.testing.assert_identical(mine.drop_attrs(), without.drop_attrs())  # exact: same integration


def test_result_nc_round_trips_the_window(setup, window):
    """result.nc carries the window (embedded), equal to windows/window_0.nc after a reload."""
    _, out, _ = setup
    back = extract_windows(Result.load(out / "result.nc").dataset)
    assert len(back) == 1
    xr.testing.assert_identical(back[0].drop_attrs(), window.drop_attrs())
    for key in ("status", "momentum_drift", "ledger_drift", "display_deformation_scale"):
        assert back[0].attrs[key] == window.attrs[key], key
    assert_allclose(back[0].attrs["H_N_long"], window.attrs["H_N_long"], rtol=0)


def test_summary_reports_the_window(setup):
    """The run summary has one line per window with its invariants."""
    text = runner.summary_text(setup[2])
    line = [ln for ln in text.splitlines() if "flexible window 0" in ln]
    assert len(line) == 1 and "status ok" in line[0] and "ledger" in line[0] and "ΔH_N" in line[0]
    info = json.loads(setup[2].dataset.attrs["flexible_windows"])[0]
    assert info["momentum_drift"] < 1e-4 and info["E_diss"] > 0  # the numbers the line prints


def test_display_scale_shows_the_max_deflection_at_the_stated_fraction(window):
    """Exaggerated deflection = DISPLAY_FRACTION × the panel size at its largest."""
    rest, nodes = window["node_rest_B"].values, window["node_B"].values
    defl = np.max(np.linalg.norm(nodes - rest[None], axis=2))
    size = np.ptp(rest, axis=0).max()  # one appendage here
    assert defl > 0  # precondition: the panel deflects
    assert_allclose(window.attrs["display_deformation_scale"] * defl, DISPLAY_FRACTION * size, rtol=1e-12)


def _window_rows(path):
    stream = RrdReader(path).stream().filter(content="/window/sat/appendages", is_static=False,
                                             components="LineStrips3D:strips")
    tbl = pa.Table.from_batches([c.to_record_batch().select(["sim_time", "LineStrips3D:strips"])
                                 for c in stream])
    return tbl.sort_by("sim_time")


def _check_rrd(path, window):
    tbl = _window_rows(path)
    assert tbl.num_rows == window.sizes["time"]  # every window sample, below the frame budget
    t = np.array(tbl.column("sim_time").cast(pa.int64()).to_pylist()) * 1e-9
    assert_allclose([t[0], t[-1]], [T_W, T_W + DURATION], atol=1e-6)  # logged at the window's times
    strips = tbl.column("LineStrips3D:strips").to_pylist()[-1]
    assert len(strips) == window.sizes["element"]
    rest, nodes = window["node_rest_B"].values, window["node_B"].values[-1]
    e0 = window["elements"].values[0]
    shown = rest[e0] + window.attrs["display_deformation_scale"] * (nodes[e0] - rest[e0])
    assert_allclose(np.array(strips[0]), shown, atol=1e-6)  # float32 storage, metre-sized values


def test_rrd_of_the_run_has_the_deformed_appendages(setup, window):
    """The live .rrd has /window/sat/appendages at the window times, deformation exaggerated."""
    _check_rrd(setup[1] / "run.rrd", window)


def test_replaying_result_nc_streams_the_window(setup, window, tmp_path):
    """`spinevo stream RESULT.nc` (stream_result on the reloaded dataset) replays the window too."""
    path = tmp_path / "replay.rrd"
    stream_result(Result.load(setup[1] / "result.nc").to_dataset(), rrd=path, max_frames=300)
    _check_rrd(path, window)
    bps = RrdReader(path).blueprints()
    chunks = RrdReader(path).stream(store=bps[0]).filter(components=["ViewBlueprint:class_identifier"])
    kinds = [v for c in chunks for row in c.to_record_batch().column("ViewBlueprint:class_identifier").to_pylist()
             for v in (row if isinstance(row, list) else [row])]
    assert kinds.count("3D") == 2  # the satellite and the flexible-window view


def test_resume_across_a_window_equals_an_uninterrupted_run(setup, tmp_path):
    """Interrupt after the window's chunk is checkpointed, resume: result, window file and the
    resumed session's .rrd (window replayed) as in an uninterrupted run."""
    path, full_out, _ = setup
    out = tmp_path / "cut"

    def hook(p: ChunkProgress):
        if p.chunk == 4:  # after chunk 3 (the window's) and chunk 4 are checkpointed
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        _run(path, out, progress=hook)
    resumed = _run(path, out, resume=True, rrd=out / "resumed.rrd")
    full = Result.load(full_out / "result.nc")
    xr.testing.assert_identical(resumed.to_dataset(), full.to_dataset())  # bit-for-bit
    xr.testing.assert_identical(load_window(out / "windows" / "window_0.nc"),
                                load_window(full_out / "windows" / "window_0.nc"))
    # the resumed session's recording replays the window finished before the interrupt
    _check_rrd(out / "resumed.rrd", load_window(full_out / "windows" / "window_0.nc"))


def test_interrupt_inside_the_window_chunk_reruns_the_window(setup, tmp_path, monkeypatch):
    """A crash while the window runs leaves no checkpoint for its chunk; resume re-runs it."""
    path, full_out, _ = setup
    out = tmp_path / "crash"
    real = runner._run_one_window

    def boom(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(runner, "_run_one_window", boom)
    with pytest.raises(KeyboardInterrupt):
        _run(path, out)
    ck = json.loads((out / "checkpoint.json").read_text())
    assert ck["chunks_done"] == 3  # chunks 0-2 done, chunk 3 (the window's) not checkpointed
    monkeypatch.setattr(runner, "_run_one_window", real)
    resumed = _run(path, out, resume=True)
    xr.testing.assert_identical(resumed.to_dataset(), Result.load(full_out / "result.nc").to_dataset())


def test_rigid_satellite_with_a_window_is_a_scenario_error(tmp_path):
    """The scenario layer refuses [[flexible_window]] for model = 'rigid', naming the key."""
    path = tmp_path / "rigid_window.toml"
    path.write_text(f'extends = "{(REPO / "scenarios" / "demo.toml").as_posix()}"\n'
                    '[[flexible_window]]\nstart_h = 1.0\nduration_min = 1.0\n')
    with pytest.raises(ScenarioError, match=r"flexible_window.*rigid"):
        load_scenario(path)


def _never(*args, **kwargs):
    raise AssertionError("the integrator ran")


def test_runner_refuses_windows_without_a_structure_before_integrating(tmp_path):
    """A scenario object with windows but no structure: a SpinevoError, the integrator never called."""
    from spinevo.scenario import FlexibleWindow

    rigid_with_window = FakeScenario(flexible_windows=(FlexibleWindow(100.0, 10.0),))  # structure() is None
    with pytest.raises(SpinevoError, match="no structural model"):
        runner.run_scenario(rigid_with_window, tmp_path, integrate=_never, progress=False, summary=False,
                            plots=False)


def test_inertia_override_with_windows_is_refused(tmp_path):
    """Windows need the structure's own inertias: an inherited satellite.inertia is a clear error."""
    path = tmp_path / "override.toml"
    path.write_text(f'extends = "{(REPO / "scenarios" / "demo_window.toml").as_posix()}"\n'
                    '[satellite]\ninertia = [100.0, 150.0, 200.0]\n')
    with pytest.raises(SpinevoError, match="principal moments"):
        runner.run_scenario(path, tmp_path / "o", integrate=_never, progress=False, summary=False, plots=False)


def test_window_stream_keeps_the_frame_budget_and_logs_the_scale(setup, window, tmp_path):
    """With max_frames below the window's samples, the window is decimated to the budget; the
    exaggeration factor is logged beside it."""
    path = tmp_path / "budget.rrd"
    stream_result(Result.load(setup[1] / "result.nc").to_dataset(), rrd=path, max_frames=50)
    assert window.sizes["time"] > 50  # precondition: decimation is needed
    assert _window_rows(path).num_rows == 50
    stream = RrdReader(path).stream().filter(content="/window/deformation_scale", is_static=False,
                                             components="Scalars:scalars")
    values = [v[0] for c in stream for v in c.to_record_batch().column("Scalars:scalars").to_pylist()]
    assert len(values) == 50
    assert_allclose(values, window.attrs["display_deformation_scale"], rtol=1e-12)  # logged as float64

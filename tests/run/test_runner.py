"""The chunked runner: files written, invariants across chunk boundaries, interrupt + resume, CLI.

Most tests drive :func:`spinevo.run.runner.run_scenario` with the independent scipy integrator and
the fake scenario of ``conftest.py`` (passed as ``integrate``), so the runner's bookkeeping is
checked on its own; the end-to-end tests use the shipped demo scenario and the
project's integrator.
"""

from __future__ import annotations

import io
import shutil
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from numpy.testing import assert_allclose
from conftest import FakeScenario, synthetic_evolve

import spinevo.run.runner as runner
from spinevo.run import assembly
from spinevo.errors import SpinevoError
from spinevo.result import Result
from spinevo.run.progress import ChunkProgress, ProgressPrinter

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def synthetic():
    return FakeScenario()


def _run(sc, out, **kw):
    kw.setdefault("progress", False)
    kw.setdefault("summary", False)
    kw.setdefault("saves_per_chunk", 8)
    kw.setdefault("plots", False)  # figures are checked once, on the module-wide full run
    if not isinstance(sc, (str, Path)):
        kw.setdefault("integrate", synthetic_evolve)  # the fake scenario runs on the fake integrator
    return runner.run_scenario(sc, out, **kw)


@pytest.fixture(scope="module")
def full_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("full")
    return _run(FakeScenario(), out, plots=True), out


def test_chunk_slices_cover_every_save_once():
    """Chunks share their boundary index and together cover 0..n-1 without gaps."""
    sl = runner.chunk_slices(41, 7)
    assert sl[0][0] == 0 and sl[-1][1] == 40
    assert all(b0 == a1 for (_, a1), (b0, _) in zip(sl[:-1], sl[1:]))
    assert all(0 < b - a <= 7 for a, b in sl)


def test_run_writes_netcdf_with_units_and_attributes(full_run):
    """result.nc reloads with every save time, CF units and the scenario provenance."""
    result, out = full_run
    back = Result.load(out / "result.nc")
    ds = back.dataset
    assert_allclose(ds["time"].values, assembly.save_times(FakeScenario()), rtol=0)  # exactly the save times
    units = {"q_BN": "1", "omega_BN_B": "rad s-1", "H_N": "N m s", "T": "J", "I_d": "kg m2",
             "nutation_angle": "rad", "P_d": "W", "E_diss": "J", "period_omega": "s",
             "period_precession": "s", "E_over_E0": "1"}
    for name, unit in units.items():
        assert ds[name].attrs["units"] == unit, name
    assert back.status == "ok"
    assert back.provenance["scenario_digest"] == FakeScenario().digest
    assert back.provenance["n_chunks"] == 5
    assert "created_utc" in back.provenance  # from the side file


def test_run_writes_standard_pngs(full_run):
    """Five PNG figures are written into plots/."""
    _, out = full_run
    pngs = sorted((out / "plots").glob("*.png"))
    assert [p.stem for p in pngs] == sorted(
        ["inertia_nutation", "periods", "dissipated_power", "polhode", "energy_ledger"])
    assert all(p.read_bytes()[:8] == PNG_MAGIC for p in pngs)


def test_angular_momentum_is_constant_across_chunks(full_run):
    """Internal dissipation leaves H_N fixed, also across chunk restarts."""
    ds = full_run[0].dataset
    H = ds["H_N"].values
    # integrator rtol 1e-10 per step, ~10^3 steps: 1e-8 relative is a generous accumulation bound
    assert_allclose(H, np.broadcast_to(H[0], H.shape), atol=1e-8 * np.linalg.norm(H[0]))


def test_ledger_closes_across_chunks(full_run):
    """T(0) − T(t) = E_diss(t): the runner carries E_diss over chunk boundaries."""
    ds = full_run[0].dataset
    T = ds["T"].values
    # same accumulation bound as above, relative to T(0)
    assert_allclose(T[0] - T, ds["E_diss"].values, atol=1e-8 * T[0])
    assert T[0] - T[-1] > 0.1 * T[0]  # precondition: substantial dissipation happened


@pytest.fixture(scope="module")
def interrupted(tmp_path_factory):
    """A run stopped by KeyboardInterrupt raised from the progress hook after chunk 2 of 5."""
    out = tmp_path_factory.mktemp("cut")

    def hook(p: ChunkProgress):
        if p.chunk == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        _run(FakeScenario(), out, progress=hook)
    return out


def test_interrupted_run_leaves_partial_result_and_checkpoint(interrupted):
    """After the interrupt: result.nc with status 'interrupted' up to chunk 2's end, and a checkpoint."""
    part = Result.load(interrupted / "result.nc")
    assert part.status == "interrupted"
    assert part.dataset.sizes["time"] == 3 * 8 + 1
    ck = runner.Checkpoint.load(interrupted / "checkpoint.json")
    assert ck.chunks_done == 3
    assert ck.t == part.dataset["time"].values[-1]


def test_resume_equals_uninterrupted_run(synthetic, full_run, interrupted, tmp_path):
    """Interrupt after chunk 2 of 5, resume: the result file is byte-identical to the uninterrupted one.

    Exact equality holds because both runs restart the integrator at the same chunk boundaries
    from the same float64 state (the checkpoint's JSON floats round-trip exactly).
    """
    _, full_out = full_run
    out = tmp_path / "resumed"
    shutil.copytree(interrupted, out)
    resumed = _run(synthetic, out, resume=True)
    assert resumed.status == "ok"
    xr.testing.assert_identical(resumed.dataset, Result.load(full_out / "result.nc").dataset)
    assert (out / "result.nc").read_bytes() == (full_out / "result.nc").read_bytes()


def test_rerun_writes_identical_file(synthetic, full_run, tmp_path):
    """Running the same scenario again gives a byte-identical result.nc."""
    _, full_out = full_run
    _run(synthetic, tmp_path / "again")
    assert (tmp_path / "again" / "result.nc").read_bytes() == (full_out / "result.nc").read_bytes()


def test_resume_refuses_a_changed_scenario(synthetic, tmp_path):
    """A checkpoint written for another digest is refused with a message naming both digests."""
    out = tmp_path / "x"

    def hook(p):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        _run(synthetic, out, progress=hook)
    changed = FakeScenario(digest="f" * 64, kappa=0.4)
    with pytest.raises(SpinevoError, match="scenario digest 0000000000000000.*ffffffffffffffff"):
        _run(changed, out, resume=True)


def test_resume_without_checkpoint_is_a_clear_error(synthetic, tmp_path):
    with pytest.raises(SpinevoError, match="no checkpoint"):
        _run(synthetic, tmp_path / "empty", resume=True)


def test_summary_reports_relaxation_and_invariants(full_run):
    """The summary finds the first time I_d ≥ 0.99 I_max and reports tiny invariant errors."""
    result, _ = full_run
    s = runner.run_summary(result.dataset)
    ds = result.dataset
    ratio = ds["I_d"].values / 1000.0
    k = int(np.argmax(ratio >= 0.99))
    assert ratio[k] >= 0.99 and ratio[k - 1] < 0.99  # precondition: relaxation happens inside the run
    assert s["t_relax"] == ds["time"].values[k]
    assert s["H_N_rel_error"] < 1e-8  # same bound as the H_N test
    assert s["regime"] == "SAM"
    text = runner.summary_text(result)
    assert "time to relax to I_d = 0.99 I_max" in text and "|ΔH_N|/|H|" in text


def test_progress_bar_on_a_terminal_shows_time_eta_and_regime():
    buf = io.StringIO()
    ProgressPrinter(buf, tty=True)(ChunkProgress(4, 10, 6.0e7, 1.2e8, "SAM", 0.97, 10.0))
    line = buf.getvalue()
    assert line.startswith("\r[") and "50.0 %" in line and "SAM" in line
    assert "ETA 00:10" in line  # 10 s for the first half → 10 s for the second
    assert "yr" in line


def test_progress_without_terminal_writes_plain_lines():
    buf = io.StringIO()
    printer = ProgressPrinter(buf, tty=False)
    for k in range(10):
        printer(ChunkProgress(k, 10, (k + 1) * 10.0, 100.0, "LAM", 0.8, 1.0 + k))
    lines = buf.getvalue().splitlines()
    assert "\r" not in buf.getvalue()
    assert len(lines) == 10 and all(ln.startswith("spinevo run:") for ln in lines)


# --- end to end: shipped demo scenario, project integrator, CLI ---------------------------------

DEMO = REPO / "scenarios" / "demo.toml"


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    from spinevo.cli import main

    out = tmp_path_factory.mktemp("demo")
    code = main(["run", str(DEMO), "-o", str(out)])
    return code, out


def test_cli_run_demo_writes_result_and_plots(demo_run):
    """`spinevo run scenarios/demo.toml -o OUT` exits 0 with result.nc, checkpoint and five PNGs."""
    code, out = demo_run
    assert code == 0
    assert (out / "result.nc").is_file() and (out / "checkpoint.json").is_file()
    assert len(list((out / "plots").glob("*.png"))) == 5


def test_demo_result_variables_units_and_provenance(demo_run):
    """On reload: every time series with its CF units, the scenario digest and package versions."""
    from spinevo.scenario import load_scenario

    _, out = demo_run
    back = Result.load(out / "result.nc")
    sc = load_scenario(DEMO)
    ds = back.dataset
    assert back.status == "ok"
    assert_allclose(ds["time"].values, assembly.save_times(sc), rtol=0)  # exactly the scenario's save times
    assert ds["q_BN"].dims == ("time", "quat") and list(ds["quat"].values) == ["w", "x", "y", "z"]
    assert ds["omega_BN_B"].attrs["units"] == "rad s-1" and ds["P_d"].attrs["units"] == "W"
    assert back.provenance["scenario_digest"] == sc.digest
    assert back.provenance["scenario_name"] == "demo"
    assert back.provenance["solver_settings"]["method"] == "full"
    assert back.provenance["spinevo_version"] and back.provenance["exudyn_version"]


def test_demo_invariants_hold(demo_run):
    """H_N constant and T(0) − T = E_diss within n_rotations × rtol, and the demo relaxes.

    An rtol-controlled integration loses at most about rtol of an invariant per rotation, so
    n_rotations · rtol bounds the global drift (the demo makes ~300 rotations at rtol 1e-9).
    """
    _, out = demo_run
    back = Result.load(out / "result.nc")
    s = runner.run_summary(back.dataset)
    bound = back.provenance["solver_stats"]["n_rotations"] * back.provenance["solver_settings"]["rtol"]
    assert s["H_N_rel_error"] < bound
    assert s["ledger_rel_error"] < bound
    assert np.isfinite(s["t_relax"]) and s["regime"] == "SAM"  # the demo's point: LAM → SAM → relaxed


def test_cli_stream_replays_a_result_into_an_rrd(demo_run, tmp_path):
    from rerun.chunk import RrdReader

    from spinevo.cli import main

    _, out = demo_run
    rrd = tmp_path / "demo.rrd"
    assert main(["stream", str(out / "result.nc"), "--rrd", str(rrd), "--max-frames", "100"]) == 0
    assert "/world/sat" in RrdReader(rrd).store().summary()


def test_cli_run_missing_scenario_is_a_clear_error(capsys, tmp_path):
    from spinevo.cli import main

    assert main(["run", str(tmp_path / "nope.toml"), "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "nope.toml" in err and "Traceback" not in err


@pytest.mark.slow
def test_demo_resume_equals_uninterrupted_run(demo_run, tmp_path):
    """With the project's compiled integrator too, interrupt + resume gives a byte-identical file."""
    _, full_out = demo_run
    out = tmp_path / "demo_cut"

    def hook(p):
        if p.chunk == 10:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        runner.run_scenario(DEMO, out, progress=hook, summary=False, plots=False)
    runner.run_scenario(DEMO, out, resume=True, progress=False, summary=False, plots=False)
    assert (out / "result.nc").read_bytes() == (full_out / "result.nc").read_bytes()


def _failing_after(n_ok: int, *, status=None):
    """An integrator that works for ``n_ok`` chunks, then raises (status None) or returns ``status``."""
    calls = {"n": 0}

    def evolve(*args, **kw):
        calls["n"] += 1
        traj = synthetic_evolve(*args, **kw)
        if calls["n"] > n_ok:
            if status is None:
                raise FloatingPointError("synthetic integrator failure")
            traj.status, traj.message = status, "step budget exhausted"
        return traj

    return evolve


def test_integrator_exception_leaves_partial_result(tmp_path):
    """An exception in chunk 2 is re-raised after a partial result (status 'error') is written."""
    with pytest.raises(FloatingPointError):
        _run(FakeScenario(), tmp_path, integrate=_failing_after(2))
    part = Result.load(tmp_path / "result.nc")
    assert part.status == "error" and "FloatingPointError" in part.message and "--resume" in part.message
    assert part.dataset.sizes["time"] == 2 * 8 + 1


def test_integrator_status_is_reported_not_raised(tmp_path):
    """A chunk returning status 'max_steps' ends the run with that status and its message."""
    res = _run(FakeScenario(), tmp_path, integrate=_failing_after(1, status="max_steps"))
    assert res.status == "max_steps" and "step budget exhausted" in res.message
    assert Result.load(tmp_path / "result.nc").status == "max_steps"


def test_chunk_files_alone_rebuild_the_partial_result(interrupted):
    """After a hard crash (no chance to stack), the chunk files still give the partial time series."""
    from spinevo.result import load_chunks

    part = Result.load(interrupted / "result.nc")
    xr.testing.assert_identical(load_chunks(interrupted / "chunks").dataset, part.dataset.drop_attrs(deep=False))


def test_cli_stream_without_viewer_is_one_warning_line(demo_run, capsys):
    """`spinevo stream RESULT.nc --address A` with nothing at A: exit 0, one plain warning line."""
    import socket

    from spinevo.cli import main

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    _, out = demo_run
    assert main(["stream", str(out / "result.nc"), "--address", f"rerun+http://127.0.0.1:{port}/proxy"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("spinevo: warning: no Rerun viewer listening")


def test_bouc_wen_table_build_is_announced_before_it_starts(monkeypatch, tmp_path, capsys):
    """A 'building Bouc–Wen dissipation table' line reaches stderr before the table is built."""
    import sys

    from spinevo.dissipation.laws import ViscousNutationLaw

    def table(scn, *, progress=None):
        print("<table build>", file=sys.stderr)
        return ViscousNutationLaw(scn.kappa)

    monkeypatch.setattr(assembly, "bouc_wen_law", table)
    _run(FakeScenario(law="bouc_wen"), tmp_path, progress=lambda p: None)
    err = capsys.readouterr().err
    assert "building Bouc–Wen dissipation table (cached)" in err
    assert err.index("building Bouc–Wen") < err.index("<table build>")


def test_progress_is_reported_inside_a_long_chunk(tmp_path):
    """A chunk of ~1 M compiled steps (spin period 60 ms, 4 h of the demo in two chunks; ~2 s of wall
    each at the full integrator's ~5e4 rotations per second, 2 h chunks took < 1 s) reports its
    progress while it runs (about once a second of wall time), not only when it ends: at least one
    within-chunk update lies strictly inside a chunk's time span."""
    sc = tmp_path / "fast.toml"
    sc.write_text(f'extends = "{DEMO.as_posix()}"\n[initial]\nspin_period_min = 1e-3\n'
                  "[solver]\nhorizon_h = 4.0\nsave_every_min = 120.0\n[output]\nplots = false\n")
    seen = []
    runner.run_scenario(sc, tmp_path / "out", progress=seen.append, summary=False)
    inside = [p for p in seen if p.within_chunk]
    done = [p for p in seen if not p.within_chunk]
    assert [p.chunk for p in done] == [0, 1]
    assert inside, "no progress update inside a chunk"
    for p in inside:
        assert 7200.0 * p.chunk < p.t < 7200.0 * (p.chunk + 1)

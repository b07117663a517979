"""Sweeps on a real local Dask cluster: every case runs once, a rerun skips finished cases, an
interrupted sweep resumes to the same stacked dataset, a killed worker loses no finished case,
and a failing case is recorded while the others continue.

Cases are the demo tumbler over one simulated hour (about a second each once the integrator is
compiled and cached), so the whole module stays well under a minute of work on 2 cores.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from spinevo.run.runner import run_scenario
from spinevo.scenario import load_scenario
from spinevo.sweep import load_grid, run_sweep
from spinevo.sweep.engine import case_folder, read_case

DEMO = Path(__file__).resolve().parents[2] / "scenarios" / "demo.toml"
GRID = ('combine = "product"\n[keys]\n"initial.nutation_deg" = [55.0, 60.0, 65.0, 70.0]\n'
        '"dissipation.relaxation_time_h" = [0.25, 0.5]\n')
ENV = {**os.environ, "PYTHONUNBUFFERED": "1"}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep_files")
    (d / "base.toml").write_text(f'extends = "{DEMO.as_posix()}"\nname = "sweep_base"\n'
                                 "[solver]\nhorizon_h = 1.0\n[output]\nplots = false\n")
    (d / "grid.toml").write_text(GRID)
    return d / "base.toml", d / "grid.toml"


@pytest.fixture(scope="module")
def client(dask_client):
    return dask_client


@pytest.fixture(scope="module")
def reference(files, client, tmp_path_factory):
    """One uninterrupted sweep of the 8 cases."""
    base, grid = files
    out = tmp_path_factory.mktemp("reference") / "sweep"
    res = run_sweep(base, grid, out, client=client, progress=False)
    return out, res


def test_every_case_runs_and_matches_a_serial_run(files, reference, tmp_path):
    out, res = reference
    assert res.ran == tuple(range(8)) and res.skipped == () and res.failed == ()
    ds = res.dataset
    assert ds["t_relax"].shape == (4, 2) and (ds["case_status"].values == "finished").all()
    assert (ds["run_status"].values == "ok").all()
    xr.testing.assert_identical(ds, xr.load_dataset(out / "sweep.nc"))
    # one case, run serially in this process through the ordinary runner: the same numbers
    # (the same deterministic integration, so equal to round-off of the summary arithmetic)
    grid = load_grid(base_of(files), files[1])
    c = grid.cases[5]
    serial = run_scenario(grid.scenario(c), tmp_path / "serial", progress=False, plots=False, summary=False)
    from spinevo.run.summary import run_summary

    s = run_summary(serial.dataset)
    for name in ("I_d_ratio", "spin_period", "nutation_deg"):
        assert ds[name].values[c.index] == pytest.approx(s[name], rel=1e-12), name
    np.testing.assert_array_equal(ds["I_d_ratio_t"].values[c.index],
                                  serial.dataset["I_d"].values / serial.dataset["I_B"].values.max())
    np.testing.assert_array_equal(ds["omega_norm_t"].values[c.index],
                                  np.linalg.norm(serial.dataset["omega_BN_B"].values, axis=1))
    # the stack reads the series straight from the HDF5 file; a netCDF-3 file goes through Result.load
    from spinevo.sweep.stack import _case_series

    nc3 = serial.save(tmp_path / "netcdf3.nc", chunk=True)
    for a, b in zip(_case_series(case_folder(out, c) / "result.nc"), _case_series(nc3)):
        np.testing.assert_array_equal(a, b)


def test_faster_dissipation_relaxes_further(reference):
    """Physics across cases: at each start, the shorter relaxation time ends nearer the major axis."""
    ds = reference[1].dataset
    fast = ds["I_d_ratio"].isel({"dissipation.relaxation_time_h": 0}).values
    slow = ds["I_d_ratio"].isel({"dissipation.relaxation_time_h": 1}).values
    assert np.all(fast > slow), (fast, slow)


def test_a_rerun_skips_finished_cases(files, reference, client):
    out, res = reference
    cases = load_grid(base_of(files), files[1]).cases
    before = {c.number: (case_folder(out, c) / "case.json").read_bytes() for c in cases}
    again = run_sweep(files[0], files[1], out, client=client, progress=False)
    assert again.ran == () and again.skipped == tuple(range(8))
    xr.testing.assert_identical(again.dataset, res.dataset)
    assert all((case_folder(out, cases[n]) / "case.json").read_bytes() == b for n, b in before.items())


def test_plot_is_written(reference):
    out = reference[0]
    png = out / "plots" / "t_relax.png"
    assert png.is_file() and png.stat().st_size > 10_000  # a rendered map, not an empty canvas


def test_a_failing_case_is_recorded_and_the_others_finish(files, client, tmp_path):
    """Case 1's full-method horizon is refused by the cost estimate at run time (not by the grid
    check): it is recorded as failed with the runner's message; case 0 finishes."""
    grid = tmp_path / "grid.toml"
    grid.write_text('combine = "zip"\n[keys]\n"solver.horizon_h" = [0.5, 1.0e9]\n'
                    '"solver.save_every_min" = [1.0, 1.0e7]\n')
    res = run_sweep(files[0], grid, tmp_path / "sweep", client=client, progress=False)
    assert res.failed == (1,)
    ds = res.dataset
    assert list(ds["case_status"].values) == ["finished", "failed"]
    assert np.isfinite(ds["I_d_ratio"].values[0]) and np.isnan(ds["I_d_ratio"].values[1])
    rec = read_case(tmp_path / "sweep", load_grid(base_of(files), grid).cases[1])
    assert rec["status"] == "failed" and "the full method would need" in rec["message"], rec["message"]


def test_a_killed_worker_loses_no_finished_case(files, reference, client, tmp_path):
    """SIGKILL one worker once the first case has finished: the nanny restarts it, Dask reruns the
    case that was on it, the finished case's record is untouched, and the stack is the same."""
    out = tmp_path / "sweep"
    box = {}
    th = threading.Thread(target=lambda: box.update(res=run_sweep(files[0], files[1], out, client=client,
                                                                  progress=False)))
    th.start()
    deadline = time.time() + 240
    while time.time() < deadline and not list(out.glob("cases/*/case.json")):
        time.sleep(0.05)
    first = list(out.glob("cases/*/case.json"))
    assert first, "no case finished within 240 s"
    kept = {p: p.read_bytes() for p in first}
    pids = client.run(os.getpid)
    victim = sorted(pids.values())[0]
    os.kill(victim, signal.SIGKILL)
    th.join(timeout=300)
    assert not th.is_alive()
    res = box["res"]
    assert res.failed == () and len(res.ran) == 8
    assert all(p.read_bytes() == b for p, b in kept.items())
    xr.testing.assert_identical(res.dataset, reference[1].dataset)


def test_cli_sweep_interrupted_resumes_to_the_same_dataset(files, reference, tmp_path):
    """`spinevo sweep` interrupted (SIGINT to its process group, as Ctrl-C in a terminal) after
    two cases, then run again: exit 130 with a message, then 0, and sweep.nc identical to the
    uninterrupted sweep's."""
    out = tmp_path / "sweep"
    cmd = [sys.executable, "-m", "spinevo.cli", "sweep", str(files[0]), str(files[1]), "-o", str(out),
           "--workers", "2"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV,
                            start_new_session=True)
    deadline = time.time() + 240
    while time.time() < deadline and len(list(out.glob("cases/*/case.json"))) < 2 and proc.poll() is None:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    n_before = len(list(out.glob("cases/*/case.json")))
    if proc.returncode == 0:  # every case had finished before the signal landed: nothing to resume
        pytest.skip("the sweep finished before the interrupt landed")
    assert proc.returncode == 130, err[-2000:]
    assert "interrupted" in err and "continue with the same command" in err and "Traceback" not in err
    assert 2 <= n_before < 8
    done = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert f"({8 - n_before} run now, {n_before} already done)" in done.stdout or \
        "already done" in done.stdout, done.stdout
    xr.testing.assert_identical(xr.load_dataset(out / "sweep.nc"), reference[1].dataset)
    manifest = json.loads((out / "sweep.json").read_text())
    assert len(manifest["cases"]) == 8


def test_cli_refuses_a_bad_grid_before_running(files, tmp_path):
    grid = tmp_path / "bad.toml"
    grid.write_text('[keys]\n"initial.nutation_deg" = [60.0, 200.0]\n')
    r = subprocess.run([sys.executable, "-m", "spinevo.cli", "sweep", str(files[0]), str(grid), "-o",
                        str(tmp_path / "s")], capture_output=True, text=True, env=ENV, timeout=120)
    assert r.returncode == 2 and "case 1" in r.stderr and "initial.nutation_deg" in r.stderr, r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "s").exists()


def base_of(files):
    return load_scenario(files[0])


def _profiling(dask_worker) -> tuple:
    import dask

    return (dask.config.get("distributed.worker.profile.enabled"),
            sorted(k for k in dask_worker.periodic_callbacks if k.startswith("profile")))


def test_local_workers_run_without_the_statistical_profiler(client):
    """spinevo's local cluster hands WORKER_CONFIG to its worker processes: no profiler thread takes
    the GIL from a case or a table node (it cost the table nodes ~15 % CPU in a worker)."""
    info = client.run(_profiling)
    assert len(info) == 2 and all(v == (False, []) for v in info.values()), info


def _housekeeping(dask_worker) -> dict:
    return {k: dask_worker.periodic_callbacks[k].callback_time for k in ("tick", "monitor", "memory_monitor")}


def test_local_cluster_housekeeping_runs_at_the_slower_intervals(client):
    """The local cluster's workers and its scheduler (in this process) run Dask's event-loop tick,
    system monitor and memory monitor at WORKER_CONFIG's intervals (500 ms, 5 s, 1 s, in ms here),
    not the defaults (20 ms, 500 ms, 100 ms) that cost ~7 % of a core on an idle 2-worker cluster."""
    info = client.run(_housekeeping)
    assert len(info) == 2 and all(v == {"tick": 500, "monitor": 5000, "memory_monitor": 1000}
                                  for v in info.values()), info
    sched = client.run_on_scheduler(lambda dask_scheduler: {k: dask_scheduler.periodic_callbacks[k].callback_time
                                                            for k in ("tick", "monitor")})
    assert sched == {"tick": 500, "monitor": 5000}, sched

"""`spinevo run` as a user drives it: Ctrl-C, kill -9, a folder with another run, bad paths and addresses.

Each test reproduces a failure found on the CLI (issue 9) against a real process: signals go
to the process group of a ``python -m spinevo.cli run`` subprocess, as a terminal sends them.
The run is the shipped demo at a tighter tolerance and without plots (~5 s of integration in
20 chunks on this machine), so a random moment falls inside startup, integration or writing.
"""

from __future__ import annotations

import json
import os
import random
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from spinevo.cli import build_parser, main
from spinevo.result import Result
from spinevo.run.runner import Checkpoint

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / "scenarios" / "demo.toml"
ENV = {**os.environ, "PYTHONUNBUFFERED": "1", "MPLBACKEND": "Agg"}

#: An interrupt must end the run within this many seconds (issue: "within a second or two"); the
#: compiled loop yields every ~0.1 s and the partial result takes ~0.3 s to write, so 3 s leaves
#: room for the second core being busy with a parallel trial.
STOP_WITHIN_S = 3.0


def _scenario(folder: Path, name: str = "cut", **extra) -> Path:
    path = folder / f"{name}.toml"
    solver = "\n".join(f"{k} = {v}" for k, v in extra.items())
    path.write_text(f'extends = "{DEMO.as_posix()}"\nname = "{name}"\n'
                    f"[solver]\nrtol = 1e-12\n{solver}\n[output]\nplots = false\n")
    return path


def _start(scenario: Path, out: Path, *flags: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "spinevo.cli", "run", str(scenario), "-o", str(out), *flags],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV,
                            start_new_session=True)  # its own process group, like a terminal job


def _finish(proc: subprocess.Popen, timeout: float) -> tuple[int, str, str]:
    out, err = proc.communicate(timeout=timeout)
    return proc.returncode, out, err


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """One uninterrupted run: its result.nc is what every resumed run must reproduce byte for byte."""
    folder = tmp_path_factory.mktemp("reference")
    sc = _scenario(folder)
    t0 = time.perf_counter()
    code, _, err = _finish(_start(sc, folder / "out"), timeout=300)
    assert code == 0, err
    return sc, folder / "out", time.perf_counter() - t0


def _interrupt_trial(sc: Path, out: Path, delay: float, after_first_chunk: bool = False) -> dict:
    """Start a run and SIGINT its process group ``delay`` s after the start, or (``after_first_chunk``)
    ``delay`` s after its first checkpoint appears, so that half the trials land among the chunks
    however slow the start-up is on a loaded machine."""
    proc = _start(sc, out)
    if after_first_chunk:
        t_end = time.perf_counter() + 120
        while not (out / "checkpoint.json").exists() and proc.poll() is None and time.perf_counter() < t_end:
            time.sleep(0.01)
    time.sleep(delay)
    sent = time.perf_counter()
    try:
        os.killpg(proc.pid, signal.SIGINT)
    except ProcessLookupError:  # it had already finished
        pass
    try:
        code, _, err = _finish(proc, timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        return {"delay": delay, "code": None, "stop_s": float("inf"), "err": "did not stop within 60 s"}
    return {"delay": delay, "code": code, "stop_s": time.perf_counter() - sent, "err": err, "out": out}


def test_ctrl_c_at_random_moments_always_stops_and_leaves_a_valid_state(reference, tmp_path):
    """20 trials, SIGINT to the process group at a random moment of the run (seeded; half of them
    among the chunks).

    Every trial: exit 130 within STOP_WITHIN_S with no traceback, and either a checkpoint plus a
    valid result.nc (status 'interrupted', ending at the checkpoint's time) or, when nothing was
    completed yet, neither file and a message saying so. Exit 0 is accepted only when the run
    had written its final result before the signal landed (then result.nc says 'ok' and the
    message says the results are complete). Before the fix about one
    trial in four was swallowed (exit 0 after a full run) and an interrupt inside a chunk waited
    for the chunk to end.
    """
    sc, ref_out, ref_wall = reference
    rng = random.Random(20261217)
    # even trials: any moment of the run (start-up, table, chunks, writing); odd ones: a moment
    # among the chunks, 0-0.5 s after the first checkpoint (the integration lasts ~2 s, and longer
    # on a loaded machine, so these land inside it however long the start-up took)
    plan = [(rng.uniform(0.3, 0.95 * ref_wall), False) if k % 2 == 0 else (rng.uniform(0.0, 0.5), True)
            for k in range(20)]
    with ThreadPoolExecutor(max_workers=2) as pool:
        trials = list(pool.map(lambda kd: _interrupt_trial(sc, tmp_path / f"t{kd[0]}", *kd[1]), enumerate(plan)))
    mid_run = 0
    for tr in trials:
        label = f"trial with delay {tr['delay']:.2f} s"
        assert tr["code"] in (0, 130), f"{label}: exit {tr['code']}: {tr['err'][-2000:]}"
        assert "Traceback" not in tr["err"], f"{label}: {tr['err'][-2000:]}"
        out = tr["out"]
        if tr["code"] == 0:  # the signal landed after the final result was written
            assert Result.load(out / "result.nc").status == "ok", label
            assert "Traceback" not in tr["err"]
            continue
        assert tr["stop_s"] < STOP_WITHIN_S, f"{label}: stopped {tr['stop_s']:.2f} s after the signal"
        if (out / "checkpoint.json").is_file():
            ck = Checkpoint.load(out / "checkpoint.json")
            part = Result.load(out / "result.nc")
            assert part.status == "interrupted", f"{label}: {part.status}"
            assert float(part.dataset["time"].values[-1]) == ck.t, label
            assert "--resume" in tr["err"], label
            mid_run += 1
        else:
            assert not (out / "result.nc").exists(), label
            assert "nothing was saved" in tr["err"], f"{label}: {tr['err'][-500:]}"
    assert mid_run >= 5, f"only {mid_run} of 20 trials fell between chunks; the test lost its point"

    # one interrupted run resumed: identical to the uninterrupted reference
    cut = next(tr["out"] for tr in trials if tr["code"] == 130 and (tr["out"] / "checkpoint.json").is_file())
    code, _, err = _finish(_start(sc, cut, "--resume"), timeout=300)
    assert code == 0, err
    assert (cut / "result.nc").read_bytes() == (ref_out / "result.nc").read_bytes()


def test_ctrl_c_inside_a_long_chunk_stops_at_once(tmp_path):
    """Two chunks of ~4 M compiled steps each (spin period 60 ms for 8 h, two save intervals): an
    interrupt in the middle of the first chunk stops the run within STOP_WITHIN_S instead of
    waiting for the chunk to end (the compiled loop yields every SLICE_STEPS steps)."""
    sc = tmp_path / "long_chunk.toml"
    sc.write_text(f'extends = "{DEMO.as_posix()}"\n[initial]\nspin_period_min = 1e-3\n'
                  "[solver]\nsave_every_min = 240.0\n[output]\nplots = false\n")
    out = tmp_path / "out"
    proc = _start(sc, out)
    # wait until the integration is under way: the output folder's chunks/ exists just before it
    t_end = time.perf_counter() + 60
    while not (out / "chunks").is_dir() and time.perf_counter() < t_end:
        time.sleep(0.02)
    time.sleep(1.5)
    assert proc.poll() is None and not (out / "checkpoint.json").exists()  # precondition: inside chunk 0
    sent = time.perf_counter()
    os.killpg(proc.pid, signal.SIGINT)
    code, _, err = _finish(proc, timeout=60)
    stop = time.perf_counter() - sent
    assert code == 130, err
    assert stop < STOP_WITHIN_S, f"stopped {stop:.2f} s after the signal"
    assert "nothing was saved" in err and not (out / "result.nc").exists()


def _wait_for_chunks(out: Path, n: int, proc: subprocess.Popen, timeout: float = 120.0) -> Checkpoint:
    t_end = time.perf_counter() + timeout
    while time.perf_counter() < t_end:
        assert proc.poll() is None, "the run ended before it could be killed"
        try:
            ck = Checkpoint.load(out / "checkpoint.json")
            if ck.chunks_done >= n:
                return ck
        except Exception:  # not written yet (or mid-replace)
            pass
        time.sleep(0.02)
    raise AssertionError(f"no checkpoint with {n} chunks within {timeout} s")


def test_kill_9_leaves_an_incomplete_result_a_refusal_and_a_resume(reference, tmp_path):
    """kill -9 mid-run: result.nc is there and says 'incomplete'; a plain rerun is refused without
    touching anything; --resume finishes with the uninterrupted run's bytes."""
    sc, ref_out, _ = reference
    out = tmp_path / "killed"
    proc = _start(sc, out)
    _wait_for_chunks(out, 4, proc)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.communicate()
    ck = Checkpoint.load(out / "checkpoint.json")
    part = Result.load(out / "result.nc")
    assert part.status == "incomplete"
    assert 0 < float(part.dataset["time"].values[-1]) <= ck.t
    chunks_before = sorted(p.name for p in (out / "chunks").glob("chunk_*.nc"))

    code, _, err = _finish(_start(sc, out), timeout=120)  # no --resume, no --overwrite
    assert code == 2
    assert f"an interrupted run ({ck.chunks_done} of {ck.n_chunks} chunks done)" in err
    assert "--resume" in err and "--overwrite" in err
    assert sorted(p.name for p in (out / "chunks").glob("chunk_*.nc")) == chunks_before  # nothing deleted

    code, _, err = _finish(_start(sc, out, "--resume"), timeout=300)
    assert code == 0, err
    assert (out / "result.nc").read_bytes() == (ref_out / "result.nc").read_bytes()


def test_killed_overwrite_never_leaves_the_previous_scenarios_result(reference, tmp_path):
    """--overwrite into a finished folder, killed before its first chunk: no stale 'ok' result remains."""
    sc, _, _ = reference
    other = _scenario(tmp_path, name="other", save_every_min=2.0)
    out = tmp_path / "reused"
    code, _, err = _finish(_start(sc, out), timeout=300)
    assert code == 0, err
    old_digest = Result.load(out / "result.nc").provenance["scenario_digest"]
    code, _, err = _finish(_start(other, out), timeout=120)
    assert code == 2 and "a finished run" in err and "--overwrite" in err

    proc = _start(other, out, "--overwrite")
    t_end = time.perf_counter() + 60
    while (out / "result.nc").exists() and time.perf_counter() < t_end:  # the old files go first
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.communicate()
    # what may remain: the old run's chunks/checkpoint (a --resume of the new scenario refuses them
    # by digest), never a result.nc that looks current
    if (out / "result.nc").exists():
        left = Result.load(out / "result.nc")
        assert left.status == "incomplete"
        assert left.provenance["scenario_digest"] != old_digest


class _SilentListener:
    """A TCP server on 127.0.0.1 that accepts connections and never answers (not a Rerun viewer)."""

    def __init__(self, lifetime_s: float = 120.0):
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.sock.settimeout(0.2)
        self.port = self.sock.getsockname()[1]
        self.conns = []
        self._stop = time.perf_counter() + lifetime_s  # bounded: stops by itself
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self):
        while time.perf_counter() < self._stop:
            try:
                conn, _ = self.sock.accept()
                self.conns.append(conn)
            except OSError:
                continue

    def close(self):
        self._stop = 0.0
        self.thread.join()
        for c in self.conns:
            c.close()
        self.sock.close()


def test_stream_to_a_listener_that_is_not_a_viewer_finishes_with_results(reference, tmp_path):
    """Before the fix the final gRPC flush waited forever and result.nc/plots were never written."""
    sc, ref_out, ref_wall = reference
    fake = _SilentListener()
    try:
        proc = _start(sc, tmp_path / "out", "--address", f"rerun+http://127.0.0.1:{fake.port}/proxy")
        code, _, err = _finish(proc, timeout=ref_wall + 60)
    finally:
        fake.close()
    assert code == 0, err
    assert Result.load(tmp_path / "out" / "result.nc").status == "ok"
    assert "Traceback" not in err


# ----------------------------------------------------------------------------- checked before any work

@pytest.mark.parametrize("case", ["out_is_file", "rrd_is_dir", "rrd_folder_missing", "bad_port", "bad_scheme",
                                  "scenario_is_dir", "resume_and_overwrite"])
def test_bad_paths_and_addresses_are_one_line_errors_before_any_work(case, tmp_path, capsys):
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    args = {"out_is_file": ["-o", str(a_file)],
            "rrd_is_dir": ["--rrd", str(tmp_path)],
            "rrd_folder_missing": ["--rrd", str(tmp_path / "no" / "such" / "x.rrd")],
            "bad_port": ["--address", "rerun+http://127.0.0.1:99999/proxy"],
            "bad_scheme": ["--address", "ftp://127.0.0.1:9876"],
            "scenario_is_dir": [],
            "resume_and_overwrite": ["--resume", "--overwrite"]}[case]
    scenario = str(tmp_path) if case == "scenario_is_dir" else str(DEMO)
    out = [] if case == "out_is_file" else ["-o", str(tmp_path / "out")]
    t0 = time.perf_counter()
    assert main(["run", scenario, *out, *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("spinevo: error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    assert time.perf_counter() - t0 < 5.0  # refused up front (integrating the demo takes longer)
    assert not (tmp_path / "out" / "chunks").exists()


@pytest.fixture
def as_nobody():
    """Run a block with the effective user 'nobody' (the kernel's permission checks apply; root
    ignores them). In-process, because this machine's interpreter lives under /root, which nobody
    cannot enter; everything the CLI imports lazily is imported first."""
    if os.geteuid() != 0:
        pytest.skip("permission cases drop privileges from root; not running as root")
    import spinevo.run.runner  # noqa: F401
    import spinevo.scenario  # noqa: F401
    import spinevo.view.stream  # noqa: F401

    folder = Path(tempfile.mkdtemp(prefix="spinevo-perm-"))
    folder.chmod(0o777)

    class Nobody:
        dir = folder

        def __enter__(self):
            os.setegid(65534)
            os.seteuid(65534)

        def __exit__(self, *exc):
            os.seteuid(0)
            os.setegid(0)

    yield Nobody()
    assert os.geteuid() == 0
    subprocess.run(["rm", "-rf", str(folder)])


@pytest.mark.parametrize("case", ["scenario_unreadable", "out_unwritable", "rrd_unwritable"])
def test_permission_denied_is_a_one_line_error(case, as_nobody, capsys):
    d = as_nobody.dir
    scenario = d / "s.toml"
    scenario.write_text(DEMO.read_text())
    locked = d / "locked"
    locked.mkdir()
    locked.chmod(0o555)  # readable, not writable, by nobody
    args = {"scenario_unreadable": ["-o", str(d / "out")],
            "out_unwritable": ["-o", str(locked / "out")],
            "rrd_unwritable": ["-o", str(d / "out"), "--rrd", str(locked / "x.rrd")]}[case]
    if case == "scenario_unreadable":
        scenario.chmod(0o000)
    with as_nobody:
        code = main(["run", str(scenario), *args])
    assert code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("spinevo: error: "), lines
    assert "Permission denied" in lines[0], lines[0]
    assert not (d / "out" / "chunks").exists()


# ----------------------------------------------------------------------------- argument handling

def test_stream_flag_does_not_swallow_the_scenario_path():
    args = build_parser().parse_args(["run", "--stream", "scenarios/demo.toml"])
    assert args.stream is True and args.scenario == "scenarios/demo.toml"


@pytest.mark.parametrize("argv, words", [
    (["run", str(DEMO), "-o", ""], "-o/--out: empty"),
    (["run", str(DEMO), "-o", "a", "-o", "b"], "-o/--out: given more than once"),
    (["run", str(DEMO), "--max-frames", "0"], "--max-frames: 0 is out of range"),
    (["stream", "x.nc", "--max-frames", "-3"], "--max-frames: -3 is out of range"),
])
def test_bad_arguments_name_the_flag(argv, words, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert words in capsys.readouterr().err


def test_no_command_is_an_error_with_the_help():
    proc = subprocess.run([sys.executable, "-m", "spinevo.cli"], capture_output=True, text=True, env=ENV)
    assert proc.returncode == 2
    assert "a command is required" in proc.stderr and "run" in proc.stderr


def test_bench_help_lists_the_benchmarks():
    from spinevo.cli import benchmark_names

    proc = subprocess.run([sys.executable, "-m", "spinevo.cli", "bench", "--help"], capture_output=True,
                          text=True, env=ENV)
    assert proc.returncode == 0
    for name in benchmark_names():
        assert f"  {name} " in proc.stdout


def test_validate_refuses_a_path(tmp_path, capsys):
    """Only the known validation names run: a folder with a run.py elsewhere is never executed."""
    evil = tmp_path / "evil"
    evil.mkdir()
    marker = tmp_path / "executed"
    (evil / "run.py").write_text(f"open({str(marker)!r}, 'w').close()\ndef main(**kw): pass\n")
    rel = os.path.relpath(evil, REPO / "validation")
    assert main(["validate", rel]) == 2
    assert not marker.exists()
    assert "unknown validation" in capsys.readouterr().err


def test_check_validates_without_running(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(f'extends = "{DEMO.as_posix()}"\n[initial]\nspin_period_min = -1.0\n')
    assert main(["check", str(DEMO)]) == 0
    assert "ok" in capsys.readouterr().out
    assert main(["check", str(DEMO), str(bad)]) == 2
    captured = capsys.readouterr()
    assert "spin_period_min" in captured.err and str(DEMO) in captured.out
    assert not (tmp_path / "results").exists()


# ----------------------------------------------------------------------------- hopeless runs

@pytest.mark.parametrize("change", ["horizon_h = 8e9\nsave_every_min = 5e7", "spin_period_min = 1e-9"])
def test_a_run_that_would_take_forever_is_refused_with_the_remedy(change, tmp_path, capsys):
    section = "[initial]" if "spin" in change else "[solver]"
    sc = tmp_path / "forever.toml"
    sc.write_text(f'extends = "{DEMO.as_posix()}"\n{section}\n{change}\n')
    t0 = time.perf_counter()
    assert main(["run", str(sc), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "rotations" in err and "max_steps" in err and 'method = "averaged"' in err
    assert time.perf_counter() - t0 < 30.0  # decided from a probe, not by running into the budget
    assert not (tmp_path / "out" / "chunks").exists()


def test_cost_estimate_predicts_the_steps_of_a_real_run(reference):
    """The probe's steps per rotation extrapolate to the demo's real step count within a factor 2
    (|omega| changes by sqrt(I_max/I_min)-order factors as the tumble relaxes, which the estimate
    ignores)."""
    from spinevo.evolve.cost import estimate_cost
    from spinevo.run import assembly
    from spinevo.run.runner import chunk_slices, default_saves_per_chunk
    from spinevo.scenario import load_scenario

    sc_path, ref_out, _ = reference
    sc = load_scenario(sc_path)
    ts = assembly.save_times(sc)
    slices = chunk_slices(ts.size, default_saves_per_chunk(ts.size))
    est = estimate_cost(sc.initial_state()[0], sc.I_B, assembly.dissipation_law(sc), assembly.solver_settings(sc),
                        ts, slices)
    prov = Result.load(ref_out / "result.nc").provenance
    actual = float(prov["solver_stats"]["n_steps"]) if "solver_stats" in prov else float(prov["n_steps"])
    assert 0.5 < est.steps / actual < 2.0, (est.steps, actual)


def test_run_json_wall_time_is_the_whole_run(reference):
    _, ref_out, ref_wall = reference
    side = json.loads((ref_out / "result.run.json").read_text())
    assert side["integrator_wall_s"] < side["wall_s"] < ref_wall

"""Run a sweep's cases as Dask tasks, one output folder per case, resumable.

Layout of a sweep folder ``DIR``::

    DIR/sweep.json                  the grid (keys, values, combine) and the case list
    DIR/cases/<digest16>/           one ordinary run folder per case (result.nc, checkpoint, chunks)
    DIR/cases/<digest16>/case.json  written last, when the case has finished or failed
    DIR/cases/<digest16>/log.txt    what the case printed (table progress, warnings)
    DIR/sweep.nc                    the stacked dataset (:mod:`spinevo.sweep.stack`)
    DIR/plots/*.png                 summary plots

A case is *finished* when its ``case.json`` says so; a rerun of the same command skips finished
cases, resumes interrupted ones from their checkpoint and retries failed ones, so nothing
finished is ever lost (Ctrl-C, a crash, a lost worker). Cases run in worker *processes*
(Exudyn holds the GIL), one thread each.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from spinevo.errors import SpinevoError
from spinevo.files import atomic_write_text
from spinevo.sweep.grid import SweepCase, SweepGrid, grid_from_dict, load_grid

__all__ = ["SweepResult", "run_sweep", "run_case", "case_folder", "local_cluster", "submit_in_order", "CASE_FILE",
           "WORKER_CONFIG"]

CASE_FILE = "case.json"
MANIFEST = "sweep.json"

#: Dask settings of spinevo's local worker processes. The statistical profiler (a thread that
#: takes the GIL every 10 ms to walk the task's stack, for the dashboard's profile page) made the
#: Python-heavy table nodes cost more CPU in a worker: ``time.process_time`` around 8 GOES-like
#: nodes, twice, gave 1.94 and 1.83 s in a default worker, 1.68 and 1.51 s without the profiler,
#: 1.35 and 1.42 s in a plain process (a loaded machine; CPU time, not wall). The GIL monitor
#: likewise polls every 1 ms when ``gilknocker`` is installed. Neither is needed to run a sweep.
#: Workers of an existing scheduler take them from their own configuration, e.g.
#: ``DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False dask worker ...``.
#: The periodic housekeeping of Dask's servers is slowed too: the event-loop tick (default 20 ms),
#: the system monitor (500 ms, the dashboard's CPU/memory plots) and the memory monitor (100 ms,
#: memory-limit enforcement) woke the client's process (scheduler and nannies) and every worker
#: hundreds of times a second: a 2-worker cluster holding two idle 20-s tasks spent 0.66-0.87 CPU s
#: in the client's process and 0.30-0.44 in each worker (together ~7 % of a core, taken from the
#: cases on a 2-core machine); with 500 ms / 5 s / 1 s, 0.15-0.18 and 0.05-0.07.
#: The scheduler sends a one-thread worker one queued task at a time (worker saturation 1.0; Dask's
#: default 1.1 rounds up to two), so that no task waits behind a running one while another worker
#: is free: the last table groups and sweep cases go to whichever worker finishes first. An existing
#: scheduler takes it from its own configuration (``DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION=1.0``).
WORKER_CONFIG = {"distributed.worker.profile.enabled": False,
                 "distributed.admin.system-monitor.gil.enabled": False,
                 "distributed.admin.tick.interval": "500ms",
                 "distributed.admin.system-monitor.interval": "5s",
                 "distributed.worker.memory.monitor-interval": "1s",
                 "distributed.scheduler.worker-saturation": 1.0}


def case_folder(out_dir, case: SweepCase) -> Path:
    """Folder of one case: ``out_dir/cases/<first 16 hex digits of its digest>``."""
    return Path(out_dir) / "cases" / case.digest[:16]


def _complete_run(folder: Path) -> bool:
    """True when ``folder`` holds a run whose every chunk is checkpointed and whose result says ok."""
    from spinevo.result import Result
    from spinevo.run.outdir import Checkpoint

    if not (folder / "checkpoint.json").is_file() or not (folder / "result.nc").is_file():
        return False
    try:
        ck = Checkpoint.load(folder / "checkpoint.json")
        return ck.chunks_done >= ck.n_chunks and Result.load(folder / "result.nc").status == "ok"
    except Exception:  # an unreadable leftover is not a finished run: the case runs again
        return False


def run_case(scenario_content: dict, digest: str, folder: str, allow_long: bool = False) -> dict:
    """Run one case in ``folder`` (the task a worker executes); never raises for a case's own error.

    Resumes from a checkpoint left by an interrupted attempt, re-summarises a run that finished
    before its ``case.json`` was written, and records a failure (its error message) instead of
    raising, so one bad case does not stop the others. Returns the record written to
    ``case.json`` (with the case's wall and CPU seconds, its start and end as Unix times and the
    process id that ran it).
    """
    from spinevo.run.runner import run_scenario
    from spinevo.run.summary import run_summary
    from spinevo.scenario import scenario_from_dict

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    previous = _read_record(folder / CASE_FILE)
    if previous is not None and previous.get("status") == "finished" and previous.get("digest") == digest:
        return previous  # finished already (Dask reruns a task whose result was on a lost worker)
    record = {"digest": digest, "status": "failed", "run_status": "", "message": "", "summary": {}}
    import dask

    wall, cpu, started = time.perf_counter(), time.process_time(), time.time()
    # xarray picks a *distributed* lock for netCDF writes inside a Dask worker (a scheduler round
    # trip per write, and failures when the cluster closes); a case is one thread of one process
    with open(folder / "log.txt", "a", encoding="utf-8") as log, contextlib.redirect_stderr(log), \
            contextlib.redirect_stdout(log), dask.config.set(scheduler="synchronous"):
        try:
            scn = scenario_from_dict(scenario_content, source=f"sweep case {digest[:16]}")
            if scn.digest != digest:
                raise SpinevoError(f"case {digest[:16]}: the scenario sent to the worker has digest "
                                   f"{scn.digest[:16]} (spinevo versions differ between client and worker?)")
            if _complete_run(folder):
                from spinevo.result import Result

                result = Result.load(folder / "result.nc")
            else:
                resume = (folder / "checkpoint.json").is_file()
                result = run_scenario(scn, folder, resume=resume, overwrite=not resume, progress=False,
                                      plots=False, summary=False, allow_long=allow_long)
            record.update(status="finished", run_status=result.status, message=result.message,
                          summary=run_summary(result.dataset))
        except Exception as exc:  # the case's own error: recorded, the sweep goes on
            record["message"] = f"{type(exc).__name__}: {exc}"
            print(f"spinevo sweep: case failed: {record['message']}", file=log)
    # where the time went (the sweep benchmark's overhead account; never part of the stacked dataset)
    record.update(wall_s=time.perf_counter() - wall, cpu_s=time.process_time() - cpu, started=started,
                  ended=time.time(), pid=os.getpid())
    atomic_write_text(folder / CASE_FILE, json.dumps(record, indent=1, default=float))
    return record


def read_case(out_dir, case: SweepCase) -> dict | None:
    """The ``case.json`` record of ``case`` (None if the case has not ended)."""
    return _read_record(case_folder(out_dir, case) / CASE_FILE)


def _read_record(path: Path) -> dict | None:
    if not path.is_file():
        return None
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        return None


@dataclass(frozen=True)
class SweepResult:
    """What :func:`run_sweep` did.

    Attributes
    ----------
    dataset : xarray.Dataset
        The stacked dataset (also written to ``out_dir/sweep.nc``).
    out_dir : Path
    ran, skipped, failed : tuple of int
        Case numbers run in this call, skipped as already finished, and failed (now or before).
    wall_s : float
        Wall time of this call [s].
    """

    dataset: object
    out_dir: Path
    ran: tuple
    skipped: tuple
    failed: tuple
    wall_s: float


class _Bar:
    """``sweep: k/N cases (s skipped, f failed), elapsed, ETA`` on stderr (a bar on a terminal)."""

    def __init__(self, n_total: int, n_skipped: int, enabled: bool):
        self.n, self.skipped, self.enabled = n_total, n_skipped, enabled
        self.t0 = time.perf_counter()
        self.tty = enabled and sys.stderr.isatty()

    def show(self, done_now: int, failed: int, last: str = "") -> None:
        if not self.enabled:
            return
        from spinevo.units import format_duration

        el = time.perf_counter() - self.t0
        todo = self.n - self.skipped
        eta = el / done_now * (todo - done_now) if done_now else float("nan")
        line = (f"sweep: {self.skipped + done_now}/{self.n} cases ({self.skipped} skipped, {failed} failed), "
                f"elapsed {format_duration(el)}" + (f", ETA {format_duration(eta)}" if done_now else "")
                + (f" - {last}" if last and not self.tty else ""))
        print(("\r" + line + " " * 8) if self.tty else line, end="" if self.tty else "\n",
              file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.tty:
            print(file=sys.stderr)


def local_cluster(n_workers: int):
    """A ``dask.distributed.LocalCluster`` for spinevo work: ``n_workers`` processes (Exudyn holds
    the GIL) of one thread, bound to 127.0.0.1 (dashboard too, on a free port), quiet logs,
    :data:`WORKER_CONFIG` (no statistical profiler, slower housekeeping), and workers that leave Ctrl-C to the client
    (:mod:`spinevo.sweep.worker`)."""
    import copy

    import dask
    from dask.distributed import LocalCluster

    # a whole configuration of their own for the nannies: they pass it to every worker process they
    # start, a restarted one too (a nanny keeps only a shallow copy of the global configuration)
    config = copy.deepcopy(dask.config.config)
    dask.config.set(WORKER_CONFIG, config=config)
    # the scheduler and the nannies live in this process and read their intervals when created
    with dask.config.set(WORKER_CONFIG):
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                            dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR,
                            preload=["spinevo.sweep.worker"], config=config)


@contextlib.contextmanager
def _client(client, workers: int | None, scheduler: str | None):
    """The Dask client to use: the caller's, one connected to ``scheduler``, or a local cluster
    of ``workers`` processes bound to loopback only."""
    if client is not None:
        yield client
        return
    from dask.distributed import Client

    if scheduler:
        try:
            c = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise SpinevoError(f"--scheduler {scheduler}: no Dask scheduler answers there ({exc}); "
                               "start one (`dask scheduler`) or omit --scheduler for a local cluster") from None
        try:
            yield c
        finally:
            c.close()
        return
    cluster = local_cluster(workers if workers is not None else (os.cpu_count() or 1))
    try:
        with Client(cluster) as c:
            yield c
    finally:
        cluster.close()


def _write_manifest(out_dir: Path, grid: SweepGrid) -> None:
    manifest = {
        "base": grid.base.source_file, "base_digest": grid.base.digest, "grid": grid.source,
        "combine": grid.combine, "keys": list(grid.keys), "values": grid.values,
        "cases": [{"number": c.number, "index": list(c.index), "overrides": c.overrides,
                   "digest": c.digest, "folder": str(case_folder(out_dir, c).relative_to(out_dir))}
                  for c in grid.cases],
    }
    atomic_write_text(out_dir / MANIFEST, json.dumps(manifest, indent=1, default=float))


def _as_grid(base, grid) -> SweepGrid:
    if isinstance(grid, SweepGrid):
        return grid
    if isinstance(grid, dict):
        return grid_from_dict(base, grid)
    return load_grid(base, grid)


def run_sweep(base, grid, out_dir, client=None, *, workers: int | None = None, scheduler: str | None = None,
              progress: bool = True, allow_long: bool = False, plots: bool = True) -> SweepResult:
    """Run every case of a sweep on Dask and stack the results.

    Parameters
    ----------
    base : Scenario or path
        The base scenario.
    grid : SweepGrid, dict or path
        The grid (file format: :mod:`spinevo.sweep.grid`).
    out_dir : path
        Sweep folder (layout: module docstring); reused by a rerun, which skips finished cases.
    client : dask.distributed.Client, optional
        Run on this client (its cluster is left running).
    workers : int, optional
        Size of the local cluster started when neither ``client`` nor ``scheduler`` is given
        (default: one worker process per core).
    scheduler : str, optional
        Address of an existing Dask scheduler (e.g. ``tcp://10.0.0.5:8786``); workers need
        spinevo installed and ``out_dir`` on a file system they share with the client.
    progress : bool
        Case counter with an ETA on stderr.
    allow_long : bool
        Passed to each case (runs estimated above the long-run limit are refused otherwise).
    plots : bool
        Write the summary plots to ``out_dir/plots``.

    Returns
    -------
    SweepResult
    """
    from spinevo.sweep.stack import stack_sweep, sweep_plots

    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise SpinevoError(f"workers = {workers!r} is invalid: expected an integer >= 1")
    grid = _as_grid(base, grid)
    out_dir = Path(out_dir)
    try:
        (out_dir / "cases").mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise SpinevoError(f"sweep folder {out_dir} cannot be created ({exc.strerror or exc})") from None
    _write_manifest(out_dir, grid)
    wall = time.perf_counter()
    done = {c.number: read_case(out_dir, c) for c in grid.cases}
    skipped = tuple(n for n, r in done.items() if r is not None and r["status"] == "finished")
    todo = [c for c in grid.cases if c.number not in skipped]
    ran, failed = [], []
    bar = _Bar(len(grid.cases), len(skipped), progress)
    bar.show(0, 0)
    if todo:
        from spinevo.run.interrupt import interrupt_guard

        with interrupt_guard(), _client(client, workers, scheduler) as cl:
            _run_cases(cl, grid, todo, out_dir, allow_long, bar, ran, failed)
    bar.close()
    failed_all = tuple(sorted(set(failed) | {c.number for c in grid.cases
                                             if (r := read_case(out_dir, c)) is not None and r["status"] != "finished"}))
    ds = stack_sweep(grid, out_dir)
    if plots:
        sweep_plots(ds, out_dir / "plots")
    return SweepResult(dataset=ds, out_dir=out_dir, ran=tuple(sorted(ran)), skipped=skipped,
                       failed=failed_all, wall_s=time.perf_counter() - wall)


def submit_in_order(client, func, *iterables, name: str, **kwargs) -> list:
    """``func(*args, **kwargs)`` for each tuple of ``iterables`` (lists of equal length) as Dask tasks,
    submitted as one graph (``client.map``) and keyed ``<name>-<8 hex digits of this call>-<index>``;
    the futures, in order.

    In one graph the tasks form one task group from the start, which the scheduler counts as
    root-ish (more tasks than twice the cluster's threads, few dependencies) and keeps queued,
    handing the next to the first worker that is free, in order: greedy list scheduling (one task
    at a time with the local cluster's worker saturation 1.0, :data:`WORKER_CONFIG`). Submitted one
    by one (``client.submit``), the first tasks reached the scheduler while their group was still
    too small to be queued and were spread over the workers at once, two to a worker: a GOES-like
    table's worker held the third-largest group behind the largest while the other worked through
    the small ones and idled (the workers ended 0.2-0.6 s apart in 2-s builds), and a sweep's case
    could wait behind another while a worker was free. Used for the table's node groups
    (:func:`spinevo.dissipation.table.build_table`) and a sweep's cases."""
    import uuid

    call = uuid.uuid4().hex[:8]
    keys = [f"{name}-{call}-{k}" for k in range(len(iterables[0]))]
    return client.map(func, *iterables, key=keys, pure=False, **kwargs)


def _run_cases(client, grid: SweepGrid, todo, out_dir: Path, allow_long: bool, bar: _Bar, ran, failed) -> None:
    """Submit ``todo`` and collect as they finish; a lost worker's case is recorded as failed.

    Waits in short polls with Ctrl-C *recorded* (:func:`spinevo.run.interrupt.cleanup_phase`), so
    an interrupt never lands inside Dask's own event-loop machinery: at the next poll nothing more
    is started, the pending cases are cancelled and :class:`KeyboardInterrupt` is raised here.
    """
    from dask.distributed import wait

    from spinevo.run.interrupt import cleanup_phase, interrupted

    futs = submit_in_order(client, run_case, [grid.scenario(c).to_dict() for c in todo], [c.digest for c in todo],
                           [str(case_folder(out_dir, c)) for c in todo], [allow_long] * len(todo), name="spinevo-case")
    futures = {fut.key: c for fut, c in zip(futs, todo)}
    pending = {fut.key: fut for fut in futs}
    k = 0
    try:
        while pending:
            with cleanup_phase():
                done = _wait_some(wait, list(pending.values()))
            if interrupted():
                raise KeyboardInterrupt
            for fut in done:
                k += 1
                c = futures[fut.key]
                pending.pop(fut.key)  # handled: its result need not outlive a worker
                record = _record_of(fut, c, out_dir)
                ran.append(c.number)
                if record["status"] != "finished":
                    failed.append(c.number)
                bar.show(k, len(failed), f"case {c.number} ({c.label()}): {record['status']}"
                         + (f" - {record['message']}" if record["status"] != "finished" else ""))
    finally:  # an interrupt: nothing more is started (what finished is on disk)
        if pending:
            client.cancel(list(pending.values()))


def _wait_some(wait, futs, poll_s: float = 0.25) -> list:
    """The futures of ``futs`` that are done after at most ``poll_s`` seconds (maybe none)."""
    try:
        return list(wait(futs, timeout=poll_s, return_when="FIRST_COMPLETED").done)
    except TimeoutError:
        return []


def _record_of(fut, case: SweepCase, out_dir: Path) -> dict:
    """The task's record, or (the task could not complete, e.g. its worker died too often) a
    failure record written on the client's side."""
    if fut.status != "error":
        return fut.result()
    exc = fut.exception()
    record = {"digest": case.digest, "status": "failed", "run_status": "",
              "message": f"{type(exc).__name__}: {exc}", "summary": {}}
    folder = case_folder(out_dir, case)
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write_text(folder / CASE_FILE, json.dumps(record, indent=1))
    return record

"""Benchmark: sweep parallel efficiency on a local Dask cluster, and the table build on Dask.

Two measurements, each against a serial baseline run in the same process:

* **Sweep.** Eight cases of the demo tumbler (full integrator, rtol 1e-12, a horizon sized by probe runs
  so that one case takes 15 s on this machine: the target is for cases >= 10 s, and the probes'
  estimate drifts with the host's speed) run one after the other through
  :func:`spinevo.sweep.engine.run_case`, then as a sweep on a fresh local cluster of 2 worker
  processes (:func:`spinevo.sweep.run_sweep`). Efficiency = serial wall / (2 x sweep wall); the
  sweep wall includes the cluster start-up and each worker's first import, which is what a user
  pays; the same sweep is then timed on an already running cluster whose workers are warm (a
  user's existing scheduler). Overhead per case = (sweep wall - serial wall / 2) / cases, printed
  with its parts (:func:`overhead_account`: start-up, each fresh worker's first case, the other
  cases' slow-down, gaps between cases, imbalance at the end, what follows the last case), from the
  timings each case records in its ``case.json``. Target (issue 15): >= 90 %. The same cases on two
  plain processes forked from the benchmark's (no Dask) give the machine's own ceiling: on this shared
  2-vCPU host two compute-bound processes slow each other by 0-35 % from one run to the next, with or
  without Dask, and the sweep's efficiency is printed also as a fraction of that ceiling. The serial
  run is repeated after the sweeps and the baseline is the mean of the two: they bracket the sweeps in
  time, and their difference (printed; flagged above :data:`DRIFT_WARN`) says how far the machine's
  own speed drifted meanwhile.
* **Table.** The quasi-static Bouc–Wen table of the GOES-like satellite (the main job's table
  grid and options, :func:`spinevo.run.assembly.table_options` — equivalent labels, the hinges'
  geometric stiffness — ``table_points = 6``: 32 nodes on one |H| row; then the same grid on the 3 |H| rows a
  solar-torque run of that scenario covers, 96 nodes) built serially and on a 2-worker cluster
  (:func:`spinevo.dissipation.table.build_table` with ``client``), then on 2 local processes
  forked from this one (``build_table(workers=2)``, what ``spinevo run`` uses), each in
  :data:`TABLE_ROUNDS` rounds of serial and parallel alternating; the median round's speed-up is the
  figure and every round's is printed. Target: >= 1.8x.

Run: ``spinevo bench sweep [--quick]`` (quick: 2-s cases, a coarser table grid).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from spinevo.benchmarks import Row

#: the shipped scenarios of a source checkout (benchmarks run from one, like the validations)
SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
SWEEP_TARGET = 0.90
TABLE_TARGET = 1.8
N_WORKERS = 2
#: serial baselines further apart than this (before/after the sweeps) are flagged as a drifting machine
DRIFT_WARN = 0.10
#: rounds of the table builds (serial and parallel alternating); the speed-up is the median round's
TABLE_ROUNDS = 5


def _demo_base(folder: Path, horizon_h: float) -> Path:
    demo = SCENARIOS / "demo.toml"
    base = folder / "base.toml"
    base.write_text(f'extends = "{demo.as_posix()}"\nname = "bench_sweep"\n[solver]\nrtol = 1e-12\n'
                    f"horizon_h = {horizon_h}\n[output]\nplots = false\n")
    return base


def _jobs(grid, folder: Path) -> list:
    """The grid's cases as ``(scenario dict, digest, folder)`` arguments of ``run_case``."""
    from spinevo.sweep.engine import case_folder

    return [(grid.scenario(c).to_dict(), c.digest, str(case_folder(folder, c))) for c in grid.cases]


def _time_serial(grid, folder: Path) -> float:
    """The grid's cases one after the other in this process; the wall time."""
    return _run_cases(_jobs(grid, folder))


def _run_cases(jobs) -> float:
    """Run ``(scenario dict, digest, folder)`` jobs one after the other; the wall time."""
    from spinevo.sweep.engine import run_case

    t0 = time.perf_counter()
    for d, digest, folder in jobs:
        rec = run_case(d, digest, folder)
        assert rec["status"] == "finished", rec["message"]
    return time.perf_counter() - t0


def _time_plain_processes(grid, folder: Path) -> float:
    """The machine's own ceiling: the cases split over ``N_WORKERS`` processes forked from this warm
    one (no Dask, no scheduling: case k to process k mod N), wall time until both are done."""
    import multiprocessing

    jobs = _jobs(grid, folder)
    t0 = time.perf_counter()
    with multiprocessing.get_context("fork").Pool(N_WORKERS) as pool:
        pool.map(_run_cases, [jobs[k::N_WORKERS] for k in range(N_WORKERS)], chunksize=1)
    return time.perf_counter() - t0


def _thread_cpu() -> dict:
    """CPU seconds (user + system) of each thread of this process, by thread id, from ``/proc``
    (empty where there is none). Run on the workers through ``client.run``."""
    import os

    out = {}
    try:
        tids = os.listdir("/proc/self/task")
    except OSError:
        return out
    tick = os.sysconf("SC_CLK_TCK")
    for tid in tids:
        try:
            with open(f"/proc/self/task/{tid}/stat") as fh:
                fields = fh.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        out[int(tid)] = (int(fields[11]) + int(fields[12])) / tick
    return out


def _split_thread_cpu(before: dict, after: dict) -> tuple[float, float]:
    """(CPU s of the busiest thread, CPU s of all the others) between two :func:`_thread_cpu`
    samples per worker, summed over the workers: the task thread against Dask's own threads."""
    task = rest = 0.0
    for w, a in after.items():
        b = before.get(w, {})
        d = sorted((v - b.get(t, 0.0) for t, v in a.items()), reverse=True)
        if d:
            task += d[0]
            rest += sum(d[1:])
    return task, rest


def _records(grid, folder: Path) -> dict:
    from spinevo.sweep.engine import read_case

    return {c.digest: read_case(folder, c) for c in grid.cases}


def overhead_account(sweep: dict, serial: dict, t_start: float, t_end: float, n_workers: int) -> dict:
    """Where a sweep's wall time beyond serial / workers went, in worker-seconds.

    ``sweep`` and ``serial``: the case records (``case.json``: ``wall_s``, ``started``, ``ended``,
    ``pid``) of the sweep and of the same cases run one after the other in one warm process;
    ``t_start``, ``t_end``: Unix times around the sweep call. With W workers,
    W x wall = sum of the sweep's case walls + the workers' idle time, so
    W x wall - serial = the parts below (divide by W x cases for seconds of wall per case):

    * ``start-up``: from the call to each worker's first case (cluster start, worker processes
      spawned and registered, the preload, submission);
    * ``first case``: each worker's first case minus the same case's serial wall (the fresh
      process's imports and compiled-kernel loads, first file writes);
    * ``other cases``: the other cases' wall minus their serial wall (contention, the worker's own
      threads);
    * ``gaps``: a worker's idle time between two of its cases (scheduling round trips);
    * ``imbalance``: a worker idle after its last case while another still runs;
    * ``after``: every worker idle after the last case (collecting, closing the cluster, stacking).
    """
    by_pid = {}
    for d, r in sweep.items():
        by_pid.setdefault(r["pid"], []).append((r["started"], r["ended"], r["wall_s"] - serial[d]["wall_s"]))
    last = max(r["ended"] for r in sweep.values())
    acc = dict.fromkeys(("start-up", "first case", "other cases", "gaps", "imbalance", "after"), 0.0)
    for runs in by_pid.values():
        runs.sort()
        acc["start-up"] += runs[0][0] - t_start
        acc["first case"] += runs[0][2]
        acc["other cases"] += sum(x[2] for x in runs[1:])
        acc["gaps"] += sum(b[0] - a[1] for a, b in zip(runs, runs[1:]))
        acc["imbalance"] += last - runs[-1][1]
    idle_workers = n_workers - len(by_pid)  # a worker that got no case idles throughout
    acc["start-up"] += idle_workers * (last - t_start)
    acc["after"] = n_workers * (t_end - last)
    return acc


def cpu_account(sweep: dict, serial: dict) -> tuple[float, float]:
    """CPU seconds a case costs in a sweep worker beyond the same case run serially (the records'
    ``cpu_s``, which counts every thread of the process): (mean over each worker's first case,
    mean over the others). Less sensitive than wall times to other jobs on the machine (only to
    their contention for caches and memory bandwidth), so it separates a worker's own extra work
    (imports, kernel loads, its threads) from waiting for a core."""
    by_pid = {}
    for d, r in sweep.items():
        by_pid.setdefault(r["pid"], []).append((r["started"], r["cpu_s"] - serial[d]["cpu_s"]))
    first = [sorted(v)[0][1] for v in by_pid.values()]
    rest = [x for v in by_pid.values() for _, x in sorted(v)[1:]]
    return sum(first) / len(first), (sum(rest) / len(rest) if rest else 0.0)


def _account_text(acc: dict, n_cases: int, n_workers: int) -> str:
    per = {k: v / (n_workers * n_cases) for k, v in acc.items()}
    return ", ".join(f"{k} {v:+.2f}" for k, v in per.items()) + " s"


def _sweep_rows(quick: bool, tmp: Path) -> dict:
    import os

    from spinevo.scenario import load_scenario
    from spinevo.sweep import grid_from_dict, run_sweep
    from spinevo.sweep.engine import run_case

    warm = load_scenario(_demo_base(tmp, 0.5))
    run_case(warm.to_dict(), warm.digest, str(tmp / "warm"))  # compiled kernels loaded, untimed
    # size the horizon: the grid's own cases run at two horizons (after the relaxation, which takes
    # ~2 h, a case's wall grows linearly with the number of rotations), a line through the two mean
    # walls gives the horizon whose mean wall is the target
    target = 2.0 if quick else 15.0
    keys = {"keys": {"initial.nutation_deg": [52.0, 55.0, 58.0, 61.0, 64.0, 67.0, 70.0, 73.0]}}
    walls = []
    for h in (24.0, 240.0):
        probe = grid_from_dict(load_scenario(_demo_base(tmp, h)), keys)
        walls.append(_time_serial(probe, tmp / f"probe_{h:g}") / len(probe.cases))
    per_h = max((walls[1] - walls[0]) / 216.0, 1e-6)
    horizon = round(max(24.0 + (target - walls[0]) / per_h, 1.0), 1)
    base = load_scenario(_demo_base(tmp, horizon))
    grid = grid_from_dict(base, keys)
    load = [os.getloadavg()[0]]
    serial = _time_serial(grid, tmp / "serial")
    serial_rec = _records(grid, tmp / "serial")
    plain = _time_plain_processes(grid, tmp / "plain")
    t_start, t0 = time.time(), time.perf_counter()
    res = run_sweep(base, grid, tmp / "sweep", workers=N_WORKERS, progress=False, plots=False)
    par, t_end = time.perf_counter() - t0, time.time()
    assert not res.failed, res.failed
    cold = overhead_account(_records(grid, tmp / "sweep"), serial_rec, t_start, t_end, N_WORKERS)
    cold_cpu = cpu_account(_records(grid, tmp / "sweep"), serial_rec)
    # warm: an already running cluster whose workers have imported spinevo and loaded the kernels
    # (a user's existing scheduler, or the second sweep of a session)
    from dask.distributed import Client

    from spinevo.sweep.engine import local_cluster

    (tmp / "warmup_base").mkdir()
    small = load_scenario(_demo_base(tmp / "warmup_base", 0.5))
    with local_cluster(N_WORKERS) as cluster, Client(cluster) as client:
        run_sweep(small, grid_from_dict(small, keys), tmp / "warmup", client, progress=False, plots=False)
        threads0 = client.run(_thread_cpu)
        t_start, t0 = time.time(), time.perf_counter()
        res = run_sweep(base, grid, tmp / "sweep_warm", client, progress=False, plots=False)
        warm, t_end = time.perf_counter() - t0, time.time()
        threads = _split_thread_cpu(threads0, client.run(_thread_cpu))
    assert not res.failed, res.failed
    hot = overhead_account(_records(grid, tmp / "sweep_warm"), serial_rec, t_start, t_end, N_WORKERS)
    # the serial baseline once more after the sweeps: the machine's speed drifts over minutes on this
    # shared host, and the two serial runs bracket the sweeps (the baseline is their mean)
    serial_after = _time_serial(grid, tmp / "serial_after")
    load.append(os.getloadavg()[0])
    return {"serial": 0.5 * (serial + serial_after), "serial_runs": (serial, serial_after), "plain": plain, "par": par, "warm": warm, "n": len(grid.cases), "cold": cold, "hot": hot,
            "load": load, "cold_cpu": cold_cpu, "threads": threads, "hot_cpu": cpu_account(_records(grid, tmp / "sweep_warm"), serial_rec)}


def _goes_table_case(quick: bool, rows: int = 1):
    """(structure, |H| rows, I_d grid) of the GOES-like table: the main job's (``rows = 1``: one row at
    the initial |H|), or with the 3 |H| rows a solar-torque run of the same scenario covers (H0/3,
    H0, 3 H0: ``environment.solar.H_factor`` 3, :func:`spinevo.run.assembly.solar_H_range`)."""
    from spinevo.run.assembly import SOLAR_H_ROWS, table_grid, table_H_grid
    from spinevo.scenario import load_scenario

    scn = load_scenario(SCENARIOS / "goes8_detumble.toml")
    structure = scn.structure()
    I_B = np.asarray(structure.principal_inertia()[0], dtype=float)
    omega0, _ = scn.initial_state()
    H0 = float(np.linalg.norm(I_B * omega0))
    H_grid = table_H_grid(H0, None if rows == 1 else (H0 / 3.0, 3.0 * H0), SOLAR_H_ROWS)
    return structure, H_grid, table_grid(I_B, 3 if quick else scn.dissipation.table_points)


def _table_rows(quick: bool, rows: int = 1) -> dict:
    """The GOES-like table (:func:`_goes_table_case`) built serially and in parallel,
    :data:`TABLE_ROUNDS` rounds of the two alternating (so that a drift of the machine's speed hits
    both alike), on 2 Dask workers beside the running cluster, then on 2 forked local processes with
    the cluster closed; per round the wall times and their ratio, and the tables compared."""
    from dask.distributed import Client

    from spinevo.dissipation.table import build_table
    from spinevo.sweep.engine import local_cluster

    from spinevo.run.assembly import table_options

    structure, H_grid, grid = _goes_table_case(quick, rows)
    varying = H_grid.size > 1
    options = table_options()  # the main job's nodes: equivalent labels, the hinges' geometric stiffness

    def timed(**kw):
        t0 = time.perf_counter()
        table = build_table(structure, H_grid, grid, options, progress=None, varying_H=varying, **kw)
        return time.perf_counter() - t0, table

    def same(a, b) -> bool:
        return all(np.array_equal(getattr(a.law, k), getattr(b.law, k)) for k in ("P_table", "H_grid", "Id_grid"))

    dask_rounds, pool_rounds = [], []
    with local_cluster(N_WORKERS) as cluster, Client(cluster) as client:
        # warm the workers (imports, compiled kernels) on one node so both builds start warm
        build_table(structure, H_grid[:1], grid[:2], options, progress=None, client=client)
        build_table(structure, H_grid[:1], grid[:1], options, progress=None)
        for _ in range(TABLE_ROUNDS):
            t_serial, serial = timed()
            t_par, par = timed(client=client)
            assert same(serial, par), "the Dask table differs from the serial one"
            dask_rounds.append((t_serial, t_par))
    # the processes' baseline is measured again once the cluster is gone: the same conditions for both
    for _ in range(TABLE_ROUNDS):
        t_serial, serial = timed()
        t_pool, pool = timed(workers=N_WORKERS)
        assert same(serial, pool), "the local-process table differs from the serial one"
        pool_rounds.append((t_serial, t_pool))
    return {"dask": dask_rounds, "pool": pool_rounds, "n_nodes": H_grid.size * grid.size, "rows": H_grid.size}


def _median_round(rounds) -> tuple[float, float, float]:
    """(serial, parallel, speed-up) of the round whose speed-up is the median."""
    s, p = sorted(rounds, key=lambda r: r[0] / r[1])[len(rounds) // 2]
    return s, p, s / p


def main(quick: bool = False) -> dict:
    import os

    print(f"spinevo bench sweep{' (quick)' if quick else ''}: {N_WORKERS} local worker processes, "
          f"baselines serial in this process; 1-min load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory(prefix="spinevo-bench-sweep-") as tmp:
        m = _sweep_rows(quick, Path(tmp))
    serial, par, warm, n = m["serial"], m["par"], m["warm"], m["n"]
    eff = serial / (N_WORKERS * par)
    eff_warm = serial / (N_WORKERS * warm)
    over = (par - serial / N_WORKERS) / n
    over_warm = (warm - serial / N_WORKERS) / n
    s1, s2 = m["serial_runs"]
    drift = abs(s2 - s1) / serial
    print(f"  serial baseline: {s1:.1f} s before the sweeps, {s2:.1f} s after ({drift:.0%} apart; the mean is the "
          "baseline" + (", and the efficiencies below carry that uncertainty: the machine's speed drifted"
                        if drift > DRIFT_WARN else "") + ")")
    print(f"  sweep of {n} cases: serial {serial:.1f} s ({serial / n:.1f} s per case), "
          f"{N_WORKERS} workers {par:.1f} s -> efficiency {eff:.0%} (target >= {SWEEP_TARGET:.0%}: "
          f"{'met' if eff >= SWEEP_TARGET else 'NOT met'}); overhead {over:.2f} s per case "
          "(cluster start-up and first imports included)")
    print(f"    overhead per case: {_account_text(m['cold'], n, N_WORKERS)}")
    print(f"    CPU beyond the serial case: {m['cold_cpu'][0]:+.2f} s for a fresh worker's first case (imports, "
          f"kernel loads), {m['cold_cpu'][1]:+.2f} s for each other case")
    print(f"  the same sweep on a running cluster (workers warm): {warm:.1f} s -> efficiency {eff_warm:.0%}; "
          f"overhead {over_warm:.2f} s per case")
    print(f"    overhead per case: {_account_text(m['hot'], n, N_WORKERS)}")
    print(f"    CPU beyond the serial case: {m['hot_cpu'][0]:+.2f} s for a worker's first case of this sweep, "
          f"{m['hot_cpu'][1]:+.2f} s for each other case")
    if m["threads"][0] > 0.0:
        print(f"    worker threads (/proc): the task threads {m['threads'][0]:.1f} CPU s, Dask's own threads "
              f"(event loop, heartbeats, monitors) {m['threads'][1]:.2f} CPU s, for {n} cases")
    eff_plain = serial / (N_WORKERS * m["plain"])
    print(f"  the machine's ceiling: the same cases on {N_WORKERS} plain processes forked from this one (no Dask, "
          f"case k to process k mod {N_WORKERS}): {m['plain']:.1f} s -> efficiency {eff_plain:.0%}; the sweep reaches "
          f"{eff / eff_plain:.0%} of it cold, {eff_warm / eff_plain:.0%} warm (two cases at once cost each other what "
          "the machine's shared core resources take, with or without Dask)")
    print(f"  1-min load average {m['load'][0]:.2f} before the serial run, {m['load'][1]:.2f} after the sweeps")
    tables = {rows: _table_rows(quick, rows) for rows in (1, 3)}
    spread = lambda rounds: ", ".join(f"{a / b:.2f}x" for a, b in rounds)  # noqa: E731
    table_rows = []
    for rows, tab in tables.items():
        n_nodes = tab["n_nodes"]
        t_s, t_p, sp = _median_round(tab["dask"])
        t_s2, t_l, sp_l = _median_round(tab["pool"])
        what = ("GOES-like table (the main job's)" if rows == 1 else
                f"GOES-like table with the {tab['rows']} H rows of a solar-torque run")
        print(f"  {what}, {n_nodes} nodes, {TABLE_ROUNDS} rounds of serial and parallel builds alternating "
              f"(the median round's figures): serial {t_s:.2f} s beside the idle cluster, {N_WORKERS} Dask workers "
              f"{t_p:.2f} s -> speed-up {sp:.2f}x (target >= {TABLE_TARGET}x: {'met' if sp >= TABLE_TARGET else 'NOT met'}; "
              f"rounds {spread(tab['dask'])}); serial {t_s2:.2f} s with the cluster closed, {N_WORKERS} local processes "
              f"(build_table(workers=...), forked) {t_l:.2f} s -> {sp_l:.2f}x (rounds {spread(tab['pool'])}); tables "
              f"identical (1-min load average {os.getloadavg()[0]:.2f} after)")
        table_rows += [Row("sweep", f"{what} build, {n_nodes} nodes, {N_WORKERS} workers", t_p, "s",
                           "serial build in this process", sp, f">= {TABLE_TARGET}x", sp >= TABLE_TARGET),
                       Row("sweep", f"the same on {N_WORKERS} local processes (forked, no Dask)", t_l, "s",
                           "serial build in this process, cluster closed", sp_l, f">= {TABLE_TARGET}x",
                           sp_l >= TABLE_TARGET)]
    judged = serial / n >= 10.0  # the target's condition (cases sized to 15 s: the host's speed drifts)
    rows = [Row("sweep", f"sweep of {n} cases ({serial / n:.1f} s each), {N_WORKERS} workers, cluster start-up included",
                eff * 100.0, "% efficiency", "serial in this process", serial / par,
                f">= {SWEEP_TARGET:.0%} for cases >= 10 s", eff >= SWEEP_TARGET if judged else None),
            Row("sweep", f"the same on a running cluster ({N_WORKERS} warm workers)", eff_warm * 100.0, "% efficiency",
                "serial in this process", serial / warm, f">= {SWEEP_TARGET:.0%} for cases >= 10 s",
                eff_warm >= SWEEP_TARGET if judged else None),
            Row("sweep", f"the same cases on {N_WORKERS} plain forked processes (no Dask): the machine's ceiling",
                eff_plain * 100.0, "% efficiency", "serial in this process", serial / m["plain"], "", None)]
    rows += table_rows
    main_table = tables[1]
    return {"rows": rows, "efficiency": eff, "efficiency_plain": eff_plain,
            "table_speedup": _median_round(main_table["dask"])[2],
            "table_speedup_processes": _median_round(main_table["pool"])[2], "serial_runs": m["serial_runs"],
            "table_rounds": main_table, "tables": tables}

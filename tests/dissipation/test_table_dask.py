"""The dissipation table built node by node on Dask, and its per-node store.

Nodes are independent: the table built on two worker processes must equal the serial one bit for
bit (the same deterministic node computation), and a build that stopped part-way resumes from the
nodes it kept without recomputing them.
"""

import io
import math

import numpy as np
import pytest

import spinevo.dissipation.table as dt_mod
from spinevo.dissipation.table import TableOptions, bouc_wen_law, build_table, id_nodes
from spinevo.hysteresis.boucwen import BoucWen
from spinevo.structure.satellite import JointLaw, seed_satellite

OPT = TableOptions(steps_per_cycle=200)


@pytest.fixture(scope="module")
def case():
    s = seed_satellite("asymmetric", JointLaw(k=0.0, bouc_wen=BoucWen.seed(20.0, k=2.0, u_y=2e-3)), n_modes=4)
    I_B = s.principal_inertia()[0]
    return s, float(I_B[2] * 2 * math.pi / 10.0), id_nodes(I_B, n_lam=1, n_sam=2, inner=0.01, outer=0.8)


@pytest.fixture(scope="module")
def client(dask_client):
    return dask_client


def test_table_on_dask_equals_the_serial_table(case, client):
    s, H, grid = case
    serial = build_table(s, [H], grid, OPT, progress=None)
    log = io.StringIO()
    par = build_table(s, [H], grid, OPT, progress=log, client=client)
    np.testing.assert_array_equal(par.law.P_table, serial.law.P_table)
    np.testing.assert_array_equal(par.transient, serial.transient)
    assert par.law.digest == serial.law.digest
    assert "2 Dask workers" in log.getvalue() and f"[{grid.size}/{grid.size}]" in log.getvalue()


@pytest.mark.parametrize("where", ["dask", "processes"])
def test_an_equivalent_labelled_table_in_parallel_equals_the_serial_one(case, client, where, monkeypatch):
    """label = "equivalent" (the main job's tables): the rigid-equivalent map is one more task beside the
    nodes; the law (its grid is the map's labels) and the map equal the serial build's bit for bit, and
    the map was not computed again in this process."""
    s, H, grid = case
    opt = TableOptions(steps_per_cycle=200, label="equivalent")
    serial = build_table(s, [H], grid, opt, progress=None)
    here = []
    real = dt_mod.equivalent_rigid_map
    monkeypatch.setattr(dt_mod, "equivalent_rigid_map", lambda *a: here.append(1) or real(*a))
    par = build_table(s, [H], grid, opt, progress=None, **({"client": client} if where == "dask" else {"workers": 2}))
    for k in ("P_table", "H_grid", "Id_grid"):
        np.testing.assert_array_equal(getattr(par.law, k), getattr(serial.law, k))
    for k in ("H_major", "E_major", "H_int", "E_int"):
        np.testing.assert_array_equal(getattr(par.rigid_map, k), getattr(serial.rigid_map, k))
    # a call in the task (a pickled copy on a Dask worker, the inherited patch in a forked process)
    # appends to that process's copy of the list: only a call in this process lands here
    assert not here


def test_a_dask_build_keeps_every_node_and_a_rerun_reads_them(case, client, tmp_path):
    """Nodes go out in groups (fewer tasks); each node is still kept in node_dir (by the worker as
    it finishes, and by the client as it arrives), so a second build computes nothing."""
    s, H, grid = case
    par = build_table(s, [H], grid, OPT, progress=None, client=client, node_dir=tmp_path)
    assert len(list(tmp_path.glob("*.json"))) == grid.size
    log = io.StringIO()
    again = build_table(s, [H], grid, OPT, progress=log, client=client, node_dir=tmp_path)
    assert f"{grid.size} of {grid.size} nodes from" in log.getvalue()
    np.testing.assert_array_equal(again.law.P_table, par.law.P_table)


def test_builds_back_to_back_on_one_client_do_not_hang(case, client):
    """Two Dask builds of the same model, the second started as the first returns: with Dask's
    default content-hashed scatter the second reuses the key whose release is still in flight and
    waits forever (seen with distributed 2026.11: ``client.scatter(x, broadcast=True)`` twice in a
    row); each build's scatter has a key of its own. 60 s is ~100x what the two builds take."""
    from concurrent.futures import ThreadPoolExecutor

    from spinevo.appendage.model import reduce_satellite

    s, H, grid = case
    red = reduce_satellite(s)
    todo = [(0, 0, H, float(grid[0]))]
    got = []
    with ThreadPoolExecutor(1) as ex:
        fut = ex.submit(lambda: [dt_mod._nodes_on_dask(client, red, OPT, todo, lambda *a: got.append(a))
                                 for _ in range(3)])
        fut.result(timeout=60)
    assert len(got) == 3 and got[0][4] == got[1][4] == got[2][4]


def test_tasks_go_out_in_order_to_whichever_worker_is_free(client):
    """Greedy list scheduling (how the table's groups and a sweep's cases are submitted): the
    scheduler holds the tasks and hands the next one to the first worker that finishes, so they
    start in their order. Submitted one by one, the first four went out at once, two to a worker
    (their task group was still too small to be queued): here the second worker, done with task 1
    at 0.3 s, would start task 3 while task 2 waited behind task 0 until 0.5 s. Six tasks sleep
    (longest first, like the groups); greedy in order they start at 0, 0, 0.3, 0.5, 0.6, 0.75 s,
    so a start may precede its predecessor's only within 0.05 s (the scheduling latency, a few ms
    here) where they tie at 0."""
    import time

    from dask.distributed import get_task_stream

    from spinevo.sweep.engine import submit_in_order

    sleeps = [0.5, 0.3, 0.3, 0.25, 0.2, 0.2]
    with get_task_stream(client) as ts:
        client.gather(submit_in_order(client, time.sleep, sleeps, name="spinevo-test-sleep"))
    starts = {}
    for rec in ts.data:
        if rec["key"].startswith("spinevo-test-sleep"):
            starts[int(rec["key"].rsplit("-", 1)[1])] = min(s["start"] for s in rec["startstops"]
                                                              if s["action"] == "compute")
    assert sorted(starts) == list(range(len(sleeps)))
    t = [starts[k] - starts[0] for k in range(len(sleeps))]
    assert all(t[k + 1] >= t[k] - 0.05 for k in range(len(t) - 1)), t
    assert t[2] > 0.25 and t[3] > 0.45, t  # task 2 waited for the first free worker, task 3 for the next


@pytest.mark.parametrize("n, workers", [(1, 2), (2, 2), (5, 1), (32, 2), (33, 2), (100, 4), (7, 16)])
def test_guided_groups_cover_the_order_and_shrink_to_single_nodes(n, workers):
    """The groups are the order cut into consecutive pieces (every node once, longest-first kept),
    none larger than 1/(2 workers) of what is left when it is handed out (so the work still to hand
    out always exceeds what one worker holds), non-increasing, ending in a single node; 32 nodes on
    2 workers make 10 tasks instead of 32."""
    order = list(range(n))
    groups = dt_mod._guided_groups(order, workers)
    assert [x for g in groups for x in g] == order
    sizes = [len(g) for g in groups]
    left = n - np.concatenate([[0], np.cumsum(sizes)[:-1]])
    assert all(1 <= sz <= max(1, math.ceil(r / (2 * workers))) for sz, r in zip(sizes, left))
    assert sizes == sorted(sizes, reverse=True) and sizes[-1] == 1
    if (n, workers) == (32, 2):
        assert len(groups) == 10


def test_an_interrupted_build_resumes_from_its_kept_nodes(case, tmp_path, monkeypatch):
    """The third node raises (as a Ctrl-C would): the first two are kept; the rerun computes only
    the missing nodes and gives the table of an uninterrupted build."""
    s, H, grid = case
    real = dt_mod.node_power
    calls = []

    def flaky(reduced, H_, Id, options=None):
        calls.append(Id)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(reduced, H_, Id, options)

    monkeypatch.setattr(dt_mod, "node_power", flaky)
    with pytest.raises(KeyboardInterrupt):
        bouc_wen_law(s, [H], grid, OPT, cache_dir=tmp_path, progress=None)
    kept = list((tmp_path / "dissipation" / "nodes").glob("*/*.json"))
    assert len(kept) == 2
    calls.clear()
    monkeypatch.setattr(dt_mod, "node_power", lambda *a, **k: calls.append(a[2]) or real(*a, **k))
    log = io.StringIO()
    law = bouc_wen_law(s, [H], grid, OPT, cache_dir=tmp_path, progress=log)
    assert len(calls) == grid.size - 2 and f"2 of {grid.size} nodes from" in log.getvalue()
    np.testing.assert_array_equal(law.P_table, build_table(s, [H], grid, OPT, progress=None).law.P_table)


def test_an_unreadable_kept_node_is_computed_again(case, tmp_path):
    s, H, grid = case
    first = bouc_wen_law(s, [H], grid, OPT, cache_dir=tmp_path, progress=None)
    node_files = sorted((tmp_path / "dissipation" / "nodes").glob("*/*.json"))
    node_files[0].write_text("{not json")
    for f in (tmp_path / "dissipation").glob("*.npz"):
        f.unlink()  # drop the whole-table cache so the nodes are read
    again = bouc_wen_law(s, [H], grid, OPT, cache_dir=tmp_path, progress=None)
    np.testing.assert_array_equal(again.P_table, first.P_table)


def test_the_longest_shakedown_is_handed_out_first():
    """The Dask build submits nodes nearest a principal axis first (list scheduling, longest first)
    because the shakedown is slowest there: on a grid from 0.5 % to 90 % of each regime's width,
    the node that needs the most shakedown cycles is the first one handed out."""
    s = seed_satellite("asymmetric", JointLaw(k=0.0, bouc_wen=BoucWen.seed(20.0, k=2.0, u_y=2e-3)), n_modes=4)
    I_B = s.principal_inertia()[0]
    H = float(I_B[2] * 2 * math.pi / 10.0)
    grid = id_nodes(I_B, n_lam=3, n_sam=3, inner=0.005, outer=0.9)
    table = build_table(s, [H], grid, OPT, progress=None)
    order = dt_mod._longest_first([(0, j, H, float(x)) for j, x in enumerate(grid)], I_B)
    distance = [dt_mod._axis_distance(I_B, g[3]) for g in order]
    assert np.all(np.diff(distance) > -1e-9)
    first = order[0][1]
    assert table.transient[0, first] == table.transient.max() > table.transient.min()


def test_table_on_local_processes_equals_the_serial_table(case, tmp_path):
    """The nodes on 2 local processes (forked on Linux): the same table bit for bit, every node kept
    in node_dir as it arrives, and a second build reads them all instead of computing."""
    s, H, grid = case
    serial = build_table(s, [H], grid, OPT, progress=None)
    log = io.StringIO()
    par = build_table(s, [H], grid, OPT, progress=log, workers=2, node_dir=tmp_path)
    np.testing.assert_array_equal(par.law.P_table, serial.law.P_table)
    np.testing.assert_array_equal(par.transient, serial.transient)
    assert "2 local processes" in log.getvalue() and len(list(tmp_path.glob("*.json"))) == grid.size
    log = io.StringIO()
    again = build_table(s, [H], grid, OPT, progress=log, workers=2, node_dir=tmp_path)
    assert f"{grid.size} of {grid.size} nodes from" in log.getvalue()
    np.testing.assert_array_equal(again.law.P_table, serial.law.P_table)


def test_a_failing_node_on_local_processes_raises_its_own_error(case):
    """A node's error in a worker process reaches the caller as itself (here an I_d off the range)."""
    from spinevo.appendage.model import reduce_satellite
    from spinevo.errors import ParameterError

    s, H, grid = case
    todo = [(0, 0, H, float(grid[0])), (0, 1, H, 1e9)]
    with pytest.raises(ParameterError, match="I_d"):
        dt_mod._nodes_on_processes(2, reduce_satellite(s), OPT, todo, lambda *a: None)


@pytest.mark.parametrize("bad", [0, -1, 1.5, True])
def test_workers_must_be_a_positive_integer(case, bad):
    s, H, grid = case
    with pytest.raises(Exception, match="workers"):
        build_table(s, [H], grid, OPT, progress=None, workers=bad)


def _build_with_workers(s, H, grid):
    import io as _io
    log = _io.StringIO()
    return build_table(s, [H], grid, OPT, progress=log, workers=2).law.P_table, log.getvalue()


def test_a_daemonic_process_builds_serially(case, client):
    """Inside a Dask worker (a daemonic process, as when a sweep case builds its table) workers=2
    falls back to the serial build (a daemon may not start children) and gives the same table."""
    s, H, grid = case
    P, log = client.submit(_build_with_workers, s, H, grid, pure=False).result()
    np.testing.assert_array_equal(P, build_table(s, [H], grid, OPT, progress=None).law.P_table)
    assert "local processes" not in log

"""`spinevo bench all`: every benchmark's rows in one table, a failing benchmark reported, not fatal."""

import math
import sys
import types

from spinevo.benchmarks import Row
from spinevo.benchmarks import all as bench_all
from spinevo.cli import benchmark_names


def _fake(monkeypatch, name, main):
    mod = types.ModuleType(f"spinevo.benchmarks.{name}")
    mod.main = main
    monkeypatch.setitem(sys.modules, mod.__name__, mod)


def test_rows_of_every_benchmark_end_in_one_table_and_a_failure_is_a_row(monkeypatch, capsys):
    _fake(monkeypatch, "_ok", lambda quick: {"rows": [Row("_ok", "speed", 2.5e4, "rot/s", "python", 12.0,
                                                          ">= 1e4 rot/s", True)]})

    def broken(quick):
        raise RuntimeError("the machine caught fire")

    _fake(monkeypatch, "_broken", broken)
    _fake(monkeypatch, "_silent", lambda quick: None)
    out = bench_all.main(quick=True, only=["_ok", "_broken", "_silent"])
    printed = capsys.readouterr().out
    rows = out["rows"]
    assert [r.benchmark for r in rows] == ["_ok", "_broken", "_silent"]
    assert rows[1].met is False and "RuntimeError: the machine caught fire" in rows[1].quantity
    assert rows[2].met is None and "no table rows" in rows[2].quantity
    table = printed[printed.index("| benchmark"):]
    lines = [ln for ln in table.splitlines() if ln.startswith("|")]
    assert len(lines) == 2 + 3  # header, rule, one line per row
    assert "2.5e+04 rot/s" in lines[2] and "12x" in lines[2] and "| met" in lines[2]
    assert "NOT met" in lines[3]
    assert "1 of 2 targets met." in printed


def test_all_runs_every_other_benchmark_module():
    assert "all" in benchmark_names()
    assert "all" not in bench_all.names()
    assert set(bench_all.names()) == set(benchmark_names()) - {"all"}


def test_row_cells_leave_missing_ratio_and_target_blank():
    cells = Row("x", "q", 1.0, "s").cells()
    assert cells[4] == "" and cells[5] == "" and cells[6] == ""
    assert math.isnan(Row("x", "q", 1.0, "s").ratio)

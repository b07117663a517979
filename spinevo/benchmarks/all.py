"""Benchmark: every benchmark in turn, then one table (name, figure, baseline, ratio, target, met).

The project's performance dashboard. Each benchmark runs in this process, one after another (so
they do not compete for the machine's cores), prints its own detailed report as ``spinevo bench
NAME`` does, and returns its rows (:class:`spinevo.benchmarks.Row`); the table at the end collects
them, as Markdown so that it can be pasted into the README. A benchmark that raises is reported
as a failed row and the others still run. ``--quick`` passes ``quick=True`` to each (shorter spans:
the figures are then indicative, not the targets' conditions).

Full run: ~20–30 min on 2 cores (the flexible, seed and sweep benchmarks dominate).
"""

from __future__ import annotations

import importlib
import math
import sys
import time
import traceback

from spinevo.benchmarks import Row

HEADER = ["benchmark", "quantity", "figure", "baseline", "ratio", "target", ""]


def table(rows: list[Row]) -> str:
    """The rows as a Markdown table (one line per row, header first)."""
    cells = [HEADER] + [r.cells() for r in rows]
    width = [max(len(c[k]) for c in cells) for k in range(len(HEADER))]
    lines = ["| " + " | ".join(c[k].ljust(width[k]) for k in range(len(HEADER))) + " |" for c in cells]
    lines.insert(1, "|" + "|".join("-" * (w + 2) for w in width) + "|")
    return "\n".join(lines)


def names() -> list[str]:
    """The benchmarks ``all`` runs: every other module of the package, in name order."""
    from spinevo.cli import benchmark_names

    return [n for n in benchmark_names() if n != "all"]


def main(quick: bool = False, only: list[str] | None = None) -> dict:
    """Run the benchmarks (``only``: a subset by name), print each report, then the table."""
    todo = names() if only is None else list(only)
    rows: list[Row] = []
    walls = {}
    for name in todo:
        print(f"\n== bench {name}{' (quick)' if quick else ''}", flush=True)
        t0 = time.perf_counter()
        try:
            out = importlib.import_module(f"spinevo.benchmarks.{name}").main(quick=quick)
        except KeyboardInterrupt:
            raise
        except Exception as exc:  # one broken benchmark must not hide the others
            traceback.print_exc(file=sys.stderr)
            rows.append(Row(name, f"FAILED: {type(exc).__name__}: {exc}"[:120], math.nan, "", met=False))
            continue
        finally:
            walls[name] = time.perf_counter() - t0
        got = (out or {}).get("rows") if isinstance(out, dict) else None
        if not got:
            rows.append(Row(name, "reports no table rows (see its printout above)", walls[name], "s wall"))
        else:
            rows.extend(got)
    print(f"\n== spinevo bench all{' (quick)' if quick else ''}: {sum(walls.values()):.0f} s "
          f"({', '.join(f'{n} {w:.0f} s' for n, w in walls.items())})\n", flush=True)
    print(table(rows), flush=True)
    n_met = sum(r.met is True for r in rows)
    n_target = sum(r.met is not None for r in rows)
    print(f"\n{n_met} of {n_target} targets met.", flush=True)
    return {"rows": rows, "walls": walls}


if __name__ == "__main__":  # pragma: no cover
    main(quick="--quick" in sys.argv[1:])

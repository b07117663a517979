"""An interrupt that lands on any line between a chunk's file and its checkpoint leaves a partial
``result.nc`` that ends exactly at the checkpoint (the state ``--resume`` continues from)."""

import inspect
import signal
import sys
from pathlib import Path

import pytest

from spinevo.result import Result
from spinevo.run import runner
from spinevo.run.outdir import Checkpoint
from spinevo.scenario import load_scenario

DEMO = Path(__file__).resolve().parents[2] / "scenarios" / "demo.toml"


def _lines_after_the_chunk_file():
    """Line numbers of ``runner._one_chunk`` from the chunk file's save to the safe point after the
    checkpoint (the stretch where a Ctrl-C must not split the chunk from its checkpoint)."""
    src, first = inspect.getsourcelines(runner._one_chunk)
    start = first + next(i for i, t in enumerate(src) if "chunk=True" in t)
    end = first + next(i for i, t in enumerate(src) if "the right moment to stop" in t)
    code_lines = {ln for _, _, ln in runner._one_chunk.__code__.co_lines() if ln is not None}
    return sorted(ln for ln in code_lines if start <= ln <= end)


def _interrupt_at(line: int, chunk: int):
    """A tracer that raises SIGINT (the real handler runs) when ``_one_chunk`` reaches ``line`` for ``chunk``."""
    code, fired = runner._one_chunk.__code__, []

    def local(frame, event, arg):
        if event == "line" and frame.f_lineno == line and not fired and frame.f_locals.get("k") == chunk:
            fired.append(line)
            signal.raise_signal(signal.SIGINT)
        return local

    def tracer(frame, event, arg):
        return local if frame.f_code is code else None

    return tracer, fired


def test_an_interrupt_on_any_line_after_a_chunk_leaves_the_result_at_the_checkpoint(tmp_path):
    """For every line from the second chunk's file to the safe point after its checkpoint, a SIGINT
    delivered there (through spinevo's own handler, in this process) ends the run with
    KeyboardInterrupt, and the partial result.nc ends at the checkpoint's time, status "interrupted".
    Before the fix, a signal between the chunk joining the results and the checkpoint's write left the
    result one chunk ahead of the checkpoint (seen once in 20 random Ctrl-C trials)."""
    scn = load_scenario(DEMO).with_overrides({"solver.horizon_h": 6.0, "output.plots": False,
                                               "solver.save_every_min": 5.0})
    lines = _lines_after_the_chunk_file()
    assert len(lines) >= 10  # precondition: the stretch is found in the source
    hit = 0
    for line in lines:
        out = tmp_path / f"line{line}"
        tracer, fired = _interrupt_at(line, 1)
        sys.settrace(tracer)
        try:
            with pytest.raises(KeyboardInterrupt):
                runner.run_scenario(scn, out, progress=False, summary=False, plots=False, overwrite=True)
        except BaseException:
            if fired:
                raise
            continue  # a line this run does not execute (e.g. the failed-chunk branch): nothing to check
        finally:
            sys.settrace(None)
        hit += 1
        ck = Checkpoint.load(out / "checkpoint.json")
        part = Result.load(out / "result.nc")
        assert part.status == "interrupted", (line, part.status)
        assert float(part.dataset["time"].values[-1]) == ck.t, (line, float(part.dataset["time"].values[-1]), ck.t)
    assert hit >= 8, f"only {hit} lines were interrupted"

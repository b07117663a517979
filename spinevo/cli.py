"""Command-line entry point ``spinevo``.

Subcommands are thin: they parse arguments, resolve names to the library or validation code that
does the work, and turn :class:`spinevo.errors.SpinevoError` into a one-paragraph message and a
non-zero exit status instead of a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import pkgutil
import sys
import time
from pathlib import Path

from spinevo import __version__
from spinevo.errors import SpinevoError


def validation_root() -> Path:
    """Folder holding the ``validation/<claim>/run.py`` scripts (the source checkout's)."""
    return Path(__file__).resolve().parent.parent / "validation"


def validation_names() -> list[str]:
    """Names accepted by ``spinevo validate``: folders of ``validation/`` with a ``run.py``."""
    root = validation_root()
    if not root.is_dir():
        return []
    return sorted(p.parent.name.replace("_", "-") for p in root.glob("*/run.py"))


def load_validation(name: str):
    """Import ``validation/<name>/run.py`` as a module (names use ``-`` or ``_``)."""
    folder = validation_root() / name.replace("-", "_")
    script = folder / "run.py"
    if not script.is_file():
        known = ", ".join(validation_names()) or "(none found)"
        raise SpinevoError(
            f"unknown validation {name!r}: no file {script}. Known validations: {known}. "
            "The validation scripts live in the source checkout; install with `pip install -e .`."
        )
    mod_name = f"spinevo_validation_{folder.name}"
    spec = importlib.util.spec_from_file_location(mod_name, script)
    module = importlib.util.module_from_spec(spec)
    # registered before execution: dataclasses (and pickling) resolve names via sys.modules
    sys.modules[mod_name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        sys.modules.pop(mod_name, None)
        raise
    return module


def benchmark_names() -> list[str]:
    import spinevo.benchmarks as pkg

    return sorted(m.name for m in pkgutil.iter_modules(pkg.__path__) if not m.name.startswith("_"))


def _cmd_validate(args: argparse.Namespace) -> int:
    names = args.names or validation_names()
    modules = [(name, load_validation(name)) for name in names]  # unknown names fail before any run
    failed = []
    for name, module in modules:
        out = Path(args.out) / name.replace("-", "_") if args.out else None
        print(f"== validate {name}{' (fast)' if args.fast else ''}", flush=True)
        wall0 = time.perf_counter()
        try:
            module.main(fast=args.fast, out=out)
        except AssertionError as exc:  # a physical claim of the validation failed: report, go on
            failed.append(name)
            print(f"spinevo: validation {name} FAILED: {exc}", file=sys.stderr, flush=True)
        else:
            print(f"== validate {name}: PASS ({time.perf_counter() - wall0:.0f} s)", flush=True)
    if failed:
        print(f"spinevo: {len(failed)} of {len(modules)} validations failed: {', '.join(failed)}",
              file=sys.stderr)
        return 1
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    known = benchmark_names()
    if args.name not in known:
        raise SpinevoError(f"unknown benchmark {args.name!r}; expected one of: {', '.join(known)}")
    module = importlib.import_module(f"spinevo.benchmarks.{args.name}")
    module.main(quick=args.quick)
    return 0


class _plain_warnings:
    """Show warnings raised by `run`/`stream` as one ``spinevo: warning: ...`` line each."""

    def __enter__(self):
        import warnings

        self._ctx = warnings.catch_warnings()
        self._ctx.__enter__()
        warnings.showwarning = lambda message, *a, **k: print(f"spinevo: warning: {message}",
                                                              file=sys.stderr, flush=True)
        return self

    def __exit__(self, *exc):
        return self._ctx.__exit__(*exc)


def _cmd_run(args: argparse.Namespace) -> int:
    with _plain_warnings():
        return _run(args)


def _cmd_stream(args: argparse.Namespace) -> int:
    with _plain_warnings():
        return _stream(args)


def _run(args: argparse.Namespace) -> int:
    from spinevo.runner import run_scenario

    out = Path(args.out) if args.out else Path("results") / Path(args.scenario).stem
    try:
        run_scenario(args.scenario, out, stream=args.stream, rrd=args.rrd, resume=args.resume,
                     max_frames=args.max_frames)
    except KeyboardInterrupt:
        newline = "\n" if sys.stderr.isatty() else ""  # end the progress bar's line first
        print(f"{newline}spinevo: interrupted; the partial result and a checkpoint are in {out}; "
              f"continue with `spinevo run {args.scenario} -o {out} --resume`", file=sys.stderr)
        return 130
    print(f"results in {out}: result.nc, plots/*.png" + (f", {args.rrd}" if args.rrd else ""))
    return 0


def _stream(args: argparse.Namespace) -> int:
    from spinevo.result import Result
    from spinevo.stream import DEFAULT_ADDRESS, stream_result

    result = Result.load(args.result)
    address = None if args.rrd else (args.address or DEFAULT_ADDRESS)
    n = stream_result(result.to_dataset(), rrd=args.rrd, address=address, max_frames=args.max_frames)
    where = args.rrd if args.rrd else address
    print(f"streamed {n} frames to {where}" if n else "nothing streamed (no viewer listening, no --rrd)")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="spinevo",
        description="Spin evolution of defunct satellites with Bouc-Wen structural dissipation feedback.",
    )
    parser.add_argument("--version", action="version", version=f"spinevo {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser("validate", help="run validation claims (seed paper, analytic checks, ...)")
    p.add_argument("names", nargs="*", metavar="NAME",
                   help="validation names (default: all); known: " + (", ".join(validation_names()) or "none"))
    p.add_argument("--fast", action="store_true", help="reduced version (each under a minute)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: validation/<name>/output)")
    p.set_defaults(func=_cmd_validate)

    p = sub.add_parser("bench", help="print benchmark timings and ratios against an in-process baseline")
    p.add_argument("name", metavar="NAME", help="benchmark name")
    p.add_argument("--quick", action="store_true", help="shorter problem, for smoke testing")
    p.set_defaults(func=_cmd_bench)

    p = sub.add_parser("run", help="run a scenario: result netCDF, standard plots, summary, optional live view",
                       description="Integrate a scenario in checkpointed chunks; write result.nc, plots/*.png "
                                   "and a checkpoint into OUT, and print a summary.")
    p.add_argument("scenario", metavar="SCENARIO.toml", help="scenario file")
    p.add_argument("-o", "--out", metavar="OUT", help="output folder (default: results/<scenario file stem>)")
    p.add_argument("--stream", nargs="?", const=True, default=None, metavar="ADDR",
                   help="stream live to a Rerun viewer (default address rerun+http://127.0.0.1:9876/proxy; "
                        "start one with `rerun`); a missing viewer is a warning")
    p.add_argument("--rrd", metavar="FILE", help="also write the Rerun recording to FILE (open with `rerun FILE`)")
    p.add_argument("--resume", action="store_true", help="continue an interrupted run from OUT/checkpoint.json")
    p.add_argument("--max-frames", type=int, default=None, metavar="N",
                   help="Rerun frame budget (default: the scenario's output.max_frames)")
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("stream", help="replay a saved result in a Rerun viewer or into an .rrd file")
    p.add_argument("result", metavar="RESULT.nc", help="result file written by `spinevo run`")
    target = p.add_mutually_exclusive_group()
    target.add_argument("--rrd", metavar="FILE", help="write a Rerun recording file instead of streaming live")
    target.add_argument("--address", metavar="ADDR",
                        help="viewer gRPC address (default rerun+http://127.0.0.1:9876/proxy)")
    p.add_argument("--max-frames", type=int, default=2000, metavar="N", help="frame budget (default 2000)")
    p.set_defaults(func=_cmd_stream)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    try:
        return args.func(args)
    except SpinevoError as exc:
        print(f"spinevo: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("spinevo: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())

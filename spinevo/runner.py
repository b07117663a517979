"""``spinevo run``: integrate a scenario in checkpointed chunks and write result, plots and summary.

A run is cut into chunks at fixed save-time indices that depend only on the scenario (every
``saves_per_chunk`` save times). Each chunk calls :func:`spinevo.evolve.evolve` from the previous
chunk's end state, so the integrator restarts at the same boundaries whether or not the run was
interrupted: a resumed run is bit-for-bit equal to an uninterrupted one.

After every chunk the runner writes ``chunks/chunk_<k>.nc`` and ``checkpoint.json`` (last state,
scenario digest, chunking), each atomically. Ctrl-C or an exception stacks the completed chunks
into a valid partial ``result.nc`` (status ``"interrupted"``/``"error"``) before re-raising;
``resume=True`` continues after the last checkpointed chunk and refuses a changed scenario.

Output folder layout::

    result.nc, result.run.json   the Result (see spinevo.result) and its volatile provenance
    checkpoint.json              last completed chunk and state
    chunks/chunk_00000.nc ...    per-chunk results (a crash leaves these readable)
    windows/window_0.nc ...      flexible windows (spinevo.windows), also embedded in result.nc
    plots/*.png                  standard figures (spinevo.plots)

Flexible windows: a ``[[flexible_window]]`` starting at t_w is run (:func:`spinevo.windows.run_window`)
from the long-horizon state at t_w: the saved state when t_w is a save time, else a side
integration from the last save time before t_w, so the long-horizon result is bit-for-bit the
same with or without windows. The window is a diagnostic zoom: the long-horizon run continues
from its own state. A chunk is checkpointed only after its windows are written, so a resumed run
re-runs an unfinished window and equals an uninterrupted run.
"""

from __future__ import annotations

import json
import math
import os
import socket
import sys
import warnings
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from spinevo.errors import SpinevoError, check
from spinevo.progress import ChunkProgress, ProgressPrinter, WallClock
from spinevo.result import REGIME_CODES, Result, display_geometry, load_chunks, stack

CHECKPOINT_FORMAT = 1
_REGIME_NAMES = {v: k for k, v in REGIME_CODES.items()}


def _evolve():
    """The integrator entry point (resolved lazily so importing the runner stays cheap)."""
    from spinevo.evolve import evolve

    return evolve


def default_saves_per_chunk(n_save: int, target_chunks: int = 20) -> int:
    """Save intervals per chunk so a run has about ``target_chunks`` chunks (>= 1 interval)."""
    return max(1, math.ceil((n_save - 1) / target_chunks))


def chunk_slices(n_save: int, saves_per_chunk: int) -> list[tuple[int, int]]:
    """Inclusive (first, last) save indices of each chunk; consecutive chunks share a boundary."""
    check(n_save >= 2, "number of save times", n_save, "at least 2 (start and end)")
    check(saves_per_chunk >= 1, "saves_per_chunk", saves_per_chunk, "an integer >= 1")
    bounds = list(range(0, n_save - 1, saves_per_chunk)) + [n_save - 1]
    return list(zip(bounds[:-1], bounds[1:]))


@dataclass(frozen=True)
class Checkpoint:
    """State after the last completed chunk (JSON floats round-trip float64 exactly)."""

    scenario_digest: str
    saves_per_chunk: int
    n_chunks: int
    chunks_done: int
    t: float
    omega_BN_B: tuple
    q_BN: tuple
    E_diss: float

    def save(self, path: Path) -> None:
        data = {"format": CHECKPOINT_FORMAT, **self.__dict__,
                "omega_BN_B": list(self.omega_BN_B), "q_BN": list(self.q_BN)}
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(json.dumps(data, indent=2))
        os.replace(tmp, path)

    @classmethod
    def load(cls, path: Path) -> "Checkpoint":
        try:
            data = json.loads(Path(path).read_text())
        except (OSError, ValueError) as exc:
            raise SpinevoError(f"cannot read checkpoint {path}: {exc}") from exc
        if data.pop("format", None) != CHECKPOINT_FORMAT:
            raise SpinevoError(f"checkpoint {path} has an unknown format; run again without --resume")
        data["omega_BN_B"] = tuple(data["omega_BN_B"])
        data["q_BN"] = tuple(data["q_BN"])
        return cls(**data)


def _as_scenario(scenario):
    if isinstance(scenario, (str, Path)):
        from spinevo.scenario import load_scenario

        return load_scenario(scenario)
    return scenario


def _save_times(scenario) -> np.ndarray:
    ts = np.asarray(scenario.save_times(), dtype=float)
    if ts.size == 0 or ts[0] != 0.0:
        ts = np.concatenate([[0.0], ts])  # the initial state is always recorded
    return ts


def run_scenario(scenario, out_dir, *, stream=None, rrd=None, resume: bool = False, progress=True,
                 saves_per_chunk: int | None = None, max_frames: int | None = None,
                 plots: bool | None = None, summary: bool = True) -> Result:
    """Run a scenario in checkpointed chunks; write result, plots and summary into ``out_dir``.

    Parameters
    ----------
    scenario : Scenario or path
        A loaded :class:`spinevo.scenario.Scenario` or the path of its TOML file.
    out_dir : path
        Output folder (created).
    stream : None, True or str
        Live-stream to a Rerun viewer: True for the local default address, or a gRPC URL.
        A viewer that is not listening costs one warning.
    rrd : path, optional
        Also write the Rerun recording to this ``.rrd`` file.
    resume : bool
        Continue from ``out_dir/checkpoint.json``; refused if the scenario digest differs.
    progress : bool or callable
        True: bar on a terminal, log lines otherwise (stderr); False: silent; a callable is
        called with a :class:`spinevo.progress.ChunkProgress` after each checkpointed chunk.
    saves_per_chunk : int, optional
        Save intervals per chunk (default: about 20 chunks, so a crash loses at most ~5 % of the
        run). Part of the checkpoint: a resume must use the same value.
    max_frames : int, optional
        Frame budget of the Rerun stream (default: the scenario's ``output.max_frames``, else 2000).
    plots : bool, optional
        Write the standard PNGs (default: the scenario's ``output.plots``, else True).
    summary : bool
        Print the summary to stdout.

    Returns
    -------
    Result
        The stacked result, also saved as ``out_dir/result.nc``.
    """
    scenario = _as_scenario(scenario)
    out_dir = Path(out_dir)
    chunk_dir = out_dir / "chunks"
    chunk_dir.mkdir(parents=True, exist_ok=True)
    win_dir = out_dir / "windows"
    ckpt_path = out_dir / "checkpoint.json"
    digest = str(scenario.digest)
    I_B = np.asarray(scenario.I_B, dtype=float)
    ts = _save_times(scenario)
    spc = int(saves_per_chunk) if saves_per_chunk is not None else default_saves_per_chunk(ts.size)
    slices = chunk_slices(ts.size, spc)
    output = getattr(scenario, "output", None)
    if max_frames is None:
        max_frames = int(getattr(output, "max_frames", 2000) or 2000)
    if plots is None:
        plots = bool(getattr(output, "plots", True))
    check(int(max_frames) >= 1, "max_frames", max_frames, "an integer >= 1")
    windows = tuple(getattr(scenario, "flexible_windows", ()) or ())
    structure = _window_structure(scenario, I_B) if windows else None
    window_chunk = _assign_windows(windows, ts, slices)
    if progress and getattr(getattr(scenario, "dissipation", None), "law", None) == "bouc_wen":
        print("spinevo run: building Bouc–Wen dissipation table (cached) …", file=sys.stderr, flush=True)
    law = scenario.dissipation_law()
    settings = scenario.solver_settings()
    evolve = _evolve()
    hook = ProgressPrinter() if progress is True else (progress or None)
    if hook is not None and not callable(hook):
        raise SpinevoError(f"progress = {progress!r} is invalid: expected True, False or a callable")

    results: list[Result] = []
    if resume:
        if not ckpt_path.is_file():
            raise SpinevoError(f"cannot resume: no checkpoint {ckpt_path}; run without --resume first")
        ck = Checkpoint.load(ckpt_path)
        if ck.scenario_digest != digest:
            raise SpinevoError(
                f"cannot resume from {ckpt_path}: it was written for scenario digest "
                f"{ck.scenario_digest[:16]}…, but this scenario has digest {digest[:16]}… (the scenario "
                "changed since the interrupted run); run without --resume to start afresh")
        if ck.saves_per_chunk != spc or ck.n_chunks != len(slices):
            raise SpinevoError(
                f"cannot resume from {ckpt_path}: it used saves_per_chunk = {ck.saves_per_chunk} "
                f"({ck.n_chunks} chunks), this run asks for {spc} ({len(slices)} chunks)")
        results = [Result.load(chunk_dir / f"chunk_{k:05d}.nc") for k in range(ck.chunks_done)]
        done_windows = [_load_window(win_dir, j) for j, k in enumerate(window_chunk) if k < ck.chunks_done]
        omega, q, E0 = np.array(ck.omega_BN_B), np.array(ck.q_BN), float(ck.E_diss)
        start = ck.chunks_done
    else:
        for old in [*chunk_dir.glob("chunk_*.nc"), *chunk_dir.glob("chunk_*.run.json")]:
            old.unlink()
        ckpt_path.unlink(missing_ok=True)
        for old in win_dir.glob("window_*.nc"):
            old.unlink()
        done_windows = []
        omega, q = (np.asarray(x, dtype=float) for x in scenario.initial_state())
        E0, start = 0.0, 0

    extra = {"saves_per_chunk": spc, "n_chunks": len(slices), "scenario_file": _source(scenario)}
    geometry = _geometry_json(scenario)
    clock = WallClock()
    f0 = ts[slices[start][0]] / ts[-1] if start < len(slices) else 1.0
    want_stream = stream not in (None, False) or rrd is not None
    streamer = None
    try:
        if want_stream and results:
            streamer, want_stream = _open_live(results, stream, rrd, max_frames, len(slices), geometry,
                                               done_windows, len(windows)), False
        for k in range(start, len(slices)):
            a, b = slices[k]
            t_a = ts[a]
            t_rel = ts[a:b + 1] - t_a
            traj = evolve(omega, q, I_B, law, float(t_rel[-1]), settings, t_save=t_rel)
            if len(traj.t) == b - a + 1 and traj.status == "ok":
                for j in (j for j, kk in enumerate(window_chunk) if kk == k):
                    if progress:
                        print(f"spinevo run: flexible window {j}: {_duration(float(windows[j].duration))} "
                              f"of the Exudyn model from t = {_duration(float(windows[j].start))} …",
                              file=sys.stderr, flush=True)
                    state = _state_at(traj, t_rel, float(windows[j].start) - t_a, I_B, law, settings, evolve)
                    wds = _run_one_window(structure, state, I_B, windows[j], j, win_dir)
                    done_windows.append(wds)
                    if streamer is not None:
                        streamer.send_window(wds, max_frames)
            rows = slice(0, None) if k == 0 else slice(1, None)  # the boundary row is the previous chunk's last
            piece = Result.from_trajectory(
                _rows(traj, rows), I_B, scenario=scenario,
                t=ts[a:b + 1][rows] if len(traj.t) == b - a + 1 else None,
                E_diss_offset=E0, extra_provenance=extra)
            piece.save(chunk_dir / f"chunk_{k:05d}.nc")
            results.append(piece)
            if piece.status != "ok" or len(traj.t) != b - a + 1:
                raise _ChunkFailed(piece.status, f"chunk {k} ({t_a:.6g} s to {ts[b]:.6g} s): {piece.message}")
            omega = np.asarray(traj.omega_BN_B[-1], dtype=float)
            q = np.asarray(traj.q_BN[-1], dtype=float)
            E0 = float(piece.dataset["E_diss"].values[-1])
            Checkpoint(digest, spc, len(slices), k + 1, float(ts[b]), tuple(map(float, omega)),
                       tuple(map(float, q)), E0).save(ckpt_path)
            if want_stream:  # first chunk of this session: open (replays every chunk done so far)
                streamer, want_stream = _open_live(results, stream, rrd, max_frames, len(slices), geometry,
                                                   done_windows, len(windows)), False
            elif streamer is not None:
                streamer.send(piece.dataset, max(1, max_frames // len(slices)))
            if hook is not None:
                hook(_progress_info(piece, k, len(slices), ts[-1], clock(), f0))
    except _ChunkFailed as exc:
        final = _finish(results, out_dir, scenario, exc.status, str(exc), plots, resume, start, geometry,
                        done_windows)
        _print_summary(final, summary)
        return final
    except BaseException as exc:
        status = "interrupted" if isinstance(exc, KeyboardInterrupt) else "error"
        done = len(results)
        msg = (f"{status} after {done} of {len(slices)} chunks"
               + (f" (t = {results[-1].dataset['time'].values[-1]:.6g} s)" if results else "")
               + f": {type(exc).__name__}: {exc}; continue with `spinevo run ... --resume`")
        if results:
            _finish(results, out_dir, scenario, status, msg, plots, resume, start, geometry, done_windows)
        raise
    finally:
        if streamer is not None:
            streamer.close()
    final = _finish(results, out_dir, scenario, "ok", "completed", plots, resume, start, geometry,
                    done_windows)
    _print_summary(final, summary)
    return final


def _window_structure(scenario, I_B):
    """The structure a scenario's windows run on; SpinevoError for a rigid body or other inertias."""
    structure_of = getattr(scenario, "structure", None)
    structure = structure_of() if callable(structure_of) else None
    if structure is None:
        raise SpinevoError(
            "the scenario has [[flexible_window]] entries but no structural model (satellite.model "
            "= 'rigid'): flexible windows need a beam model; choose a structural satellite.model or "
            "remove the windows")
    from spinevo.windows import check_window_inertia

    check_window_inertia(structure, I_B)
    return structure


def _assign_windows(windows, ts, slices) -> list[int]:
    """Chunk index of each window: the chunk (t_a, t_b] holding its start (chunk 0 for t = 0)."""
    out = []
    for w in windows:
        t_w = float(w.start)
        if not 0.0 <= t_w <= ts[-1]:
            raise SpinevoError(f"flexible window start {t_w:.6g} s is outside the run [0, {ts[-1]:.6g}] s")
        k = next((i for i, (a, b) in enumerate(slices) if ts[a] < t_w <= ts[b]), 0)
        out.append(k)
    return out


def _state_at(traj, t_rel: np.ndarray, t: float, I_B, law, settings, evolve):
    """Long-horizon (omega_BN_B, q_BN, H_N) at chunk-relative time ``t``.

    A save time is read from the chunk; otherwise the state is integrated from the last save
    time before ``t``, in a side integration, so the chunk's own integration (and with it the
    long-horizon result) is the same with or without windows.
    """
    i = int(np.searchsorted(t_rel, t, side="right")) - 1
    row = lambda tr, n: tuple(np.asarray(x, dtype=float)[n] for x in (tr.omega_BN_B, tr.q_BN, tr.H_N))  # noqa: E731
    if t_rel[i] == t:
        return row(traj, i)
    omega, q, _ = row(traj, i)
    side = evolve(omega, q, I_B, law, float(t - t_rel[i]), settings)
    if side.status != "ok":
        raise SpinevoError(f"cannot reach the flexible window start t = {t:.6g} s (chunk-relative): "
                           f"{side.message}")
    return row(side, -1)


def _run_one_window(structure, state, I_B, window, j: int, win_dir: Path):
    """Run window ``j`` from the long-horizon ``state``; write windows/window_<j>.nc."""
    from spinevo.result import write_netcdf
    from spinevo.windows import run_window

    omega, q, H_N = state
    wr = run_window(structure, omega, q, I_B, float(window.start), float(window.duration), index=j,
                    H_N_long=H_N)
    win_dir.mkdir(parents=True, exist_ok=True)
    write_netcdf(wr.dataset, win_dir / f"window_{j}.nc")
    return wr.dataset


def _load_window(win_dir: Path, j: int):
    from spinevo.windows import load_window

    return load_window(win_dir / f"window_{j}.nc")


class _ChunkFailed(Exception):
    def __init__(self, status, message):
        super().__init__(message)
        self.status = status


def _source(scenario) -> str:
    src = getattr(scenario, "source_file", None)
    return Path(src).name if src else ""


def _rows(traj, rows: slice):
    """A light view of ``traj`` restricted to ``rows`` (Trajectory fields only)."""
    from types import SimpleNamespace

    return SimpleNamespace(
        t=np.asarray(traj.t)[rows], omega_BN_B=np.asarray(traj.omega_BN_B)[rows],
        q_BN=np.asarray(traj.q_BN)[rows], P_d=np.asarray(traj.P_d)[rows],
        E_diss=np.asarray(traj.E_diss)[rows], H_N=np.asarray(traj.H_N)[rows],
        status=traj.status, message=traj.message, stats=dict(getattr(traj, "stats", {}) or {}))


def _progress_info(piece: Result, k: int, n: int, t_end: float, wall: float, f0: float) -> ChunkProgress:
    ds = piece.dataset
    code = int(ds["regime"].values[-1])
    I_max = float(np.max(ds["I_B"].values))
    return ChunkProgress(k, n, float(ds["time"].values[-1]), float(t_end),
                         _REGIME_NAMES.get(code, "?"), float(ds["I_d"].values[-1]) / I_max, wall, f0)


def _open_live(results, stream, rrd, max_frames, n_chunks, geometry="", windows=(), n_windows=0):
    """Open the Rerun stream (None if no sink is available) and send every chunk done so far.

    Streaming happens at chunk ends only, in columns, with a frame budget of
    ``max_frames // n_chunks`` per chunk so the whole run stays within ``max_frames``.
    """
    from spinevo.stream import DEFAULT_ADDRESS, open_stream

    address = DEFAULT_ADDRESS if stream is True else (stream or None)
    first = results[0].to_dataset()
    if geometry:
        first.attrs["geometry"] = geometry
    first.attrs["n_flexible_windows"] = int(n_windows)
    streamer = open_stream(first, rrd=rrd, address=address)
    if streamer is not None:
        for r in results:
            streamer.send(r.dataset, max(1, max_frames // n_chunks))
        for w in windows:
            streamer.send_window(w, max_frames)
    return streamer


def _geometry_json(scenario) -> str:
    """Display geometry of the scenario's structure as JSON ("" for a rigid body or on failure)."""
    structure_of = getattr(scenario, "structure", None)
    if not callable(structure_of):
        return ""
    try:
        structure = structure_of()
        return json.dumps(display_geometry(structure)) if structure is not None else ""
    except Exception as exc:  # display only: never let it stop a run, but say so
        warnings.warn(f"no display geometry for the Rerun view ({type(exc).__name__}: {exc}); "
                      "a box with the inertia ratios is shown instead", stacklevel=3)
        return ""


def _finish(results, out_dir, scenario, status, message, plots, resume, start, geometry="",
            windows=()) -> Result:
    final = stack(results, status=status, message=message)
    if geometry:
        final = Result(final.dataset.assign_attrs(geometry=geometry), final.status, final.message,
                       final.provenance)
    if windows:
        from spinevo.windows import embed_windows

        final = Result(embed_windows(final.dataset, windows), final.status, final.message, final.provenance)
    prov = dict(final.provenance)
    prov["created_utc"] = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    prov["host"] = socket.gethostname()
    if resume:
        prov["resumed_at_chunk"] = start
    final = Result(final.dataset, final.status, final.message, prov)
    final.save(out_dir / "result.nc")
    if plots:
        from spinevo.plots import write_standard_plots

        write_standard_plots(final.to_dataset(), out_dir / "plots")
    return final


def run_summary(ds, relax_fraction: float = 0.99) -> dict:
    """Headline numbers of a result dataset.

    Returns a dict with the final time [s], |ω| [rad/s], spin period 2π/|ω| [s], I_d/I_max,
    nutation angle [deg], regime; ``t_relax`` the first time I_d ≥ ``relax_fraction``·I_max [s]
    (NaN if never); ``H_N_rel_error`` = max_t |H_N(t) − H_N(0)|/|H_N(0)|; ``ledger_rel_error`` =
    max_t |T(0) − T(t) − E_diss(t)| / T(0).
    """
    I_max = float(np.max(ds["I_B"].values))
    ratio = ds["I_d"].values / I_max
    t = ds["time"].values
    hit = np.nonzero(ratio >= relax_fraction)[0]
    H = ds["H_N"].values
    T = ds["T"].values
    w = float(np.linalg.norm(ds["omega_BN_B"].values[-1]))
    return {
        "t_final": float(t[-1]),
        "omega_norm": w,
        "spin_period": 2.0 * np.pi / w if w > 0 else float("inf"),
        "I_d_ratio": float(ratio[-1]),
        "nutation_deg": float(np.degrees(ds["nutation_angle"].values[-1])),
        "regime": _REGIME_NAMES.get(int(ds["regime"].values[-1]), "?"),
        "t_relax": float(t[hit[0]]) if hit.size else float("nan"),
        "H_N_rel_error": float(np.max(np.linalg.norm(H - H[0], axis=1)) / np.linalg.norm(H[0])),
        "ledger_rel_error": float(np.max(np.abs(T[0] - T - ds["E_diss"].values)) / T[0]),
    }


def summary_text(result: Result) -> str:
    """A few lines describing the run's outcome (see :func:`run_summary`)."""
    from spinevo.plots import time_unit

    s = run_summary(result.dataset)
    unit, f = time_unit(s["t_final"])
    return "\n".join([*_summary_lines(result, s, unit, f), *_window_lines(result.dataset)])


def _window_lines(ds) -> list[str]:
    """One line per flexible window: status, invariants, dissipation, deflection."""
    if "flexible_windows" not in ds.attrs:
        return []
    lines = []
    for w in json.loads(ds.attrs["flexible_windows"]):
        lines.append(
            f"  flexible window {w['window']} at t = {_duration(w['start'])} for {_duration(w['duration'])}: "
            f"status {w['status']}, max |ΔH_N|/|H| = {w['momentum_drift']:.2e}, "
            f"max |ledger|/E(0) = {w['ledger_drift']:.2e}, E_diss = {w['E_diss']:.3e} J "
            f"({w['E_diss_over_E0']:.2e} E(0)), max hinge angle {w['max_hinge_angle']:.2e} rad, "
            f"max deflection {w['max_deflection']:.2e} m (shown x{w['display_deformation_scale']:.3g})")
    return lines


def _summary_lines(result, s, unit, f) -> list[str]:
    if not np.isfinite(s["t_relax"]):
        relax = "not reached within the horizon"
    elif s["t_relax"] == float(result.dataset["time"].values[0]):
        relax = "already there at the start"
    else:
        relax = f"{s['t_relax'] / f:.4g} {unit}"
    name = result.provenance.get("scenario_name", "")
    return [
        f"spinevo run {name}: status {result.status} ({result.message})",
        f"  final state at t = {s['t_final'] / f:.4g} {unit}: {s['regime']}, |ω| = {s['omega_norm']:.4g} rad/s "
        f"(2π/|ω| = {_duration(s['spin_period'])}), I_d/I_max = {s['I_d_ratio']:.6f}, "
        f"nutation {s['nutation_deg']:.3f} deg",
        f"  time to relax to I_d = 0.99 I_max: {relax}",
        f"  invariants: max |ΔH_N|/|H| = {s['H_N_rel_error']:.2e}, "
        f"max |T(0) − T − E_diss|/T(0) = {s['ledger_rel_error']:.2e}",
    ]


def _duration(seconds: float) -> str:
    from spinevo.plots import time_unit

    unit, f = time_unit(seconds)
    return f"{seconds / f:.4g} {unit}"


def _print_summary(result: Result, enabled: bool) -> None:
    if enabled:
        print(summary_text(result), file=sys.stdout, flush=True)


__all__ = ["run_scenario", "run_summary", "summary_text", "chunk_slices", "Checkpoint", "load_chunks"]

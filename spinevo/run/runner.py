"""``spinevo run``: integrate a scenario in checkpointed chunks and write result, plots and summary.

A run is cut into chunks at fixed save-time indices that depend only on the scenario (every
``saves_per_chunk`` save times). Each chunk calls the integrator (``integrate``, by default
:func:`spinevo.evolve.evolve`) from the previous chunk's end state, so the integrator restarts at
the same boundaries whether or not the run was interrupted: a resumed run is bit-for-bit equal to
an uninterrupted one. The physics (dissipation law, solver settings, save times) is assembled from
the scenario by :mod:`spinevo.run.assembly`.

After every chunk the runner writes ``chunks/chunk_<k>.nc`` and ``checkpoint.json`` (last state,
scenario digest, chunking), each atomically. Ctrl-C or an exception stacks the completed chunks
into a valid partial ``result.nc`` (status ``"interrupted"``/``"error"``) before re-raising;
``resume=True`` continues after the last checkpointed chunk and refuses a changed scenario.

Output folder layout::

    result.nc, result.run.json   the Result (see spinevo.result) and its volatile provenance
    checkpoint.json              last completed chunk and state
    chunks/chunk_00000.nc ...    per-chunk results (a crash leaves these readable)
    windows/window_0.nc ...      flexible windows (spinevo.run.windows), also embedded in result.nc
    observations/light_curve_0.nc ...  light-curve windows (spinevo.run.observe), also embedded
    plots/*.png                  standard figures (spinevo.view.plots)

Flexible windows: a ``[[flexible_window]]`` starting at t_w is run (:func:`spinevo.run.windows.run_window`)
from the long-horizon state at t_w: the saved state when t_w is a save time, else a side
integration from the last save time before t_w, so the long-horizon result is bit-for-bit the
same with or without windows. The window is a diagnostic zoom: the long-horizon run continues
from its own state. A chunk is checkpointed only after its windows are written, so a resumed run
re-runs an unfinished window and equals an uninterrupted run.
"""

from __future__ import annotations

import inspect
import json
import math
import socket
import sys
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from spinevo.errors import ParameterError, SpinevoError, check
from spinevo.evolve import evolve
from spinevo.evolve.cost import estimate_cost, judge_cost
from spinevo.result import Result, display_geometry, load_chunks, stack
from spinevo.run import assembly, observe
from spinevo.run.interrupt import cleanup_phase, interrupt_guard, raise_if_interrupted
from spinevo.run.outdir import (
    Checkpoint,
    describe_run_files,
    prepare_out_dir,
)
from spinevo.run.progress import ChunkProgress, ProgressPrinter, WallClock
from spinevo.run.summary import (
    _REGIME_NAMES,
    _duration,
    _print_summary,
    run_summary,
    summary_text,
)


class _ChunkPoll:
    """Called by the integrator between slices: Ctrl-C, and progress inside a long chunk."""

    def __init__(self, hook, k, n, t_a, t_end, clock, f0, last, every_s: float = 1.0):
        self.hook, self.k, self.n, self.t_a, self.t_end = hook, k, n, t_a, t_end
        self.clock, self.f0, self.last, self.every_s = clock, f0, last, every_s
        self._next = clock() + every_s

    def __call__(self, t: float) -> None:
        raise_if_interrupted()
        if self.hook is None or self.clock() < self._next:
            return
        self._next = self.clock() + self.every_s
        regime, ratio = (self.last.regime, self.last.I_d_ratio) if self.last is not None else ("…", float("nan"))
        self.hook(ChunkProgress(self.k, self.n, self.t_a + t, self.t_end, regime, ratio, self.clock(), self.f0,
                                within_chunk=True))


class _PartialWriter:
    """Keeps ``result.nc`` current while a run goes on, so a kill -9 leaves a readable result.

    The stacked chunks so far are written with status ``"incomplete"`` after the first chunk and
    then whenever the time since the last write exceeds ``overhead`` ** -1 times what that write
    took (so the writes cost at most ~``overhead`` of the run's wall time; ~0.05 s each for a
    20-chunk demo). The file says how many chunks it holds; the checkpoint may be further ahead.
    Nothing is lost between two writes: every chunk is on disk in ``chunks/`` with the checkpoint.
    At 0.2 the writes were 14 % of a 6-s sweep case's wall time (cProfile), now ~4 %.
    """

    def __init__(self, overhead: float = 0.05):
        self.overhead = overhead
        self.next_at = -1.0

    def maybe_write(self, results, out_dir: Path, done: int, n: int, geometry: str) -> bool:
        now = time.perf_counter()
        if now < self.next_at:
            return False
        t = float(results[-1].dataset["time"].values[-1])
        part = stack(results, status="incomplete",
                     message=f"incomplete: {done} of {n} chunks (t = {t:.6g} s); the run was still going "
                             "when this was written, or it was killed; continue with `spinevo run ... --resume`")
        if geometry:
            part = Result(part.dataset.assign_attrs(geometry=geometry), part.status, part.message,
                          part.provenance)
        part.save(out_dir / "result.nc")
        took = time.perf_counter() - now
        self.next_at = time.perf_counter() + took / self.overhead
        return True


def default_saves_per_chunk(n_save: int, target_chunks: int = 20) -> int:
    """Save intervals per chunk so a run has about ``target_chunks`` chunks (>= 1 interval)."""
    return max(1, math.ceil((n_save - 1) / target_chunks))


def chunk_slices(n_save: int, saves_per_chunk: int) -> list[tuple[int, int]]:
    """Inclusive (first, last) save indices of each chunk; consecutive chunks share a boundary."""
    check(n_save >= 2, "number of save times", n_save, "at least 2 (start and end)")
    check(saves_per_chunk >= 1, "saves_per_chunk", saves_per_chunk, "an integer >= 1")
    bounds = list(range(0, n_save - 1, saves_per_chunk)) + [n_save - 1]
    return list(zip(bounds[:-1], bounds[1:]))


def _as_scenario(scenario):
    if isinstance(scenario, (str, Path)):
        from spinevo.scenario import load_scenario

        return load_scenario(scenario)
    return scenario


@dataclass
class _Plan:
    """What a run is, fixed before its first chunk: the scenario's physics and the chunking."""

    scenario: object
    out_dir: Path
    ts: np.ndarray
    spc: int
    slices: list
    I_B: np.ndarray
    law: object
    settings: object
    integrate: Callable
    windows: tuple
    window_chunk: list
    structure: object
    max_frames: int
    plots: bool
    extra: dict
    omega0: np.ndarray = None  # where the long-horizon run starts (assembly.initial_state)
    q0: np.ndarray = None
    geometry: str = ""
    observations: object = None  # spinevo.run.observe.ObservationPlan (None: no light curves)
    solar: object = None  # SolarTorqueModel (time 0 at the epoch) or None: assembly.solar_torque_model

    @property
    def ckpt_path(self) -> Path:
        return self.out_dir / "checkpoint.json"

    @property
    def n(self) -> int:
        return len(self.slices)


@dataclass
class _Progress:
    """Where a run stands: the chunks and windows done and the state to continue from."""

    results: list
    done_windows: list
    omega: np.ndarray
    q: np.ndarray
    E0: float
    start: int
    impulse0: np.ndarray = None  # angular impulse of the solar torque before this chunk [N m s]


def run_scenario(scenario, out_dir, *, integrate: Callable = evolve, stream=None, rrd=None,
                 resume: bool = False, overwrite: bool = False, progress=True,
                 saves_per_chunk: int | None = None, max_frames: int | None = None,
                 plots: bool | None = None, summary: bool = True, allow_long: bool = False) -> Result:
    """Run a scenario in checkpointed chunks; write result, plots and summary into ``out_dir``.

    Parameters
    ----------
    scenario : Scenario or path
        A loaded :class:`spinevo.scenario.Scenario` (or an object with the attributes of
        :class:`spinevo.run.assembly.RunnableScenario`) or the path of its TOML file.
    out_dir : path
        Output folder (created).
    integrate : callable
        The integrator, with the signature of :func:`spinevo.evolve.evolve` (the default); a
        ``poll`` keyword is passed when it accepts one. The full method's cost estimate is made
        for the default only.
    stream : None, True or str
        Live-stream to a Rerun viewer: True for the local default address, or a gRPC URL.
        A viewer that is not listening costs one warning.
    rrd : path, optional
        Also write the Rerun recording to this ``.rrd`` file.
    resume : bool
        Continue from ``out_dir/checkpoint.json``; refused if the scenario digest differs.
    overwrite : bool
        Replace another run's files in ``out_dir``. Without it (and without ``resume``), a folder
        holding a result, checkpoint or chunks is refused, naming what is there.
    progress : bool or callable
        True: bar on a terminal, log lines otherwise (stderr); False: silent; a callable is
        called with a :class:`spinevo.run.progress.ChunkProgress` after each checkpointed chunk.
    saves_per_chunk : int, optional
        Save intervals per chunk (default: about 20 chunks, so a crash loses at most ~5 % of the
        run). Part of the checkpoint: a resume must use the same value.
    max_frames : int, optional
        Frame budget of the Rerun stream (default: the scenario's ``output.max_frames``).
    plots : bool, optional
        Write the standard PNGs (default: the scenario's ``output.plots``).
    summary : bool
        Print the summary to stdout.
    allow_long : bool
        Start even when the full method's cost estimate (:func:`estimate_cost`) exceeds
        :data:`spinevo.evolve.cost.LONG_RUN_S` of wall time (it is always refused when it exceeds the step budget).

    Returns
    -------
    Result
        The stacked result, also saved as ``out_dir/result.nc``.
    """
    with interrupt_guard():  # from the start: a Ctrl-C during the table build or a JIT compile is kept too
        return _run_scenario(scenario, out_dir, integrate, stream, rrd, resume, overwrite, progress,
                             saves_per_chunk, max_frames, plots, summary, allow_long)


def _run_scenario(scenario, out_dir, integrate, stream, rrd, resume, overwrite, progress, saves_per_chunk,
                  max_frames, plots, summary, allow_long) -> Result:
    clock_total = WallClock()
    scenario = _as_scenario(scenario)
    out_dir = Path(out_dir)
    prepare_out_dir(out_dir, resume=resume, overwrite=overwrite)
    plan = _plan(scenario, out_dir, integrate, saves_per_chunk, max_frames, plots, progress)
    hook = ProgressPrinter() if progress is True else (progress or None)
    if hook is not None and not callable(hook):
        raise SpinevoError(f"progress = {progress!r} is invalid: expected True, False or a callable")
    if plan.settings.method == "full" and integrate is evolve:
        cost = estimate_cost(plan.omega0, plan.I_B, plan.law, plan.settings, plan.ts, plan.slices)
        judge_cost(cost, plan.settings, allow_long, progress)
    raise_if_interrupted()  # one swallowed while the table was built or the integrator compiled
    (out_dir / "chunks").mkdir(parents=True, exist_ok=True)
    state = _resumed(plan) if resume else _fresh(plan)
    plan.geometry = _geometry_json(scenario)
    final = _run_chunks(plan, state, hook, progress, stream, rrd, resume, clock_total)
    _print_summary(final, summary)
    return final


def _plan(scenario, out_dir: Path, integrate, saves_per_chunk, max_frames, plots, progress) -> _Plan:
    """The run's save times, chunks, windows and physics (the dissipation table is built here)."""
    I_B = np.asarray(scenario.I_B, dtype=float)
    ts = assembly.save_times(scenario)
    spc = int(saves_per_chunk) if saves_per_chunk is not None else default_saves_per_chunk(ts.size)
    slices = chunk_slices(ts.size, spc)
    max_frames = int(scenario.output.max_frames) if max_frames is None else max_frames
    plots = bool(scenario.output.plots) if plots is None else plots
    check(int(max_frames) >= 1, "max_frames", max_frames, "an integer >= 1")
    windows = tuple(scenario.flexible_windows)
    structure = _window_structure(scenario, I_B) if windows else None
    window_chunk = _assign_windows(windows, ts, slices)
    if progress and scenario.dissipation.law == "bouc_wen":
        print("spinevo run: building Bouc–Wen dissipation table (cached) …", file=sys.stderr, flush=True)
    law = assembly.dissipation_law(scenario)
    settings = assembly.solver_settings(scenario)
    omega0, q0, start = assembly.initial_state(scenario)
    solar = assembly.solar_torque_model(scenario)
    extra = {"saves_per_chunk": spc, "n_chunks": len(slices), "scenario_file": _source(scenario)}
    if hasattr(scenario, "to_dict"):  # what light_curve_at needs to rebuild facets and orbit
        extra["scenario_content"] = json.dumps(scenario.to_dict(), sort_keys=True)
    if start:
        extra["initial_state"] = json.dumps(start)
    return _Plan(scenario, out_dir, ts, spc, slices, I_B, law, settings, integrate, windows, window_chunk,
                 structure, int(max_frames), plots, extra, omega0=omega0, q0=q0,
                 observations=observe.plan_observations(scenario, ts, slices), solar=solar)


def _fresh(plan: _Plan) -> _Progress:
    return _Progress([], [], plan.omega0.copy(), plan.q0.copy(), 0.0, 0, np.zeros(3))


def _resumed(plan: _Plan) -> _Progress:
    """The chunks and windows of the checkpoint; refused for another scenario or chunking."""
    ckpt_path, digest = plan.ckpt_path, str(plan.scenario.digest)
    if not ckpt_path.is_file():
        raise SpinevoError(f"cannot resume: no checkpoint {ckpt_path}; run without --resume first")
    ck = Checkpoint.load(ckpt_path)
    if ck.scenario_digest != digest:
        raise SpinevoError(
            f"cannot resume from {ckpt_path}: it was written for scenario digest "
            f"{ck.scenario_digest[:16]}…, but this scenario has digest {digest[:16]}… (the scenario "
            "changed since the interrupted run); run without --resume to start afresh")
    if ck.saves_per_chunk != plan.spc or ck.n_chunks != plan.n:
        raise SpinevoError(
            f"cannot resume from {ckpt_path}: it used saves_per_chunk = {ck.saves_per_chunk} "
            f"({ck.n_chunks} chunks), this run asks for {plan.spc} ({plan.n} chunks)")
    chunk_dir, win_dir = plan.out_dir / "chunks", plan.out_dir / "windows"
    results = [Result.load(chunk_dir / f"chunk_{k:05d}.nc") for k in range(ck.chunks_done)]
    done_windows = [_load_window(win_dir, j) for j, k in enumerate(plan.window_chunk) if k < ck.chunks_done]
    impulse0 = np.zeros(3)
    if results and "impulse_N" in results[-1].dataset:
        impulse0 = np.asarray(results[-1].dataset["impulse_N"].values[-1], dtype=float)
    return _Progress(results, done_windows, np.array(ck.omega_BN_B), np.array(ck.q_BN), float(ck.E_diss),
                     ck.chunks_done, impulse0)


class _Session:
    """The live parts of one session: progress hook, stream, partial writer, wall clocks."""

    def __init__(self, plan: _Plan, state: _Progress, hook, progress, stream, rrd):
        self.plan, self.state, self.hook, self.progress = plan, state, hook, progress
        self.stream, self.rrd = stream, rrd
        self.clock = WallClock()
        ts, start = plan.ts, state.start
        self.f0 = ts[plan.slices[start][0]] / ts[-1] if start < plan.n else 1.0
        self.want_stream = stream not in (None, False) or rrd is not None
        self.streamer = None
        self.accepts_poll = "poll" in inspect.signature(plan.integrate).parameters
        self.partial = _PartialWriter()
        self.last_info = None

    def open_stream(self) -> None:
        """Open the stream once, replaying every chunk and window done so far."""
        p, s = self.plan, self.state
        self.streamer = _open_live(s.results, self.stream, self.rrd, p.max_frames, p.n, p.geometry,
                                   s.done_windows, len(p.windows), observe.done_curves(p.observations, p.out_dir))
        self.want_stream = False

    def close_stream(self) -> None:
        if self.streamer is not None:
            self.streamer.close()
            self.streamer = None


def _run_chunks(plan: _Plan, state: _Progress, hook, progress, stream, rrd, resume, clock_total) -> Result:
    """The chunk loop under the interrupt guard; a partial result on any failure, then re-raise."""
    session = _Session(plan, state, hook, progress, stream, rrd)
    finish = lambda status, message: _finish(  # noqa: E731
        state.results, plan.out_dir, plan.scenario, status, message, plan.plots, resume, state.start,
        plan.geometry, state.done_windows, clock_total())
    with interrupt_guard():
        try:
            if session.want_stream and state.results:
                session.open_stream()
            if state.results:
                session.last_info = _progress_info(state.results[-1], state.start - 1, plan.n, plan.ts[-1],
                                                   session.clock(), session.f0)
            for k in range(state.start, plan.n):
                _one_chunk(session, k)
            raise_if_interrupted()
            status, message = "ok", "completed"
            spans = hybrid_full_spans(state.results)
            if spans.size:
                message = (f"completed; the hybrid method resolved every rotation in {len(spans)} stretch(es) where "
                           f"the averaging left its validity, {float(np.sum(spans[:, 1] - spans[:, 0])) / 86400.0:.4g} d "
                           f"in all, first at t = {spans[0, 0]:.6g} s")
            outside = assembly.table_range_status(
                plan.law, np.concatenate([np.linalg.norm(r.dataset["H_N"].values, axis=1) for r in state.results]))
            if outside is not None:
                status, message = outside
            with cleanup_phase():
                final = finish(status, message)
        except _ChunkFailed as exc:
            with cleanup_phase():
                final = finish(exc.status, str(exc))
        except BaseException as exc:
            with cleanup_phase():
                status = "interrupted" if isinstance(exc, KeyboardInterrupt) else "error"
                results = state.results
                msg = (f"{status} after {len(results)} of {plan.n} chunks"
                       + (f" (t = {results[-1].dataset['time'].values[-1]:.6g} s)" if results else "")
                       + f": {type(exc).__name__}: {exc}; continue with `spinevo run ... --resume`")
                if results:
                    finish(status, msg)
                session.close_stream()
            raise
        finally:
            if session.streamer is not None:  # after the result is on disk: a stuck viewer cannot cost it
                with cleanup_phase():
                    session.streamer.close()
    return final


def hybrid_full_spans(results) -> np.ndarray:
    """(n, 2) [s]: the hybrid method's full stretches over a run's chunk results (empty for the other
    methods), from each chunk's ``full_method_spans_s`` attribute."""
    spans = [np.asarray(r.dataset.attrs.get("full_method_spans_s", ()), float).reshape(-1, 2) for r in results]
    return np.concatenate(spans) if spans else np.zeros((0, 2))


def _one_chunk(session: _Session, k: int) -> None:
    """Integrate chunk ``k``, run its windows, write its file and the checkpoint, report it."""
    plan, state = session.plan, session.state
    raise_if_interrupted()
    a, b = plan.slices[k]
    ts = plan.ts
    t_a = ts[a]
    t_rel = ts[a:b + 1] - t_a
    poll = {"poll": _ChunkPoll(session.hook, k, plan.n, t_a, ts[-1], session.clock, session.f0,
                               session.last_info)} if session.accepts_poll else {}
    traj = _integrate_chunk(plan, state, t_a, t_rel, poll)
    raise_if_interrupted()
    complete = len(traj.t) == b - a + 1
    if complete and traj.status == "ok":
        _chunk_windows(session, k, traj, t_rel, t_a)
        observe.chunk_light_curves(
            plan.observations, k, lambda t: _state_at(traj, t_rel, t - t_a, plan.I_B, plan.law, plan.settings,
                                                      plan.integrate),
            plan.I_B, plan.law, plan.out_dir, streamer=session.streamer, progress=session.progress)
    rows = slice(0, None) if k == 0 else slice(1, None)  # the boundary row is the previous chunk's last
    piece = Result.from_trajectory(
        _rows(traj, rows), plan.I_B, scenario=plan.scenario, settings=plan.settings,
        t=ts[a:b + 1][rows] if complete else None, E_diss_offset=state.E0, extra_provenance=plan.extra)
    piece = _with_impulse(piece, traj, rows, state.impulse0)
    spans = [(t_a + a_, t_a + b_) for a_, b_, m in (getattr(traj, "stats", {}) or {}).get("segments", ()) if m == "full"]
    if spans:  # the hybrid method's full stretches [s from the epoch], kept with the chunk's file
        piece = Result(piece.dataset.assign_attrs(full_method_spans_s=np.asarray(spans, float).ravel()),
                       piece.status, piece.message, piece.provenance)
    failed = piece.status != "ok" or not complete
    with cleanup_phase():  # files are written whole: an interrupt waits for the next safe point
        piece.save(plan.out_dir / "chunks" / f"chunk_{k:05d}.nc", chunk=True)
        if failed:  # the failed chunk ends the partial result
            state.results.append(piece)
    if failed:
        raise _ChunkFailed(piece.status, f"chunk {k} ({t_a:.6g} s to {ts[b]:.6g} s): {piece.message}")
    omega = np.asarray(traj.omega_BN_B[-1], dtype=float)
    q = np.asarray(traj.q_BN[-1], dtype=float)
    E0 = float(piece.dataset["E_diss"].values[-1])
    # the checkpoint, then the chunk joins the results, in one phase that Ctrl-C cannot split: an
    # interrupt between the two left an interrupted result.nc one chunk ahead of the checkpoint
    with cleanup_phase():
        Checkpoint(str(plan.scenario.digest), plan.spc, plan.n, k + 1, float(ts[b]),
                   tuple(map(float, omega)), tuple(map(float, q)), E0).save(plan.ckpt_path)
        state.results.append(piece)
        state.omega, state.q, state.E0 = omega, q, E0
        if "impulse_N" in piece.dataset:
            state.impulse0 = np.asarray(piece.dataset["impulse_N"].values[-1], dtype=float)
        if k + 1 < plan.n:
            session.partial.maybe_write(state.results, plan.out_dir, k + 1, plan.n, plan.geometry)
    raise_if_interrupted()  # the chunk is whole and checkpointed: the right moment to stop
    if session.want_stream:  # first chunk of this session: open (replays every chunk done so far)
        session.open_stream()
    elif session.streamer is not None:
        session.streamer.send(piece.dataset, max(1, plan.max_frames // plan.n))
    session.last_info = _progress_info(piece, k, plan.n, ts[-1], session.clock(), session.f0)
    if session.hook is not None:
        session.hook(session.last_info)


def _integrate_chunk(plan: _Plan, state: _Progress, t_a: float, t_rel, poll):
    """One chunk from t = 0: with the solar torque, its model shifted to the chunk's start ``t_a``."""
    ext = {}
    if plan.solar is not None:
        from spinevo.evolve import ExternalTorque

        ext = {"external_torque": ExternalTorque.solar(plan.solar.shifted(t_a))}
    try:
        return plan.integrate(state.omega, state.q, plan.I_B, plan.law, float(t_rel[-1]), plan.settings,
                              t_save=t_rel, **poll, **ext)
    except ParameterError as exc:
        if plan.solar is None or not str(exc).startswith("external_torque"):
            raise
        raise SpinevoError(
            f"{_source(plan.scenario)}: solver.method = {plan.settings.method!r} cannot take the solar torque "
            f"([environment.solar] enabled = true) in this version ({exc}); set solver.method = 'full' or "
            "environment.solar.enabled = false") from None


def _with_impulse(piece: Result, traj, rows: slice, impulse0) -> Result:
    """``piece`` with the solar torque's angular impulse int_0^t tau_N dt since the epoch, when the
    integrator reports it (the full method: ``Trajectory.impulse_N``, from the chunk's start)."""
    J = getattr(traj, "impulse_N", None)
    if J is None:
        return piece
    J = np.asarray(J, dtype=float)[rows] + np.asarray(impulse0, dtype=float)
    ds = piece.dataset.assign(impulse_N=(("time", "axis"), J, {
        "units": "N m s", "long_name": "angular impulse of the external (solar) torque since the epoch, "
        "inertial axes: H_N(t) - H_N(0) equals it (the momentum budget)"}))
    return Result(ds, piece.status, piece.message, piece.provenance)


def _chunk_windows(session: _Session, k: int, traj, t_rel, t_a: float) -> None:
    """Run the flexible windows that start in chunk ``k`` (before the chunk is checkpointed)."""
    plan = session.plan
    for j in (j for j, kk in enumerate(plan.window_chunk) if kk == k):
        window = plan.windows[j]
        if session.progress:
            print(f"spinevo run: flexible window {j}: {_duration(float(window.duration))} "
                  f"of the Exudyn model from t = {_duration(float(window.start))} …",
                  file=sys.stderr, flush=True)
        state = _state_at(traj, t_rel, float(window.start) - t_a, plan.I_B, plan.law, plan.settings,
                          plan.integrate)
        wds = _run_one_window(plan.structure, state, plan.I_B, window, j, plan.out_dir / "windows")
        session.state.done_windows.append(wds)
        if session.streamer is not None:
            session.streamer.send_window(wds, plan.max_frames)


def _window_structure(scenario, I_B):
    """The structure a scenario's windows run on; SpinevoError for a rigid body or other inertias."""
    structure = scenario.structure()
    if structure is None:
        raise SpinevoError(
            "the scenario has [[flexible_window]] entries but no structural model (satellite.model "
            "= 'rigid'): flexible windows need a beam model; choose a structural satellite.model or "
            "remove the windows")
    from spinevo.run.windows import check_window_inertia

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


def _state_at(traj, t_rel: np.ndarray, t: float, I_B, law, settings, integrate):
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
    side = integrate(omega, q, I_B, law, float(t - t_rel[i]), settings)
    if side.status != "ok":
        raise SpinevoError(f"cannot reach the flexible window start t = {t:.6g} s (chunk-relative): "
                           f"{side.message}")
    return row(side, -1)


def _run_one_window(structure, state, I_B, window, j: int, win_dir: Path):
    """Run window ``j`` from the long-horizon ``state``; write windows/window_<j>.nc."""
    from spinevo.result import write_netcdf
    from spinevo.run.windows import run_window

    omega, q, H_N = state
    wr = run_window(structure, omega, q, I_B, float(window.start), float(window.duration), index=j,
                    H_N_long=H_N)
    win_dir.mkdir(parents=True, exist_ok=True)
    with cleanup_phase():
        write_netcdf(wr.dataset, win_dir / f"window_{j}.nc")
    return wr.dataset


def _load_window(win_dir: Path, j: int):
    from spinevo.run.windows import load_window

    return load_window(win_dir / f"window_{j}.nc")


class _ChunkFailed(Exception):
    def __init__(self, status, message):
        super().__init__(message)
        self.status = status


def _source(scenario) -> str:
    src = scenario.source_file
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


def _open_live(results, stream, rrd, max_frames, n_chunks, geometry="", windows=(), n_windows=0, curves=None):
    """Open the Rerun stream (None if no sink is available) and send every chunk done so far.

    Streaming happens at chunk ends only, in columns, with a frame budget of
    ``max_frames // n_chunks`` per chunk so the whole run stays within ``max_frames``.
    """
    from spinevo.view.stream import DEFAULT_ADDRESS, open_stream

    address = DEFAULT_ADDRESS if stream is True else (stream or None)
    first = results[0].to_dataset()
    if geometry:
        first.attrs["geometry"] = geometry
    first.attrs["n_flexible_windows"] = int(n_windows)
    if curves is not None:
        first.attrs["n_light_curves"] = int(curves[0])
    streamer = open_stream(first, rrd=rrd, address=address)
    if streamer is not None:
        for r in results:
            streamer.send(r.dataset, max(1, max_frames // n_chunks))
        for w in windows:
            streamer.send_window(w, max_frames)
        for lc in (curves[1] if curves is not None else ()):
            streamer.send_light_curve_window(lc)
    return streamer


def _geometry_json(scenario) -> str:
    """Display geometry of the scenario's structure as JSON ("" for a rigid body or on failure)."""
    try:
        structure = scenario.structure()
        return json.dumps(display_geometry(structure)) if structure is not None else ""
    except Exception as exc:  # display only: never let it stop a run, but say so
        warnings.warn(f"no display geometry for the Rerun view ({type(exc).__name__}: {exc}); "
                      "a box with the inertia ratios is shown instead", stacklevel=3)
        return ""


def _finish(results, out_dir, scenario, status, message, plots, resume, start, geometry="",
            windows=(), wall_s: float | None = None) -> Result:
    final = stack(results, status=status, message=message)
    model = getattr(getattr(scenario, "satellite", None), "model", None)
    if model:  # lets a figure tell which satellite this is (the GOES-8 history plot: goes-like only)
        final = Result(final.dataset.assign_attrs(satellite_model=str(model)), final.status, final.message,
                       final.provenance)
    if geometry:
        final = Result(final.dataset.assign_attrs(geometry=geometry), final.status, final.message,
                       final.provenance)
    if windows:
        from spinevo.run.windows import embed_windows

        final = Result(embed_windows(final.dataset, windows), final.status, final.message, final.provenance)
    t_reached = float(final.dataset["time"].values[-1])
    final = Result(observe.embed_done(final.dataset, out_dir, t_reached), final.status, final.message,
                   final.provenance)
    prov = dict(final.provenance)
    prov["created_utc"] = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    prov["host"] = socket.gethostname()
    if "wall_s" in prov:
        prov["integrator_wall_s"] = prov.pop("wall_s")
    if wall_s is not None:
        prov["wall_s"] = float(wall_s)  # the whole session: table, integration, windows, files
    if resume:
        prov["resumed_at_chunk"] = start
    final = Result(final.dataset, final.status, final.message, prov)
    final.save(out_dir / "result.nc")
    if plots:
        from spinevo.view.plots import write_standard_plots

        write_standard_plots(final.to_dataset(), out_dir / "plots")
    return final


__all__ = ["run_scenario", "run_summary", "summary_text", "chunk_slices", "Checkpoint", "load_chunks",
           "prepare_out_dir", "describe_run_files"]

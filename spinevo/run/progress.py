"""Progress display for chunked runs: a one-line bar on a terminal, plain log lines otherwise."""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass

from spinevo.units import time_unit


@dataclass(frozen=True)
class ChunkProgress:
    """What the runner reports after each completed (and checkpointed) chunk.

    Attributes
    ----------
    chunk : int
        Index of the chunk just completed (0-based).
    n_chunks : int
        Total number of chunks of the run.
    t : float
        Simulated time reached [s].
    t_end : float
        Simulated horizon [s].
    regime : str
        Rotation regime at ``t`` ("LAM", "SAM", "principal", "separatrix").
    I_d_ratio : float
        I_d / I_max at ``t``.
    wall_s : float
        Wall-clock seconds since this (possibly resumed) session started.
    fraction_at_start : float
        Fraction of the horizon already done when the session started (for the ETA).
    within_chunk : bool
        True for an update from inside a long chunk (``chunk`` is then the chunk in progress,
        ``regime`` and ``I_d_ratio`` those at its start); nothing is checkpointed at such a point.
    """

    chunk: int
    n_chunks: int
    t: float
    t_end: float
    regime: str
    I_d_ratio: float
    wall_s: float
    fraction_at_start: float = 0.0
    within_chunk: bool = False

    @property
    def fraction(self) -> float:
        return self.t / self.t_end if self.t_end > 0 else 1.0

    @property
    def eta_s(self) -> float:
        """Remaining wall time [s] extrapolated from this session's rate (NaN before any progress)."""
        done = self.fraction - self.fraction_at_start
        if done <= 0:
            return float("nan")
        return self.wall_s * (1.0 - self.fraction) / done


def _clock(seconds: float) -> str:
    if seconds != seconds:  # NaN
        return "--:--"
    seconds = int(round(seconds))
    h, rem = divmod(seconds, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


def _sim_time(t: float, t_end: float) -> str:
    unit, f = time_unit(t_end)
    return f"{t / f:.3g}/{t_end / f:.3g} {unit}"


class ProgressPrinter:
    """Callable progress hook: a bar with simulated time, ETA and regime on a TTY, log lines otherwise.

    Parameters
    ----------
    stream : text stream, default ``sys.stderr``.
    tty : bool, optional
        Force bar (True) or log lines (False); default ``stream.isatty()``.
    width : int
        Bar width in characters.
    """

    def __init__(self, stream=None, *, tty: bool | None = None, width: int = 28):
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(self.stream.isatty()) if tty is None else tty
        self.width = width
        self._last_log = -1.0
        self._width_shown = 0

    def line(self, p: ChunkProgress) -> str:
        """The text shown for ``p`` (without carriage return or newline)."""
        text = (f"t = {_sim_time(p.t, p.t_end)}  chunk {p.chunk + 1}/{p.n_chunks}  "
                f"{p.regime}  I_d/I_max = {p.I_d_ratio:.4f}  ETA {_clock(p.eta_s)}")
        if not self.tty:
            return f"spinevo run: {100 * p.fraction:5.1f} %  {text}"
        filled = int(round(self.width * min(max(p.fraction, 0.0), 1.0)))
        return f"[{'#' * filled}{'.' * (self.width - filled)}] {100 * p.fraction:5.1f} %  {text}"

    def __call__(self, p: ChunkProgress) -> None:
        last = p.chunk + 1 >= p.n_chunks and not p.within_chunk
        if self.tty:
            text = self.line(p)
            pad = " " * max(0, self._width_shown - len(text))  # erase the rest of a longer previous line
            self._width_shown = len(text)
            self.stream.write("\r" + text + pad + ("\n" if last else ""))
            self.stream.flush()
            return
        # Log lines: at most one per ~10 % of the horizon (and the last), to keep logs short.
        if last or self._last_log < 0 or p.fraction - self._last_log >= 0.1 - 1e-9:
            self._last_log = p.fraction
            self.stream.write(self.line(p) + "\n")
            self.stream.flush()


class WallClock:
    """Seconds since construction (monotonic)."""

    def __init__(self):
        self.t0 = time.perf_counter()

    def __call__(self) -> float:
        return time.perf_counter() - self.t0

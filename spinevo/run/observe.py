"""Light-curve windows of a run: the runner's hook for a scenario's ``[[observation]]`` entries.

With ``output.light_curve = true`` each ``[[observation]]`` window is computed when the chunk that
holds its start has been integrated (before that chunk is checkpointed, like the flexible windows
of :mod:`spinevo.run.windows`): the long-horizon state at the window start (saved, or reached by a
side integration that leaves the run unchanged) is integrated densely over the window and turned
into a light curve (:func:`spinevo.observation.lightcurve.light_curve_from_state`) with the
scenario's facets and orbit, the run's dissipation law and the window's site, cadence, exposure and
noise (seeded by the window index, so a re-run or a resume gives the same samples).

With the averaged method the state handed over is the representative point of the torque-free
orbit at the window start (:func:`spinevo.evolve.averaged.representative_attitude`: H_N and T are
the run's, the rotation phase is a convention), so a window's light curve has the run's periods and
momentum geometry but not a predicted rotation phase; with the full method it continues the run's
own attitude.

Each window is written to ``observations/light_curve_<j>.nc`` at once; the final (or partial)
``result.nc`` embeds every window whose start the stacked chunks reach
(:func:`spinevo.observation.lightcurve.embed_light_curves`). A resumed run keeps the files of the
checkpointed chunks and recomputes only the windows of the chunks it integrates.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from spinevo.errors import SpinevoError

__all__ = ["PlannedObservation", "plan_observations", "chunk_light_curves", "embed_done", "done_curves", "OBS_DIR"]

#: folder of the per-window light-curve files inside a run's output folder
OBS_DIR = "observations"


@dataclass(frozen=True)
class PlannedObservation:
    """Window ``index`` of the scenario, starting at ``start`` [s after the epoch], in chunk ``chunk``."""

    index: int
    window: object
    start: float
    chunk: int


@dataclass(frozen=True, eq=False)
class ObservationPlan:
    """The windows of a run and what they share: facets, orbit, epoch."""

    windows: tuple
    facets: object
    orbit: object
    epoch_utc: str


def plan_observations(scenario, ts: np.ndarray, slices) -> ObservationPlan | None:
    """The light-curve windows of ``scenario`` assigned to chunks (None when none are asked for)."""
    out = getattr(scenario, "output", None)
    windows = tuple(getattr(scenario, "observations", ()) or ())
    if not windows or not getattr(out, "light_curve", False):
        return None
    from spinevo.environment.sun import utc_seconds
    from spinevo.observation.lightcurve import observation_facets, observation_orbit

    epoch = scenario.epoch_utc
    planned = []
    for j, w in enumerate(windows):
        start = float(w.start) if w.epoch_utc is None else round(float(utc_seconds(epoch, w.epoch_utc)), 6)
        if not 0.0 <= start <= ts[-1]:
            raise SpinevoError(f"observation[{j}] starts at t = {start:.6g} s, outside the run [0, {ts[-1]:.6g}] s")
        k = next((i for i, (a, b) in enumerate(slices) if ts[a] < start <= ts[b]), 0)
        planned.append(PlannedObservation(j, w, start, k))
    return ObservationPlan(tuple(planned), observation_facets(scenario), observation_orbit(scenario), epoch)


def chunk_light_curves(plan: ObservationPlan | None, k: int, state_at, I_B, law, out_dir: Path, *,
                       streamer=None, progress=False) -> list:
    """Compute and write the windows starting in chunk ``k``; return their datasets.

    ``state_at(t)`` gives the long-horizon ``(omega_BN_B, q_BN, H_N)`` at run time ``t``.
    """
    if plan is None:
        return []
    from spinevo.observation.lightcurve import light_curve_from_state
    from spinevo.result import write_netcdf
    from spinevo.run.interrupt import cleanup_phase

    done = []
    for p in (p for p in plan.windows if p.chunk == k):
        w = p.window
        if progress:
            print(f"spinevo run: light curve {p.index}: {w.duration:.6g} s at {w.cadence:.6g} s cadence from "
                  f"{w.site}, t = {p.start:.6g} s …", file=sys.stderr, flush=True)
        omega, q, _ = state_at(p.start)
        lc = light_curve_from_state(omega, q, p.start, I_B, t_start=p.start, duration_s=float(w.duration),
                                    cadence_s=float(w.cadence), exposure_s=float(w.exposure),
                                    epoch_utc=plan.epoch_utc, site=w.site, facets=plan.facets, orbit=plan.orbit,
                                    law=law, noise=float(w.noise) if w.noise else None, seed=p.index)
        lc.attrs.update({"window": p.index, "site_name": str(w.site),
                         "window_epoch_utc": str(w.epoch_utc) if w.epoch_utc else ""})
        folder = Path(out_dir) / OBS_DIR
        folder.mkdir(parents=True, exist_ok=True)
        with cleanup_phase():
            write_netcdf(lc, folder / f"light_curve_{p.index}.nc")
        if streamer is not None and hasattr(streamer, "send_light_curve_window"):
            streamer.send_light_curve_window(lc)
        done.append(lc)
    return done


def _load_all(out_dir: Path, t_reached: float = float("inf")) -> list:
    import xarray as xr

    folder = Path(out_dir) / OBS_DIR
    if not folder.is_dir():
        return []
    curves = []
    for path in sorted(folder.glob("light_curve_*.nc"), key=lambda p: int(p.stem.rsplit("_", 1)[1])):
        with xr.open_dataset(path, engine="h5netcdf") as handle:
            c = handle.load()
        if float(c.attrs["start"]) <= t_reached:
            curves.append(c)
    return curves


def embed_done(ds, out_dir: Path, t_reached: float):
    """``ds`` with the light-curve files of ``out_dir`` whose window starts by ``t_reached`` embedded."""
    from spinevo.observation.lightcurve import embed_light_curves

    return embed_light_curves(ds, _load_all(out_dir, t_reached))


def done_curves(plan: ObservationPlan | None, out_dir: Path):
    """``(number of windows, finished window datasets)`` for the stream (None without windows)."""
    if plan is None:
        return None
    return len(plan.windows), _load_all(out_dir)

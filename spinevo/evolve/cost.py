"""What a full-method run will cost, estimated before it starts, and the refusal of hopeless runs.

The full integrator resolves every rotation, so its cost is rotations x steps per rotation: a
horizon of years at a spin period of minutes, or a spin period of nanoseconds, is ~1e11 steps
and would run for years (or exhaust ``solver.max_steps`` in every chunk). :func:`estimate_cost`
measures steps per rotation and seconds per step on a short probe from the run's own initial
state, law and settings; :func:`judge_cost` refuses what cannot finish and names the remedy.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass

import numpy as np

from spinevo.errors import SpinevoError
from spinevo.units import format_duration as _duration

#: Above this estimated wall time a full-method run is refused unless ``allow_long``.
LONG_RUN_S = 6 * 3600.0


@dataclass(frozen=True)
class CostEstimate:
    """What a full-method run will cost, from a short probe integration of the same state.

    Attributes: ``rotations`` (body-rate revolutions over the horizon), ``steps`` (accepted
    steps, total), ``steps_per_chunk`` (the largest chunk's), ``wall_s`` (estimated wall time of
    the integration alone, s), ``steps_per_rotation`` and ``seconds_per_step`` as measured.
    """

    rotations: float
    steps: float
    steps_per_chunk: float
    wall_s: float
    steps_per_rotation: float
    seconds_per_step: float

    def text(self) -> str:
        return (f"~{self.rotations:.3g} rotations, ~{self.steps:.3g} steps "
                f"({self.steps_per_rotation:.3g} per rotation), ~{_duration(self.wall_s)} of integration")


def estimate_cost(omega0_B, I_B, law, settings, ts, slices, probe_rotations: float = 50.0) -> CostEstimate:
    """Estimate the full method's cost: rotations x steps per rotation, timed on a short probe.

    The probe integrates ``probe_rotations`` revolutions (at most the horizon) from the initial
    state with the run's law and settings; steps per rotation and seconds per step are taken from
    it. |omega| is taken as constant over the run (dissipation at fixed |H| changes it by a factor
    of order sqrt(I_max/I_min) at most), so this is an order-of-magnitude figure.
    """
    from spinevo.evolve import evolve

    w0 = float(np.linalg.norm(omega0_B))
    period = 2.0 * np.pi / w0
    t_probe = min(float(ts[-1]), probe_rotations * period)
    wall = time.perf_counter()
    probe = evolve(np.asarray(omega0_B, float), np.array([1.0, 0.0, 0.0, 0.0]), I_B, law, t_probe, settings,
                   t_save=np.array([0.0, t_probe]))
    wall = time.perf_counter() - wall
    n_steps = max(int(probe.stats.get("n_steps", 1)), 1)
    turns = max(float(probe.stats.get("n_rotations", t_probe / period)), 1e-300)
    per_rot = n_steps / turns
    per_step = float(probe.stats.get("wall_s", wall)) / n_steps
    longest = max(float(ts[b] - ts[a]) for a, b in slices)
    rotations = float(ts[-1]) / period
    steps = rotations * per_rot
    return CostEstimate(rotations, steps, longest / period * per_rot, steps * per_step, per_rot, per_step)


def judge_cost(cost: CostEstimate, settings, allow_long: bool, progress) -> None:
    """Refuse a run that cannot finish (step budget) or would take too long; say the remedy."""
    remedy = ("use method = \"averaged\" in [solver] (it steps over many rotations), or a shorter "
              "solver horizon")
    if cost.steps_per_chunk > float(settings.max_steps):
        raise SpinevoError(
            f"the full method would need {cost.text()}: a chunk needs ~{cost.steps_per_chunk:.3g} steps, "
            f"more than solver.max_steps = {settings.max_steps}; {remedy}")
    if cost.wall_s > LONG_RUN_S and not allow_long:
        raise SpinevoError(
            f"the full method would need {cost.text()} (more than {_duration(LONG_RUN_S)}); {remedy}, "
            "or pass --allow-long to start it anyway")
    if progress and cost.wall_s > 60.0:
        print(f"spinevo run: cost estimate: {cost.text()}", file=sys.stderr, flush=True)



__all__ = ["CostEstimate", "estimate_cost", "judge_cost", "LONG_RUN_S"]

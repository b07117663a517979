"""Benchmarks run by ``spinevo bench NAME``: each module has ``main(quick=False)`` and prints ratios against a baseline measured in the same process.

Each module's ``main`` returns a dict whose ``"rows"`` entry is a list of :class:`Row`: one line of
the project's performance dashboard (``spinevo bench all``) per figure with a target.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Row"]


@dataclass(frozen=True)
class Row:
    """One benchmark figure against its target (a line of ``spinevo bench all``).

    Attributes
    ----------
    benchmark : str
        Module name (``spinevo bench <benchmark>``).
    quantity : str
        What is measured, e.g. ``"full integrator, 10 yr viscous"``.
    figure : float
        The measured value, in ``unit``.
    unit : str
        Unit of ``figure`` and of ``target_value`` (e.g. ``"s"``, ``"rot/s"``, ``"x"``).
    baseline : str
        What the ratio is against (measured in the same process), or ``""``.
    ratio : float
        figure's speed relative to the baseline (> 1: faster), NaN when there is none.
    target : str
        The target as a sentence fragment, e.g. ``"<= 60 s"``.
    met : bool or None
        Whether the target is met (None: informative row without a target).
    """

    benchmark: str
    quantity: str
    figure: float
    unit: str
    baseline: str = ""
    ratio: float = math.nan
    target: str = ""
    met: bool | None = None

    def cells(self) -> list[str]:
        """The row's table cells (strings): benchmark, quantity, figure, baseline, ratio, target, met."""
        fig = f"{self.figure:.3g} {self.unit}".strip()
        ratio = "" if math.isnan(self.ratio) else f"{self.ratio:.3g}x"
        met = {True: "met", False: "NOT met", None: ""}[self.met]
        return [self.benchmark, self.quantity, fig, self.baseline, ratio, self.target, met]

"""Bouc–Wen hysteresis with an explicit yield scale (the hinge law's memory), numpy/numba only."""

from spinevo.hysteresis.boucwen import BoucWen, loop_area
from spinevo.hysteresis.n1 import dissipated_increment, increment_n1, work_n1

__all__ = ["BoucWen", "loop_area", "increment_n1", "work_n1", "dissipated_increment"]

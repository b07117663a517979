"""Parameter sweeps on Dask: a base scenario x a grid of dotted keys, one resumable run per case.

>>> from spinevo.sweep import run_sweep                                  # doctest: +SKIP
>>> res = run_sweep("scenarios/demo.toml", "grid.toml", "out/sweep")     # doctest: +SKIP
>>> res.dataset["t_relax"]                                               # doctest: +SKIP

Grid format: :mod:`spinevo.sweep.grid`; folder layout and resumption: :mod:`spinevo.sweep.engine`;
the stacked dataset: :mod:`spinevo.sweep.stack`.
"""

from spinevo.sweep.engine import SweepResult, run_case, run_sweep
from spinevo.sweep.grid import GridError, SweepCase, SweepGrid, grid_from_dict, load_grid
from spinevo.sweep.stack import stack_sweep, sweep_plots

__all__ = ["GridError", "SweepCase", "SweepGrid", "SweepResult", "grid_from_dict", "load_grid",
           "run_case", "run_sweep", "stack_sweep", "sweep_plots"]

"""Free-floating flexible satellite in Exudyn (the only spinevo package importing exudyn).

The model without a clock (reduction, quasi-static response, steady spin, invariants) is
:mod:`spinevo.appendage`; this package integrates it in time. Public API::

    FlexibleSettings                                        (settings.py)
    run_flexible, FlexibleRun                               (run.py)
    settle_finite_start, SettledStart                       (run.py: the finite layout's settled start)
    build_system, ExudynSystem                              (model.py: modal hinge layout)
    build_finite_system, FiniteExudynSystem                 (finite.py: finite-rotation hinge layout)
    build_tree_system, TreeExudynSystem                     (tree.py: minimal-coordinate kinematic tree)
    dissipated_power                                        (power.py: the direct-run estimate)
    prescribed_hinge_cycles                                 (prescribed.py)
"""

from spinevo.flexible.finite import FiniteExudynSystem, build_finite_system
from spinevo.flexible.model import ExudynSystem, build_system
from spinevo.flexible.power import dissipated_power
from spinevo.flexible.prescribed import prescribed_hinge_cycles
from spinevo.flexible.run import FlexibleRun, SettledStart, run_flexible, settle_finite_start
from spinevo.flexible.settings import FlexibleSettings
from spinevo.flexible.tree import TreeExudynSystem, build_tree_system

__all__ = ["FlexibleSettings", "FlexibleRun", "run_flexible", "SettledStart", "settle_finite_start", "ExudynSystem",
           "build_system", "FiniteExudynSystem", "build_finite_system", "TreeExudynSystem", "build_tree_system",
           "dissipated_power", "prescribed_hinge_cycles"]

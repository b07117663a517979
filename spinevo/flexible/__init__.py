"""Free-floating flexible satellite in Exudyn (the only spinevo package importing exudyn).

Public API::

    FlexibleSettings                                        (settings.py)
    run_flexible, FlexibleRun, state_invariants,
    initial_invariants                                      (run.py)
    reduce_satellite, build_system                          (model.py)
    dissipated_power, quasi_static_power, quasi_static_initial,
    quasi_static_response, first_appendage_frequency,
    body_rate_period, PowerEstimate                         (power.py)
    prescribed_hinge_cycles                                 (prescribed.py)
    steady_spin_state                                       (steady.py)
"""

from spinevo.flexible.model import build_system, reduce_satellite
from spinevo.flexible.power import (PowerEstimate, body_rate_period, dissipated_power,
                                    first_appendage_frequency, quasi_static_initial,
                                    quasi_static_power, quasi_static_response)
from spinevo.flexible.prescribed import prescribed_hinge_cycles
from spinevo.flexible.run import FlexibleRun, initial_invariants, run_flexible, state_invariants
from spinevo.flexible.settings import FlexibleSettings
from spinevo.flexible.steady import steady_spin_state

__all__ = ["FlexibleSettings", "FlexibleRun", "run_flexible", "initial_invariants", "state_invariants",
           "reduce_satellite", "build_system", "PowerEstimate", "dissipated_power",
           "quasi_static_power", "quasi_static_initial", "quasi_static_response",
           "first_appendage_frequency", "body_rate_period", "prescribed_hinge_cycles",
           "steady_spin_state"]

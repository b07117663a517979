"""The full integrator's per-step kernels are compiled without numba's reference counting.

A non-inlined numba call that takes arrays increments and decrements each array's reference count with
atomic operations (in the caller and again in every nested call); on the bench's 32-facet tumbler that was
~2/3 of the right-hand side's time (law_power_nb alone ~120 of its ~170 ns, through two levels with four
arrays each). These kernels allocate nothing, so they are compiled with ``_nrt=False`` (numba's switch for
the runtime that counts them). The claim checked here is structural -- timings are the bench's job
(``spinevo bench solar``) -- and it fails if one of them loses the flag.
"""

from __future__ import annotations

import pytest

import spinevo.dissipation.laws as laws
import spinevo.environment.orbit as orbit
import spinevo.environment.solar as solar
import spinevo.environment.srp as srp
import spinevo.environment.sun as sun
import spinevo.evolve.full as full
import spinevo.evolve.kernels as kernels

HOT = [laws.law_power_nb, laws._base_power_nb, laws.table_power_nb, laws._row_power, laws._interp_index,
       kernels.spin_rhs_nb, kernels.spin_rhs_split_nb, kernels.dcm_times_nb,
       solar.solar_geometry_nb, solar.solar_torque_nb, solar.solar_torque_poly_nb, srp.srp_torque_nb, srp.srp_torque_split_nb, srp.srp_branch_poly_nb,
       sun.sun_position_nb, orbit.kepler_position_nb,
       full._dop853_core, full._kink_predict, full._kink_impulse, full._kink_response, full._kink_sun,
       full._poly_root, full._project_invariants]


@pytest.mark.parametrize("kernel", HOT, ids=lambda f: f.py_func.__name__)
def test_hot_kernel_compiled_without_reference_counting(kernel):
    """Each kernel on the step's path has the ``_nrt=False`` target option (the step loop _dop853_core gets
    its work arrays from the _dop853_spin wrapper, so it allocates nothing either)."""
    assert kernel.targetoptions.get("_nrt") is False

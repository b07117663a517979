"""GOES-like satellite structure (assumptions documented in spinevo.structure.goes)."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.appendage.model import reduce_satellite
from spinevo.errors import ParameterError
from spinevo.structure.goes import GoesParameters, goes_like_satellite


def test_mass_budget_sums_the_stated_assumptions():
    p = GoesParameters()
    s = goes_like_satellite()
    assert_allclose(s.mass(), p.bus_mass + p.wing_mass + p.boom_mass + p.sail_mass, rtol=1e-12)  # exact sums


def test_overrides_apply_and_unknown_keys_raise():
    assert_allclose(goes_like_satellite(bus_mass=1500.0).bus.mass, 1500.0)
    with pytest.raises(ParameterError):
        goes_like_satellite(bus_mas=1500.0)
    with pytest.raises(ParameterError):
        goes_like_satellite(boom_length=-1.0)


def test_first_appendage_mode_far_above_tumbling_frequencies():
    """Quasi-static premise: the lowest appendage mode (~0.13 Hz) >> 1/600 Hz."""
    s = goes_like_satellite()
    f = reduce_satellite(s).first_appendage_frequency / (2 * np.pi)
    assert f > 30.0 / 600.0

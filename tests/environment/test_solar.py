"""The combined solar torque model (facets + Sun table + orbit + shadow): compiled = numpy, zero in umbra."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.environment.facets import facets_from_structure, goes_layout
from spinevo.environment.orbit import KeplerOrbit, shadow_fraction
from spinevo.environment.solar import SolarTorqueModel, solar_torque_nb
from spinevo.environment.srp import P_1AU
from spinevo.environment.sun import sun_table
from spinevo.errors import ParameterError
from spinevo.structure.goes import goes_like_satellite


@pytest.fixture(scope="module")
def model():
    f = facets_from_structure(goes_like_satellite(), goes_layout(array_angle_deg=35.0))
    return SolarTorqueModel(f, sun=sun_table("2005-03-01T00:00:00", 40 * 86400.0), orbit=KeplerOrbit.geostationary())


def test_compiled_solar_torque_equals_numpy(model):
    """solar_torque_nb (the integrator's) = SolarTorqueModel.torque_B, random times and attitudes
    (1e-12 of the largest torque: the two evaluate the same formulas in a different order)."""
    rng = np.random.default_rng(5)
    t = rng.uniform(0, 40 * 86400.0, 300)
    q = rng.normal(size=(300, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    tau = model.torque_B(t, q)
    p = model.kernel_params()
    scale = np.abs(tau).max()
    for i in range(300):
        assert_allclose(solar_torque_nb(t[i], *q[i], p), tau[i], rtol=0, atol=1e-12 * scale)


def test_torque_is_zero_in_umbra_and_scaled_in_penumbra(model):
    """During a GEO eclipse (March: eclipse season) the torque vanishes in umbra and is the lit
    fraction times the sunlit torque in penumbra."""
    t = np.arange(19 * 86400.0, 21 * 86400.0, 20.0)
    nu = shadow_fraction(model.orbit.position(t), model.sun.position(t))
    assert np.any(nu == 0) and np.any((nu > 0) & (nu < 1))
    q = np.tile([0.9, 0.1, -0.3, 0.3], (t.size, 1))
    tau = model.torque_B(t, q)
    p = model.kernel_params()
    for i in np.nonzero(nu == 0)[0][::10]:
        assert solar_torque_nb(t[i], *q[i], p) == (0.0, 0.0, 0.0)
        assert np.all(tau[i] == 0)
    lit = SolarTorqueModel(model.facets, sun=model.sun, orbit=model.orbit, eclipses=False)
    pen = np.nonzero((nu > 0) & (nu < 1))[0]
    ref = nu[pen, None] * lit.torque_B(t[pen], q[pen])
    assert_allclose(tau[pen], ref, rtol=0, atol=1e-13 * np.abs(ref).max())   # roundoff of the facet sums


def test_fixed_sun_mode_is_one_au_without_shadow():
    f = facets_from_structure(goes_like_satellite(), goes_layout())
    m = SolarTorqueModel(f, fixed_sun_N=(0.0, 0.0, 2.0))
    s, P = m.sun_N([0.0, 1e6])
    assert_allclose(s, [[0, 0, 1], [0, 0, 1]]) and np.all(P == P_1AU)
    ref = m.torque_B(5.0, [1, 0, 0, 0])
    assert_allclose(solar_torque_nb(5.0, 1.0, 0.0, 0.0, 0.0, m.kernel_params()), ref, rtol=0,
                    atol=1e-13 * np.abs(ref).max())      # roundoff of sums in a different order


def test_model_needs_exactly_one_sun():
    f = facets_from_structure(goes_like_satellite(), goes_layout())
    with pytest.raises(ParameterError, match="exactly one"):
        SolarTorqueModel(f)

"""Facet photometry against closed forms, symmetry and the BRDF's energy budget."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from spinevo.environment.bodies import plate, polyhedral_sphere
from spinevo.environment.optics import Optical
from spinevo.errors import ParameterError
from spinevo.observation.photometry import (M_SUN_V, apparent_magnitude, directional_albedo, facet_brdf,
                                            reflected_flux)


def lambert_sphere(alpha, R, rho, E=1.0, d=1.0):
    """Flux of a Lambertian sphere at phase angle alpha: (2 rho R^2 E / (3 pi d^2)) (sin a + (pi - a) cos a).

    Russell, H. N. (1916), ApJ 43:173 (the Lambert sphere's phase law); geometric albedo 2 rho / 3.
    """
    return 2 * rho * R * R * E / (3 * math.pi * d * d) * (np.sin(alpha) + (math.pi - alpha) * np.cos(alpha))


def _geometry(alpha):
    s = np.array([[1.0, 0.0, 0.0]]).repeat(np.size(alpha), 0)
    o = np.stack([np.cos(alpha), np.sin(alpha), 0 * alpha], 1)
    return s, o


ALPHA = np.linspace(0.0, 3.0, 31)


def test_lambert_sphere_phase_curve_converges_at_second_order():
    """The inscribed lat-lon polyhedron's phase curve tends to the Lambert sphere's at order 2 in the
    grid spacing: error ratio ~4 when the grid is halved, and the fine grid within 2 (pi/n)^2."""
    opt = Optical(0.0, 0.6, 0.8)
    s, o = _geometry(ALPHA)
    exact = lambert_sphere(ALPHA, 1.0, 0.6)
    err = []
    for n in (16, 32):
        F = reflected_flux(polyhedral_sphere(1.0, opt, n), s, o, 1.0, 1.0)
        err.append(np.max(np.abs(F - exact)) / exact[0])
    assert err[1] < 2 * (math.pi / 32) ** 2            # second-order bound of the inscribed polyhedron
    assert 3.0 < err[0] / err[1] < 5.0                # order 2 (ratio 4), allowing the grid's facet-edge jitter


def test_sphere_is_constant_under_rotation():
    """A uniform sphere looks the same in any attitude: over 50 random rotations the spread of the
    flux is within the polyhedron's discretisation error (2 (pi/n)^2) and shrinks with the grid."""
    opt = Optical(0.2, 0.5, 0.8)
    rots = Rotation.random(50, random_state=1).as_matrix()
    s0, o0 = np.array([1.0, 0, 0]), np.array([math.cos(1.0), math.sin(1.0), 0.0])
    spread = []
    for n in (16, 32):
        f = polyhedral_sphere(1.0, opt, n)
        F = reflected_flux(f, rots @ s0, rots @ o0, 1.0, 1.0)
        spread.append(np.ptp(F) / F.mean())
    assert spread[1] < 2 * (math.pi / 32) ** 2
    assert spread[1] < spread[0]


@pytest.mark.parametrize("mu0", [1.0, 0.8, 0.5, 0.2, 0.05])
def test_brdf_conserves_energy(mu0):
    """Directional-hemispherical albedo <= rho_s + rho_d (the lobe clipped by the horizon); the
    Lambert part alone returns rho_d exactly (quadrature to 1e-6) at every incidence."""
    a = directional_albedo(mu0, 0.3, 0.5, 100.0, n_theta=300, n_phi=300)
    assert a <= 0.8 + 1e-5                            # quadrature error of 300 x 300 nodes on a 7-deg lobe
    assert_allclose(directional_albedo(mu0, 0.0, 0.5, 100.0, n_theta=300, n_phi=300), 0.5, rtol=1e-6)


@pytest.mark.parametrize("m", [10.0, 100.0, 1000.0])
def test_phong_lobe_returns_rho_s_at_normal_incidence(m):
    """The (m + 2)/(2 pi) normalisation makes the specular albedo exactly rho_s at normal incidence."""
    # azimuth-independent at normal incidence: 8 azimuths are exact; 1000 Gauss nodes resolve the lobe
    assert_allclose(directional_albedo(1.0, 0.4, 0.0, m, n_theta=1000, n_phi=8), 0.4, rtol=1e-4)


def test_flat_plate_diffuse_and_specular_closed_forms():
    """Plate of area A at the phase-angle bisector (mu0 = mu = cos(a/2), mirror geometry):
    F = E A cos^2(a/2) [rho_d / pi + rho_s (m + 2)/(2 pi)] / d^2; off the mirror the lobe is
    cos^m(beta) with beta = 2 x the normal's tilt from the bisector (in the scattering plane)."""
    A, E, d, m = 2.0, 1361.0, 4.0e7, 100.0
    opt = Optical(0.3, 0.4, 0.8)
    for a in (0.2, 1.0, 2.0):
        s = np.array([math.cos(a / 2), math.sin(a / 2), 0.0])
        o = np.array([math.cos(a / 2), -math.sin(a / 2), 0.0])
        F = reflected_flux(plate([1.0, 0, 0], A, opt), s, o, E, d, exponent=m)
        c2 = math.cos(a / 2) ** 2
        assert_allclose(F, E * A * c2 * (0.4 / math.pi + 0.3 * (m + 2) / (2 * math.pi)) / d ** 2, rtol=1e-12)
        tilt = 0.05
        n = np.array([math.cos(tilt), math.sin(tilt), 0.0])
        F2 = reflected_flux(plate(n, A, opt), s, o, E, d, exponent=m)
        mu0, mu = math.cos(a / 2 - tilt), math.cos(a / 2 + tilt)
        ref = E * A * mu0 * mu * (0.4 / math.pi + 0.3 * (m + 2) / (2 * math.pi) * math.cos(2 * tilt) ** m) / d ** 2
        assert_allclose(F2, ref, rtol=1e-12)


def test_two_sided_sheet_and_unseen_faces():
    """A two-sided sheet reflects from its back when lit and seen from behind; a one-sided plate does
    not; a face lit from one side and seen from the other is dark."""
    opt = Optical(0.0, 0.5, 0.8)
    s = np.array([-1.0, 0.0, 0.0])
    o = np.array([-math.cos(0.5), math.sin(0.5), 0.0])
    one = reflected_flux(plate([1.0, 0, 0], 1.0, opt), s, o, 1.0, 1.0)
    two = reflected_flux(plate([1.0, 0, 0], 1.0, opt, two_sided=True), s, o, 1.0, 1.0)
    front = reflected_flux(plate([-1.0, 0, 0], 1.0, opt), s, o, 1.0, 1.0)
    assert one[0] == 0.0
    assert_allclose(two, front, rtol=1e-14)
    through = reflected_flux(plate([1.0, 0, 0], 1.0, opt, two_sided=True), s, -o, 1.0, 1.0)
    assert through[0] == 0.0


def test_illumination_fraction_scales_each_facet():
    """The self-shadowing hook multiplies each facet's contribution by its lit fraction."""
    opt = Optical(0.1, 0.5, 0.8)
    f = polyhedral_sphere(1.0, opt, 6)
    s, o = _geometry(np.array([0.3]))
    full = reflected_flux(f, s, o, 1.0, 1.0)
    half = reflected_flux(f, s, o, 1.0, 1.0, illumination=np.full(f.n, 0.5))
    fn = reflected_flux(f, s, o, 1.0, 1.0, illumination=lambda sB: np.full((sB.shape[0], f.n), 0.25))
    assert_allclose(half, 0.5 * full, rtol=1e-14)
    assert_allclose(fn, 0.25 * full, rtol=1e-14)


def test_magnitude_zero_point_and_ratio():
    """F = 1361 W/m^2 is the Sun's magnitude; a factor 100 in flux is 5 magnitudes; no flux -> NaN."""
    assert_allclose(apparent_magnitude(1361.0), M_SUN_V, atol=1e-12)
    assert_allclose(apparent_magnitude(1361e-10) - apparent_magnitude(1361e-8), 5.0, atol=1e-12)
    assert np.isnan(apparent_magnitude(0.0))


def test_brdf_zero_unless_lit_and_seen():
    assert facet_brdf(-0.1, 0.5, 1.0, 0.2, 0.3) == 0.0
    assert facet_brdf(0.5, -0.1, 1.0, 0.2, 0.3) == 0.0


@pytest.mark.parametrize("kwargs, key", [
    ({"s_B": [0.0, 0.0, 0.0]}, "s_B"), ({"range_m": -1.0}, "range_m"), ({"exponent": 0.0}, "exponent"),
    ({"irradiance": -1.0}, "irradiance"), ({"illumination": np.full(6, 1.5)}, "illumination"),
])
def test_bad_input_names_the_key(kwargs, key):
    f = plate([0, 0, 1.0], 1.0, Optical(0.1, 0.5, 0.8), n_split=1)
    f = type(f).concatenate([f] * 6)
    args = {"s_B": [0, 0, 1.0], "o_B": [0, 0.1, 1.0], "irradiance": 1.0, "range_m": 1.0}
    args.update({k: v for k, v in kwargs.items() if k in args})
    extra = {k: v for k, v in kwargs.items() if k not in args}
    with pytest.raises(ParameterError, match=key):
        reflected_flux(f, **args, **extra)


def test_compiled_facet_sum_equals_the_numpy_reference():
    """The compiled one-pass sum and the numpy (samples x facets) formulation agree to roundoff on
    random geometries over a body with one- and two-sided facets and specular parts."""
    from spinevo.environment.facets import facets_from_structure, goes_layout
    from spinevo.observation.photometry import reflected_flux_reference
    from spinevo.structure.goes import goes_like_satellite

    f = facets_from_structure(goes_like_satellite(), goes_layout(array_angle_deg=35.0))
    rng = np.random.default_rng(4)
    s, o = rng.normal(size=(500, 3)), rng.normal(size=(500, 3))
    E, d = rng.uniform(0, 1400, 500), rng.uniform(3e7, 4e7, 500)
    for m in (5.0, 100.0):
        assert_allclose(reflected_flux(f, s, o, E, d, exponent=m), reflected_flux_reference(f, s, o, E, d, exponent=m),
                        rtol=1e-12, atol=1e-30)

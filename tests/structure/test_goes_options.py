"""GOES-like structure options: array angle, boom offset, bus aspect (spinevo.structure.goes).

Each option must change the beam structure itself (so its inertia and principal axes), reduce
to today's structure at its reference value, and keep the facet model (optics) in step.
"""

import math
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.environment.facets import facets_from_structure, goes_layout, panel_from_nodes
from spinevo.errors import ParameterError
from spinevo.structure.goes import GoesParameters, goes_like_satellite, wing_rotation
from spinevo.structure.satellite import _section_rotary_inertia

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def _part_inertia_about_origin(frame) -> np.ndarray:
    """Inertia of one appendage about the structure origin, (3, 3) [kg m^2], from its own
    centre-of-mass inertia by the parallel-axis theorem."""
    m = float(frame.mass())
    c = np.asarray(frame.center_of_mass(), float)
    J = np.asarray(frame.inertia(about=c), float) + _section_rotary_inertia(frame)
    return J + m * (c @ c * np.eye(3) - np.outer(c, c))


def _about_com(J_O, mass, com) -> np.ndarray:
    """Inertia about the centre of mass from the one about the origin (parallel axes)."""
    return J_O - mass * (com @ com * np.eye(3) - np.outer(com, com))


def test_reference_values_reproduce_the_default_structure_bit_for_bit():
    """array_angle = 0, boom_offset = (0, 0), bus_aspect = None spelled out is the default model."""
    s0 = goes_like_satellite()
    s1 = goes_like_satellite(array_angle=0.0, boom_offset=(0.0, 0.0), bus_aspect=None)
    assert s1.digest() == s0.digest()
    assert np.array_equal(s1.inertia_B(), s0.inertia_B())
    assert s0.appendages[0].hinge_axes == ("x", "z")


def test_the_reference_shortcut_is_the_limit_of_the_turned_wing():
    """The unrotated branch (angle exactly 0) agrees with the rotated branch at a tiny angle:
    the inertia changes by O(angle) only (1e-9 rad of a ~3.4e3 kg m^2 tensor: < 1e-5 kg m^2)."""
    J0 = goes_like_satellite().inertia_B()
    J1 = goes_like_satellite(array_angle=1e-9).inertia_B()
    assert_allclose(J1, J0, rtol=0, atol=1e-5)


def test_bus_aspect_of_the_default_box_gives_the_default_box():
    """bus_aspect = z/x of bus_size (2.3/2.0) rebuilds the same box to round-off (sqrt of a
    product and a quotient: a few ulp)."""
    p = GoesParameters(bus_aspect=2.3 / 2.0)
    assert_allclose(p.bus_edges, (2.0, 2.0, 2.3), rtol=1e-15)
    assert_allclose(goes_like_satellite(bus_aspect=2.3 / 2.0).inertia_B(), goes_like_satellite().inertia_B(),
                    rtol=1e-13, atol=0)


@pytest.mark.parametrize("aspect", [0.8, 1.0, 1.4])
def test_bus_aspect_keeps_face_area_and_sets_the_ratio(aspect):
    """Definition: z/x = bus_aspect, x z = 2.0 * 2.3, y edge and mass unchanged (round-off)."""
    sx, sy, sz = GoesParameters(bus_aspect=aspect).bus_edges
    assert_allclose((sz / sx, sx * sz, sy), (aspect, 2.0 * 2.3, 2.0), rtol=1e-14)
    s = goes_like_satellite(bus_aspect=aspect)
    assert_allclose(2 * s.bus.half_extents, (sx, sy, sz), rtol=1e-15)
    assert_allclose(s.mass(), goes_like_satellite().mass(), rtol=1e-15)


@pytest.mark.parametrize("angle_deg", [90.0, 37.0, -120.0])
def test_array_angle_turns_the_wing_inertia_as_a_rigid_rotation_about_y(angle_deg):
    """The wing's inertia about the structure origin (on the rotation axis) is R J0 R^T; bus
    and boom are untouched, so the whole satellite's inertia about its (unchanged, since the
    wing's centre of mass lies on the y axis) centre of mass follows by adding the parts.
    Tolerance: round-off of sums of ~1e3 kg m^2 terms."""
    a = math.radians(angle_deg)
    R = wing_rotation(a)
    s0, s1 = goes_like_satellite(), goes_like_satellite(array_angle=a)
    w0, w1 = s0.appendages[0].frame, s1.appendages[0].frame
    J0, J1 = _part_inertia_about_origin(w0), _part_inertia_about_origin(w1)
    assert_allclose(J1, R @ J0 @ R.T, rtol=0, atol=1e-10 * np.abs(J0).max())
    # whole satellite: bus + boom unchanged, wing rotated
    J_O = (s0.bus.inertia + _part_inertia_about_origin(s0.appendages[1].frame) + R @ J0 @ R.T)
    com = s0.center_of_mass()
    assert_allclose(s1.center_of_mass(), com, rtol=0, atol=1e-14)
    assert_allclose(s1.inertia_B(), _about_com(J_O, s0.mass(), com), rtol=0,
                    atol=1e-10 * np.abs(J_O).max())


def test_array_angle_moves_principal_axes_and_the_inertia_gap():
    """Turned 90 deg, the wing's x^2 mass moment becomes z^2: the gap between the two largest
    moments changes by 2 (J_wing,zz - J_wing,xx) about the y line (the default major axis is x,
    so the gap widens); a 30 deg turn adds a product of inertia, so the principal axes leave the
    structure axes."""
    I0, _ = goes_like_satellite().principal_inertia()
    I90, _ = goes_like_satellite(array_angle=math.pi / 2).principal_inertia()
    J0 = _part_inertia_about_origin(goes_like_satellite().appendages[0].frame)
    # the x and z moments swap on the wing: the gap Ixx - Izz grows by 2 (Jw_zz - Jw_xx)
    assert_allclose((I90[2] - I90[1]) - (I0[2] - I0[1]), 2 * (J0[2, 2] - J0[0, 0]), rtol=1e-9)
    assert I90[1] / I90[2] < I0[1] / I0[2] - 0.02  # 0.985 -> 0.960: a change the study can see
    # 30 deg: the x-z products of inertia tilt the major axis in the x-z plane by
    # phi = atan2(2 J_xz, J_xx - J_zz) / 2 (the 2x2 eigenproblem); y stays principal
    s30 = goes_like_satellite(array_angle=math.radians(30))
    J = s30.inertia_B()
    _, dcm30 = s30.principal_inertia()
    phi = 0.5 * math.atan2(2 * J[0, 2], J[0, 0] - J[2, 2])
    assert abs(phi) > 1e-3
    assert_allclose(abs(dcm30[2] @ [math.cos(phi), 0.0, math.sin(phi)]), 1.0, atol=1e-12)
    assert_allclose(abs(dcm30[0, 1]), 1.0, atol=1e-12)


def test_the_turned_wing_is_the_same_elastic_structure():
    """A rigid rotation changes no clamped-root frequency: equal to 1e-7 relative (round-off of
    the eigen-solve, ~eps times the stiffness spread of ~1e8 between the rails' axial and the
    wing's first bending stiffness). The same nodes with the section orientations left at the
    reference (the rails' 5:1 section not turned) change them by more than 1 %: what the test
    guards. The hinge axes turn with the wing."""
    from spinevo.structure.satellite import Appendage
    w0 = goes_like_satellite().appendages[0]
    a = math.radians(50.0)
    w1 = goes_like_satellite(array_angle=a).appendages[0]
    assert_allclose(w1.reduce().omega2, w0.reduce().omega2, rtol=1e-7)
    unturned = Appendage(w1.frame._replace(element_up=w0.frame.element_up), 0, w1.joint,
                         w1.hinge_axes, n_modes=w1.n_modes)
    assert np.max(np.abs(unturned.reduce().omega2 / w0.reduce().omega2 - 1)) > 0.01
    R = wing_rotation(a)
    assert_allclose(w1.axes, (R @ np.eye(3)[:, [0, 2]]).T, atol=1e-15)


@pytest.mark.parametrize("offset", [(0.6, 0.0), (0.0, -0.9), (-0.4, 1.1)])
def test_boom_offset_moves_the_centre_of_mass_by_the_mass_moment(offset):
    """The boom + sail (mass m_b) translated by d = (x, 0, z): the centre of mass moves by
    m_b d / M and the inertia about it by the parallel-axis terms (round-off)."""
    bx, bz = offset
    d = np.array([bx, 0.0, bz])
    s0, s1 = goes_like_satellite(), goes_like_satellite(boom_offset=offset)
    boom0 = s0.appendages[1].frame
    m_b, M = float(boom0.mass()), s0.mass()
    assert_allclose(s1.center_of_mass() - s0.center_of_mass(), m_b * d / M, rtol=0, atol=1e-15)
    c_b = np.asarray(boom0.center_of_mass(), float)
    shift = m_b * ((np.dot(c_b + d, c_b + d) - c_b @ c_b) * np.eye(3)
                   - (np.outer(c_b + d, c_b + d) - np.outer(c_b, c_b)))
    J_O0 = s0.inertia_B() + M * (s0.center_of_mass() @ s0.center_of_mass() * np.eye(3)
                                 - np.outer(s0.center_of_mass(), s0.center_of_mass()))
    expected = _about_com(J_O0 + shift, M, s1.center_of_mass())
    assert_allclose(s1.inertia_B(), expected, rtol=0, atol=1e-10 * np.abs(expected).max())
    assert_allclose(s1.appendages[1].root_position, (bx, -1.0, bz), atol=1e-15)


@pytest.mark.parametrize("angle_deg", [0.0, 35.0, 90.0, -150.0])
def test_facets_follow_the_structure_array_angle(angle_deg):
    """goes_layout(params) turns the array panel with params.array_angle: its front normal is
    the normal of the plane of the wing's beam nodes (an independent reading of the structure,
    by SVD) and the turned +z, to round-off."""
    p = GoesParameters(array_angle=math.radians(angle_deg))
    s = goes_like_satellite(array_angle=p.array_angle)
    f = facets_from_structure(s, goes_layout(p))
    _, dcm_BS = s.principal_inertia()
    n_S = dcm_BS.T @ f.normal_B[f.labels.index("solar_array.front")]
    assert_allclose(n_S, wing_rotation(p.array_angle)[:, 2], atol=1e-14)
    n_nodes = np.asarray(panel_from_nodes(s.appendages[0].frame.nodes).normal)
    assert_allclose(abs(n_S @ n_nodes), 1.0, atol=1e-12)


def test_explicit_array_angle_deg_overrides_the_optics_only():
    p = GoesParameters(array_angle=math.radians(20.0))
    n = np.asarray(goes_layout(p, array_angle_deg=-45.0)["solar_array"].normal)
    assert_allclose(n, wing_rotation(math.radians(-45.0))[:, 2], atol=1e-15)


def test_boom_and_sail_facets_sit_at_the_boom_offset():
    """The boom prism's area-weighted centroid is the midpoint of the boom's beam line, the
    sail's centre is on that line (x, z of the offset), in structure axes (round-off)."""
    p = GoesParameters(boom_offset=(0.5, -0.7))
    s = goes_like_satellite(boom_offset=p.boom_offset)
    f = facets_from_structure(s, goes_layout(p))
    _, dcm_BS = s.principal_inertia()
    to_S = lambda v: dcm_BS.T @ v + s.center_of_mass()  # noqa: E731
    boom = np.array([lab.startswith("solar_sail.boom") for lab in f.labels])
    c = (f.area[boom, None] * f.centroid_B[boom]).sum(axis=0) / f.area[boom].sum()
    nodes = np.asarray(s.appendages[1].frame.nodes)[: p.boom_elements + 1]
    assert_allclose(to_S(c), 0.5 * (nodes[0] + nodes[-1]), atol=1e-12)
    sail = to_S(f.centroid_B[f.labels.index("solar_sail.panel0.front")])
    assert_allclose(sail[[0, 2]], p.boom_offset, atol=1e-12)


@pytest.mark.parametrize("field, value, match", [
    ("array_angle", 4.0, r"goes.array_angle = 4.0 is invalid: expected a finite angle in \[-pi, pi\]"),
    ("array_angle", float("nan"), r"goes.array_angle = nan"),
    ("boom_offset", (0.1,), r"goes.boom_offset = \(0.1,\) is invalid: expected two finite numbers"),
    ("boom_offset", (1.2, 0.0), r"goes.boom_offset = \(1.2, 0.0\) is invalid: expected a boom root on the "
                                r"bus's -y face: \|x\| <= 1 m and \|z\| <= 1.15 m"),
    ("boom_offset", "ab", r"goes.boom_offset = 'ab'"),
    ("bus_aspect", 0.0, r"goes.bus_aspect = 0.0 is invalid: expected a finite number > 0"),
    ("bus_aspect", float("inf"), r"goes.bus_aspect = inf"),
])
def test_bad_option_values_are_refused_naming_the_field(field, value, match):
    with pytest.raises(ParameterError, match=match):
        goes_like_satellite(**{field: value})


def test_scenario_keys_build_that_structure():
    """[satellite.goes] array_angle_deg / boom_offset / bus_aspect reach the structure in SI."""
    from spinevo.scenario import load_scenario
    base = load_scenario(SCENARIOS / "goes8_detumble.toml")
    scn = base.with_overrides({"satellite.goes.array_angle_deg": 90.0,
                               "satellite.goes.boom_offset": [0.3, -0.2],
                               "satellite.goes.bus_aspect": 1.0})
    direct = goes_like_satellite(array_angle=math.pi / 2, boom_offset=(0.3, -0.2), bus_aspect=1.0,
                                 joint=scn.satellite.joint.build())
    assert scn.structure().digest() == direct.digest() != base.structure().digest()


def test_unloaded_steady_spin_of_the_turned_wing_converges_at_every_rate():
    """Wing turned 90 deg (in the y-z plane): a spin about the intermediate axis (z) loads no
    hinge (every appendage lies in its centrifugal field's radial direction), so the deflections
    are round-off (~1e-18) and the fixed-point iteration must accept that (it failed at random
    with a 1e-9 rad floor on the convergence scale, 2 in 20 rates with single-threaded BLAS),
    returning zero deflection to round-off."""
    from spinevo.appendage.model import reduce_satellite
    from spinevo.appendage.steady import steady_spin_state
    from spinevo.hysteresis.boucwen import BoucWen
    from spinevo.structure.satellite import JointLaw
    bw = BoucWen(k=2.0, beta=10.0, gamma=-9.0, u_y=math.radians(0.01))
    red = reduce_satellite(goes_like_satellite(array_angle=math.pi / 2, joint=JointLaw(k=0.0, bouc_wen=bw)))
    for rate in np.linspace(1.0e-3, 2.0e-3, 12):
        _, initial, info = steady_spin_state(red, float(rate), axis="intermediate")
        assert info["residual"] <= 1e-10
        assert max(float(np.max(np.abs(q))) for q in initial["q"]) < 1e-15

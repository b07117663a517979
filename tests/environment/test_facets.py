"""The facet model: geometry built from the structure, in the principal frame B, and checked optics."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.environment.facets import (BoomShape, FacetModel, PanelShape, box_facets, facets_from_structure,
                                        goes_layout, panel_from_nodes)
from spinevo.environment.optics import DEFAULT_MATERIALS, materials
from spinevo.errors import ParameterError
from spinevo.structure.goes import GoesParameters, goes_like_satellite
from spinevo.structure.satellite import seed_satellite


@pytest.fixture(scope="module")
def goes():
    s = goes_like_satellite()
    return s, facets_from_structure(s, goes_layout())


def _part(f, prefix):
    return np.array([lab.startswith(prefix) for lab in f.labels])


def test_closed_bodies_have_zero_vector_area(goes):
    """A closed surface's outward vector area sum(A n) vanishes (divergence theorem): bus box, boom prism
    (its caps omitted, but the caps' normals lie along the boom axis, so the cross-axis part must vanish)."""
    s, f = goes
    bus = _part(f, "bus")
    assert_allclose((f.area[bus, None] * f.normal_B[bus]).sum(axis=0), 0.0, atol=1e-12)  # roundoff of O(1) areas
    boom = _part(f, "solar_sail.boom")
    assert_allclose((f.area[boom, None] * f.normal_B[boom]).sum(axis=0), 0.0, atol=1e-12)


def test_areas_follow_the_structure(goes):
    """Bus faces 2(ab+bc+ca) of Bus.half_extents; each array side wing_length x wing_width; sail 5 m^2 per side."""
    s, f = goes
    p = GoesParameters()
    a, b, c = 2 * s.bus.half_extents
    assert_allclose(f.area[_part(f, "bus")].sum(), 2 * (a * b + b * c + c * a), rtol=1e-14)
    assert_allclose(f.area[_part(f, "solar_array.front")].sum(), p.wing_length * p.wing_width, rtol=1e-14)
    assert_allclose(f.area[_part(f, "solar_sail.panel0.back")].sum(), 5.0, rtol=1e-14)


def test_facets_are_in_the_principal_frame_about_the_centre_of_mass(goes):
    """Normals are dcm_BS n_S and centroids dcm_BS (c_S - com): the bus's area-weighted face centroid is
    the bus centre, so it must land at dcm_BS (bus.center - com)."""
    s, f = goes
    _, dcm_BS = s.principal_inertia()
    bus = _part(f, "bus")
    mean_c = (f.area[bus, None] * f.centroid_B[bus]).sum(axis=0) / f.area[bus].sum()
    assert_allclose(mean_c, dcm_BS @ (s.bus.center - s.center_of_mass()), atol=1e-12)
    front = f.normal_B[f.labels.index("solar_array.front")]
    assert_allclose(front, dcm_BS @ np.array([0.0, 0.0, 1.0]), atol=1e-15)


@pytest.mark.parametrize("angle", [0.0, 30.0, -75.0])
def test_the_array_angle_turns_the_array_about_the_wing_axis(angle):
    """The front normal stays perpendicular to the wing axis (+y in S) and turns by the given angle."""
    s = goes_like_satellite()
    f = facets_from_structure(s, goes_layout(array_angle_deg=angle))
    _, dcm_BS = s.principal_inertia()
    n_S = dcm_BS.T @ f.normal_B[f.labels.index("solar_array.front")]
    assert abs(n_S[1]) < 1e-15
    assert_allclose(math.degrees(math.atan2(n_S[0], n_S[2])), angle, atol=1e-12)


def test_a_panel_spans_the_bounding_rectangle_of_planar_nodes():
    """The seed panels (planar ladders) get their node rectangle; front and back are opposite."""
    s = seed_satellite("symmetric")
    f = facets_from_structure(s)
    nodes = np.asarray(s.appendages[0].frame.nodes)
    ext = np.sort(nodes.max(axis=0) - nodes.min(axis=0))
    i, j = f.labels.index("panel0.front"), f.labels.index("panel0.back")
    assert_allclose(f.area[i], ext[1] * ext[2], rtol=1e-12)
    assert_allclose(f.normal_B[i], -f.normal_B[j], atol=0)


def test_collinear_nodes_need_a_layout_entry():
    with pytest.raises(ParameterError, match="planar, non-collinear"):
        panel_from_nodes([[0, 0, 0], [1, 0, 0], [2, 0, 0]])


def test_layout_naming_an_unknown_appendage_is_refused():
    with pytest.raises(ParameterError, match="unknown appendage"):
        facets_from_structure(goes_like_satellite(), {"wing": PanelShape((0, 0, 0), (0, 0, 1), (1, 0, 0), 1, 1)})


def test_unknown_material_in_a_shape_is_named():
    s = goes_like_satellite()
    lay = goes_layout()
    lay["solar_sail"] = [BoomShape((0, -1, 0), (0, -5, 0), material="gold_foil")]
    with pytest.raises(ParameterError, match=r"solar_sail.material = 'gold_foil' is an unknown material"):
        facets_from_structure(s, lay)


def test_optics_overrides_apply():
    m = materials({"mli": {"rho_s": 0.5}})
    assert m["mli"].rho_s == 0.5 and m["mli"].rho_d == DEFAULT_MATERIALS["mli"].rho_d
    s = goes_like_satellite()
    f = facets_from_structure(s, goes_layout(), optics={"mli": {"rho_s": 0.5, "rho_d": 0.5}})
    assert_allclose(f.alpha[_part(f, "bus")], 0.0, atol=1e-15)


@pytest.mark.parametrize("table, match", [
    ({"mli": {"rho_s": -0.1}}, r"satellite.optics.mli.rho_s = -0.1 is invalid"),
    ({"mli": {"rho_s": 0.7, "rho_d": 0.6}}, r"satellite.optics.mli.rho_s \+ rho_d = 1.29"),
    ({"unobtainium": {"rho_s": 0.1}}, r"satellite.optics.unobtainium is an unknown material"),
    ({"mli": {"albedo": 0.1}}, r"satellite.optics.mli: unknown key\(s\) \['albedo'\]"),
    ({"mli": {"emissivity": float("nan")}}, r"satellite.optics.mli.emissivity = nan is invalid"),
])
def test_bad_optics_are_refused_naming_the_key(table, match):
    with pytest.raises(ParameterError, match=match):
        materials(table)


def test_facet_model_validates_its_arrays():
    with pytest.raises(ParameterError, match="facets.rho_s \\+ rho_d"):
        FacetModel([1.0], [[0, 0, 1]], [[0, 0, 0]], 0.6, 0.6, 0.8, 0.0, False)
    with pytest.raises(ParameterError, match="facets.area"):
        FacetModel([0.0], [[0, 0, 1]], [[0, 0, 0]], 0.1, 0.1, 0.8, 0.0, False)


def test_kernel_array_columns():
    f = box_facets((0, 0, 0), (1, 2, 3), DEFAULT_MATERIALS["mli"])
    K = f.kernel_array()
    assert K.shape == (6, 15) and K.flags.c_contiguous
    assert_allclose(K[:, 12:], np.cross(f.centroid_B, f.normal_B))
    assert_allclose(K[:, 9], f.alpha)
    assert_allclose(K[:, 10], 1.0)      # emis_back = 0: all heat leaves through the face

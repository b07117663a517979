"""Tests of the seed paper's two satellite models (spinevo.structure.seed_models).

Counts, lengths and sizes are from the seed paper sec. 2.2 and Table 4.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.errors import ParameterError
from spinevo.structure import SEED_MATERIAL, SEED_MODEL_NAMES, SEED_SECTION, modal_analysis, seed_model
from spinevo.structure.frame import segment_inertia
from spinevo.structure.modal import count_rigid_body_modes

SPEC = {  # name: (elements, element length [m], extent X, Y, Z [m] of our topology, seed's "about" extent)
    "asymmetric": (29, 0.35, (0.35, 1.40, 0.70), (0.35, 1.4, 0.70)),
    "symmetric": (32, 0.31, (0.31, 1.55, 0.62), (0.35, 1.6, 0.62)),
}
ZERO_RTOL = 1e-12  # |eigenvalue| / max below this is zero: roundoff ~1e-16, smallest elastic ~2e-8 (measured)


@pytest.fixture(scope="module", params=SEED_MODEL_NAMES)
def model(request):
    return seed_model(request.param)


def test_names():
    """The two seed models are known by name."""
    assert SEED_MODEL_NAMES == ("asymmetric", "symmetric")


def test_element_count(model):
    """29 (asymmetric) and 32 (symmetric) elements, as in the seed."""
    assert model.frame.n_elements == SPEC[model.name][0]


def test_all_elements_have_the_seed_length(model):
    """Every element is L = 0.35 m (asymmetric) or 0.31 m (symmetric), seed Table 4."""
    assert_allclose(model.frame.element_lengths(), SPEC[model.name][1], rtol=1e-12)  # coordinates are multiples of L
    assert model.element_length == SPEC[model.name][1]


def test_extent(model):
    """Overall size equals our topology's multiples of L, within 13 % of the seed's approximate figures."""
    assert_allclose(model.extent(), SPEC[model.name][2], rtol=1e-12)  # exact multiples of L
    assert_allclose(model.extent(), SPEC[model.name][3], rtol=0.13)  # seed says "about"; X = 0.31 vs 0.35 is the largest gap


def test_center_of_mass_at_origin(model):
    """Seed sec. 3.2: coordinate [0 0 0] is the centre of mass."""
    f = model.frame  # a mass-weighted sum over the elements: ≲ n_e ε max|x| of rounding
    assert_allclose(f.center_of_mass(), 0.0, atol=len(f.elements) * np.finfo(float).eps * np.abs(f.nodes).max())


def test_seed_section_and_material(model):
    """All elements use the seed's aluminium strip."""
    assert model.frame.material == SEED_MATERIAL and model.frame.section == SEED_SECTION


def test_mass_is_sum_over_elements(model):
    """Mass = n_elements rho A L, computed from the seed's numbers alone."""
    n, L = SPEC[model.name][:2]
    assert_allclose(model.frame.mass(), n * 2857.4 * 0.02 * 0.002 * L, rtol=1e-13)  # roundoff


def test_inertia_is_sum_over_elements(model):
    """Inertia about the CoM = sum of slender-bar inertias + torsional rotary terms, element by element."""
    f = model.frame
    m_e = SEED_MATERIAL.rho * SEED_SECTION.area * model.element_length
    I = np.zeros((3, 3))
    for i, j in f.elements:
        p1, p2 = f.nodes[i], f.nodes[j]
        # independent form: bar inertia about its midpoint + parallel axis
        c = 0.5 * (p1 + p2)
        e = (p2 - p1) / np.linalg.norm(p2 - p1)
        I_bar = m_e * model.element_length**2 / 12 * (np.eye(3) - np.outer(e, e))
        I += I_bar + m_e * (c @ c * np.eye(3) - np.outer(c, c))
        I += SEED_MATERIAL.rho * SEED_SECTION.Ip * model.element_length * np.outer(e, e)
    assert_allclose(f.inertia(), I, rtol=1e-12, atol=1e-15)  # same physics, different algebra: roundoff


def test_inertia_from_mass_matrix(model):
    """The rigid-rotation energy of the assembled M reproduces Frame.inertia."""
    _, M = model.frame.assemble()
    Phi = model.frame.rigid_body_modes()
    assert_allclose(Phi[:, 3:].T @ M @ Phi[:, 3:], model.frame.inertia(), rtol=1e-12, atol=1e-15)  # roundoff


def test_stiffness_has_exactly_six_zero_eigenvalues(model):
    """The free model has six rigid-body modes: no mechanism, no spurious constraint."""
    K, _ = model.frame.assemble()
    ev = np.linalg.eigvalsh(K)
    assert np.count_nonzero(np.abs(ev) <= ZERO_RTOL * ev.max()) == 6


def test_generalized_problem_has_six_rigid_modes(model):
    """K phi = omega^2 M phi of the free model: exactly six zero frequencies."""
    r = modal_analysis(*model.frame.assemble())
    assert count_rigid_body_modes(r, ZERO_RTOL) == 6


def test_assembled_matrices_symmetric_and_mass_positive_definite(model):
    """Global K and M are symmetric; M is positive definite."""
    K, M = model.frame.assemble()
    assert np.array_equal(K, K.T) and np.array_equal(M, M.T)
    assert np.linalg.eigvalsh(M).min() > 0.0


def test_topology_partition(model):
    """Bus has 12 nodes and 20 elements; bus and panels partition nodes and elements; roots are on the bus."""
    f = model.frame
    assert len(model.bus_nodes) == 12 and len(model.bus_elements) == 20
    all_nodes = list(model.bus_nodes) + [n for p in model.panel_nodes for n in p]
    assert sorted(all_nodes) == list(range(f.n_nodes))
    all_el = list(model.bus_elements) + [e for p in model.panel_elements for e in p]
    assert sorted(all_el) == list(range(f.n_elements))
    assert all(r in model.bus_nodes for e in model.root_edges for r in e)
    assert model.root_nodes == tuple(e[0] for e in model.root_edges)
    assert model.node1 == 0 and model.n_panels == (1 if model.name == "asymmetric" else 2)


def test_panels_are_flat_at_mid_height(model):
    """Each panel lies in the bus's mid-height plane (z of its root edge)."""
    z = model.frame.nodes[:, 2]
    for root, nodes in zip(model.root_edges, model.panel_nodes):
        assert_allclose(z[list(nodes)], z[root[0]], atol=1e-15)  # same plane by construction


def test_symmetric_model_is_mirror_symmetric():
    """The symmetric model's inertia has no products of inertia (three mirror planes through the CoM)."""
    I = seed_model("symmetric").frame.inertia()
    assert_allclose(I - np.diag(np.diag(I)), 0.0, atol=1e-15)  # mirror symmetry, roundoff only


def test_panel_frame_is_the_panel(model):
    """panel_frame(k) has the panel's elements and mass, root-edge nodes first."""
    for k in range(model.n_panels):
        pf = model.panel_frame(k)
        assert pf.n_elements == len(model.panel_elements[k])
        assert_allclose(pf.nodes[:2], model.frame.nodes[list(model.root_edges[k])], atol=0)  # copied
        assert_allclose(pf.mass(), pf.n_elements * SEED_MATERIAL.rho * SEED_SECTION.area * model.element_length, rtol=1e-13)  # roundoff


def test_bus_mass_option_adds_lumped_mass(model):
    """bus_mass adds a lumped mass spread over the 12 bus nodes; CoM stays at the origin."""
    heavy = seed_model(model.name, bus_mass=12.0)
    assert_allclose(heavy.frame.mass(), model.frame.mass() + 12.0, rtol=1e-13)  # roundoff
    assert_allclose(heavy.frame.center_of_mass(), 0.0, atol=1e-14)  # re-centred after adding the masses


def test_unknown_model_name_lists_known_names():
    """An unknown name raises ParameterError naming the known models."""
    with pytest.raises(ParameterError, match="asymmetric.*symmetric"):
        seed_model("nope")


def test_negative_bus_mass_rejected():
    """A negative lumped mass is rejected."""
    with pytest.raises(ParameterError, match="bus_mass"):
        seed_model("asymmetric", bus_mass=-1.0)


def test_segment_inertia_of_rod_about_centre():
    """Textbook: a rod of mass m, length l about its centre has m l^2 / 12 transverse, 0 axial."""
    I = segment_inertia(np.array([-0.5, 0, 0]), np.array([0.5, 0, 0]), 3.0)
    assert_allclose(I, np.diag([0.0, 0.25, 0.25]), atol=1e-15)  # m l^2/12 = 0.25

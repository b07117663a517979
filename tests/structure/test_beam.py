"""Physics tests of the 12-DOF Euler-Bernoulli frame element (spinevo.structure.beam/material)."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.linalg import eigh
from scipy.spatial.transform import Rotation

from spinevo.errors import ParameterError
from spinevo.structure import (
    SEED_MATERIAL,
    SEED_SECTION,
    Material,
    Section,
    beam_element_matrices,
    element_rotation,
)
from spinevo.structure.beam import transformation_matrix

L_E = 0.35  # seed element length of the asymmetric model [m]
ROTATIONS = [Rotation.random(random_state=s).as_matrix() for s in range(3)]
ZERO_RTOL = 1e-12  # |eigenvalue| / max eigenvalue below this counts as zero (roundoff ~1e-16, smallest elastic ~3e-7)


def _rigid_modes(p1, p2):
    """Six rigid-body displacement fields of a two-node element (global axes), shape (12, 6)."""
    Phi = np.zeros((12, 6))
    for node, p in enumerate((p1, p2)):
        for k in range(3):
            Phi[6 * node + k, k] = 1.0
            e = np.eye(3)[k]
            Phi[6 * node : 6 * node + 3, 3 + k] = np.cross(e, p)
            Phi[6 * node + 3 + k, 3 + k] = 1.0
    return Phi


@pytest.mark.parametrize("R", [None] + ROTATIONS)
def test_element_matrices_symmetric(R):
    """K_e and M_e are symmetric (energy forms), in local and in rotated global axes."""
    K, M = beam_element_matrices(L_E, SEED_MATERIAL, SEED_SECTION, orientation=R)
    assert_allclose(K, K.T, rtol=0, atol=1e-12 * np.abs(K).max())  # roundoff of T^T K T only
    assert_allclose(M, M.T, rtol=0, atol=1e-12 * np.abs(M).max())  # roundoff of T^T M T only


@pytest.mark.parametrize("R", [None] + ROTATIONS)
def test_element_mass_positive_definite(R):
    """The consistent mass is positive definite: every motion has kinetic energy."""
    _, M = beam_element_matrices(L_E, SEED_MATERIAL, SEED_SECTION, orientation=R)
    ev = np.linalg.eigvalsh(M)
    assert ev.min() > 1e-6 * ev.max()  # smallest is the torsion term rho Ip L/6 ~ 3e-6 of max; roundoff is 1e-16


@pytest.mark.parametrize("R", [None] + ROTATIONS)
def test_free_element_has_exactly_six_zero_stiffness_eigenvalues(R):
    """A free element has six zero-energy (rigid-body) modes and no more."""
    K, _ = beam_element_matrices(L_E, SEED_MATERIAL, SEED_SECTION, orientation=R)
    ev = np.linalg.eigvalsh(K)
    assert np.count_nonzero(np.abs(ev) <= ZERO_RTOL * ev.max()) == 6


@pytest.mark.parametrize("R", ROTATIONS)
def test_rigid_motion_costs_no_strain_energy(R):
    """Rigid translations and small rotations of a rotated element lie in the null space of the global K_e."""
    p1 = np.array([0.3, -0.2, 0.5])
    p2 = p1 + L_E * R[0]
    K, _ = beam_element_matrices(L_E, SEED_MATERIAL, SEED_SECTION, orientation=R)
    Phi = _rigid_modes(p1, p2)
    assert_allclose(K @ Phi, 0.0, atol=1e-10 * np.abs(K).max())  # roundoff of products with entries ~EA/L


@pytest.mark.parametrize("R", ROTATIONS)
def test_rotated_element_has_same_frequencies(R):
    """Element frequencies (generalized eigenvalues) do not depend on the element's orientation."""
    K0, M0 = beam_element_matrices(L_E, SEED_MATERIAL, SEED_SECTION)
    K1, M1 = beam_element_matrices(L_E, SEED_MATERIAL, SEED_SECTION, orientation=R)
    lam0 = eigh(K0, M0, eigvals_only=True)[6:]
    lam1 = eigh(K1, M1, eigvals_only=True)[6:]
    assert_allclose(lam1, lam0, rtol=1e-9)  # LAPACK eigenvalue error ~ eps * cond for the 12x12 pencil


def test_rigid_translation_mass_is_element_mass():
    """A rigid translation of the consistent mass carries the element mass rho A L along each axis."""
    R = ROTATIONS[0]
    _, M = beam_element_matrices(L_E, SEED_MATERIAL, SEED_SECTION, orientation=R)
    Phi = _rigid_modes(np.zeros(3), L_E * R[0])[:, :3]
    m = SEED_MATERIAL.rho * SEED_SECTION.area * L_E
    # exact algebra; each entry sums 12 x 12 products of entries ≲ m: rounding ≲ 12 ε m off the diagonal
    assert_allclose(Phi.T @ M @ Phi, m * np.eye(3), rtol=1e-12, atol=12 * np.finfo(float).eps * m)


def test_element_rotation_is_proper_and_follows_up_rule():
    """Direction cosines are orthonormal, x along the element, z = up projected off the axis."""
    p1, p2 = np.zeros(3), np.array([1.0, 1.0, 1.0])
    up = np.array([0.0, 0.0, 1.0])
    R = element_rotation(p1, p2, up)
    assert_allclose(R @ R.T, np.eye(3), atol=8 * np.finfo(float).eps)  # rows unit to ~2 ε each, 3-term dots add 3 ε
    assert_allclose(np.linalg.det(R), 1.0, rtol=1e-15)  # right-handed triad
    assert_allclose(R[0], np.ones(3) / np.sqrt(3.0), rtol=1e-15)  # local x along p2 - p1
    z_expected = up - np.dot(up, R[0]) * R[0]
    assert_allclose(R[2], z_expected / np.linalg.norm(z_expected), rtol=1e-14)  # Gram-Schmidt of up


def test_vertical_element_uses_global_x_as_up():
    """Default rule: a vertical element gets its strip normal (local z) along global X."""
    R = element_rotation(np.zeros(3), np.array([0.0, 0.0, 2.0]))
    assert_allclose(R[2], [1.0, 0.0, 0.0], atol=1e-15)  # exact by construction


# ---- the seed's printed matrices (eqs. 26-27, Appendix 7.2), transcribed as printed ----

def _seed_eq26(rho, A, Ip, L):
    """Seed eq. 26 as printed: rho A L / 420 times the tabulated entries."""
    r = Ip / A
    rows = [
        [140, 0, 0, 0, 0, 0, 70, 0, 0, 0, 0, 0],
        [0, 156, 0, 0, 0, 22 * L, 0, 54, 0, 0, 0, -13 * L],
        [0, 0, 156, 0, -22 * L, 0, 0, 0, 54, 0, 13 * L, 0],
        [0, 0, 0, 140 * r, 0, 0, 0, 0, 0, 70 * r, 0, 0],
        [0, 0, -22 * L, 0, 4 * L**2, 0, 0, 0, -13 * L, 0, -3 * L**2, 0],
        [0, 22 * L, 0, 0, 0, 4 * L**2, 0, 13 * L, 0, 0, 0, -3 * L**2],
        [70, 0, 0, 0, 0, 0, 140, 0, 0, 0, 0, 0],
        [0, 54, 0, 0, 0, 13 * L, 0, 156, 0, 0, 0, -22 * L],
        [0, 0, 54, 0, -13 * L, 0, 0, 0, 156, 0, 22 * L, 0],
        [0, 0, 0, 70 * r, 0, 0, 0, 0, 0, 140 * r, 0, 0],
        [0, 0, 13 * L, 0, -3 * L**2, 0, 0, 0, 22 * L, 0, 4 * L**2, 0],
        [0, -13 * L, 0, 0, 0, -3 * L**2, 0, -22 * L, 0, 0, 0, 4 * L**2],
    ]
    return rho * A * L / 420.0 * np.array(rows, dtype=float)


def _seed_eq27(E, G, A, Iy, Iz, J, L):
    """Seed eq. 27 as printed (including its row-6 entry 6 E Iy / L^2 in column 2)."""
    a, t = E * A / L, G * J / L
    z3, z2, z1 = E * Iz / L**3, E * Iz / L**2, E * Iz / L
    y3, y2, y1 = E * Iy / L**3, E * Iy / L**2, E * Iy / L
    rows = [
        [a, 0, 0, 0, 0, 0, -a, 0, 0, 0, 0, 0],
        [0, 12 * z3, 0, 0, 0, 6 * z2, 0, -12 * z3, 0, 0, 0, 6 * z2],
        [0, 0, 12 * y3, 0, -6 * y2, 0, 0, 0, -12 * y3, 0, -6 * y2, 0],
        [0, 0, 0, t, 0, 0, 0, 0, 0, -t, 0, 0],
        [0, 0, -6 * y2, 0, 4 * y1, 0, 0, 0, 6 * y2, 0, 2 * y1, 0],
        [0, 6 * y2, 0, 0, 0, 4 * z1, 0, -6 * z2, 0, 0, 0, 2 * z1],
        [-a, 0, 0, 0, 0, 0, a, 0, 0, 0, 0, 0],
        [0, -12 * z3, 0, 0, 0, -6 * z2, 0, 12 * z3, 0, 0, 0, -6 * z2],
        [0, 0, -12 * y3, 0, 6 * y2, 0, 0, 0, 12 * y3, 0, 6 * y2, 0],
        [0, 0, 0, -t, 0, 0, 0, 0, 0, t, 0, 0],
        [0, 0, -6 * y2, 0, 2 * y1, 0, 0, 0, 6 * y2, 0, 4 * y1, 0],
        [0, 6 * z2, 0, 0, 0, 2 * z1, 0, -6 * z2, 0, 0, 0, 4 * z1],
    ]
    return np.array(rows, dtype=float)


def test_mass_matches_seed_eq26():
    """Our consistent mass equals the seed's printed eq. 26 entry by entry (L = element length)."""
    m, s = SEED_MATERIAL, SEED_SECTION
    _, M = beam_element_matrices(L_E, m, s)
    assert_allclose(M, _seed_eq26(m.rho, s.area, s.Ip, L_E), rtol=1e-14, atol=0)  # same formula, roundoff only


def test_stiffness_differs_from_seed_eq27_only_at_its_index_typo():
    """Our stiffness equals the seed's printed eq. 27 except K[5, 1] (thz1, uy1), printed with Iy for Iz."""
    m, s = SEED_MATERIAL, SEED_SECTION
    K, _ = beam_element_matrices(L_E, m, s)
    Ks = _seed_eq27(m.E, m.G, s.area, s.Iy, s.Iz, s.J, L_E)
    differs = ~np.isclose(K, Ks, rtol=1e-12, atol=0)  # identical formulas agree to roundoff
    assert [tuple(ix) for ix in np.argwhere(differs)] == [(5, 1)]


def test_seed_eq27_as_printed_is_not_symmetric():
    """The printed eq. 27 violates the symmetry of a stiffness matrix (evidence that K[5, 1] is a typo)."""
    m, s = SEED_MATERIAL, SEED_SECTION
    Ks = _seed_eq27(m.E, m.G, s.area, s.Iy, s.Iz, s.J, L_E)
    assert not np.allclose(Ks, Ks.T, rtol=1e-6)


# ---- section and material ----

def test_section_second_moments_of_seed_strip():
    """A, Iy, Iz, Ip of the 20 x 2 mm strip from b t, b t^3/12, t b^3/12."""
    s = SEED_SECTION
    assert_allclose([s.area, s.Iy, s.Iz, s.Ip], [4e-5, 0.02 * 0.002**3 / 12, 0.002 * 0.02**3 / 12, 1.3466666666666667e-09], rtol=1e-14)  # closed forms


def test_torsion_constant_matches_exact_series():
    """Roark's J equals the exact St-Venant series for a rectangle (Timoshenko & Goodier, Theory of Elasticity, sec. 109).

    J = (b t^3 / 3) [1 - (192 / pi^5) (t / b) sum_{n odd} tanh(n pi b / 2t) / n^5].
    """
    s = SEED_SECTION
    b, t = s.width, s.thickness
    n = np.arange(1, 400, 2)
    series = b * t**3 / 3.0 * (1.0 - 192.0 / np.pi**5 * (t / b) * np.sum(np.tanh(n * np.pi * b / (2 * t)) / n**5))
    assert_allclose(s.J, series, rtol=1e-4)  # Roark's closed form is a fit to the series, accurate to ~3e-5 at b/t = 10


def test_torsion_constant_tends_to_thin_strip_limit():
    """J -> b t^3 / 3 as t/b -> 0."""
    s = Section(1.0, 1e-4)
    assert_allclose(s.J, s.width * s.thickness**3 / 3.0, rtol=1e-3)  # correction 0.63 t/b = 6.3e-5 relative


@pytest.mark.parametrize("kwargs, name", [
    (dict(E=-70e9, G=28e9, rho=2857.4), "E"),
    (dict(E=70e9, G=0.0, rho=2857.4), "G"),
    (dict(E=70e9, G=28e9, rho=float("nan")), "rho"),
    (dict(E="70e9", G=28e9, rho=2857.4), "E"),
])
def test_bad_material_raises_parameter_error(kwargs, name):
    """Non-positive or non-finite moduli/density raise ParameterError naming the parameter."""
    with pytest.raises(ParameterError, match=f"Material.{name}"):
        Material(**kwargs)


def test_bad_section_raises_parameter_error():
    """A zero thickness raises ParameterError naming it."""
    with pytest.raises(ParameterError, match="thickness"):
        Section(0.02, 0.0)


@pytest.mark.parametrize("L", [0.0, -0.35, float("inf")])
def test_bad_element_length_raises_parameter_error(L):
    """A zero, negative or infinite element length is rejected with a clear message."""
    with pytest.raises(ParameterError, match="element length"):
        beam_element_matrices(L, SEED_MATERIAL, SEED_SECTION)


def test_non_rotation_orientation_rejected():
    """A reflection is not an admissible orientation."""
    with pytest.raises(ParameterError, match="orientation"):
        beam_element_matrices(L_E, SEED_MATERIAL, SEED_SECTION, orientation=np.diag([1.0, 1.0, -1.0]))


def test_up_parallel_to_element_rejected():
    """An up vector along the element cannot define the section orientation."""
    with pytest.raises(ParameterError, match="up"):
        element_rotation(np.zeros(3), np.array([1.0, 0, 0]), np.array([2.0, 0, 0]))


def test_transformation_matrix_is_orthogonal():
    """T = diag(R, R, R, R) is orthogonal, so T^T K T preserves the spectrum of K."""
    T = transformation_matrix(ROTATIONS[1])
    assert_allclose(T @ T.T, np.eye(12), atol=1e-14)  # orthonormal blocks, roundoff only

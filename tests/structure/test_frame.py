"""Physics tests of Frame assembly and modal analysis (spinevo.structure.frame/modal).

The meshed strip is the seed's aluminium strip (Table 4), 1.05 m long (three seed elements),
along the global X axis; its modes decouple into four families identified by kinetic energy.
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from spinevo.errors import ParameterError
from spinevo.structure import SEED_MATERIAL, SEED_SECTION, Frame, Material, modal_analysis
from spinevo.structure.modal import count_rigid_body_modes

MAT, SEC = SEED_MATERIAL, SEED_SECTION
L_TOT = 1.05  # strip length [m]
MESHES = (4, 8, 16)  # elements; 32 would hit roundoff in the weak-axis fundamental (error ~1e-8)
FAMILIES = {"axial": (0,), "torsion": (3,), "bend_xy": (1, 5), "bend_xz": (2, 4)}
EI = {"bend_xy": MAT.E * SEC.Iz, "bend_xz": MAT.E * SEC.Iy}


def _strip(n, direction=(1.0, 0.0, 0.0)):
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    s = np.linspace(0.0, L_TOT, n + 1)
    nodes = s[:, None] * d
    elements = np.c_[np.arange(n), np.arange(1, n + 1)]
    return Frame(nodes, elements, MAT, SEC)


def _beta_roots(bc):
    """First three roots of cos b cosh b = -1 (cantilever) or +1 (free-free), solved independently."""
    sign, brackets = {"cantilever": (1.0, (1, 4, 7)), "free": (-1.0, (4, 7, 10))}[bc]
    return np.array([brentq(lambda b: np.cos(b) * np.cosh(b) + sign, a, a + 3) for a in brackets])


def _family_omegas(frame, bc):
    """Natural frequencies [rad/s] of the strip sorted into the four families (elastic modes only)."""
    K, M = frame.assemble()
    fixed = frame.node_dofs(0) if bc == "cantilever" else ()
    res = modal_analysis(K, M, fixed)
    out = {k: [] for k in FAMILIES}
    lam_max = res.eigenvalues.max()
    for lam, w, phi in zip(res.eigenvalues, res.omega, res.modes.T):
        if lam <= 1e-12 * lam_max:  # rigid-body mode of the free strip
            continue
        energy = {}
        for fam, comps in FAMILIES.items():
            idx = np.array([6 * i + c for i in range(frame.n_nodes) for c in comps])
            energy[fam] = phi[idx] @ M[np.ix_(idx, idx)] @ phi[idx]
        best = max(energy, key=energy.get)
        assert energy[best] > 0.999, "straight-strip modes must decouple into one family"
        out[best].append(w)
    return {k: np.array(v) for k, v in out.items()}


def _exact(bc, fam):
    """Exact first three omegas [rad/s] of the continuous strip (Euler-Bernoulli, bar, St-Venant torsion)."""
    rhoA = MAT.rho * SEC.area
    if fam in EI:
        return _beta_roots(bc) ** 2 * np.sqrt(EI[fam] / (rhoA * L_TOT**4))
    c = np.sqrt(MAT.E / MAT.rho) if fam == "axial" else np.sqrt(MAT.G * SEC.J / (MAT.rho * SEC.Ip))
    k = np.arange(1, 4)
    factor = (2 * k - 1) * np.pi / 2 if bc == "cantilever" else k * np.pi
    return factor * c / L_TOT


_CACHE = {}


def _relative_errors(bc, fam):
    key = (bc, fam)
    if key not in _CACHE:
        _CACHE[key] = {n: _family_omegas(_strip(n), bc)[fam][:3] / _exact(bc, fam) - 1.0 for n in MESHES}
    return _CACHE[key]


def test_beta_roots_match_design_values():
    """The characteristic-equation roots agree with the textbook values (beta L = 1.8751, 4.6941,
    7.8548 clamped-free; 4.7300, 7.8532, 10.9956 free-free)."""
    assert_allclose(_beta_roots("cantilever"), [1.8751, 4.6941, 7.8548], atol=5e-5)  # values quoted to 4 decimals
    assert_allclose(_beta_roots("free"), [4.7300, 7.8532, 10.9956], atol=5e-5)  # values quoted to 4 decimals


@pytest.mark.parametrize("bc", ["cantilever", "free"])
@pytest.mark.parametrize("fam", list(FAMILIES))
def test_frequencies_converge_from_above(bc, fam):
    """Consistent-mass Rayleigh-Ritz: every FE frequency is an upper bound of the exact one."""
    errs = _relative_errors(bc, fam)
    assert all(np.all(e > 0) for e in errs.values())


@pytest.mark.parametrize("bc", ["cantilever", "free"])
@pytest.mark.parametrize("fam", ["bend_xy", "bend_xz"])
def test_bending_frequencies_match_euler_bernoulli(bc, fam):
    """16 elements reproduce the first three EB bending frequencies of each plane."""
    assert_allclose(_relative_errors(bc, fam)[16], 0.0, atol=2e-4)  # measured <= 1.5e-4 (free mode 3); O(h^4) discretisation error


@pytest.mark.parametrize("bc", ["cantilever", "free"])
@pytest.mark.parametrize("fam", ["axial", "torsion"])
def test_axial_and_torsion_frequencies_match_continuum(bc, fam):
    """16 linear elements reproduce the first three axial / torsion frequencies."""
    assert_allclose(_relative_errors(bc, fam)[16], 0.0, atol=1.5e-2)  # measured <= 1.45e-2 (free mode 3); O(h^2) error of linear elements


@pytest.mark.parametrize("bc", ["cantilever", "free"])
@pytest.mark.parametrize("fam", ["bend_xy", "bend_xz"])
def test_bending_convergence_order_is_four(bc, fam):
    """Cubic Hermite bending: frequency error ~ h^4 (Strang & Fix, eigenvalue error O(h^(2(k+1-m))), k=3, m=2)."""
    e = _relative_errors(bc, fam)
    order = np.log2(e[8] / e[16])
    # asymptotic 4; mode 3 of the free strip is still pre-asymptotic at 8 elements (measured 3.82)
    assert np.all((order > 3.6) & (order < 4.2)), order


@pytest.mark.parametrize("bc", ["cantilever", "free"])
@pytest.mark.parametrize("fam", ["axial", "torsion"])
def test_axial_torsion_convergence_order_is_two(bc, fam):
    """Linear axial/twist shape functions: frequency error ~ h^2."""
    e = _relative_errors(bc, fam)
    order = np.log2(e[8] / e[16])
    assert np.all((order > 1.9) & (order < 2.1)), order  # measured 1.99-2.01


def test_both_bending_planes_converge_identically():
    """The relative error depends only on the mesh, so both planes of a strip agree (a plane mix-up would break it)."""
    e_xy, e_xz = _relative_errors("cantilever", "bend_xy"), _relative_errors("cantilever", "bend_xz")
    lam = modal_analysis(*_strip(8).assemble(), _strip(8).node_dofs(0)).eigenvalues
    # eigh leaves each λ_i an absolute error ≲ n ε λ_max, so e_i carries ~n ε λ_max / (2 ω_i²): ~1e-6 on the
    # weak-axis fundamental (e ≈ 2e-6, resolved only to its order there), negligible on the others
    noise = 0.5 * lam.size * np.finfo(float).eps * lam.max() * (_exact("cantilever", "bend_xz") ** -2.0
                                                                 + _exact("cantilever", "bend_xy") ** -2.0)
    assert np.all(np.abs(e_xz[8] - e_xy[8]) <= 1e-3 * np.abs(e_xy[8]) + noise), (e_xz[8], e_xy[8], noise)


@pytest.mark.parametrize("direction", [(1.0, 2.0, 3.0), (0.0, 0.0, 1.0), (-1.0, 0.5, 0.0)])
def test_strip_frequencies_independent_of_direction(direction):
    """A strip along any direction (including the vertical default-up branch) has the same spectrum."""
    f0, f1 = _strip(8), _strip(8, direction)
    r0 = modal_analysis(*f0.assemble(), f0.node_dofs(0))
    r1 = modal_analysis(*f1.assemble(), f1.node_dofs(0))
    # eigh: each λ_i to ~n ε λ_max absolute (relative error n ε λ_max/λ_1 ≈ 2e-6 on the fundamental)
    assert_allclose(r1.eigenvalues, r0.eigenvalues, rtol=0, atol=r0.eigenvalues.size * np.finfo(float).eps * r0.eigenvalues.max())


def test_modes_are_mass_orthonormal():
    """Phi^T M Phi = I and Phi^T K Phi = diag(omega^2) for the clamped strip."""
    f = _strip(6)
    K, M = f.assemble()
    r = modal_analysis(K, M, f.node_dofs(0))
    assert_allclose(r.modes.T @ M @ r.modes, np.eye(r.n_modes), atol=1e-10)  # LAPACK orthogonality ~ eps * cond
    assert_allclose(r.modes.T @ K @ r.modes, np.diag(r.eigenvalues), atol=1e-7 * r.eigenvalues.max())  # same, scaled by max omega^2


def test_fixed_dofs_are_zero_in_modes():
    """Modes are returned on the full DOF vector with zeros at clamped DOFs."""
    f = _strip(4)
    r = modal_analysis(*f.assemble(), f.node_dofs(0), n_modes=5)
    assert r.modes.shape == (f.n_dof, 5)
    assert np.all(r.modes[list(f.node_dofs(0)), :] == 0.0)


def test_free_strip_has_six_rigid_body_modes():
    """The free assembled strip has exactly six zero-frequency modes."""
    f = _strip(8)
    r = modal_analysis(*f.assemble())
    assert count_rigid_body_modes(r) == 6


def _random_frame(seed):
    """A small irregular connected 3D frame (a closed ring plus a chord) with explicit up vectors."""
    rng = np.random.default_rng(seed)
    nodes = rng.uniform(-1, 1, size=(6, 3))
    elements = np.array([[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [5, 0], [0, 3]])
    up = rng.normal(size=(7, 3))
    return Frame(nodes, elements, MAT, SEC, element_up=up)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(quat=st.lists(st.floats(-1, 1, allow_nan=False), min_size=4, max_size=4).filter(lambda q: np.linalg.norm(q) > 0.1),
       seed=st.integers(0, 1000))
def test_rotated_frame_has_same_frequencies(quat, seed):
    """Property: a rigid rotation of a frame (nodes and section up vectors) leaves its spectrum unchanged."""
    f0 = _random_frame(seed)
    R = Rotation.from_quat(quat).as_matrix()
    f1 = f0.rotated(R, about=np.array([0.3, -0.1, 0.2]))
    w0 = modal_analysis(*f0.assemble()).eigenvalues
    w1 = modal_analysis(*f1.assemble()).eigenvalues
    assert_allclose(w1[6:], w0[6:], rtol=1e-7)  # elastic eigenvalues; roundoff ~ eps * lam_max / lam


# ---- rigid-body properties ----

def test_mass_is_sum_of_element_masses():
    """Frame mass equals sum rho A |p2 - p1| over elements, computed from the node coordinates."""
    f = _random_frame(3)
    p = f.nodes
    expected = sum(MAT.rho * SEC.area * np.linalg.norm(p[j] - p[i]) for i, j in f.elements)
    assert_allclose(f.mass(), expected, rtol=1e-14)  # same sum, roundoff only


def test_inertia_equals_rigid_rotation_energy_of_mass_matrix():
    """Frame.inertia (closed form per element) equals Phi_rot^T M Phi_rot of the assembled M (independent route)."""
    f = _random_frame(4)
    _, M = f.assemble()
    Phi = f.rigid_body_modes()
    assert_allclose(Phi[:, 3:].T @ M @ Phi[:, 3:], f.inertia(), rtol=1e-12, atol=1e-14 * np.abs(f.inertia()).max())  # exact (Hermite reproduces rigid motion)


def test_translation_mass_matrix_gives_total_mass_and_com():
    """Phi_trans^T M Phi_trans = m I, and the rotational/translational coupling vanishes about the CoM."""
    f = _random_frame(5)
    _, M = f.assemble()
    Phi = f.rigid_body_modes()
    assert_allclose(Phi[:, :3].T @ M @ Phi[:, :3], f.mass() * np.eye(3), rtol=1e-12, atol=1e-14)  # roundoff
    assert_allclose(Phi[:, :3].T @ M @ Phi[:, 3:], 0.0, atol=1e-13 * f.mass())  # static moment about CoM is zero


def test_inertia_close_to_solid_strip_point_cloud():
    """The EB inertia agrees with a dense point cloud of the real 3D strips to the omitted section rotary terms."""
    f = _random_frame(6)
    c = f.center_of_mass()
    I_cloud = np.zeros((3, 3))
    g = np.polynomial.legendre.leggauss(4)
    for (i, j), R in zip(f.elements, f.element_rotations()):
        L = np.linalg.norm(f.nodes[j] - f.nodes[i])
        for s, ws in zip(*g):
            for y, wy in zip(*g):
                for z, wz in zip(*g):
                    r = f.nodes[i] + (s + 1) / 2 * (f.nodes[j] - f.nodes[i]) + y * SEC.width / 2 * R[1] + z * SEC.thickness / 2 * R[2] - c
                    dm = MAT.rho * L * SEC.area * ws * wy * wz / 8
                    I_cloud += dm * (r @ r * np.eye(3) - np.outer(r, r))
    bound = MAT.rho * SEC.area * SEC.width**2 / 12 * f.element_lengths().sum()  # largest omitted term: rho L Iz per element
    assert_allclose(f.inertia(), I_cloud, atol=1.01 * bound)  # the difference is exactly the omitted rho I L terms


def test_translated_frame_moves_com_keeps_inertia():
    """Translation shifts the CoM by the offset and leaves the inertia about the CoM unchanged."""
    f = _random_frame(7)
    off = np.array([1.0, -2.0, 0.5])
    g = f.translated(off)
    assert_allclose(g.center_of_mass(), f.center_of_mass() + off, rtol=1e-13)  # roundoff
    assert_allclose(g.inertia(), f.inertia(), rtol=1e-12, atol=1e-15)  # roundoff of the shifted coordinates


def test_rotated_frame_inertia_transforms_as_tensor():
    """I' = R I R^T for a rotated frame."""
    f = _random_frame(8)
    R = Rotation.random(random_state=8).as_matrix()
    assert_allclose(f.rotated(R).inertia(), R @ f.inertia() @ R.T, atol=1e-14)  # roundoff


def test_node_masses_add_to_mass_and_inertia():
    """Lumped node masses add m to the mass and m (|r|^2 1 - r r^T) to the inertia, and to M."""
    f0 = _random_frame(9)
    masses = np.linspace(0.1, 0.6, 6)
    f1 = Frame(f0.nodes, f0.elements, MAT, SEC, element_up=f0.element_up, node_masses=masses)
    assert_allclose(f1.mass(), f0.mass() + masses.sum(), rtol=1e-14)  # roundoff
    _, M = f1.assemble()
    Phi = f1.rigid_body_modes()
    assert_allclose(Phi[:, 3:].T @ M @ Phi[:, 3:], f1.inertia(), rtol=1e-12, atol=1e-14)  # two routes, roundoff


def test_digest_is_stable_and_sensitive():
    """Equal frames built twice share a digest; a material change alters it."""
    a, b = _random_frame(10), _random_frame(10)
    assert a.digest() == b.digest()
    c = Frame(a.nodes, a.elements, Material(71e9, 28e9, 2857.4), SEC, element_up=a.element_up)
    assert c.digest() != a.digest()


def test_dof_index():
    """Global DOF index is 6 node + comp."""
    f = _strip(3)
    assert f.n_dof == 24 and f.dof(2, 4) == 16 and f.dof(1, "uz") == 8


# ---- bad inputs ----

@pytest.mark.parametrize("nodes, elements, match", [
    ([[0, 0, 0], [0, 0, 0], [1, 0, 0]], [[0, 1], [1, 2]], "length"),
    ([[0, 0, 0], [1, 0, 0]], [[0, 2]], "elements"),
    ([[0, 0, 0], [1, 0, 0]], [[0, 0]], "elements"),
    ([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], [[0, 1], [2, 3]], "disconnected"),
    ([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1]], "not in any element"),
    ([[0, 0, 0], [1, 0, 0]], [[0, 1], [1, 0]], "elements"),
    ([[0, 0], [1, 0]], [[0, 1]], "nodes"),
])
def test_bad_frame_raises_parameter_error(nodes, elements, match):
    """Zero-length elements, bad indices, self-loops, disconnected parts, orphan nodes, duplicates, bad shapes."""
    with pytest.raises(ParameterError, match=match):
        Frame(np.array(nodes, float), np.array(elements), MAT, SEC)


def test_bad_fixed_dofs_raise_parameter_error():
    """A DOF index outside the model is rejected."""
    f = _strip(2)
    with pytest.raises(ParameterError, match="fixed_dofs"):
        modal_analysis(*f.assemble(), fixed_dofs=(0, 999))


# ---- statics: Hermite elements are nodally exact for end loads ----

@pytest.mark.parametrize("direction", [(1.0, 0.0, 0.0), (0.3, -0.5, 0.8)])
def test_cantilever_tip_load_matches_beam_theory(direction):
    """Tip force/torque on a clamped strip: u = PL/EA, w = PL^3/3EI (both planes), phi = TL/GJ, exactly at the nodes."""
    f = _strip(5, direction)
    K, _ = f.assemble()
    R = f.element_rotations()[0]  # all elements share the local axes
    free = np.setdiff1d(np.arange(f.n_dof), f.node_dofs(0))
    tip = f.n_nodes - 1
    P, T = 0.01, 1e-3  # [N], [N m]
    cases = [  # (local load vector (force, moment), local response index, expected)
        ((P * R[0], 0 * R[0]), 0, P * L_TOT / (MAT.E * SEC.area)),
        ((P * R[1], 0 * R[0]), 1, P * L_TOT**3 / (3 * MAT.E * SEC.Iz)),
        ((P * R[2], 0 * R[0]), 2, P * L_TOT**3 / (3 * MAT.E * SEC.Iy)),
        ((0 * R[0], T * R[0]), 3, T * L_TOT / (MAT.G * SEC.J)),
    ]
    for (force, moment), k, expected in cases:
        F = np.zeros(f.n_dof)
        F[6 * tip : 6 * tip + 3] = force
        F[6 * tip + 3 : 6 * tip + 6] = moment
        u = np.zeros(f.n_dof)
        u[free] = np.linalg.solve(K[np.ix_(free, free)], F[free])
        disp_local = R @ u[6 * tip : 6 * tip + 3]
        rot_local = R @ u[6 * tip + 3 : 6 * tip + 6]
        got = disp_local[k] if k < 3 else rot_local[0]
        # exact in exact arithmetic; a backward-stable solve leaves ~ε·cond(K_ff) relative (cond ≈ 2e8 here)
        assert_allclose(got, expected, rtol=np.finfo(float).eps * np.linalg.cond(K[np.ix_(free, free)]))


def _random_tree(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 9))
    nodes = rng.uniform(-1, 1, size=(n, 3))
    parents = [int(rng.integers(0, i)) for i in range(1, n)]
    elements = np.array([[p, i] for i, p in zip(range(1, n), parents)])
    return Frame(nodes, elements, MAT, SEC)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_any_connected_frame_has_exactly_six_rigid_modes(seed):
    """Property: a connected frame with rigid joints has a PSD K with exactly six zero eigenvalues."""
    f = _random_tree(seed)
    K, M = f.assemble()
    ev = np.linalg.eigvalsh(K)
    assert ev.min() >= -1e-12 * ev.max()  # PSD up to roundoff
    r = modal_analysis(K, M)
    # over 300 seeds: smallest elastic omega^2 >= 3.9e-10 of the maximum, roundoff zeros <= 1.6e-15
    assert count_rigid_body_modes(r, 1e-12) == 6

"""Craig–Bampton reduction of an appendage with respect to its root (spinevo.structure.reduction)."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.errors import ParameterError
from spinevo.structure import SEED_MATERIAL, SEED_SECTION, Frame, modal_analysis
from spinevo.structure.reduction import clamped_modes, craig_bampton
from spinevo.structure.satellite import seed_satellite


def strip(n_el=10, L=1.05):
    """Uniform seed strip along x, root at node 0, strip normal z."""
    nodes = np.column_stack([np.linspace(0.0, L, n_el + 1), np.zeros(n_el + 1), np.zeros(n_el + 1)])
    el = np.column_stack([np.arange(n_el), np.arange(1, n_el + 1)])
    return Frame(nodes, el, SEED_MATERIAL, SEED_SECTION)


def test_fixed_interface_modes_match_direct_clamped_fe():
    """CB fixed-interface frequencies = direct FE eigen-analysis of the panel clamped at its root edge.

    Precondition: same K, M; the CB elastic block of Phi^T K Phi is diag(omega^2).
    """
    app = seed_satellite("asymmetric").appendages[0]
    K, M = app.frame.assemble()
    cb = app.reduce()
    K_red, M_red = cb.reduced(K, M)
    f_cb = np.sqrt(np.diag(K_red)[cb.n_hinge:]) / (2 * np.pi)
    fixed = [6 * n + c for n in (app.root_node,) + app.clamp_nodes for c in range(6)]
    f_fe = modal_analysis(K, M, fixed_dofs=fixed, n_modes=6).omega / (2 * np.pi)
    lam = modal_analysis(K, M, fixed_dofs=fixed).omega ** 2  # whole clamped spectrum, for cond = λ_max/λ_1
    # eigh's λ_i carry ~n·ε·λ_max absolute error (the Rayleigh quotients diag(Φᵀ K Φ) do not): f to ½ n ε λ_max/λ_1
    assert_allclose(f_cb[:5], f_fe[:5], rtol=0.5 * lam.size * np.finfo(float).eps * lam[-1] / lam[0])


def test_cantilever_strip_matches_euler_bernoulli():
    """Flap modes of a uniform clamped strip: omega = (beta L)^2 sqrt(E Iy / (rho A L^4))."""
    L = 1.05
    f = strip(10, L)
    K, M = f.assemble()
    cb = craig_bampton(K, M, 0, ("y", "z"), n_modes=8)
    w = np.sqrt(cb.omega2)
    # flap modes are the bending modes about local y (weak axis): pick them by shape (uz dominant)
    flap = [i for i in range(8) if np.abs(cb.Phi[2::6, cb.n_hinge + i]).max()
            > np.abs(cb.Phi[1::6, cb.n_hinge + i]).max()]
    EI, rhoA = SEED_MATERIAL.E * SEED_SECTION.Iy, SEED_MATERIAL.rho * SEED_SECTION.area
    beta_L = np.array([1.87510407, 4.69409113, 7.85475744])
    w_eb = beta_L**2 * np.sqrt(EI / (rhoA * L**4))
    assert_allclose(w[flap[:3]], w_eb, rtol=1e-3)  # 10 Hermite elements: discretisation error < 1e-4


def test_static_hinge_modes_are_strain_free_rigid_rotations():
    """A root held only through the hinge: the static modes carry no strain, K Phi_s = 0."""
    f = strip(6)
    K, M = f.assemble()
    cb = craig_bampton(K, M, 0, ("y", "z"), n_modes=3)
    Ks = cb.Phi[:, :2].T @ K @ cb.Phi[:, :2]
    assert_allclose(Ks, 0.0, atol=1e-9 * np.abs(K).max())  # round-off of the static solve
    # unit rotation about z: tip (x = L) moves +L along y
    assert_allclose(cb.Phi[6 * 6 + 1, 1], f.nodes[6, 0], rtol=1e-10)  # rigid rotation, exact


def test_clamped_modes_agree_with_craig_bampton_fixed_interface():
    """clamped_modes and craig_bampton solve the same clamped eigenproblem."""
    f = strip(5)
    K, M = f.assemble()
    w2, _ = clamped_modes(K, M, 0, 4)
    assert_allclose(craig_bampton(K, M, 0, n_modes=4).omega2, w2, rtol=1e-12)  # identical solve


@pytest.mark.parametrize("kwargs", [dict(n_modes=0), dict(n_modes=-1), dict(hinge_axes=()),
                                    dict(hinge_axes=("q",)), dict(hinge_axes=((0, 0, 0),)),
                                    dict(hinge_axes=("y", (0, 2.0, 0)))])
def test_bad_reduction_parameters_raise(kwargs):
    f = strip(3)
    K, M = f.assemble()
    with pytest.raises(ParameterError):
        craig_bampton(K, M, 0, **kwargs)


def test_rigid_appendage_keeps_static_modes_only():
    f = strip(3)
    K, M = f.assemble()
    cb = craig_bampton(K, M, 0, ("y", "z"), rigid=True)
    assert cb.Phi.shape[1] == 2 and cb.n_modes == 0

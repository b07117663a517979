"""The hinge geometric stiffness of the quasi-static model against exact rotation kinematics."""

import numpy as np
import pytest
from scipy.linalg import expm

from spinevo.appendage.model import reduce_satellite
from spinevo.appendage.quasistatic import HingeUnstableError, hinge_geometric_stiffness, quasi_static_response
from spinevo.benchmarks.flexible import hub_and_plate
from spinevo.errors import ParameterError
from spinevo.hysteresis.boucwen import BoucWen
from spinevo.structure.satellite import JointLaw, seed_satellite


def _skew(a):
    return np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])


def _numeric_K(reduced, k_app, w, wd, h=1e-4):
    """-dQ/du by central differences of the exact d'Alembert generalised force: the panel's points
    rotated by expm(sum u_j [a_j x]) about the hinge point, Q_j = sum f . dr/du_j (also by
    differences); no second-order expansion anywhere."""
    app, am = reduced.structure.appendages[k_app], reduced.appendages[k_app]
    c = reduced.center_of_mass
    p = np.asarray(app.frame.nodes[am.basis.root_node], float)
    d = am.cloud.positions - p
    m = am.cloud.masses
    A = [_skew(a) for a in am.basis.axes]
    nh = len(A)

    def r(u):
        return p - c + d @ expm(sum(uj * Aj for uj, Aj in zip(u, A))).T

    def Q(u):
        x = r(u)
        f = -m[:, None] * (np.cross(wd, x) + np.cross(w, np.cross(w, x)))
        out = np.zeros(nh)
        for j in range(nh):
            e = np.zeros(nh)
            e[j] = h
            out[j] = np.sum(f * (r(u + e) - r(u - e)) / (2 * h))
        return out

    K = np.zeros((nh, nh))
    for l in range(nh):
        e = np.zeros(nh)
        e[l] = h
        K[:, l] = -(Q(e) - Q(-e)) / (2 * h)
    return K


@pytest.mark.parametrize("case", ["hub_plate", "seed_two_axis"])
def test_geometric_stiffness_matches_exact_rotation_kinematics(case):
    if case == "hub_plate":
        red = reduce_satellite(hub_and_plate())
    else:
        bw = BoucWen.seed(20.0, k=2.0, u_y=2e-3)
        red = reduce_satellite(seed_satellite("asymmetric", JointLaw(k=0.0, bouc_wen=bw), n_modes=2))
    rng = np.random.default_rng(11)
    w = rng.normal(size=(3, 3)) * 0.3
    wd = rng.normal(size=(3, 3)) * 0.05
    K = hinge_geometric_stiffness(red, w, wd)
    for k_app in range(len(red.appendages)):
        scale = np.abs(K[k_app]).max()
        for t in range(3):
            num = _numeric_K(red, k_app, w[t], wd[t])
            # 1e-6 of the largest entry: the central differences' h^2 error (h = 1e-4)
            np.testing.assert_allclose(K[k_app][t], num, atol=1e-6 * scale)


def test_flapping_panel_is_stiffened_and_a_panel_along_the_spin_axis_softened():
    """The textbook limits (hub + plate hinged about y at x = 0.5 m, plate along +x): a spin about z
    (normal to the panel's flapping plane) stiffens flapping (centrifugal restoring,
    K = Omega^2 sum m (r_x d_x - d_z^2) > 0); a spin about x (along the panel) softens it
    (K = Omega^2 sum m (r_z d_z - d_x^2) < 0: the panel tipped off the spin axis is flung further)."""
    red = reduce_satellite(hub_and_plate())
    am = red.appendages[0]
    p = np.asarray(red.structure.appendages[0].frame.nodes[am.basis.root_node], float)
    d = am.cloud.positions - p
    r = am.cloud.positions - red.center_of_mass
    m = am.cloud.masses
    Om = 0.4
    K_z = hinge_geometric_stiffness(red, np.array([[0, 0, Om]]), np.zeros((1, 3)))[0][0, 0, 0]
    K_x = hinge_geometric_stiffness(red, np.array([[Om, 0, 0]]), np.zeros((1, 3)))[0][0, 0, 0]
    # spin about z: v = y x d = (d_z, 0, -d_x), omega x v = Om (0, d_z, 0); a_rig . s = Om^2 r_x d_x
    assert K_z == pytest.approx(Om**2 * np.sum(m * (r[:, 0] * d[:, 0] - d[:, 2] ** 2)), rel=1e-12)
    assert K_z > 0
    # spin about x: omega x v = Om (0, d_x, 0): -Om^2 sum m d_x^2; a_rig . s = Om^2 sum m r_z d_z
    assert K_x == pytest.approx(Om**2 * np.sum(m * (r[:, 2] * d[:, 2] - d[:, 0] ** 2)), rel=1e-12)
    assert K_x < 0


def test_a_spin_that_makes_the_hinge_unstable_is_refused():
    """Soft hinge (k = 0.5 N m/rad) on the hub + plate, fast spin about the panel's own axis: the
    total stiffness goes negative and the quasi-static model says so instead of returning numbers."""
    red = reduce_satellite(hub_and_plate(k=0.5, c=0.0))
    _, dcm_BS = red.structure.principal_inertia()
    w_B = dcm_BS @ np.array([1.0, 0.02, 0.01])
    with pytest.raises(HingeUnstableError, match="statically unstable"):
        quasi_static_response(red, w_B, 20.0, 200, geometric=True)
    quasi_static_response(red, w_B, 20.0, 200, geometric=False)  # the model without it is silent


def test_table_options_key_the_new_choices_without_changing_old_keys():
    from spinevo.dissipation.table import TableOptions

    base = TableOptions()
    assert "geometric" not in base.key() and "finite" not in TableOptions(method="direct").key()
    assert TableOptions(geometric=True).key() != base.key()
    assert TableOptions(method="direct", hinge="finite").key() != TableOptions(method="direct").key()
    with pytest.raises(ParameterError, match="TableOptions.hinge"):
        TableOptions(hinge="exact")


def test_inertial_loads_from_constant_tensors_equal_the_point_sum():
    """The quasi-static loads as two small products (constant point-sum tensors) against the direct
    sum over the cloud of -m Psi . (omega_dot x r + omega x (omega x r))."""
    from spinevo.appendage.quasistatic import _hinge_loads
    from spinevo.structure.goes import goes_like_satellite

    red = reduce_satellite(goes_like_satellite())
    rng = np.random.default_rng(5)
    w, wd = rng.normal(size=(7, 3)), rng.normal(size=(7, 3)) * 0.1
    got = _hinge_loads(red, w, wd)
    for am, Q in zip(red.appendages, got):
        r = am.cloud.positions - red.center_of_mass
        a = np.cross(wd[:, None], r[None]) + np.cross(w[:, None], np.cross(w[:, None], r[None]))
        ref = -np.einsum("rpk,p,tpk->tr", am.Psi.T.reshape(am.n_red, -1, 3), am.cloud.masses, a)
        np.testing.assert_allclose(Q, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())

"""Attitude convention and adapters (spinevo.rotations): round trips and kinematics.

Claims: q_BN → dcm_BN maps N components into B; every adapter inverts its partner; the
scipy and Exudyn adapters agree with those libraries' own conversions; ``quat_rate`` is the
derivative of the attitude for a body rate in B components (checked against finite
differences of the dcm, which satisfies d/dt dcm_BN = −[ω×] dcm_BN).
"""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from spinevo.errors import ParameterError
from spinevo.rotations import (
    dcm_to_quat,
    from_exudyn_euler_parameters,
    from_exudyn_rotation_matrix,
    from_scipy,
    quat_conjugate,
    quat_multiply,
    quat_normalise,
    quat_rate,
    quat_to_dcm,
    to_exudyn_euler_parameters,
    to_exudyn_rotation_matrix,
    to_scipy,
)

EPS = 1e-12  # a few ulps of O(1) quantities after ~10 flops

unit_quats = st.lists(st.floats(-1, 1, allow_nan=False), min_size=4, max_size=4).filter(
    lambda v: np.linalg.norm(v) > 1e-3).map(lambda v: quat_normalise(v))


def canonical(q):
    """The representative with w >= 0 of ±q."""
    q = np.asarray(q)
    return np.where(q[..., :1] < 0, -q, q)


def random_quats(n, seed=1):
    return quat_normalise(np.random.default_rng(seed).normal(size=(n, 4)))


def test_dcm_of_rotation_about_z_maps_inertial_into_body():
    """A body turned by +a about z_N sees the inertial x axis at angle −a (passive DCM)."""
    a = 0.3
    q_BN = np.array([np.cos(a / 2), 0, 0, np.sin(a / 2)])
    v_B = quat_to_dcm(q_BN) @ np.array([1.0, 0, 0])
    assert_allclose(v_B, [np.cos(a), -np.sin(a), 0.0], atol=EPS)  # exact trig identity


def test_dcm_is_proper_orthogonal():
    """dcm_BN(q) is orthogonal with determinant +1 for every unit quaternion."""
    C = quat_to_dcm(random_quats(50))
    assert_allclose(C @ np.swapaxes(C, -1, -2), np.broadcast_to(np.eye(3), C.shape), atol=EPS)  # rounding
    assert_allclose(np.linalg.det(C), 1.0, atol=EPS)  # rounding


@given(unit_quats)
def test_dcm_quat_round_trip(q):
    """dcm_to_quat(quat_to_dcm(q)) = ±q (|q·back| = 1), returned with w >= 0."""
    back = dcm_to_quat(quat_to_dcm(q))
    assert back[0] >= 0.0
    assert_allclose(abs(np.dot(back, q)), 1.0, atol=1e-12)  # Shepperd's method is well conditioned everywhere


def test_dcm_to_quat_vectorised_and_near_pi():
    """Round trip holds over a batch including 180-degree rotations (w = 0 pivots)."""
    q = np.concatenate([random_quats(20), [[0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1], [0, 0.6, 0.8, 0]]])
    back = dcm_to_quat(quat_to_dcm(q))
    assert_allclose(np.abs(np.sum(back * q, axis=-1)), 1.0, atol=EPS)  # ±q, rounding


def test_multiply_composes_like_dcms():
    """q_CN = q_BN ⊗ q_CB corresponds to dcm_CN = dcm_CB dcm_BN."""
    q_BN, q_CB = random_quats(10, 2), random_quats(10, 3)
    q_CN = quat_multiply(q_BN, q_CB)
    assert_allclose(quat_to_dcm(q_CN), quat_to_dcm(q_CB) @ quat_to_dcm(q_BN), atol=EPS)  # rounding


def test_conjugate_is_inverse():
    """q ⊗ q* = identity and dcm(q*) = dcm(q)ᵀ."""
    q = random_quats(10, 4)
    assert_allclose(quat_multiply(q, quat_conjugate(q)), np.tile([1.0, 0, 0, 0], (10, 1)), atol=EPS)  # rounding
    assert_allclose(quat_to_dcm(quat_conjugate(q)), np.swapaxes(quat_to_dcm(q), -1, -2), atol=EPS)  # rounding


def test_quat_rate_matches_finite_difference_of_dcm():
    """For q(t) = q0 ⊗ exp(½ω t) (constant ω_B), dcm_BN(t) satisfies d/dt dcm_BN = −[ω×] dcm_BN,
    and quat_rate(q, ω) equals the central difference of q(t)."""
    q0 = random_quats(1, 5)[0]
    w = np.array([0.3, -0.7, 0.5])
    h = 1e-5

    def q_of(t):
        ang = np.linalg.norm(w) * t
        dq = np.concatenate([[np.cos(ang / 2)], np.sin(ang / 2) * w / np.linalg.norm(w)])
        return quat_multiply(q0, dq)

    fd_q = (q_of(h) - q_of(-h)) / (2 * h)
    assert_allclose(quat_rate(q0, w), fd_q, atol=1e-10)  # O(h²|ω|³) truncation ≈ 1e-11
    fd_C = (quat_to_dcm(q_of(h)) - quat_to_dcm(q_of(-h))) / (2 * h)
    wx = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    assert_allclose(fd_C, -wx @ quat_to_dcm(q0), atol=1e-9)  # O(h²) truncation


def test_quat_rate_preserves_norm_and_broadcasts():
    """q·q̇ = 0 (unit norm is an invariant), and (N,4) with (3,) broadcasts to (N,4)."""
    q = random_quats(7, 6)
    qd = quat_rate(q, np.array([0.1, 0.2, -0.3]))
    assert qd.shape == (7, 4)
    assert_allclose(np.sum(q * qd, axis=-1), 0.0, atol=EPS)  # exact algebraic identity up to rounding


@given(unit_quats)
def test_scipy_round_trip(q):
    """from_scipy(to_scipy(q)) = ±q."""
    assert_allclose(abs(np.dot(from_scipy(to_scipy(q)), q)), 1.0, atol=EPS)  # ±q; rounding


def test_scipy_matrix_is_body_to_inertial():
    """to_scipy(q_BN).as_matrix() = dcm_NB, and .apply maps body vectors to inertial ones."""
    q = random_quats(5, 7)
    rot = to_scipy(q)
    assert_allclose(rot.as_matrix(), np.swapaxes(quat_to_dcm(q), -1, -2), atol=EPS)  # rounding
    v_B = np.array([0.2, -1.0, 0.4])
    assert_allclose(quat_to_dcm(q) @ rot.apply(v_B)[..., None], np.tile(v_B, (5, 1))[..., None], atol=EPS)  # rounding
    assert_allclose(from_scipy(Rotation.from_matrix(rot.as_matrix())), canonical(q), atol=EPS)  # rounding


@given(unit_quats)
def test_exudyn_rotation_matrix_round_trip(q):
    """from_exudyn_rotation_matrix(to_exudyn_rotation_matrix(q)) = ±q."""
    assert_allclose(abs(np.dot(from_exudyn_rotation_matrix(to_exudyn_rotation_matrix(q)), q)), 1.0, atol=EPS)  # ±q; rounding


@given(unit_quats)
def test_exudyn_euler_parameter_round_trip(q):
    """from_exudyn_euler_parameters(to_exudyn_euler_parameters(q)) = q."""
    assert_allclose(from_exudyn_euler_parameters(to_exudyn_euler_parameters(q)), q, atol=EPS)  # rounding


def test_adapters_agree_with_exudyn():
    """Exudyn's own EulerParameters2RotationMatrix of our EP equals our body-to-global matrix,
    and its RotationMatrix2EulerParameters of our matrix gives back our EP (up to sign)."""
    rbu = pytest.importorskip("exudyn.rigidBodyUtilities")
    for q in random_quats(10, 8):
        ep = to_exudyn_euler_parameters(q)
        R = to_exudyn_rotation_matrix(q)
        assert_allclose(np.asarray(rbu.EulerParameters2RotationMatrix(ep)), R, atol=EPS)  # rounding
        ep_ex = np.asarray(rbu.RotationMatrix2EulerParameters(R))
        assert_allclose(canonical(ep_ex), canonical(ep), atol=1e-12)  # rounding in Exudyn's conversion


def test_exudyn_ep_rate_matches_quat_rate():
    """Exudyn's AngularVelocity2EulerParameters_t (global ω) equals quat_rate with ω_B = dcm_BN ω_N."""
    rbu = pytest.importorskip("exudyn.rigidBodyUtilities")
    q = random_quats(1, 9)[0]
    w_N = np.array([0.4, -0.1, 0.9])
    w_B = quat_to_dcm(q) @ w_N
    assert_allclose(np.asarray(rbu.AngularVelocity2EulerParameters_t(w_N, q)), quat_rate(q, w_B), atol=EPS)  # rounding


@pytest.mark.parametrize("bad", [np.zeros(4), np.ones(3), [np.nan, 0, 0, 1]])
def test_bad_quaternion_raises_parameter_error(bad):
    """A zero, mis-shaped or non-finite quaternion is a ParameterError naming the parameter."""
    with pytest.raises(ParameterError):
        quat_to_dcm(bad)


def test_improper_matrix_raises_parameter_error():
    """A reflection is not an attitude."""
    with pytest.raises(ParameterError, match="det"):
        dcm_to_quat(np.diag([1.0, 1.0, -1.0]))

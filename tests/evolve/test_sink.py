"""Energy sink: tau_d keeps |H| (tau.H = 0), removes exactly P_d (omega.tau = -P_d), vanishes at
principal-axis spin, and with the attitude correction leaves H_N fixed; the compiled right-hand
side agrees with the rigid engineer's numpy reference functions."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from spinevo.dissipation.laws import ViscousNutationLaw
from spinevo.evolve.full import full_rhs
from spinevo.evolve.sink import attitude_correction, sink_torque
from spinevo.evolve.types import ExternalTorque
from spinevo.rigid.euler import euler_rhs
from spinevo.rotations import quat_normalise, quat_rate, quat_to_dcm

I_B = np.array([3.0, 1.0, 2.0])
vec = st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3)
quat = st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(lambda q: np.linalg.norm(q) > 0.1)
power = st.one_of(st.just(0.0), st.floats(1e-6, 10.0))  # W; no subnormals (norms would underflow)


def _non_principal(w):
    w = np.asarray(w)
    H = I_B * w
    return np.linalg.norm(np.cross(w, H)) > 1e-3 * np.linalg.norm(w) * np.linalg.norm(H)


inertia = st.lists(st.floats(0.5, 5.0), min_size=3, max_size=3)


@given(w=vec.filter(_non_principal), P=power, I=inertia)
def test_sink_torque_perpendicular_to_H(w, P, I):
    """tau_d . H_B = 0 for any body: the sink cannot change |H|."""
    w = np.array(w)
    I = np.array(I)
    tau = sink_torque(w, I, P)
    H = I * w
    assert_allclose(tau @ H, 0.0, atol=1e-13 * (np.linalg.norm(tau) * np.linalg.norm(H) + 1e-300))  # rounding of 3 products


@given(w=vec, P=power, I=inertia)
def test_sink_torque_removes_exactly_P(w, P, I):
    """omega . tau_d = -P_d for any body away from principal-axis spin: T falls at the dissipated power."""
    w = np.array(w)
    I = np.array(I)
    H = I * w
    if np.linalg.norm(np.cross(w, H)) <= 1e-3 * np.linalg.norm(w) * np.linalg.norm(H):
        return  # (near-)principal spin: torque is zero by construction, tested below
    assert_allclose(w @ sink_torque(w, I, P), -P, rtol=1e-11, atol=1e-14)  # 1/|w x H|^2 amplifies rounding for near-parallel states


def test_sink_torque_zero_at_principal_axis_spin():
    """omega ∥ H (any principal axis): the torque is set to exactly zero, no 0/0."""
    for axis in range(3):
        w = np.zeros(3)
        w[axis] = 1.3
        assert_allclose(sink_torque(w, I_B, 5.0), 0.0, atol=0.0)  # explicit limit


@given(w=vec.filter(_non_principal), q=quat, P=power)
def test_attitude_correction_keeps_H_N_fixed(w, q, P):
    """dH_N/dt = dcm_NB (I omega_dot + omega_att x H_B) = 0 with omega_att = omega + delta.

    Built from the rigid engineer's euler_rhs and the sink; independent of the compiled RHS.
    """
    w = np.array(w)
    q = quat_normalise(np.array(q))
    tau = sink_torque(w, I_B, P)
    H_B = I_B * w
    w_att = w + attitude_correction(tau, H_B)
    dH_B_inertial = I_B * euler_rhs(w, I_B, tau) + np.cross(w_att, H_B)
    dH_N = quat_to_dcm(q).T @ dH_B_inertial
    scale = np.linalg.norm(H_B) * np.linalg.norm(w) + np.linalg.norm(tau)
    assert_allclose(dH_N, 0.0, atol=1e-13 * scale)  # exact identity, rounding only


@given(w=vec.filter(_non_principal), q=quat)
def test_compiled_rhs_matches_numpy_reference(w, q):
    """The numba RHS equals euler_rhs + sink_torque + quat_rate(q, omega + delta) and E_dot = P_d."""
    law = ViscousNutationLaw(0.7)
    w = np.array(w)
    q = quat_normalise(np.array(q))
    P = law.power(w, I_B)
    tau = sink_torque(w, I_B, P)
    expected = np.concatenate([euler_rhs(w, I_B, tau),
                               quat_rate(q, w + attitude_correction(tau, I_B * w)), [P]])
    got = full_rhs(0.0, np.concatenate([w, q, [0.0]]), I_B, law)
    assert_allclose(got, expected, rtol=1e-12, atol=1e-13 * (1 + np.abs(expected).max()))  # same formulas, op order differs


@given(w=vec, q=quat, tau=vec)
def test_compiled_rhs_external_inertial_torque(w, q, tau):
    """With a constant inertial torque the compiled RHS adds dcm_BN tau_N to I omega_dot."""
    law = ViscousNutationLaw(0.0)
    w = np.array(w)
    q = quat_normalise(np.array(q))
    tau_N = np.array(tau)
    got = full_rhs(0.0, np.concatenate([w, q, [0.0]]), I_B, law, ExternalTorque.constant_inertial(tau_N))
    expected = euler_rhs(w, I_B, quat_to_dcm(q) @ tau_N)
    assert_allclose(got[:3], expected, rtol=1e-12, atol=1e-13 * (1 + np.abs(expected).max()))  # rounding

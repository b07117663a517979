"""Acceleration field of a rotating body: general field vs the seed's eq. 6."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.errors import ParameterError
from spinevo.seed.acceleration import (
    acceleration_field,
    centrifugal_matrix,
    seed_acceleration_matrix,
    seed_field_history,
    seed_omega,
)

RNG = np.random.default_rng(7)


def test_constant_omega_gives_outward_centrifugal_field():
    """Constant omega: a = -omega x (omega x r), i.e. |omega|^2 times the distance vector from the
    spin axis, pointing away from it (independent construction from the axis geometry)."""
    omega = np.array([0.3, -0.2, 0.9])
    r = RNG.normal(size=(20, 3))
    a = acceleration_field(omega, np.zeros(3), r)
    e = omega / np.linalg.norm(omega)
    r_perp = r - np.outer(r @ e, e)  # position relative to the spin axis
    # pure linear algebra on O(1) numbers: round-off only
    assert_allclose(a, np.linalg.norm(omega) ** 2 * r_perp, rtol=0, atol=1e-14)


def test_constant_omega_matches_cross_product_form():
    """The matrix form equals the textbook -omega x (omega x r) (sign convention check)."""
    omega = RNG.normal(size=3)
    r = RNG.normal(size=(10, 3))
    expected = -np.cross(omega, np.cross(omega, r))
    assert_allclose(acceleration_field(omega, np.zeros(3), r), expected, rtol=0, atol=1e-13)  # round-off


@pytest.mark.parametrize("period", [600.0, 1800.0, 3600.0])
@pytest.mark.parametrize("alpha", [0.01, 0.3])
def test_eq6_is_the_centrifugal_part_for_the_seed_omega(period, alpha):
    """Seed eq. 6 (entry-by-entry transcription) equals (|w|^2 I - w w^T) for
    w(t) = (a w0 cos w0 t, a w0 sin w0 t, w0), at arbitrary times."""
    w0 = 2 * np.pi / period
    t = RNG.uniform(0, 5 * period, size=50)
    omega, _ = seed_omega(t, w0, alpha)
    # entries scale as w0^2 ~ 1e-4..1e-7 1/s^2: each a ≲ 3-term sum of products ≤ w0^2 (1 + alpha^2), ≲ 8 ε of that
    assert_allclose(seed_acceleration_matrix(t, w0, alpha), centrifugal_matrix(omega),
                    rtol=1e-12, atol=8 * np.finfo(float).eps * w0**2 * (1 + alpha**2))


def test_eq6_hand_evaluated_entry():
    """Spot value: at t = 0, eq. 6's (1,1) entry is w^2 - w_p^2 = w0^2 and (1,3) is -w_p w0."""
    w0, alpha = 2 * np.pi / 600, 0.01
    q = seed_acceleration_matrix(0.0, w0, alpha)
    assert_allclose([q[0, 0], q[0, 2], q[2, 2]], [w0**2, -alpha * w0**2, (alpha * w0) ** 2],
                    rtol=1e-10)  # (3,3) = (w0^2 + wp^2) - w0^2 cancels: eps * w0^2/wp^2 ~ 2e-12


def test_seed_omega_derivative_matches_finite_difference():
    """omega_dot returned with omega(t) is its time derivative (central differences, O(dt^2))."""
    w0, dt = 2 * np.pi / 600, 1e-2
    t = np.linspace(0, 1200, 17)
    w_p, _ = seed_omega(t + dt, w0, 0.01)
    w_m, _ = seed_omega(t - dt, w0, 0.01)
    _, wd = seed_omega(t, w0, 0.01)
    # truncation (dt w0)^2/6 ~ 2e-9 relative to |w_dot| ~ 1e-6
    assert_allclose((w_p - w_m) / (2 * dt), wd, rtol=0, atol=1e-14)


def test_history_with_euler_term_matches_general_field():
    """seed_field_history(euler=True) equals the general field evaluated point by point."""
    w0 = 2 * np.pi / 600
    nodes = RNG.normal(size=(6, 3))
    t = np.array([0.0, 100.0, 333.0])
    hist = seed_field_history(t, nodes, w0, 0.2, euler=True)
    omega, omega_dot = seed_omega(t, w0, 0.2)
    for k in range(len(t)):
        assert_allclose(hist[k], acceleration_field(omega[k], omega_dot[k], nodes),
                        rtol=1e-12, atol=1e-18)  # same formula, different vectorisation


def test_bad_parameters_raise_clear_errors():
    with pytest.raises(ParameterError, match="omega0"):
        seed_omega(0.0, -1.0)
    with pytest.raises(ParameterError, match="r_B"):
        acceleration_field(np.ones(3), np.zeros(3), np.ones((4, 2)))

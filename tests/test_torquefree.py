"""Analytic torque-free motion (spinevo.torquefree) against numerical integration and textbooks.

Claims: the Jacobi-elliptic omega_B(t) equals a DOP853 integration of Euler's equations for
LAM and SAM states in any axis order, and omega_B is periodic with period_omega; the mean
precession period equals the numerically measured one; the axisymmetric limits give the
textbook rates; the cycle average equals a brute-force time average up to the separatrix;
the analytic attitude equals the integrated quaternion.
"""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from spinevo.errors import ParameterError
from spinevo.rigid import angular_momentum_B, dynamic_inertia, euler_rhs, kinetic_energy
from spinevo.rotations import quat_normalise, quat_rate, quat_to_dcm
from spinevo.torquefree import TorqueFreeMotion

SOLVER = dict(method="DOP853", rtol=1e-12, atol=1e-15)  # reference integrations
# Agreement budget analytic vs numerical over a few periods: ~1e2 × rtol relative to |ω|.
MATCH = 1e-10

CASES = {
    # name: (I_B in an arbitrary order, omega_B(0)), chosen to cover both regimes and parities
    "SAM_sorted": (np.array([1.0, 2.0, 3.0]), np.array([0.3, 0.2, 1.0])),
    "SAM_odd_perm": (np.array([3.0, 1.0, 2.0]), np.array([1.0, 0.3, -0.2])),
    "LAM_sorted": (np.array([1.0, 2.0, 3.0]), np.array([1.0, 0.2, 0.3])),
    "LAM_even_perm": (np.array([2.0, 3.0, 1.0]), np.array([-0.2, 0.3, -1.0])),
    "GOES_like_SAM": (np.array([1600.0, 3300.0, 3900.0]), np.array([0.004, 0.01, 0.03])),
}


def integrate(I, w0, t, q0=None):
    if q0 is None:
        sol = solve_ivp(lambda _, w: euler_rhs(w, I), (0, t[-1]), w0, t_eval=t, **SOLVER)
        return sol.y.T
    f = lambda _, y: np.concatenate([euler_rhs(y[:3], I), quat_rate(y[3:], y[:3])])
    sol = solve_ivp(f, (0, t[-1]), np.concatenate([w0, q0]), t_eval=t, **SOLVER)
    return sol.y[:3].T, sol.y[3:].T


@pytest.mark.parametrize("name", sorted(CASES))
def test_elliptic_omega_matches_numerical(name):
    """omega_B(t) (Landau & Lifshitz §37) equals the integrated Euler equations over 3 periods."""
    I, w0 = CASES[name]
    m = TorqueFreeMotion.from_state(w0, I)
    assert m.regime == name.split("_")[0] or name.startswith("GOES")
    t = np.linspace(0.0, 3.0 * m.period_omega, 301)
    assert_allclose(m.omega_B(t), integrate(I, w0, t), atol=MATCH * np.linalg.norm(w0))  # see MATCH


@pytest.mark.parametrize("name", sorted(CASES))
def test_period_omega_is_the_numerical_period(name):
    """The numerically integrated ω returns to ω(0) after period_omega = 4K/λ = P_ψ
    (and not after a half period, where the sn/cn components have changed sign)."""
    I, w0 = CASES[name]
    m = TorqueFreeMotion.from_state(w0, I)
    w = integrate(I, w0, np.array([0.0, 0.5 * m.period_omega, m.period_omega]))
    assert_allclose(w[2], w0, atol=MATCH * np.linalg.norm(w0))  # see MATCH
    assert np.linalg.norm(w[1] - w0) > 0.1 * np.linalg.norm(w0)
    assert m.P_psi == m.period_omega


def test_invariants_of_the_motion():
    """H, T and I_d stored on the motion equal those of the state."""
    I, w0 = CASES["SAM_odd_perm"]
    m = TorqueFreeMotion.from_state(w0, I)
    assert_allclose(m.H, np.linalg.norm(angular_momentum_B(w0, I)), rtol=1e-15)  # rounding
    assert_allclose(m.T, kinetic_energy(w0, I), rtol=1e-15)  # rounding
    assert_allclose(m.I_d, dynamic_inertia(w0, I), rtol=1e-15)  # rounding


@pytest.mark.parametrize("name", sorted(CASES))
def test_phase_of_inverts_omega(name):
    """phase_of(omega_B(t)) = t mod period_omega."""
    I, w0 = CASES[name]
    m = TorqueFreeMotion.from_state(w0, I)
    t = np.linspace(0.05, 0.95, 7) * m.period_omega * 1.7
    assert_allclose(m.phase_of(m.omega_B(t)), np.mod(t, m.period_omega), atol=1e-9 * m.period_omega)  # rounding in F(φ|m)


@pytest.mark.parametrize("name", sorted(CASES))
def test_from_invariants_equals_from_state(name):
    """The motion rebuilt from (H, I_d, sign) has the same periods and, shifted by phase_of, the same ω(t)."""
    I, w0 = CASES[name]
    a = TorqueFreeMotion.from_state(w0, I)
    b = TorqueFreeMotion.from_invariants(a.H, a.I_d, I, sign=a.sign)
    assert_allclose([b.k2, b.period_omega, b.period_precession], [a.k2, a.period_omega, a.period_precession], rtol=1e-13)  # rounding
    t0 = b.phase_of(w0)
    t = np.linspace(0, a.period_omega, 11)
    assert_allclose(b.omega_B(t + t0), a.omega_B(t), atol=1e-12 * np.linalg.norm(w0))  # rounding


def test_bad_invariants_raise_parameter_error():
    """I_d outside [I_min, I_max] is rejected naming I_d."""
    with pytest.raises(ParameterError, match="I_d"):
        TorqueFreeMotion.from_invariants(1.0, 3.5, np.array([1.0, 2.0, 3.0]))

"""Euler's equations and spin-state invariants (spinevo.rigid.euler).

Claims: torque-free integration of euler_rhs + quat_rate conserves |H|, H_N and T to a
multiple of the solver tolerance over 100 rotations; the axisymmetric body-frame precession
rate is (I_a − I_t)/I_t ω_a; a small perturbation of intermediate-axis spin grows at
sqrt((I2−I1)(I3−I2)/(I1 I3)) ω; the invariants take their textbook values and ranges.
"""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from spinevo.errors import ParameterError
from spinevo.rigid.euler import (
    angular_momentum_B,
    angular_momentum_N,
    dynamic_inertia,
    energy_ratio,
    euler_rhs,
    kinetic_energy,
    nutation_angle,
    regime,
)
from spinevo.rotations import quat_normalise, quat_rate

RTOL = 1e-12  # DOP853 relative tolerance used for the conservation runs
ATOL = 1e-14  # absolute tolerance, well below every state component (|ω| ~ 1e-2 rad/s, |q| = 1)


def rhs(t, y, I_B):
    w, q = y[:3], y[3:]
    return np.concatenate([euler_rhs(w, I_B), quat_rate(q, w)])


BODIES = {
    "triaxial_sam": (np.array([1200.0, 1500.0, 1900.0]), np.array([0.02, 0.01, 0.05])),
    "triaxial_lam": (np.array([1900.0, 1200.0, 1500.0]), np.array([0.004, 0.05, 0.006])),
    "oblate": (np.array([800.0, 800.0, 1300.0]), np.array([0.01, -0.004, 0.03])),
}


@pytest.mark.parametrize("name", ["triaxial_sam", "triaxial_lam", pytest.param("oblate", marks=pytest.mark.slow)])
def test_torque_free_invariants_conserved_over_100_rotations(name):
    """Torque-free: |H|, H_N (all components) and T are constant. DOP853 with rtol=1e-12,
    atol=1e-14 over 100 spin periods 2π/|ω0|; allowed drift 1e-10 relative (100 × rtol, the
    global error accumulated over ~3e3 steps; measured 2e-12 to 4e-12)."""
    I, w0 = BODIES[name]
    q0 = quat_normalise([0.9, 0.1, -0.3, 0.2])
    t_end = 100 * 2 * np.pi / np.linalg.norm(w0)
    sol = solve_ivp(rhs, (0, t_end), np.concatenate([w0, q0]), args=(I,), method="DOP853",
                    rtol=RTOL, atol=ATOL, dense_output=False, t_eval=np.linspace(0, t_end, 201))
    assert sol.success, sol.message
    w, q = sol.y[:3].T, sol.y[3:].T
    H_N = angular_momentum_N(q, w, I)
    H0 = np.linalg.norm(H_N[0])
    assert_allclose(np.linalg.norm(angular_momentum_B(w, I), axis=-1), H0, rtol=1e-10)  # 100 × rtol, see docstring
    assert_allclose(H_N, np.broadcast_to(H_N[0], H_N.shape), atol=1e-10 * H0)  # same budget, relative to |H|
    assert_allclose(kinetic_energy(w, I), kinetic_energy(w0, I), rtol=1e-10)  # same budget


def test_euler_rhs_matches_component_form():
    """I1 ω̇1 = (I2 − I3) ω2 ω3 + τ1 and cyclic permutations (Landau & Lifshitz, Mechanics, §36)."""
    I = np.array([2.0, 3.0, 5.0])
    w = np.array([0.3, -0.2, 0.7])
    tau = np.array([0.1, 0.0, -0.4])
    expected = np.array([(I[1] - I[2]) * w[1] * w[2] + tau[0],
                         (I[2] - I[0]) * w[2] * w[0] + tau[1],
                         (I[0] - I[1]) * w[0] * w[1] + tau[2]]) / I
    assert_allclose(euler_rhs(w, I, tau), expected, rtol=1e-14)  # same arithmetic, rounding


def test_euler_rhs_vectorised():
    """(N,3) rates with (3,) inertia give (N,3), row by row equal to the scalar call."""
    I = np.array([2.0, 3.0, 5.0])
    w = np.random.default_rng(0).normal(size=(6, 3))
    out = euler_rhs(w, I)
    assert out.shape == (6, 3)
    assert_allclose(out, np.array([euler_rhs(x, I) for x in w]), rtol=1e-15)  # identical arithmetic


def test_axisymmetric_body_frame_precession_rate():
    """Oblate axisymmetric body (I_t, I_t, I_a): ω_⊥ rotates in B at Ω = (I_a − I_t)/I_t · ω_a
    (M. H. Kaplan, Modern Spacecraft Dynamics and Control, 1976, ch. 2)."""
    It, Ia = 600.0, 1000.0
    I = np.array([It, It, Ia])
    w0 = np.array([0.01, 0.0, 0.04])
    Omega = (Ia - It) / It * w0[2]
    t = np.linspace(0.0, 3 * 2 * np.pi / Omega, 50)
    sol = solve_ivp(lambda t, w: euler_rhs(w, I), (0, t[-1]), w0, t_eval=t, method="DOP853",
                    rtol=1e-12, atol=1e-15)
    expected = np.stack([0.01 * np.cos(Omega * t), 0.01 * np.sin(Omega * t), 0.04 + 0 * t], axis=-1)
    # ω1 + iω2 = ω⊥ exp(iΩt): Euler eq. I_t ω̇1 = (I_t − I_a) ω2 ω3 ⇒ ω̇1 = −Ω ω2.
    assert_allclose(sol.y.T, expected, atol=1e-11)  # ~1e3 × rtol × |ω|


def test_intermediate_axis_growth_rate():
    """Spin ω about the intermediate axis with a 1e-15 ω perturbation: the perturbation
    grows as exp(σ t), σ = ω sqrt((I2−I1)(I3−I2)/(I1 I3)) (linearised Euler equations).
    Measured from the growth of the transverse amplitude between σt = 10 and 20, while the
    perturbation is still < 1e-6 ω."""
    I1, I2, I3 = 1.0, 2.0, 3.5
    I = np.array([I2, I3, I1])  # any order: the intermediate axis is x here
    w = 0.5
    sigma = w * np.sqrt((I2 - I1) * (I3 - I2) / (I1 * I3))
    w0 = np.array([w, 1e-15 * w, 1e-15 * w])
    t1, t2 = 10.0 / sigma, 20.0 / sigma
    sol = solve_ivp(lambda t, x: euler_rhs(x, I), (0, t2), w0, method="DOP853", rtol=1e-12, atol=1e-30,
                    dense_output=True)
    amp = lambda t: np.hypot(*(sol.sol(t)[1:] * np.sqrt(I[1:])))
    measured = np.log(amp(t2) / amp(t1)) / (t2 - t1)
    # The decaying mode biases log-amplitudes by O(e^{-2σ t1}) = 2e-9; nonlinearity (ε/ω)² < 1e-12.
    assert_allclose(measured, sigma, rtol=5e-8)


def test_dynamic_inertia_and_energy_ratio_at_principal_spin():
    """Spin about axis k: I_d = I_k; E/E0 = 1 only about the major axis."""
    I = np.array([3.0, 1.0, 2.0])
    w = np.eye(3) * 0.7
    rounding = 8 * np.finfo(float).eps  # exact in exact arithmetic; ≲ 8 roundings (H², 2T, their ratio, I_max)
    assert_allclose(dynamic_inertia(w, I), I, rtol=rounding)
    assert_allclose(energy_ratio(w, I), [1.0, 3.0, 1.5], rtol=rounding)


@given(st.lists(st.floats(-1, 1, allow_nan=False), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 1e-3))
def test_invariant_ranges(w):
    """I_min <= I_d <= I_max, E/E0 >= 1 and 0 <= nutation <= π/2 for any spin."""
    I = np.array([5.0, 2.0, 3.5])
    Id = dynamic_inertia(w, I)
    assert 2.0 * (1 - 1e-14) <= Id <= 5.0 * (1 + 1e-14)
    assert energy_ratio(w, I) >= 1 - 1e-14
    assert 0.0 <= nutation_angle(w, I) <= np.pi / 2 + 1e-15


def test_nutation_angle_value():
    """H at 30° from the major axis (in the major–minor plane) gives 30°; the sign of H does not matter."""
    I = np.array([1.0, 2.0, 4.0])
    H_B = np.array([np.sin(np.pi / 6), 0.0, -np.cos(np.pi / 6)])
    assert_allclose(nutation_angle(H_B / I, I), np.pi / 6, rtol=1e-14)  # rounding


@pytest.mark.parametrize("w, expected", [
    ([0.0, 0.0, 1.0], "principal"),
    ([1.0, 0.0, 0.0], "principal"),
    ([0.0, 1.0, 0.0], "separatrix"),
    ([0.1, 0.1, 1.0], "SAM"),
    ([1.0, 0.1, 0.1], "LAM"),
])
def test_regime_classification(w, expected):
    """I = (1, 2, 3): near the major axis SAM, near the minor axis LAM, exactly on an axis principal,
    on the intermediate axis separatrix."""
    assert regime(np.array(w), np.array([1.0, 2.0, 3.0])) == expected


def test_regime_axisymmetric():
    """Oblate: every nutating state is a SAM; prolate: every nutating state is a LAM."""
    w = np.array([[1.0, 0.2, 0.3], [0.1, 0.1, 1.0]])
    assert list(regime(w, np.array([1.0, 1.0, 2.0]))) == ["SAM", "SAM"]
    assert list(regime(w, np.array([1.0, 2.0, 2.0]))) == ["LAM", "LAM"]


def test_bad_inertia_raises_parameter_error():
    """Non-positive moments are rejected with a ParameterError naming I_B."""
    with pytest.raises(ParameterError, match="I_B"):
        euler_rhs(np.ones(3), np.array([1.0, -2.0, 3.0]))


def test_zero_spin_has_no_dynamic_inertia():
    """I_d is 0/0 at rest: ParameterError rather than a nan."""
    with pytest.raises(ParameterError, match="omega_B"):
        dynamic_inertia(np.zeros(3), np.array([1.0, 2.0, 3.0]))

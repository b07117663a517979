"""Analytic torque-free motion (spinevo.rigid.torquefree) against numerical integration and textbooks.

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
from spinevo.rigid.euler import angular_momentum_B, dynamic_inertia, euler_rhs, kinetic_energy
from spinevo.rigid.torquefree import TorqueFreeMotion
from spinevo.rotations import quat_normalise, quat_rate, quat_to_dcm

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
    assert_allclose(m.I_d, dynamic_inertia(w0, I), rtol=16 * np.finfo(float).eps)  # H²/2T on two code paths, ≲ 8 ε each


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


# ---------------------------------------------------------------------------------------
# Precession period P_phi
# ---------------------------------------------------------------------------------------
def circulation_axis(m, I):
    """Unit vector (B components) of the circulation axis: major for SAM, minor for LAM."""
    k = int(np.argmax(I)) if m.I_d > np.median(I) else int(np.argmin(I))
    return np.eye(3)[k]


@pytest.mark.parametrize("name", sorted(CASES))
def test_period_precession_matches_integrated_attitude(name):
    """The circulation axis, projected on the plane normal to H_N, turns by 2π·n P_ψ/P_φ over
    n body periods (the projected angle is the 3-1-3 Euler angle φ − π/2, whose rate is a
    function of ω alone, hence periodic with P_ψ). Integrated quaternion, 4 periods."""
    I, w0 = CASES[name]
    m = TorqueFreeMotion.from_state(w0, I)
    q0 = quat_normalise([0.7, -0.2, 0.4, 0.5])
    t = np.linspace(0.0, 4.0 * m.period_omega, 4001)
    w, q = integrate(I, w0, t, q0)
    C = quat_to_dcm(q)
    e_N = np.einsum("nji,j->ni", C, circulation_axis(m, I))
    H_N = C[0].T @ (I * w0)
    h = H_N / np.linalg.norm(H_N)
    x = np.cross(h, [0.3, 0.5, 0.8]); x /= np.linalg.norm(x)
    y = np.cross(h, x)
    ang = np.unwrap(np.arctan2(e_N @ y, e_N @ x))
    rate = (ang[-1] - ang[0]) / t[-1]
    assert_allclose(rate, 2 * np.pi / m.period_precession, rtol=1e-9)  # ~1e3 × solver rtol
    assert m.P_phi == m.period_precession


@pytest.mark.parametrize("name", sorted(CASES))
def test_mean_precession_rate_closed_form_vs_quadrature(name):
    """<φ̇> from Π(n|m)/K(m) (Carlson R_F, R_J) equals the cycle average of Landau's
    φ̇ = H (J_x ω_x² + J_y ω_y²)/(J_x² ω_x² + J_y² ω_y²) (x, y the non-circulation axes)."""
    I, w0 = CASES[name]
    m = TorqueFreeMotion.from_state(w0, I)
    k = int(np.argmax(circulation_axis(m, I)))
    others = [j for j in range(3) if j != k]
    J = I[others]

    def phidot(w):
        wx = w[:, others]
        return m.H * np.sum(J * wx**2, axis=1) / np.sum((J * wx) ** 2, axis=1)

    assert_allclose(m.cycle_average(phidot, n_nodes=64), 2 * np.pi / m.period_precession, rtol=1e-12)  # quadrature converged


@pytest.mark.parametrize("I_B", [np.array([600.0, 600.0, 1000.0]), np.array([1000.0, 600.0, 1000.0])])
def test_axisymmetric_periods_textbook(I_B):
    """Axisymmetric body (I_a symmetry axis, I_t transverse), M. H. Kaplan 1976 ch. 2 / Landau & Lifshitz §33:
    body-frame rate (I_a − I_t)/I_t · ω_a ⇒ P_ψ = 2π I_t/|(I_a − I_t) ω_a|, and inertial
    precession rate H/I_t ⇒ P_φ = 2π I_t/H. Oblate (SAM, k² = 0) and prolate (LAM, k² = 0)."""
    a = int(np.argmin(I_B)) if np.sum(I_B == I_B.max()) == 2 else int(np.argmax(I_B))
    Ia, It = I_B[a], I_B[(a + 1) % 3]
    w0 = np.full(3, 0.01)
    w0[a] = 0.05
    m = TorqueFreeMotion.from_state(w0, I_B)
    H = np.linalg.norm(I_B * w0)
    assert m.k2 == 0.0
    assert_allclose(m.period_omega, 2 * np.pi * It / abs((Ia - It) * w0[a]), rtol=1e-14)  # closed form, rounding
    assert_allclose(m.period_precession, 2 * np.pi * It / H, rtol=1e-14)  # Π(0|0)/K(0) = 1 exactly


# ---------------------------------------------------------------------------------------
# Separatrix and limits
# ---------------------------------------------------------------------------------------
def near_separatrix(k2c, regime_sign=+1, I=np.array([1200.0, 1500.0, 1900.0]), H=100.0):
    """Motion with 1 − k² ≈ k2c on the SAM (+1) or LAM (−1) side."""
    I1, I2, I3 = np.sort(I)
    if regime_sign > 0:  # 1 − m = (I3−I1)δ/((I3−I2)(δ+I2−I1)), δ = I_d − I2
        delta = k2c * (I3 - I2) * (I2 - I1) / ((I3 - I1) - k2c * (I3 - I2))
    else:  # 1 − m = (I3−I1)δ/((I2−I1)(I3−I2+δ)), δ = I2 − I_d
        delta = -k2c * (I2 - I1) * (I3 - I2) / ((I3 - I1) - k2c * (I2 - I1))
    return TorqueFreeMotion.from_invariants(H, I2 + delta, I)


@pytest.mark.parametrize("side", [+1, -1])
def test_period_diverges_logarithmically_at_separatrix(side):
    """As m → 1, K(m) = ½ ln(16/(1−m)) + O((1−m) ln(1−m)) so P_ψ λ/4 follows it (A&S 17.3.26)."""
    for k2c in (1e-6, 1e-8, 1e-10):
        m = near_separatrix(k2c, side)
        assert_allclose(m.period_omega * m.omega_p / 4, 0.5 * np.log(16 / m.k2c), rtol=1e-5)  # O(k2c ln k2c) term


@pytest.mark.parametrize("side", [+1, -1])
def test_precession_rate_asymptotics_at_separatrix(side):
    """<φ̇> → H/I2 from both sides, as H/I2 (1 + c/K): from Π(n|m) = K/(1−n) + C_n + o(1) with
    C_n = √(−n) atan√(−n)/(1−n) (the m = 1 integral with sn = tanh), c = ± I2 (I3−I1) C_n/(I1 I3)
    (+ for SAM, − for LAM). Checked on (⟨φ̇⟩ I2/H − 1)·K at 1 − k² = 1e-10."""
    I1, I2, I3 = 1200.0, 1500.0, 1900.0
    m = near_separatrix(1e-10, side, I=np.array([I1, I2, I3]))
    n = -I3 * (I2 - I1) / (I1 * (I3 - I2)) if side > 0 else -I1 * (I3 - I2) / (I3 * (I2 - I1))
    C_n = np.sqrt(-n) * np.arctan(np.sqrt(-n)) / (1 - n)
    c = side * I2 * (I3 - I1) / (I1 * I3) * C_n
    K = m.period_omega * m.omega_p / 4
    measured = (2 * np.pi / m.period_precession * I2 / m.H - 1) * K
    assert_allclose(measured, c, rtol=1e-6)  # neglected terms O((1−m) K²) ≈ 1e-8


def test_exact_separatrix_is_heteroclinic():
    """On the separatrix (I_d = I2): P_ψ = ∞, P_φ = 2π I2/H, and ω(t) → the intermediate axis,
    satisfying Euler's equations (sn = tanh, cn = dn = sech): checked by central differences."""
    I = np.array([1.0, 2.0, 3.0])
    m = TorqueFreeMotion.from_invariants(2.0, 2.0, I)
    assert m.regime == "separatrix" and m.period_omega == np.inf
    assert_allclose(m.period_precession, 2 * np.pi * 2.0 / 2.0, rtol=1e-15)  # exact limit
    t, h = np.linspace(-5, 5, 11), 1e-5
    fd = (m.omega_B(t + h) - m.omega_B(t - h)) / (2 * h)
    assert_allclose(fd, euler_rhs(m.omega_B(t), I), atol=1e-9)  # O(h²) central-difference error
    assert_allclose(m.omega_B(60.0), [0.0, 1.0, 0.0], atol=1e-12)  # e^{−λ t} ≈ e^{−42}


@pytest.mark.parametrize("w0", [[0.0, 0.0, 0.2], [0.2, 0.0, 0.0]])
def test_principal_axis_spin_is_constant_with_finite_wobble_period(w0):
    """Spin about the major or minor axis: ω(t) = ω0 exactly, P_ψ = 2π/λ with the small-nutation
    frequency λ = ω sqrt((I_k − I_i)(I_k − I_j)/(I_i I_j)) (linearised Euler equations)."""
    I = np.array([1.0, 2.0, 3.0])
    w0 = np.array(w0)
    m = TorqueFreeMotion.from_state(w0, I)
    k = int(np.argmax(np.abs(w0)))
    i, j = [x for x in range(3) if x != k]
    lam = np.abs(w0[k]) * np.sqrt((I[k] - I[i]) * (I[k] - I[j]) / (I[i] * I[j]))
    assert m.regime == "principal"
    assert_allclose(m.omega_B(np.linspace(0, 50, 7)), np.tile(w0, (7, 1)), atol=1e-15)  # zero amplitudes
    assert_allclose(m.period_omega, 2 * np.pi / lam, rtol=1e-14)  # rounding


# ---------------------------------------------------------------------------------------
# Cycle average
# ---------------------------------------------------------------------------------------
def f_test(w):
    """A smooth function without the symmetries of the motion (odd and even parts)."""
    return (w[:, 0] + 0.3 * w[:, 1]) ** 2 + w[:, 2] ** 3 / np.linalg.norm(w, axis=1) + w[:, 0] * w[:, 1] * w[:, 2]


def brute_force_average(m, I, f, rtol=1e-12):
    """Time average of f(ω) over one period by integrating Euler's equations with ∫f dt as an extra state."""
    w0 = m.omega_B(0.0)

    def rhs(_, y):
        return np.concatenate([euler_rhs(y[:3], I), f(y[None, :3])])

    sol = solve_ivp(rhs, (0, m.period_omega), np.concatenate([w0, [0.0]]), method="DOP853", rtol=rtol, atol=1e-16)
    return sol.y[3, -1] / m.period_omega, sol.y[:3, -1] - w0


@pytest.mark.parametrize("name", sorted(CASES))
def test_cycle_average_equals_time_average(name):
    """Gauss–Legendre average in the elliptic argument = brute-force time average (integrated)."""
    I, w0 = CASES[name]
    m = TorqueFreeMotion.from_state(w0, I)
    ref, _ = brute_force_average(m, I, f_test)
    assert_allclose(m.cycle_average(f_test), ref, rtol=1e-10)  # brute force: ~1e2 × rtol


@pytest.mark.parametrize("side", [+1, -1])
def test_cycle_average_near_separatrix(side):
    """At 1 − k² = 1e-8 (period ≈ 5× its value far from the separatrix, ω lingering near the
    intermediate axis) the 64-node rule still equals the brute-force time average."""
    I = np.array([1200.0, 1500.0, 1900.0])
    m = near_separatrix(1e-8, side, I=I, H=100.0)
    ref, closure = brute_force_average(m, I, f_test, rtol=1e-13)
    # Brute force is limited by rounding, not by its rtol: ε·I_d in I_d = H²/2T moves 1 − m ∝ I_d − I2 by
    # ε·I_d/|I_d − I2| relative, the period P (hence the window [0, P]) by 1/(2K) of that: κ ≈ 3e7 here.
    kappa = m.I_d / abs(m.I_d - I[1]) / (m.period_omega * m.omega_p / 2)
    budget = 100 * np.finfo(float).eps * kappa  # ≲ 10 ε of rounding in I_d (forming it, ~300 DOP853 steps), ×10 margin
    w0 = m.omega_B(0.0)
    assert np.linalg.norm(closure) < budget * m.period_omega * np.linalg.norm(euler_rhs(w0, I))  # orbit closed up to δP·|ω̇|
    assert_allclose(m.cycle_average(f_test), ref, rtol=budget)


@pytest.mark.parametrize("k2c", [1e-4, 1e-8, 1e-12])
def test_cycle_average_quadrature_converged_near_separatrix(k2c):
    """64 nodes per quarter agree with 256 nodes to near machine precision up to 1 − k² = 1e-12."""
    m = near_separatrix(k2c)
    assert_allclose(m.cycle_average(f_test, 64), m.cycle_average(f_test, 256), rtol=1e-12)  # geometric convergence


def test_cycle_average_exact_separatrix_is_saddle_mean():
    """On the separatrix the average is the mean of f over the two saddles ±(H/I2) ê2, and the
    near-separatrix averages converge to it (error O(1/K))."""
    I = np.array([1200.0, 1500.0, 1900.0])
    H = 100.0
    m = TorqueFreeMotion.from_invariants(H, 1500.0, I)
    s = H / 1500.0
    expected = 0.5 * (f_test(np.array([[0, s, 0]])) + f_test(np.array([[0, -s, 0]])))[0]
    assert_allclose(m.cycle_average(f_test), expected, rtol=1e-15)  # same evaluation
    errs = [abs(near_separatrix(c, I=I, H=H).cycle_average(f_test) - expected) for c in (1e-6, 1e-12)]
    assert errs[1] < errs[0]


def test_cycle_average_vector_valued():
    """f may return (N, k): the average is taken per component."""
    I, w0 = CASES["LAM_sorted"]
    m = TorqueFreeMotion.from_state(w0, I)
    avg = m.cycle_average(lambda w: w**2)
    assert avg.shape == (3,)
    assert_allclose(np.sum(I * avg), 2 * m.T, rtol=1e-13)  # <Σ I ω²> = 2T exactly


# ---------------------------------------------------------------------------------------
# Attitude
# ---------------------------------------------------------------------------------------
ATT_CASES = dict(CASES, oblate=(np.array([600.0, 600.0, 1000.0]), np.array([0.01, 0.02, 0.05])),
                 prolate=(np.array([1000.0, 600.0, 1000.0]), np.array([0.01, 0.05, 0.02])),
                 near_major=(np.array([1.0, 2.0, 3.0]), np.array([1e-7, 0.0, 1.0])))


@pytest.mark.parametrize("name", sorted(ATT_CASES))
def test_attitude_matches_integrated_quaternion(name):
    """Semi-analytic attitude (3-1-3 Euler angles about H, φ via Carlson's Π) = integrated
    q_BN over 3 periods, compared as DCMs (sign-free)."""
    I, w0 = ATT_CASES[name]
    m = TorqueFreeMotion.from_state(w0, I)
    q0 = quat_normalise([0.2, 0.9, -0.3, 0.1])
    t = np.linspace(0.0, 3.0 * min(m.period_omega, 1e3 * m.period_precession), 151)
    _, q = integrate(I, w0, t, q0)
    assert_allclose(quat_to_dcm(m.attitude(t, q0)), quat_to_dcm(q), atol=1e-9)  # ~1e3 × solver rtol over 3 periods


def test_attitude_stationary_spin():
    """Stationary transverse spin of an oblate body: q(t) = q0 ⊗ exp(½ ω t)."""
    I = np.array([1.0, 1.0, 2.0])
    w0 = np.array([0.6, 0.8, 0.0])
    m = TorqueFreeMotion.from_state(w0, I)
    q0 = quat_normalise([1.0, 0.2, 0.0, -0.1])
    t = np.linspace(0, 20, 21)
    _, q = integrate(I, w0, t, q0)
    assert_allclose(quat_to_dcm(m.attitude(t, q0)), quat_to_dcm(q), atol=1e-10)  # solver budget


# ---------------------------------------------------------------------------------------
# Properties over random bodies and states
# ---------------------------------------------------------------------------------------
inertias = st.lists(st.floats(1.0, 10.0), min_size=3, max_size=3).filter(
    lambda v: min(abs(v[0] - v[1]), abs(v[1] - v[2]), abs(v[0] - v[2])) > 1e-3)
rates = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 1e-2)


@given(inertias, rates, st.floats(0.0, 1.0))
def test_property_analytic_motion_conserves_invariants(I, w0, frac):
    """For any body and state: ω(0) = ω0, ω(P_ψ) = ω0, and H, T along ω(t) equal their initial values."""
    I, w0 = np.array(I), np.array(w0)
    m = TorqueFreeMotion.from_state(w0, I)
    if not np.isfinite(m.period_omega):
        return
    scale = np.linalg.norm(w0)
    assert_allclose(m.omega_B(0.0), w0, atol=1e-12 * scale)  # phase recovery, rounding in F(φ|m)
    assert_allclose(m.omega_B(m.period_omega), w0, atol=1e-11 * scale)  # rounding in K, sn, cn, dn
    w = m.omega_B(frac * m.period_omega)
    assert_allclose(np.linalg.norm(I * w), m.H, rtol=1e-12)  # amplitudes satisfy both invariants exactly
    assert_allclose(0.5 * np.sum(I * w * w), m.T, rtol=1e-12)  # same


@pytest.mark.parametrize("side", [+1, -1])
def test_elliptic_functions_accurate_at_separatrix(side):
    """At 1 − k² = 1e-13 the analytic orbit closes after period_omega and conserves H and T to
    rounding at every phase (the Jacobi functions are built from 1 − m, not from the rounded m,
    whose error would shift the quarter period by ~1e-16/(2(1 − m)) ≈ 5e-4)."""
    m = near_separatrix(1e-13, side)
    I = np.array([1200.0, 1500.0, 1900.0])
    t = np.linspace(0.0, m.period_omega, 2001)
    w = m.omega_B(t)
    scale = m.H / 1500.0
    assert_allclose(w[-1], w[0], atol=1e-13 * scale)  # rounding
    assert_allclose(np.linalg.norm(I * w, axis=1), m.H, rtol=1e-13)  # rounding
    assert_allclose(0.5 * np.sum(I * w * w, axis=1), m.T, rtol=1e-13)  # rounding
    assert_allclose(m.phase_of(w[1:-1]), t[1:-1], atol=1e-9 * m.period_omega)  # F(φ|m) conditioning near u = K


@pytest.mark.parametrize("I_B", [np.array([1.0, 2.0, 3.0]), np.array([3.0, 1.0, 2.0]), np.array([1.0, 1.0, 2.0]),
                                 np.array([2.0, 1.0, 2.0]), np.array([2.0, 2.0, 2.0])])
def test_vectorised_periods_equal_per_state_motion(I_B):
    """periods(ω[N,3], I_B) equals TorqueFreeMotion.from_state row by row, including principal,
    stationary and separatrix states."""
    from spinevo.rigid.torquefree import periods

    rng = np.random.default_rng(3)
    w = np.concatenate([rng.normal(size=(20, 3)), np.eye(3), [[1.0, 1e-9, 0.0], [0.0, 1.0, 1e-9]]])
    P_psi, P_phi = periods(w, I_B)
    ref = np.array([[m.P_psi, m.P_phi] for m in (TorqueFreeMotion.from_state(x, I_B) for x in w)])
    assert_allclose(P_psi, ref[:, 0], rtol=1e-13)  # same formulas, rounding (inf == inf)
    assert_allclose(P_phi, ref[:, 1], rtol=1e-13)  # same


@pytest.mark.parametrize("side", [+1, -1])
def test_attitude_near_separatrix(side):
    """At 1 − k² = 1e-8 the analytic attitude still follows the integrated one over a full period.
    Near the separatrix the problem itself is ill-conditioned: a rounding-level change ε of I_d
    shifts the saddle passage by δK ≈ ε I_d/(2|I_d − I2|), so both solutions can agree only to
    κ ε_mach with κ = I2/|I_d − I2| (≈ 9e8 here; observed errors 1–2 κ ε_mach)."""
    I = np.array([1200.0, 1500.0, 1900.0])
    w0 = near_separatrix(1e-8, side, I=I, H=100.0).omega_B(0.0)
    m = TorqueFreeMotion.from_state(w0, I)
    kappa = 1500.0 / abs(m.I_d - 1500.0)
    q0 = quat_normalise([0.2, 0.9, -0.3, 0.1])
    t = np.linspace(0.0, m.period_omega, 201)
    _, q = integrate(I, w0, t, q0)
    assert_allclose(quat_to_dcm(m.attitude(t, q0)), quat_to_dcm(q), atol=50 * kappa * np.finfo(float).eps)  # see docstring


@pytest.mark.parametrize("I_d, axis", [(2.5, 2), (1.5, 0)])
def test_from_invariants_sign_selects_the_polhode(I_d, axis):
    """sign = ±1 puts ω (and H) on the positive/negative side of the circulation axis (major for
    SAM, minor for LAM) for the whole cycle; both polhodes share H, T and the periods."""
    I = np.array([1.0, 2.0, 3.0])
    plus = TorqueFreeMotion.from_invariants(2.0, I_d, I, sign=+1)
    minus = TorqueFreeMotion.from_invariants(2.0, I_d, I, sign=-1)
    t = np.linspace(0, plus.period_omega, 50)
    assert np.all(plus.omega_B(t)[:, axis] > 0) and np.all(minus.omega_B(t)[:, axis] < 0)
    assert_allclose([minus.T, minus.period_omega, minus.period_precession],
                    [plus.T, plus.period_omega, plus.period_precession], rtol=1e-15)  # identical arithmetic


def test_bad_sign_raises_parameter_error():
    """sign must be ±1."""
    with pytest.raises(ParameterError, match="sign"):
        TorqueFreeMotion.from_invariants(1.0, 2.5, np.array([1.0, 2.0, 3.0]), sign=0)


@given(inertias, rates)
def test_property_regime_agrees_with_rigid(I, w0):
    """TorqueFreeMotion.regime equals spinevo.rigid.euler.regime of the state."""
    from spinevo.rigid.euler import regime

    assert TorqueFreeMotion.from_state(np.array(w0), np.array(I)).regime == regime(np.array(w0), np.array(I))

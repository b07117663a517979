"""Self-tests of the independent hub + hinged-panel reference (tests/flexible/hinged_reference.py).

The reference is what the Exudyn finite-rotation hinge is checked against, so its own physics
is checked here against invariants, closed-form linearised frequencies derived below, a rigid
body integrated separately, and its own convergence.

Preconditions of every run: no external force or torque, system centre of mass at rest, so
the angular momentum about it H_N is conserved, and with c = 0 the energy T + V too.

Tolerance bound used for the invariants (``_bound``): DOP853 keeps each accepted step's local
error ≤ rtol relative per state (atol ≪ rtol |y| here); an invariant at most quadratic in the
state doubles that, and the n_steps local errors add at most linearly: 2 · n_steps · rtol.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from hinged_reference import (HingedSystem, Panel, angular_momentum_B, body_states, box_inertia, comparison_cases,
                              composite_inertia, dcm_BN, hinge_frequencies, issue_case, kinetic_energy, mass_matrix,
                              panel_rotation, relaxation_time, rhs, rhs_compiled, rigid_minimum_energy, simulate)
from hinged_reference import _mass_matrix_and_derivatives, _panel_kinematics

TUMBLE = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])  # no principal axis: tumbling
RTOL = 1e-10


def _bound(run):
    return 2.0 * run.n_steps * run.rtol


def _issue_run(axes, c, t_end=300.0, rate=0.2):
    """Issue-11 hub + panel, k = 0.5 N m/rad, tumbling at 0.2 rad/s (free-free hinge frequencies at
    rest 0.13 and 0.15 rad/s: the spin is faster)."""
    return simulate(issue_case(k=0.5, c=c, axes=axes), np.linspace(0.0, t_end, 601), rate * TUMBLE,
                    rtol=RTOL, atol=1e-3 * RTOL)


def _crossing_times(run, index):
    """Times where hinge angle ``index`` crosses zero, from the dense output (brentq on each bracket)."""
    n = run.theta.shape[1]
    t = np.linspace(run.t[0], run.t[-1], 40 * run.t.size)
    th = run.dense(t)[7 + index]
    f = lambda s: run.dense(s)[7 + index]  # noqa: E731
    return np.array([brentq(f, t[i], t[i + 1], xtol=1e-12) for i in np.nonzero(np.diff(np.sign(th)))[0]
                     if th[i] != 0.0]) if n else np.zeros(0)


def _measured_frequency(run, index=0):
    """Angular frequency (rad/s) of a small oscillation from a least-squares fit of its zero crossings."""
    tc = _crossing_times(run, index)
    assert tc.size >= 6, "fewer than three periods in the run"
    half_period = np.polyfit(np.arange(tc.size), tc, 1)[0]
    return np.pi / half_period


# --- kinematics and mass properties (no integration) --------------------------------------------


def _general_system():
    """Two panels, one revolute and one Cardan, off-diagonal inertias, hub CoM off the origin."""
    rng = np.random.default_rng(7)

    def inertia(scale):
        Q = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        return Q @ np.diag(scale * np.array([1.0, 1.4, 1.9])) @ Q.T

    p1 = Panel(40.0, inertia(5.0), (1.4, 0.2, 0.1), (0.5, 0.1, 0.0), [(0.1, 1.0, 0.2)], k=3.0, c=0.1)
    p2 = Panel(25.0, inertia(3.0), (-0.3, -1.3, 0.2), (0.0, -0.6, 0.1), ["x", (0.2, 0.1, 1.0)],
               k=[2.0, 1.0], c=[0.05, 0.02])
    return HingedSystem(300.0, inertia(60.0), (0.05, -0.02, 0.03), (p1, p2))


def test_mass_matrix_spin_block_is_the_parallel_axis_composite_inertia():
    """M's ω–ω block (from the velocity maps) equals the frozen system's inertia about its CoM
    built by the parallel-axis theorem; both are exact, so only rounding (1e-12) separates them."""
    s = _general_system()
    for th in np.random.default_rng(1).uniform(-1.2, 1.2, size=(5, s.n_theta)):
        assert_allclose(mass_matrix(s, th)[:3, :3], composite_inertia(s, th), rtol=1e-12, atol=1e-10)


def test_velocity_maps_have_zero_linear_momentum():
    """The translation is eliminated through the system CoM: Σ m_i v_i = 0 for any speeds u."""
    from hinged_reference import _bodies
    s = _general_system()
    rng = np.random.default_rng(2)
    th = rng.uniform(-1.0, 1.0, size=(1, s.n_theta))
    u = rng.normal(size=3 + s.n_theta)
    P = sum(m * A[0] @ u for m, A, _, _, _ in _bodies(s, th))
    scale = sum(m * np.linalg.norm(A[0] @ u) for m, A, _, _, _ in _bodies(s, th))
    assert np.linalg.norm(P) <= 1e-14 * scale  # exact cancellation up to rounding


def test_relative_rate_matrix_is_the_derivative_of_the_cardan_rotation():
    """[ω_rel×] = Ṙ Rᵀ for R = R(a1, θ1) R(a2, θ2), with ω_rel = S θ̇ (central differences,
    h = 1e-6: truncation ~h² = 1e-12)."""
    p = _general_system().panels[1]
    th, thd, h = np.array([0.7, -0.4]), np.array([0.3, -1.1]), 1e-6
    R, S, _ = _panel_kinematics(p, th[None, :])
    Rdot = (panel_rotation(p, th + h * thd) - panel_rotation(p, th - h * thd)) / (2 * h)
    W = Rdot @ R[0].T
    w = S[0] @ thd
    assert_allclose(W, [[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]], atol=1e-9)


def test_complex_step_derivative_matches_central_differences():
    """∂M/∂θ_k by complex step against central differences (h = 1e-5: error ~h² |M'''| ≈ 1e-8)."""
    s = _general_system()
    th = np.array([0.4, -0.8, 0.3])
    M, dM = _mass_matrix_and_derivatives(s, th)
    assert_allclose(M, mass_matrix(s, th), rtol=0, atol=1e-12 * np.abs(M).max())
    for k in range(s.n_theta):
        e = 1e-5 * np.eye(s.n_theta)[k]
        fd = (mass_matrix(s, th + e) - mass_matrix(s, th - e)) / 2e-5
        assert_allclose(dM[k], fd, rtol=0, atol=1e-7 * np.abs(M).max())


def test_angular_momentum_is_the_spin_gradient_of_the_kinetic_energy():
    """H_B = ∂T/∂ω (the identity the Euler–Poincaré equations rest on), by complex step on the
    body-by-body energy sum against the body-by-body momentum sum; exact up to rounding."""
    s = _general_system()
    rng = np.random.default_rng(3)
    th, w, thd = rng.uniform(-1, 1, s.n_theta), rng.normal(size=3), rng.normal(size=s.n_theta)
    M = mass_matrix(s, th)
    u = np.concatenate([w, thd])
    assert_allclose(0.5 * u @ M @ u, kinetic_energy(s, th, w, thd), rtol=1e-13)
    assert_allclose((M @ u)[:3], angular_momentum_B(s, th, w, thd), rtol=1e-12)


def test_dcm_of_a_rotation_about_z():
    """q_BN = (cos φ/2, 0, 0, sin φ/2): B is N turned by φ about z, so dcm_BN maps N's x axis to
    (cos φ, −sin φ, 0) in B components."""
    phi = 0.7
    C = dcm_BN([np.cos(phi / 2), 0.0, 0.0, np.sin(phi / 2)])
    assert_allclose(C @ [1.0, 0.0, 0.0], [np.cos(phi), -np.sin(phi), 0.0], atol=1e-15)


@pytest.mark.parametrize("which", ["issue", "cardan", "general"])
def test_compiled_right_hand_side_equals_the_numpy_one(which):
    """simulate integrates the numba twin of rhs by default: both give the same ẏ (to rounding)
    at random states, for one revolute panel, one Cardan panel and the general two-panel system."""
    s = {"issue": issue_case(), "cardan": issue_case(axes=("y", "z")), "general": _general_system()}[which]
    rng = np.random.default_rng(5)
    for _ in range(5):
        n = s.n_theta
        y = np.concatenate([rng.normal(size=4), 0.3 * rng.normal(size=3), rng.uniform(-1.5, 1.5, n),
                            0.3 * rng.normal(size=n), [0.0]])
        a = rhs(0.0, y, s)
        assert_allclose(rhs_compiled(0.0, y, s), a, rtol=0, atol=1e-12 * np.abs(a).max())


def test_compiled_and_numpy_runs_agree():
    """The two right-hand sides give the same run (the DOP853 steps see the same ẏ up to rounding,
    which chaotic growth over 100 s does not lift above 1e-9 of the rates)."""
    s = issue_case(k=0.5, c=0.5, axes=("y", "z"))
    t = np.linspace(0.0, 100.0, 51)
    a, b = (simulate(s, t, 0.2 * TUMBLE, rtol=1e-10, atol=1e-13, compiled=cmp) for cmp in (True, False))
    assert_allclose(a.omega_BN_B, b.omega_BN_B, rtol=0, atol=1e-9 * 0.2)
    assert_allclose(a.E, b.E, rtol=1e-9)


# --- invariants --------------------------------------------------------------------------------


@pytest.fixture(scope="module", params=[("y",), ("y", "z")], ids=["revolute", "cardan"])
def conservative_run(request):
    return _issue_run(request.param, c=0.0)


def test_conservative_run_reaches_large_hinge_angles(conservative_run):
    """Precondition of the invariant tests: the hinge is deep in the nonlinear range (tens of degrees)."""
    assert conservative_run.ok, conservative_run.message
    assert np.degrees(np.abs(conservative_run.theta).max()) > 10.0


def test_conservative_run_conserves_energy(conservative_run):
    """c = 0: E = T + V is constant to 2 · n_steps · rtol."""
    r = conservative_run
    assert np.max(np.abs(r.E - r.E[0])) / r.E[0] <= _bound(r)


def test_conservative_run_conserves_angular_momentum(conservative_run):
    """No external torque: H_N about the system CoM is constant to 2 · n_steps · rtol."""
    assert conservative_run.momentum_drift() <= _bound(conservative_run)


@pytest.fixture(scope="module", params=[("y",), ("y", "z")], ids=["revolute", "cardan"])
def damped_run(request):
    return _issue_run(request.param, c=2.0)


def test_damped_run_dissipates(damped_run):
    """Precondition: the damper removes a sizeable share of the energy (≥ 2 %, 1e5 × the bound)."""
    assert damped_run.ok, damped_run.message
    assert damped_run.E_visc[-1] > 0.02 * damped_run.E[0]


def test_damped_run_energy_ledger_closes(damped_run):
    """c > 0: E(0) − E(t) = E_visc(t) = ∫ Σ c θ̇² dt to 2 · n_steps · rtol (of E(0))."""
    assert damped_run.ledger_error() <= _bound(damped_run)


def test_damped_run_conserves_angular_momentum(damped_run):
    """Internal damping cannot change H_N: constant to 2 · n_steps · rtol."""
    assert damped_run.momentum_drift() <= _bound(damped_run)


def test_damped_run_energy_never_increases(damped_run):
    """Ė = −Σ c θ̇² ≤ 0: no output step gains more than the integration bound."""
    assert np.max(np.diff(damped_run.E)) <= _bound(damped_run) * damped_run.E[0]


def test_dynamic_inertia_stays_within_the_principal_range(damped_run):
    """|H|²/2T ≤ I_max(θ) of the system frozen at the current angles, at every instant: at fixed H
    the relative motion only adds kinetic energy, T ≥ ½ Hᵀ I(θ)⁻¹ H ≥ |H|²/2I_max(θ)."""
    s = issue_case(k=0.5, c=2.0, axes=("y", "z") if damped_run.theta.shape[1] == 2 else ("y",))
    I_max = np.array([np.linalg.eigvalsh(composite_inertia(s, th))[-1] for th in damped_run.theta])
    assert np.all(damped_run.I_dyn <= I_max * (1 + _bound(damped_run)))


def test_damped_tumble_relaxes_to_major_axis_spin():
    """c > 0, 8000 s (~8 e-folding times of the relaxation, t90 ≈ 1000 s): the tumbling hub +
    panel ends in spin about the major axis of the system at θ = 0 (where that spin does not load
    the hinge): E → |H|²/2I_max and I_dyn → I_max. The residual energy above the floor decays
    exponentially (≈ 1e-8 of E(0) − E_min at the end, measured), bound 1e-6; E never goes below
    the floor by more than the integration bound (the failure the issue found in the linear hinge)."""
    s = issue_case(k=0.5, c=2.0)
    run = simulate(s, np.linspace(0.0, 8000.0, 801), 0.2 * TUMBLE, rtol=1e-9, atol=1e-12)
    assert run.ok, run.message
    E_min = rigid_minimum_energy(s, run.H_N[0])
    I_max = np.linalg.eigvalsh(composite_inertia(s, [0.0]))[-1]
    assert (run.E[-1] - E_min) / (run.E[0] - E_min) <= 1e-6
    assert_allclose(run.I_dyn[-1], I_max, rtol=1e-6)
    assert np.min(run.E - E_min) >= -_bound(run) * run.E[0]


# --- linearised frequencies --------------------------------------------------------------------


@pytest.mark.parametrize("axis", ["y", "z"])
def test_free_free_hinge_frequency_matches_the_two_body_value(axis):
    """Non-spinning hub + panel, hinge along a principal axis, CoMs on the x axis through the hinge:
    the motion is planar. With φ_h, φ_p the two bodies' rotations (φ_p − φ_h = θ), d_h the hub CoM
    to hinge and d_p the hinge to panel CoM distances, the hinge point joins the bodies and the CoM
    is fixed, so the relative translation is d_h φ_h + d_p φ_p and with μ = m_h m_p/(m_h + m_p)

        T = ½ μ (d_h φ̇_h + d_p φ̇_p)² + ½ J_h φ̇_h² + ½ J_p φ̇_p²,  V = ½ k (φ_p − φ_h)².

    det(K − ω² A) = 0 gives ω² = k (A11 + A22 + 2 A12)/det A =
    k [J_h + J_p + μ (d_h + d_p)²] / [J_h J_p + μ (J_h d_p² + J_p d_h²)]
    (→ k/(J_p + m_p d_p²) for an infinite hub). Amplitude 1e-3 rad: the nonlinear shift is ~θ² =
    1e-6, the crossing fit ~1e-9, hence rtol 1e-5. hinge_frequencies (the Schur complement of the
    mass matrix at rest) is the same linearisation: equal to rounding."""
    k = 0.8
    s = issue_case(k=k, c=0.0, axes=(axis,))
    i = "xyz".index(axis)
    m_h, m_p = s.hub_mass, s.panels[0].mass
    J_h, J_p = s.hub_inertia[i, i], s.panels[0].inertia[i, i]
    d_h, d_p = 0.5, 1.0  # issue_case: hinge on the hub's +x face at 0.5 m, panel CoM 1.0 m further
    mu = m_h * m_p / (m_h + m_p)
    w2 = k * (J_h + J_p + mu * (d_h + d_p) ** 2) / (J_h * J_p + mu * (J_h * d_p**2 + J_p * d_h**2))
    period = 2 * np.pi / np.sqrt(w2)
    run = simulate(s, np.linspace(0.0, 4.2 * period, 200), np.zeros(3), theta0=[1e-3], rtol=1e-12, atol=1e-16)
    assert run.ok, run.message
    assert_allclose(_measured_frequency(run), np.sqrt(w2), rtol=1e-5)
    assert_allclose(hinge_frequencies(s), [np.sqrt(w2)], rtol=1e-12)  # the linearisation, exact


def _umbrella(k, hub_mass=500.0, hub_size=(1.0, 1.2, 0.8), m_p=50.0, size=(2.0, 1.0, 0.02)):
    """Hub with two panels at ±x, flap axes −y (at +x) and +y (at −x): equal positive angles lift
    both panel tips to +z (a mode symmetric under the half-turn about z)."""
    x_h = hub_size[0] / 2
    J_p = box_inertia(m_p, *size)
    right = Panel(m_p, J_p, (x_h + size[0] / 2, 0, 0), (x_h, 0, 0), ["-y"], k=k, c=0.0)
    left = Panel(m_p, J_p, (-x_h - size[0] / 2, 0, 0), (-x_h, 0, 0), ["y"], k=k, c=0.0)
    return HingedSystem(hub_mass, box_inertia(hub_mass, *hub_size), np.zeros(3), (right, left))


@pytest.mark.parametrize("spin", [0.05, 0.3])
def test_spin_about_the_panel_normal_stiffens_the_flap(spin):
    """Two panels at ±x on flap hinges (axes ∓y), the system spinning at Ω about z (the panel
    normal, the composite major axis: 368 > 327 > 95 kg m²). The symmetric flap (θ_1 = θ_2 = θ) is
    invariant under the half-turn about z, so it decouples from the hub's tilts and the
    antisymmetric flap; the hub only translates along z and Ω changes at O(θ²). Per panel, with d_h
    the hinge radius and d_p the hinge to panel CoM distance, the centrifugal potential −½ Ω² I_zz(θ)
    with I_zz ∋ m_p (d_h + d_p cos θ)² + J_xx sin²θ + J_zz cos²θ adds the stiffness
    Ω² [m_p d_p (d_h + d_p) + J_zz − J_xx]; the kinetic energy of the mode is
    ½ (μ₂ d_p² + 2 J_yy) θ̇² with μ₂ = 2 m_p m_h/(m_h + 2 m_p) (hub against both panels along z). So

        ω² = 2 [k + Ω² (m_p d_p (d_h + d_p) + J_zz − J_xx)] / (μ₂ d_p² + 2 J_yy),

    the k + J(ω_z² − ω_x²)-type stiffening a linearised hinge mode misses (it softens instead).
    Ω = 0.3 rad/s is 3× the non-spinning flap frequency. Amplitude 1e-3 rad: rtol 1e-5 as above."""
    k = 0.5
    s = _umbrella(k)
    p = s.panels[0]
    m_h, m_p = s.hub_mass, p.mass
    d_h, d_p = 0.5, 1.0
    Jxx, Jyy, Jzz = np.diag(p.inertia)
    mu2 = 2 * m_p * m_h / (m_h + 2 * m_p)
    w2 = 2 * (k + spin**2 * (m_p * d_p * (d_h + d_p) + Jzz - Jxx)) / (mu2 * d_p**2 + 2 * Jyy)
    w2_still = 2 * k / (mu2 * d_p**2 + 2 * Jyy)
    period = 2 * np.pi / np.sqrt(w2)
    run = simulate(s, np.linspace(0.0, 4.2 * period, 200), [0.0, 0.0, spin], theta0=[1e-3, 1e-3],
                   rtol=1e-12, atol=1e-16)
    assert run.ok, run.message
    assert w2 > 1.2 * w2_still  # the spin term is a large part of the stiffness being checked
    assert_allclose(_measured_frequency(run, 0), np.sqrt(w2), rtol=1e-5)
    assert_allclose(run.theta[:, 1], run.theta[:, 0], atol=1e-9)  # the mode stays symmetric


def test_spin_stiffens_a_single_flapping_panel_on_a_massive_hub():
    """The issue's layout (one panel, flap axis +y) on a hub 1e6 times heavier, spinning at
    Ω = 0.3 rad/s about z (3× the flap frequency at rest): the hub hardly moves, and the flap obeys
    the fixed-base form of the expression above,
    ω² = [k + Ω² (m_p d_p (d_h + d_p) + J_zz − J_xx)] / (J_yy + m_p d_p²). The hub's reaction is
    O(m_p/m_h, J_p/J_h) = 1e-6 and the amplitude term ~θ² = 1e-6: rtol 1e-5."""
    k, spin = 0.5, 0.3
    s = issue_case(k=k, c=0.0, hub_mass=5e8)
    p = s.panels[0]
    Jxx, Jyy, Jzz = np.diag(p.inertia)
    d_h, d_p = 0.5, 1.0
    w2 = (k + spin**2 * (p.mass * d_p * (d_h + d_p) + Jzz - Jxx)) / (Jyy + p.mass * d_p**2)
    period = 2 * np.pi / np.sqrt(w2)
    run = simulate(s, np.linspace(0.0, 4.2 * period, 200), [0.0, 0.0, spin], theta0=[1e-3], rtol=1e-12, atol=1e-16)
    assert run.ok, run.message
    assert_allclose(_measured_frequency(run), np.sqrt(w2), rtol=1e-5)


# --- rigid limit -------------------------------------------------------------------------------


def _rigid_omega(I, w0, t):
    """Euler's equations I ω̇ = (I ω) × ω for the frozen system (scipy DOP853, rtol 1e-12)."""
    sol = solve_ivp(lambda _, w: np.linalg.solve(I, np.cross(I @ w, w)), (t[0], t[-1]), w0, method="DOP853",
                    t_eval=t, rtol=1e-12, atol=1e-15)
    return sol.y.T


def _issue_composite_inertia():
    """Hub + panel of issue_case at zero angles about the system CoM, written out by hand: both
    CoMs on the x axis 1.5 m apart, so the parallel-axis terms are μ (1.5)² on y and z."""
    m_h, m_p = 500.0, 50.0
    J_h = m_h / 12 * np.array([1.2**2 + 0.8**2, 1.0**2 + 0.8**2, 1.0**2 + 1.2**2])
    J_p = m_p / 12 * np.array([1.0**2 + 0.02**2, 2.0**2 + 0.02**2, 2.0**2 + 1.0**2])
    mu = m_h * m_p / (m_h + m_p)
    return np.diag(J_h + J_p + mu * 1.5**2 * np.array([0.0, 1.0, 1.0]))


@pytest.fixture(scope="module")
def stiff_runs():
    """Rigid body of the combined inertia and the Cardan issue case at k = 250 and 1000 N m/rad
    (free-free hinge frequencies 2.8–6.5 rad/s: 30–65× the 0.1 rad/s tumble), 40 s."""
    I = _issue_composite_inertia()
    t = np.linspace(0.0, 40.0, 201)
    w0 = 0.1 * TUMBLE
    runs = [simulate(issue_case(k=k, c=0.0, axes=("y", "z")), t, w0, rtol=1e-9, atol=1e-13) for k in (250.0, 1000.0)]
    assert all(r.ok for r in runs)
    return I, _rigid_omega(I, w0, t), runs


def test_hand_written_composite_inertia_matches_the_reference():
    """Precondition of the rigid-limit tests: the rigid body is the hub + panel frozen at θ = 0."""
    assert_allclose(composite_inertia(issue_case(), [0.0]), _issue_composite_inertia(), rtol=1e-13)


def test_stiff_hinges_follow_the_rigid_body_attitude(stiff_runs):
    """k → ∞: the angular momentum seen from the hub, H_B(t) = dcm_BN H_N (the hub's attitude
    relative to the fixed H_N), tends to the rigid body's I ω(t). The hinge deflects by
    θ_s ≈ (inertial load)/k, which offsets the hub's attitude by ~θ_s J_hinge/I: O(1/k), so
    quadrupling k must divide the gap by ≈ 4 (≥ 3: the O(1/k²) rest at k = 250). At k = 1000 the
    load ≤ m_p d_p (d_h + d_p) |ω|² ≈ 0.75 N m gives θ_s ≤ 7.5e-4 rad and an offset ≤ 7.5e-4 · 67/400
    ≈ 1.3e-4 of |H| (67 kg m² the panel about its hinge, 400 the system): bound 2e-4."""
    I, w_rigid, runs = stiff_runs
    H_rigid = w_rigid @ I
    gaps = [np.max(np.linalg.norm(r.H_B - H_rigid, axis=1)) / np.linalg.norm(H_rigid[0]) for r in runs]
    assert gaps[0] / gaps[1] >= 3.0
    assert gaps[1] <= 2e-4


def test_stiff_hinges_follow_the_rigid_body_rates(stiff_runs):
    """The hub's ω(t) tends to the rigid body's too, but more slowly: the hinge rings at
    ω_h = √(k/J) with amplitude θ_s ∝ 1/k, so its rate θ_s ω_h, shared with the hub in the ratio
    J_hinge/I, is O(1/√k): quadrupling k halves the gap (1.6–2.5 allows the ringing phase). At
    k = 1000 (upper estimate with the larger hinge frequency): 7.5e-4 · 6.5 rad/s · 67/400 ≈ 8e-4
    rad/s, 8e-3 of |ω|."""
    _, w_rigid, runs = stiff_runs
    gaps = [np.max(np.linalg.norm(r.omega_BN_B - w_rigid, axis=1)) / np.linalg.norm(w_rigid[0]) for r in runs]
    assert 1.6 <= gaps[0] / gaps[1] <= 2.5
    assert gaps[1] <= 8e-3


# --- convergence -------------------------------------------------------------------------------


def test_halving_rtol_changes_the_outputs_by_less_than_the_error_bound():
    """The damped Cardan case at rtol 1e-9 and 5e-10: angles, rates and energy change by less
    than the global-error bound 2 · n_steps · rtol (in units of their range), and the run at
    5e-10 is closer to an rtol-1e-12 run than the run at 1e-9 (the error shrinks with rtol)."""
    s = issue_case(k=0.5, c=0.5, axes=("y", "z"))
    t = np.linspace(0.0, 200.0, 201)
    runs = [simulate(s, t, 0.2 * TUMBLE, rtol=r, atol=1e-3 * r) for r in (1e-9, 5e-10, 1e-12)]

    def gap(a, b):
        return max(np.max(np.abs(a.theta - b.theta)) / np.ptp(b.theta),
                   np.max(np.abs(a.omega_BN_B - b.omega_BN_B)) / np.max(np.abs(b.omega_BN_B)),
                   np.max(np.abs(a.E - b.E)) / b.E[0])

    assert gap(runs[0], runs[1]) <= _bound(runs[0])
    assert gap(runs[1], runs[2]) < gap(runs[0], runs[2])


# --- input checks ------------------------------------------------------------------------------


def test_parallel_cardan_axes_are_refused():
    with pytest.raises(ValueError, match="parallel"):
        Panel(1.0, [1.0, 1.0, 1.0], (1, 0, 0), (0, 0, 0), ["y", "-y"], k=1.0, c=0.0)


def test_negative_stiffness_is_refused():
    with pytest.raises(ValueError, match=r"Panel\.k"):
        Panel(1.0, [1.0, 1.0, 1.0], (1, 0, 0), (0, 0, 0), ["y"], k=-1.0, c=0.0)


def test_wrong_number_of_initial_angles_is_refused():
    with pytest.raises(ValueError, match="theta0"):
        simulate(issue_case(), [0.0, 1.0], [0.0, 0.0, 0.1], theta0=[0.1, 0.2])


# --- helpers for the comparisons ---------------------------------------------------------------


def test_body_states_carry_the_momenta_of_the_run():
    """The bodies' states (used to start a compared model) have Σ m v = 0 and give H_B and T
    back body by body: Σ m r × v + R J Rᵀ ω and Σ ½ m v² + ½ ωᵀ R J Rᵀ ω (exact up to rounding)."""
    s = _general_system()
    rng = np.random.default_rng(4)
    th, w, thd = rng.uniform(-1, 1, s.n_theta), rng.normal(size=3), rng.normal(size=s.n_theta)
    bodies = body_states(s, th, w, thd)
    masses = [s.hub_mass] + [p.mass for p in s.panels]
    J = [s.hub_inertia] + [p.inertia for p in s.panels]
    P = sum(m * b.v for m, b in zip(masses, bodies))
    H = sum(m * np.cross(b.r, b.v) + b.R @ Ji @ b.R.T @ b.omega for m, b, Ji in zip(masses, bodies, J))
    T = sum(0.5 * m * b.v @ b.v + 0.5 * b.omega @ b.R @ Ji @ b.R.T @ b.omega for m, b, Ji in zip(masses, bodies, J))
    assert np.linalg.norm(P) <= 1e-13 * sum(m * np.linalg.norm(b.v) for m, b in zip(masses, bodies))
    assert_allclose(H, angular_momentum_B(s, th, w, thd), rtol=1e-12)
    assert_allclose(T, kinetic_energy(s, th, w, thd), rtol=1e-12)


def test_relaxation_time_is_where_the_dissipation_reaches_the_fraction(damped_run):
    """relaxation_time returns the time, between output samples, at which the dense E_visc equals
    fraction · (E(0) − E_end) (Brent to 1e-9 s: E_visc changes by < 1e-9 relative over that)."""
    E_end = damped_run.E[0] - 1.6 * damped_run.E_visc[-1]  # 50 % is reached inside the run, 90 % not
    t50 = relaxation_time(damped_run, 0.5, E_end)
    assert damped_run.t[0] < t50 < damped_run.t[-1]
    assert_allclose(damped_run.dense(t50)[-1], 0.5 * (damped_run.E[0] - E_end), rtol=1e-9)
    assert np.isnan(relaxation_time(damped_run, 0.9, E_end))  # 90 % lies beyond the run


def test_unknown_axis_name_is_refused():
    with pytest.raises(ValueError, match="Panel.axes entry 'w'"):
        Panel(1.0, [1.0, 1.0, 1.0], (1, 0, 0), (0, 0, 0), ["w"], k=1.0, c=0.0)


def test_reference_shares_no_code_with_spinevo():
    """Independence is the reference's point: its module imports numpy, scipy and numba only."""
    import ast
    from pathlib import Path

    import hinged_reference

    tree = ast.parse(Path(hinged_reference.__file__).read_text(encoding="utf-8"))
    roots = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    roots |= {n.module.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
    assert roots <= {"__future__", "dataclasses", "functools", "numba", "numpy", "scipy"}, roots


@pytest.mark.parametrize("name", ["fast_spin", "slow_spin"])
def test_comparison_cases_are_in_their_regimes(name):
    """The named cases are what they say. The spin is faster (fast_spin) or slower (slow_spin) than
    every free–free hinge frequency, with the largest body rate ≥ 1.5× or ≤ 0.5× of it. The hinges
    reach tens of degrees (≥ 15°) within the first 600 s."""
    case = comparison_cases()[name]
    ratio = np.abs(case.omega0_B).max() / hinge_frequencies(case.system).max()
    assert (ratio >= 1.5) if name == "fast_spin" else (ratio <= 0.5)
    run = simulate(case.system, np.linspace(0.0, 600.0, 601), case.omega0_B, theta0=case.theta0,
                   rtol=1e-9, atol=1e-12)
    assert run.ok, run.message
    assert np.degrees(np.abs(run.theta).max()) >= 15.0


@pytest.mark.slow
@pytest.mark.parametrize("name", ["fast_spin", "slow_spin"])
def test_comparison_cases_relax_90_percent_within_their_horizon(name):
    """Each case's horizon contains its t90 (relative to E_end = |H|²/2I_max), so a comparison can
    measure both relaxation times; and t50/t90 move by < 1e-6 relative from rtol 1e-9 to 1e-11."""
    case = comparison_cases()[name]
    t = np.linspace(0.0, case.t_end, 801)
    times = []
    for rtol in (1e-9, 1e-11):
        run = simulate(case.system, t, case.omega0_B, theta0=case.theta0, rtol=rtol, atol=1e-3 * rtol)
        assert run.ok, run.message
        E_end = rigid_minimum_energy(case.system, run.H_N[0])
        times.append([relaxation_time(run, f, E_end) for f in (0.5, 0.9)])
    assert np.all(np.isfinite(times))
    assert_allclose(times[0], times[1], rtol=1e-6)

"""Seed pipeline: integrator against independent references, energy ledger, FFT, energy laws."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from spinevo.errors import ParameterError
from spinevo.hysteresis.boucwen import BoucWen
from spinevo.hysteresis.n1 import increment_n1
from spinevo.seed.fem_dynamics import (
    HystereticFEM,
    bouc_wen_increment_n1,
    eq17_jacobian,
    eq17_rhs,
    integrate,
    mass_proportional_damping,
)
from spinevo.seed.pipeline import (
    analyse_case,
    fem_setup,
    fit_sinusoids,
    k_system,
    peak_frequencies,
    run_fem,
    run_sdof,
    spectrum,
)

PERIODS = (600.0, 1800.0, 3600.0)
BETAS = (1.0, 10.0)
FAST = dict(n_periods=2.0, steps_per_period=100, sdof_cycles=2, sdof_steps=100)


@pytest.fixture(scope="module")
def setups():
    return {name: fem_setup(name) for name in ("asymmetric", "symmetric")}


@pytest.fixture(scope="module")
def grid(setups):
    """Reduced seed grid: 2 models x 3 spin periods x 2 betas (~1 s per case)."""
    return {(m, P, b): analyse_case(setups[m], P, b, **FAST)
            for m in setups for P in PERIODS for b in BETAS}


# ------------------------------------------------------------------ Bouc-Wen increment
@pytest.mark.parametrize("beta", [1.0, 5.0, 10.0, 20.0])
def test_vectorised_increment_matches_hysteresis_module(beta):
    """The integrator's vectorised exact n = 1 increment equals spinevo.hysteresis.boucwen.increment_n1
    (written independently) over loading, unloading and zero-crossing steps."""
    rng = np.random.default_rng(int(beta))
    z0 = rng.uniform(-0.99, 0.99, 400)
    du = rng.normal(scale=0.5, size=400)
    ours, _ = bouc_wen_increment_n1(z0, du, 1.0, beta, 1.0 - beta)
    ref = np.array([increment_n1(a, b, 1.0, beta, 1.0 - beta, 1.0) for a, b in zip(z0, du)])
    # both closed forms; differences are round-off of exp/log1p near the crossing
    assert_allclose(ours, ref, rtol=0, atol=1e-12)


def test_increment_derivative_is_the_rate_law():
    """d z1 / d du returned by the increment equals a central difference of z1(du)."""
    z0 = np.array([0.3, -0.4, 0.0, 0.8])
    du = np.array([0.2, 0.1, -0.3, -1.5])
    _, dz = bouc_wen_increment_n1(z0, du, 1.0, 10.0, -9.0)
    e = 1e-7
    zp, _ = bouc_wen_increment_n1(z0, du + e, 1.0, 10.0, -9.0)
    zm, _ = bouc_wen_increment_n1(z0, du - e, 1.0, 10.0, -9.0)
    # central difference truncation ~ e^2 |z'''| ~ 1e-12, round-off ~ eps/e ~ 1e-9
    assert_allclose((zp - zm) / (2 * e), dz, rtol=0, atol=1e-7)


# ------------------------------------------------------------------ integrator vs references
def _chain(n=3, uy=2e-3):
    """A fixed-free spring-mass chain with strong hysteresis (amplitude ~ u_y)."""
    k = 50.0
    K = np.diag(np.full(n, 2 * k)) - np.diag(np.full(n - 1, k), 1) - np.diag(np.full(n - 1, k), -1)
    K[-1, -1] = k
    M = np.diag(np.full(n, 0.5))
    return HystereticFEM(M=M, C=mass_proportional_damping(M, 0.1), K=K, a=0.5, A=1.0, beta=10.0,
                         gamma=-9.0, u_y=uy)


T_END = 10.0


def _chain_run(sysm, h, t_end=T_END):
    nt = int(round(t_end / h)) + 1
    t = np.arange(nt) * h
    basis = np.zeros((1, sysm.n_dof))
    basis[0, -1] = 1.0
    coeffs = (0.2 * np.sin(2 * np.pi * 0.1 * t))[:, None]
    return integrate(sysm, basis, coeffs, h, observe=np.eye(sysm.n_dof))


def _chain_reference(sysm, t_end=T_END):
    load_vec = np.zeros(sysm.n_dof)
    load_vec[-1] = 1.0
    sol = solve_ivp(eq17_rhs, (0, t_end), np.zeros(3 * sysm.n_dof), method="Radau", rtol=1e-10,
                    atol=1e-13, args=(np.linalg.inv(sysm.M), sysm.C, sysm.K, sysm.a, sysm.A, sysm.beta,
                                      sysm.gamma, sysm.u_y, lambda t: load_vec * 0.2 * np.sin(2 * np.pi * 0.1 * t)))
    return sol.y[: sysm.n_dof, -1]


@pytest.fixture(scope="module")
def chain_reference():
    return _chain_reference(_chain())


@pytest.mark.slow
def test_trapezoidal_converges_to_radau_reference_at_second_order(chain_reference):
    """Independent method: solve_ivp Radau on the plain eq. 17 RHS (tight tolerance). The trapezoidal
    + exact-increment scheme's error at t_end falls by ~4x per halving of h (second order)."""
    sysm = _chain()
    ref = chain_reference
    errs = [np.max(np.abs(_chain_run(sysm, h).obs_disp[-1] - ref)) for h in (0.02, 0.01, 0.005)]
    order = np.log2(errs[0] / errs[1]), np.log2(errs[1] / errs[2])
    # second order expected; velocity reversals (non-smooth rate law) may cost a little
    assert min(order) > 1.7, f"observed orders {order}, errors {errs}"


def test_trapezoidal_matches_radau_reference(chain_reference):
    """At h = 0.005 s (2000 steps per forcing period; chain modes up to 3 Hz) the end state
    agrees with the Radau reference to 1e-4 of the response amplitude."""
    sysm = _chain()
    ref = chain_reference
    run = _chain_run(sysm, 0.005)
    amp = np.max(np.abs(run.obs_disp))
    # O(h^2 omega^2/12) phase error of the fastest (3-Hz) mode over 10 s is ~1e-5 of the amplitude
    assert_allclose(run.obs_disp[-1], ref, rtol=0, atol=1e-4 * amp)


# ------------------------------------------------------------------ energy ledger
def _relative_ledger(traj):
    scale = max(np.max(np.abs(traj.elastic)), np.max(np.abs(traj.kinetic)), np.max(np.abs(traj.work)))
    return np.max(np.abs(traj.ledger_residual())) / scale



def test_eq17_jacobian_matches_central_differences():
    """The analytic Jacobian of eq. 17 (used by the stiff benchmark baselines) equals central
    differences of eq17_rhs at a strongly hysteretic state away from the kinks v = 0, z = 0."""
    sysm = _chain()
    n = sysm.n_dof
    rng = np.random.default_rng(7)
    sign = rng.choice([-1.0, 1.0], size=(2, n))
    y = np.concatenate([rng.normal(scale=1e-3, size=n), sign[0] * rng.uniform(1e-2, 2e-2, n),
                        sign[1] * rng.uniform(0.2, 0.8, n) * sysm.u_y])
    args = (np.linalg.inv(sysm.M), sysm.C, sysm.K, sysm.a, sysm.A, sysm.beta, sysm.gamma, sysm.u_y,
            lambda t: np.full(n, 0.1))
    J = eq17_jacobian(0.0, y, *args)
    step = 1e-6 * np.abs(y)  # far smaller than each component's distance to its kink
    fd = np.column_stack([(eq17_rhs(0.0, y + e, *args) - eq17_rhs(0.0, y - e, *args)) / (2 * e[i])
                          for i, e in enumerate(np.diag(step))])
    # the RHS is linear in each coordinate on its side of the kinks, so only the round-off of the
    # differences remains: ~eps |f| / step ~ 1e-10 of the largest entry (a wrong term is ~1e-1)
    assert_allclose(J, fd, rtol=0, atol=1e-8 * np.max(np.abs(J)))


def test_ledger_closes_for_strong_hysteresis():
    """Work of f = dT + dV_el + viscous + hysteretic, when hysteresis is a large share of it.
    Tolerance 1e-9: the identity is exact for the scheme; Newton stops at 1e-11 relative."""
    traj = _chain_run(_chain(), 0.01)
    assert traj.hysteretic[-1] > 0.1 * traj.work[-1]  # precondition: hysteresis matters
    assert _relative_ledger(traj) < 1e-9


def test_ledger_closes_for_the_seed_fem(setups):
    """The same identity for the asymmetric FEM at 2 pi/600, beta = 10, u_y = 1. Tolerance 1e-8 of
    the largest energy term: round-off of r K r with cond(K) ~ 1e8 at displacements ~1e-9 m."""
    run = run_fem(setups["asymmetric"], 600.0, beta=10.0, n_periods=0.5, steps_per_period=100)
    assert _relative_ledger(run.trajectory) < 1e-8


def test_ledger_closes_for_the_seed_fem_with_small_yield_scale(setups):
    """FEM + Bouc-Wen with u_y = 1e-10 m (loops saturate, hysteresis dominates): ledger closes."""
    run = run_fem(setups["asymmetric"], 600.0, beta=10.0, n_periods=0.25, steps_per_period=100, u_y=1e-10)
    tr = run.trajectory
    assert tr.hysteretic[-1] > 0.5 * tr.viscous[-1]  # precondition: hysteresis is not negligible
    assert _relative_ledger(tr) < 1e-8  # as above


def test_free_structure_all_node_restoring_force_vanishes(setups):
    """1^T K = 0 for a free structure: the all-node sum of restoring forces is round-off
    (the reason the totals of eqs. 8-9 are taken over a panel)."""
    run = run_fem(setups["asymmetric"], 600.0, beta=10.0, n_periods=0.2, steps_per_period=100)
    assert np.max(np.abs(run.all_force)) < 1e-9 * np.max(np.abs(run.panel_force))  # round-off of K r


# ------------------------------------------------------------------ FFT, fit, K_system
def test_fft_dominant_peak_at_spin_frequency_asymmetric_600(grid):
    """Asymmetric model at 2 pi/600: the FFT of the total restoring force peaks at 1/600 Hz."""
    c = grid["asymmetric", 600.0, 10.0]
    # a 2-period record: peak interpolation within a few per cent of the bin spacing
    assert_allclose(c.peaks_hz[0], 1 / 600.0, rtol=0.02)


def test_spectrum_and_fit_recover_a_known_signal():
    """A synthetic two-tone record: FFT peaks and fitted amplitudes match the construction."""
    t = np.arange(0, 1800.0, 1.5)
    x = 3.0 + 2e-6 * np.sin(2 * np.pi * t / 600 + 0.3) + 5e-7 * np.sin(2 * np.pi * t / 60 - 1.0)
    f, _ = peak_frequencies(spectrum(t, x), n_peaks=2)
    fit = fit_sinusoids(t, x, f)
    order = np.argsort(fit.freqs)
    # exact tones: least squares recovers them to round-off once the frequencies are refined
    assert_allclose(fit.freqs[order], [1 / 600, 1 / 60], rtol=1e-6)
    assert_allclose(fit.amplitudes[order], [2e-6, 5e-7], rtol=1e-6)


def test_k_system_is_the_slope_of_a_linear_record():
    x = np.sin(np.linspace(0, 20, 500))
    assert_allclose(k_system(3.5 * x + 1.0, x), 3.5, rtol=1e-12)  # exact linear data


def test_k_system_equals_panel_stiffness_independent_of_spin(grid):
    """Quasi-static linear structure: K_system does not depend on the spin rate."""
    ks = [grid["asymmetric", P, 10.0].k_system for P in PERIODS]
    # dynamic amplification (w0/w1)^2 ~ 1e-7 and the alpha^2 terms: far below 1e-4. Numerically K_system scatters
    # with the BLAS kernel by up to 1.3e-5 (3e-7 on others; not the Newton tolerances, whose share is ~1e-8): unexplained
    assert_allclose(ks, ks[0], rtol=1e-4)


# ------------------------------------------------------------------ SDOF and energy laws
def test_sdof_cycle_energy_equals_quasi_static_loop_area(grid):
    """SDOF time simulation (eq. 10) vs the hysteresis module's exact steady loop area at the
    simulated amplitude (independent: closed-form n = 1 branch work)."""
    c = grid["asymmetric", 600.0, 10.0]
    sd = c.sdof
    n = (len(sd.t) - 1) // len(sd.energy_per_period)
    X = 0.5 * np.ptp(sd.x[-n - 1:])
    ref = BoucWen.seed(10.0, k=c.k_system).cycle_energy(X)
    # 100 steps per cycle, trapezoidal quadrature of an O(X^2) integrand: ~4e-4
    assert_allclose(sd.energy_per_cycle, ref, rtol=2e-3)


@pytest.mark.parametrize("model", ["asymmetric", "symmetric"])
@pytest.mark.parametrize("beta", BETAS)
def test_absorbed_energy_increases_with_spin_rate(grid, model, beta):
    """Consistency check, not a finding: per-cycle absorbed energy (SDOF route) rises with omega0.
    For a quasi-static linear response E ~ beta X^3 with X ~ omega0^2, so this holds by construction;
    it catches a broken pipeline (the physical law is test_energy_power_law_in_spin_rate)."""
    e = [grid[model, P, beta].energy_sdof for P in PERIODS]  # P ascending = omega0 descending
    assert e[0] > e[1] > e[2] > 0


@pytest.mark.parametrize("model", ["asymmetric", "symmetric"])
@pytest.mark.parametrize("beta", BETAS)
def test_fem_hysteretic_energy_increases_with_spin_rate(grid, model, beta):
    """Consistency check (as above) for the FEM's own per-DOF hysteresis (eq. 17), per spin period."""
    e = [grid[model, P, beta].energy_fem for P in PERIODS]
    assert e[0] > e[1] > e[2] > 0


@pytest.mark.parametrize("model", ["asymmetric", "symmetric"])
@pytest.mark.parametrize("period", PERIODS)
def test_absorbed_energy_increases_with_beta(grid, model, period):
    """Consistency check: E ~ beta X^3 at small amplitude, so it rises with beta by construction."""
    e = [grid[model, period, b].energy_sdof for b in BETAS]
    assert e[1] > e[0] > 0


@pytest.mark.parametrize("model", ["asymmetric", "symmetric"])
def test_energy_power_law_in_spin_rate(grid, model):
    """Small-amplitude theory: E ~ beta X^3 with X ~ omega0^2, so E ~ omega0^6."""
    e = np.array([grid[model, P, 10.0].energy_sdof for P in PERIODS])
    slope = np.polyfit(np.log(2 * np.pi / np.array(PERIODS)), np.log(e), 1)[0]
    # higher-order terms are O(X/u_y) ~ 1e-8
    assert_allclose(slope, 6.0, atol=0.01)


@pytest.mark.slow
@pytest.mark.parametrize("model", ["asymmetric", "symmetric"])
def test_energy_monotone_full_seed_grid(setups, model):
    """Consistency check at full seed resolution, all four betas: monotone in beta at every spin rate."""
    for P in PERIODS:
        e = [analyse_case(setups[model], P, b).energy_sdof for b in (1.0, 5.0, 10.0, 20.0)]
        assert all(np.diff(e) > 0), (P, e)


def test_bad_inputs_raise_parameter_errors(setups):
    with pytest.raises(ParameterError, match="beta"):
        run_fem(setups["asymmetric"], 600.0, beta=-1.0, n_periods=0.1)
    with pytest.raises(ParameterError, match="start"):
        run_fem(setups["asymmetric"], 600.0, start="sideways")
    with pytest.raises(ParameterError, match="k"):
        run_sdof(fit_sinusoids(np.arange(100.0), np.sin(np.arange(100.0) / 10), [1 / 62.8]), 1.0, -1.0, 10.0)


def test_start_from_rest_rings_at_the_lowest_elastic_mode(setups):
    """Independent reference: the structure's generalized eigenproblem. A start from rest (resolved,
    h = 0.01 s) makes the panel force ring at the first elastic mode (1.99 Hz asymmetric)."""
    from spinevo.seed.pipeline import Spectrum

    s = setups["asymmetric"]
    rest = run_fem(s, 600.0, a=1.0, start="rest", h=0.01, n_periods=30.0 / 600.0)
    sp = spectrum(rest.t, rest.total_force)
    hi = sp.freq > 1.0  # above the leakage of the decaying offset, below the 1.99-Hz mode
    f, _ = peak_frequencies(Spectrum(sp.freq[hi], sp.amplitude[hi]), n_peaks=1)
    # trapezoidal period elongation (w h)^2/12 ~ 1e-3 plus peak interpolation on a 30-s record
    assert_allclose(f[0], s.omega[6] / (2 * np.pi), rtol=0.01)


def test_fem_response_converged_in_step_size(setups):
    """Quasi-static response: halving the step changes the fitted oscillating panel force amplitude
    by less than 1e-4 (trapezoidal error ~ (w0 h)^2/12 ~ 3e-4 x the small dynamic part)."""
    amps = []
    for n in (100, 200):
        r = run_fem(setups["asymmetric"], 600.0, n_periods=1.0, steps_per_period=n)
        amps.append(fit_sinusoids(r.t, r.total_force, [1 / 600.0], refine=False).amplitudes[0])
    assert_allclose(amps[0], amps[1], rtol=1e-4)

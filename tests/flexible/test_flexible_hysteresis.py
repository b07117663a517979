"""Free-floating satellite with Bouc–Wen hinges: invariants, ledger, numerical-damping guard.

Structure: the seed's asymmetric model, bus rigid, panel on a soft hysteretic hinge
(k_bw = 2 N m/rad, beta = 5, gamma = -4, a = 0.5, yield angle 2e-4 rad) — a regime where the
hysteresis dissipates visibly within a few tumbling cycles. Torque-free, no gravity.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.appendage.model import reduce_satellite
from spinevo.appendage.quasistatic import body_rate_period, quasi_static_initial
from spinevo.appendage.steady import steady_spin_state
from spinevo.flexible import FlexibleSettings, run_flexible
from spinevo.hysteresis.boucwen import BoucWen
from spinevo.structure.satellite import JointLaw, seed_satellite

AXIS = np.array([0.3, 0.8, 0.5]) / np.linalg.norm([0.3, 0.8, 0.5])
W = 2 * np.pi / 20.0 * AXIS  # tumbling, body-rate period ~79 s, 1/40 of the lowest hinge frequency
BW = BoucWen.seed(5.0, k=2.0, u_y=2e-4)


@pytest.fixture(scope="module")
def hysteretic():
    return seed_satellite("asymmetric", JointLaw(k=0.0, bouc_wen=BW), n_modes=4)


@pytest.fixture(scope="module")
def rk_run(hysteretic):
    return run_flexible(reduce_satellite(hysteretic), W, t_end=40.0, settings=FlexibleSettings(solver="RK44", dt=0.0025))


def test_momentum_conserved_with_hysteresis(rk_run):
    """Internal dissipation cannot change H_N (RK44, dt = 2.5 ms)."""
    assert rk_run.momentum_drift() <= 1e-8  # issue-3 bound; measured ~1e-12


def test_dissipation_positive_and_non_decreasing(rk_run):
    assert rk_run.E_diss[-1] > 1e-4 * rk_run.energy[0]  # the hysteresis is really at work (measured 7e-4)
    assert np.all(np.diff(rk_run.E_diss) >= 0.0)


def test_ledger_closes(rk_run):
    """E(0) - E(t) - E_diss(t) stays below 1e-4 of the dissipated energy (RK44 truncation)."""
    assert rk_run.ok, rk_run.message
    assert np.max(np.abs(rk_run.ledger)) <= 1e-4 * rk_run.E_diss[-1]  # measured ~1e-6


def test_energy_never_increases(rk_run):
    """Between saves E may only fall, up to the ledger closure."""
    assert np.max(np.diff(rk_run.energy)) <= 1e-4 * rk_run.E_diss[-1]  # same bound as the ledger


def test_numerical_damping_guard(hysteretic):
    """GA production settings (rho_inf = 1, dt = 0.05 s): with the hysteresis replaced by a
    linear spring of the same initial stiffness, the energy drift over the window is below
    1 % of the hysteretic dissipation measured over the same window with it on."""
    P = body_rate_period(hysteretic, W)
    st = FlexibleSettings(solver="GA", dt=0.05, spectral_radius=1.0)
    on = run_flexible(reduce_satellite(hysteretic), W, t_end=2 * P, settings=st)
    linear = seed_satellite("asymmetric", JointLaw(k=BW.k), n_modes=4)
    off = run_flexible(reduce_satellite(linear), W, t_end=2 * P, settings=st)
    drift = np.max(np.abs(off.energy - off.energy[0]))
    assert drift < 0.01 * on.E_diss[-1]  # issue-3 guard


@pytest.fixture(scope="module")
def major_axis(hysteretic):
    """Steady deformed major-axis spin at the tumbling |omega|, and the tumbling reference (GA, dt = 0.05 s, 2 cycles)."""
    red = reduce_satellite(hysteretic)
    P = body_rate_period(hysteretic, W)
    st = FlexibleSettings(solver="GA", dt=0.05)
    w_steady, init, info = steady_spin_state(red, float(np.linalg.norm(W)))
    spin = run_flexible(red, w_steady, t_end=2 * P, settings=st, initial=init)
    tumble = run_flexible(red, W, t_end=2 * P, settings=st, initial=quasi_static_initial(red, W, transient=1))
    return spin, tumble, info, red, P, st


def test_major_axis_spin_dissipation_vanishes_to_solver_noise(major_axis):
    """Pure spin about the (deformed) major axis, started in its steady deflected state: nothing
    cycles, so E_diss stays at solver noise. Noise level from a step study (validate flexible):
    E_diss over 2 cycles 3.4e-18 J at GA dt = 0.05 s, 8.8e-18 J at 0.025 s (no convergence with
    dt: Newton-tolerance noise on u ~ 1e-14 rad), 9e-21 J with RK44 (no Newton) — i.e. ~1e-12 of
    the tumbling state's 5.5e-6 J. Bound 1e-10: 100x above that noise, ~1e8x below the residue
    of the old undeformed-axis start (8.7e-3)."""
    spin, tumble, _, _, _, _ = major_axis
    assert spin.ok, spin.message
    assert spin.E_diss[-1] < 1e-10 * tumble.E_diss[-1]


def test_steady_spin_state_is_a_converged_fixed_point(major_axis):
    """The Picard iteration converged (contraction ~ (omega / post-yield hinge frequency)^2)."""
    info = major_axis[2]
    assert info["residual"] <= 1e-14  # the requested tolerance (relative change per iteration)


def test_major_axis_spin_is_steady(major_axis):
    """The hinge angles stay at their deflection: peak-to-peak below 1e-9 of the deflection
    (measured ~3e-12: round-off of the state, not motion)."""
    spin = major_axis[0]
    u = spin.hinge_angles
    assert np.max(np.ptp(u, axis=0)) < 1e-9 * np.max(np.abs(u))


def test_spin_about_undeformed_major_axis_nutates_and_dissipates(hysteretic, major_axis):
    """What the former residue was: the deflection tilts the major axis (measured 2.5e-3 rad),
    so a spin about the *undeformed* axis from its static deflection is a small nutation (and
    that deflection, from the undeformed geometry's loads, is 1.3 % short of the steady one);
    its hinges cycle (and ratchet) and dissipate orders of magnitude above the steady state's
    noise (measured 8.7e-3 of the tumble vs ~1e-12)."""
    spin, tumble, info, red, P, st = major_axis
    assert info["tilt"] > 1e-3  # the deformed major axis is really tilted (measured 2.48e-3 rad)
    w_major = np.array([0.0, 0.0, np.linalg.norm(W)])
    naive = run_flexible(red, w_major, t_end=2 * P, settings=st,
                         initial=quasi_static_initial(red, w_major, transient=0))
    assert naive.E_diss[-1] > 1e-4 * tumble.E_diss[-1]  # measured 8.7e-3: real yielding, not noise
    assert naive.E_diss[-1] > 1e6 * spin.E_diss[-1]  # vs the steady state (measured 1.4e10)


def test_ga_ledger_converges_second_order(hysteretic):
    """Halving dt divides the GA ledger residual (relative to E_diss) by ~4: the hysteretic
    energy accounts are consistent with the solver to its own order (measured 4.0)."""
    red = reduce_satellite(hysteretic)
    init = quasi_static_initial(red, W, transient=1)
    res = []
    for dt in (0.05, 0.025):
        run = run_flexible(red, W, t_end=80.0, settings=FlexibleSettings(dt=dt), initial=init)
        res.append(np.max(np.abs(run.ledger)) / run.E_diss[-1])
    order = np.log2(res[0] / res[1])
    assert 1.6 < order < 2.4  # second order +- 0.4 (the max over a sampled oscillating residual)


@pytest.mark.slow
def test_fast_relaxation_regime_reaches_major_axis_spin():
    """Loop-closure regime (issue 4 item 5): seed asymmetric, hinge BW k = 0.5 N m/rad,
    beta = 20, u_y = 1e-2 rad, 10-s tumble: I_d = H^2/2T climbs to the major moment within
    one simulated hour (measured tau ~ 600 s), with the ledger closed. The body rate is 0.39 of
    the first mode's frequency, beyond the modal hinge's validity range (status "validity": its
    missing spin stiffening), so the run uses the finite-rotation hinge, at dt = 0.025 s (its GA
    ledger is second order: 1.6e-3 of E_diss at 0.05 s, 4.0e-4 at 0.025 s)."""
    s = seed_satellite("asymmetric", JointLaw(k=0.0, bouc_wen=BoucWen.seed(20.0, k=0.5, u_y=1e-2)), n_modes=2)
    w = 2 * np.pi / 10.0 * AXIS
    I, _ = s.principal_inertia()
    red = reduce_satellite(s)
    run = run_flexible(red, w, t_end=3600.0, settings=FlexibleSettings(dt=0.025, hinge="finite", ledger_tolerance=1e-3,
                                                                       momentum_tolerance=1e-3),
                       save_every=30.0, initial=quasi_static_initial(red, w, transient=1))
    assert run.ok, run.message
    I_d = run.dynamic_inertia
    assert I_d[0] < I[2] - 0.05 * (I[2] - I[1])  # starts as a genuine tumble
    assert I_d[-1] > I[2] * (1 - 1e-3)  # ends at major-axis spin (deformed I_max can exceed I[2])
    assert np.max(np.abs(run.ledger)) < 1e-3 * run.E_diss[-1]  # measured 4.0e-4 (modal hinge, out of its range: 4e-5)

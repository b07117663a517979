"""Free-floating satellite with Bouc–Wen hinges: invariants, ledger, numerical-damping guard.

Structure: the seed's asymmetric model, bus rigid, panel on a soft hysteretic hinge
(k_bw = 2 N m/rad, beta = 5, gamma = -4, a = 0.5, yield angle 2e-4 rad) — a regime where the
hysteresis dissipates visibly within a few tumbling cycles. Torque-free, no gravity.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.flexible import FlexibleSettings, reduce_satellite, run_flexible
from spinevo.flexible.power import body_rate_period, quasi_static_initial
from spinevo.hysteresis import BoucWen
from spinevo.structure.satellite import JointLaw, seed_satellite

AXIS = np.array([0.3, 0.8, 0.5]) / np.linalg.norm([0.3, 0.8, 0.5])
W = 2 * np.pi / 20.0 * AXIS  # tumbling, body-rate period ~79 s, 1/40 of the lowest hinge frequency
BW = BoucWen.seed(5.0, k=2.0, u_y=2e-4)


@pytest.fixture(scope="module")
def hysteretic():
    return seed_satellite("asymmetric", JointLaw(k=0.0, bouc_wen=BW), n_modes=4)


@pytest.fixture(scope="module")
def rk_run(hysteretic):
    return run_flexible(hysteretic, W, t_end=40.0, settings=FlexibleSettings(solver="RK44", dt=0.0025))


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
    on = run_flexible(hysteretic, W, t_end=2 * P, settings=st)
    linear = seed_satellite("asymmetric", JointLaw(k=BW.k), n_modes=4)
    off = run_flexible(linear, W, t_end=2 * P, settings=st)
    drift = np.max(np.abs(off.energy - off.energy[0]))
    assert drift < 0.01 * on.E_diss[-1]  # issue-3 guard


def test_major_axis_spin_dissipates_far_less_than_tumbling(hysteretic):
    """Pure spin about the major axis, started at its quasi-static deflection: the joints see a
    constant load, so dissipation is only the residue of the start (ringing at
    (omega/omega_n)^2 of the deflection and the tilt of the deformed principal axes) — below 1 %
    of the tumbling state's at the same |omega| over the same window."""
    red = reduce_satellite(hysteretic)
    P = body_rate_period(hysteretic, W)
    w_major = np.array([0.0, 0.0, np.linalg.norm(W)])
    st = FlexibleSettings(solver="GA", dt=0.05)
    spin = run_flexible(hysteretic, w_major, t_end=2 * P, settings=st, reduced=red,
                        initial=quasi_static_initial(hysteretic, w_major, transient=0, reduced=red))
    tumble = run_flexible(hysteretic, W, t_end=2 * P, settings=st, reduced=red,
                          initial=quasi_static_initial(hysteretic, W, transient=1, reduced=red))
    assert spin.E_diss[-1] < 0.01 * tumble.E_diss[-1]  # measured ratio ~3e-3

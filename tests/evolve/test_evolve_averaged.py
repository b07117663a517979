"""Averaged integrator: the cycle average itself, agreement with the full integrator on a LAM -> SAM
relaxation through the separatrix, the constant-Q omega^-3 scaling, ledger and torque seam."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.dissipation.laws import ConstantQLaw, TabulatedLaw, ViscousNutationLaw
from spinevo.evolve import ExternalTorque, SolverSettings, evolve
from spinevo.evolve.averaged import averaged_power
from spinevo.rigid.torquefree import TorqueFreeMotion

I_STD = np.array([1.0, 2.0, 3.0])
W_LAM = np.array([1.0, 0.15, 0.1])   # I_d = 1.098: LAM near the long (minor-inertia) axis
Q0 = np.array([0.9, 0.1, 0.3, 0.2])
KAPPA = 5e-4
T_END = 16000.0
LEVELS = np.array([1.5, 2.0, 2.5, 2.9])  # kg m^2: I_d levels whose crossing times are compared


@pytest.fixture(scope="module")
def pair():
    """The same LAM -> SAM relaxation (about 100 body-rate cycles long) by both integrators."""
    law = ViscousNutationLaw(KAPPA)
    full = evolve(W_LAM, Q0, I_STD, law, T_END, SolverSettings(rtol=1e-11, save_every=20.0))
    avg = evolve(W_LAM, Q0, I_STD, law, T_END, SolverSettings(method="averaged", rtol=1e-10, save_every=20.0))
    return full, avg


def _crossing_times(t, I_d, levels):
    # first save at or above each level, refined linearly
    out = []
    for lev in levels:
        i = int(np.argmax(I_d >= lev))
        assert i > 0 and I_d[i] >= lev, f"I_d never reached {lev}"
        out.append(t[i - 1] + (lev - I_d[i - 1]) * (t[i] - t[i - 1]) / (I_d[i] - I_d[i - 1]))
    return np.array(out)


# ---------------------------------------------------------------- the cycle average
@pytest.mark.parametrize("I_B", [[1.0, 2.0, 3.0], [3.0, 1.0, 2.0], [1.0, 1.0, 1.5], [0.5, 1.0, 1.0]],
                         ids=["sorted", "unsorted", "oblate", "prolate"])
@pytest.mark.parametrize("law", [ViscousNutationLaw(1.0), ConstantQLaw(10.0, 1e3, 1.0, 1.0)], ids=["viscous", "constQ"])
def test_compiled_quarter_period_average_matches_torquefree_module(I_B, law):
    """The compiled AGM/quarter-period <P_d> equals TorqueFreeMotion.cycle_average, up to 1e-12 of the separatrix."""
    I_B = np.array(I_B)
    Is = np.sort(I_B)
    I_d = np.concatenate([np.linspace(Is[0], Is[2], 7)[1:-1], [Is[1] * (1 - 1e-12), Is[1] * (1 + 1e-12)]])
    I_d = I_d[(I_d > Is[0]) & (I_d < Is[2])]
    f = lambda om: law.power(om, I_B)
    got = [averaged_power(law, 2.0, x, I_B) for x in I_d]
    ref = [TorqueFreeMotion.from_invariants(2.0, x, I_B).cycle_average(f, 64) for x in I_d]
    assert_allclose(got, ref, rtol=1e-10)  # both spectrally accurate; measured <= 3e-13


@pytest.mark.parametrize("w", [W_LAM, np.array([0.3, 1.0, 0.2])], ids=["LAM", "SAM"])
def test_cycle_average_equals_time_average_of_integrated_motion(w):
    """<omega_1^2> over one period equals the trapezoid time average of the full torque-free integration."""
    H = np.linalg.norm(I_STD * w)
    I_d = H**2 / (w @ (I_STD * w))
    motion = TorqueFreeMotion.from_invariants(H, I_d, I_STD)
    P = motion.period_omega
    t = np.linspace(0.0, P, 4001)
    tr = evolve(w, Q0, I_STD, ViscousNutationLaw(0.0), P, SolverSettings(rtol=1e-12), t_save=t)
    # trapezoid on a periodic integrand is spectrally accurate; 1e-10 covers the integration error
    assert_allclose(motion.cycle_average(lambda om: om[:, 0] ** 2),
                    np.trapezoid(tr.omega_BN_B[:, 0] ** 2, t) / P, rtol=1e-10)


# ---------------------------------------------------------------- averaged vs full
def test_averaged_matches_full_I_d_history(pair):
    """Same I_d(t) within 1% of (I_max - I_min) on the LAM -> SAM relaxation.

    The averaging error is of order eps = (cycle period / relaxation time) ~ 1e-2 here; it
    scales like eps on the LAM side but more slowly after the separatrix, where the period
    diverges and the crossing leaves a phase-dependent offset (measured: 0.0044, 0.0023, 0.0013
    kg m^2 before and 0.017, 0.0048, 0.0035 after the crossing for kappa = 1e-3, 5e-4, 2.5e-4).
    Measured max difference here 0.0048 kg m^2 = 0.24%.
    """
    full, avg = pair
    assert avg.status == "ok" and full.status == "ok"
    assert_allclose(avg.dynamic_inertia, full.dynamic_inertia, atol=0.01 * (I_STD.max() - I_STD.min()))


def test_averaged_matches_full_crossing_times(pair):
    """Times to reach I_d = 1.5, 2.0 (separatrix), 2.5, 2.9 agree within 0.5% (measured <= 0.1%)."""
    full, avg = pair
    assert_allclose(_crossing_times(avg.t, avg.dynamic_inertia, LEVELS),
                    _crossing_times(full.t, full.dynamic_inertia, LEVELS), rtol=5e-3)


def test_averaged_crosses_separatrix_without_stalling(pair):
    """I_d passes I_int continuously, the run ends at major-axis spin, and the step count stays bounded."""
    _, avg = pair
    I_d = avg.dynamic_inertia
    assert I_d[0] < 2.0 < I_d[-1]
    assert np.all(np.diff(I_d) >= -1e-12)  # monotone up to rounding
    assert np.max(np.diff(I_d)) < 0.1  # no jump across the separatrix at the 20 s cadence
    assert_allclose(I_d[-1], I_STD.max(), rtol=1e-6)  # ~30 relaxation times: exp(-30) residual
    assert avg.stats["n_rhs"] < 20000  # measured ~1700 evaluations; a stall would need orders more


def test_averaged_energy_ledger_and_floor(pair):
    """T(0) - T(t) = E_diss (1e-9 T0, 10 x rtol) and T >= H^2/(2 I_max) throughout."""
    _, avg = pair
    T = avg.kinetic_energy
    assert_allclose(T[0] - T, avg.E_diss, atol=1e-9 * T[0])
    H2 = np.sum(avg.H_N**2, axis=1)
    assert np.all(T >= H2 / (2 * I_STD.max()) * (1 - 1e-12))


def test_averaged_representative_state_is_consistent(pair):
    """The saved (omega, q) reproduce H_N: dcm_NB(q) I omega = H_N (phase-0 representative state)."""
    from spinevo.rigid.euler import angular_momentum_N

    _, avg = pair
    assert_allclose(angular_momentum_N(avg.q_BN, avg.omega_BN_B, I_STD), avg.H_N,
                    atol=1e-12 * np.linalg.norm(avg.H_N[0]))  # rounding of the construction


# ---------------------------------------------------------------- scaling laws
def test_constant_q_relaxation_time_scales_as_omega_minus_3():
    """Constant-Q law: the time to go from I_d0 to 0.99 I_max at a fixed orbit shape scales as omega^-3."""
    law = ConstantQLaw(Q=50.0, rigidity=1e9, density=2000.0, radius=3.0)
    s_rate = np.array([1.0, 2.0, 4.0])
    times = []
    for s in s_rate:
        w0 = s * np.array([0.3, 1.0, 0.2])  # SAM, same shape for every rate
        t_end = 1.2e4 / s**3  # reaches 0.99 I_max at ~5e3 / s^3
        tr = evolve(w0, Q0, I_STD, law, t_end, SolverSettings(method="averaged", rtol=1e-10), t_save=np.linspace(0, t_end, 2001))
        times.append(_crossing_times(tr.t, tr.dynamic_inertia, [0.99 * I_STD.max()])[0])
    slope = np.polyfit(np.log(s_rate), np.log(times), 1)[0]
    assert_allclose(slope, -3.0, atol=0.01)  # Burns & Safronov exponent; linear refinement on 2001 saves


# ---------------------------------------------------------------- tabulated law
def test_table_of_cycle_averages_reproduces_analytic_law():
    """A table of <P_d> of the viscous law drives the averaged integrator like the law itself (0.5% in I_d range)."""
    law = ViscousNutationLaw(KAPPA)
    H0 = np.linalg.norm(I_STD * W_LAM)
    Id = np.concatenate([np.linspace(1.0, 2.0, 41)[:-1], [2.0 - 1e-6, 2.0, 2.0 + 1e-6], np.linspace(2.0, 3.0, 41)[1:]])
    table = TabulatedLaw.from_callable(lambda H, I_d: averaged_power(law, H, I_d, I_STD),
                                       [0.5 * H0, 2 * H0], Id, I_STD)
    s = SolverSettings(method="averaged", rtol=1e-10, save_every=100.0)
    a = evolve(W_LAM, Q0, I_STD, law, T_END, s)
    b = evolve(W_LAM, Q0, I_STD, table, T_END, s)
    # piecewise-geometric interpolation of a smooth <P>(I_d) on a 0.025 grid; the log-singular
    # slope at the separatrix is the worst cell
    assert_allclose(b.dynamic_inertia, a.dynamic_inertia, atol=5e-3 * (I_STD.max() - I_STD.min()))


# ---------------------------------------------------------------- torque seam
def test_averaged_constant_inertial_torque():
    """dH_N/dt = tau_N exactly in the averaged integrator (sink on)."""
    tau_N = np.array([1e-3, -2e-3, 5e-4])
    tr = evolve(W_LAM, Q0, I_STD, ViscousNutationLaw(KAPPA), 500.0, SolverSettings(method="averaged", save_every=50.0),
                external_torque=ExternalTorque.constant_inertial(tau_N))
    assert_allclose(tr.H_N, tr.H_N[0] + tr.t[:, None] * tau_N, atol=1e-12 * np.linalg.norm(tr.H_N[0]))  # linear ODE, exact


def test_torque_along_H_spins_up_at_constant_I_d():
    """No dissipation, tau_N ∥ H_N: |H| grows and I_d stays (secular average <omega_N> = 2T H_N/|H|^2); full agrees."""
    w0 = np.array([0.3, 1.0, 0.2])
    H_N0 = np.array([0.6, 2.0, 0.6])  # with q = identity, H_N = I omega
    tau_N = 0.01 * H_N0 / np.linalg.norm(H_N0)
    ext = ExternalTorque.constant_inertial(tau_N)
    avg = evolve(w0, [1, 0, 0, 0], I_STD, ViscousNutationLaw(0.0), 200.0,
                 SolverSettings(method="averaged", save_every=50.0), external_torque=ext)
    assert_allclose(avg.dynamic_inertia, avg.dynamic_inertia[0], rtol=1e-10)  # exact for the secular model
    full = evolve(w0, [1, 0, 0, 0], I_STD, ViscousNutationLaw(0.0), 200.0, SolverSettings(save_every=50.0),
                  external_torque=ext)
    # the full motion keeps the transverse part of omega_N, which averages out only over precession cycles
    assert_allclose(full.dynamic_inertia, avg.dynamic_inertia, rtol=2e-2)


def test_full_with_table_law_matches_averaged_with_table_law():
    """A table law is constant along a torque-free orbit, so full and averaged runs agree closely.

    With no within-cycle variation of P_d only the integration errors separate them: a budget of
    1e-7 of (I_max - I_min). Across the separatrix the averaged rate is log-singular and the averaged
    run's error depends on where its steps land: 50-1500 x its rtol over OpenBLAS kernels at rtol 1e-10
    (up to 1.5e-7 kg m^2), so it runs at rtol 1e-11 (<= 8e-10); full vs averaged: ~4e-9 kg m^2.
    """
    H0 = np.linalg.norm(I_STD * W_LAM)
    Id = np.linspace(1.0, 3.0, 21)
    fn = lambda H, I_d: 2e-4 * (H / H0) ** 3 * (3.0 - I_d) * (I_d - 1.0)
    table = TabulatedLaw.from_callable(fn, [0.5 * H0, 2 * H0], Id, I_STD)
    full = evolve(W_LAM, Q0, I_STD, table, 8000.0, SolverSettings(rtol=1e-11, save_every=40.0))
    avg = evolve(W_LAM, Q0, I_STD, table, 8000.0, SolverSettings(method="averaged", rtol=1e-11, save_every=40.0))
    assert full.status == "ok"
    assert_allclose(full.dynamic_inertia, avg.dynamic_inertia, atol=1e-7 * (I_STD.max() - I_STD.min()))

"""Full integrator (compiled DOP853 + energy sink): conservation laws, the energy ledger, the
relaxation path LAM -> separatrix -> SAM -> major-axis spin, the Explorer 1 flip, the analytic
axisymmetric decay time, the external-torque seam and the method's order."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.dissipation.laws import ViscousNutationLaw
from spinevo.errors import ParameterError
from spinevo.evolve import ExternalTorque, SolverSettings, evolve
from spinevo.rigid.euler import nutation_angle, regime
from spinevo.rigid.torquefree import TorqueFreeMotion

I_STD = np.array([1.0, 2.0, 3.0])
W_LAM = np.array([1.0, 0.15, 0.1])   # LAM close to the minor axis, I_d = 1.098 kg m^2
W_SAM = np.array([0.3, 1.0, 0.2])    # SAM, I_d = 2.05 kg m^2
Q0 = np.array([0.9, 0.1, 0.3, 0.2])  # generic attitude
KAPPA = 5e-4                          # W/rad^2: relaxation over ~100 body-rate cycles
T_END = 16000.0


def _rel_HN_error(tr):
    return np.linalg.norm(tr.H_N - tr.H_N[0], axis=1).max() / np.linalg.norm(tr.H_N[0])


@pytest.fixture(scope="module", params=[(True, 1e-12), (False, 1e-13)], ids=["projected", "unprojected"])
def relaxation(request):
    """LAM -> SAM relaxation (~1000 revolutions) of the standard body with the viscous law.

    Unprojected, H_N drifts by ~0.15 rtol per revolution (measured), so that run uses rtol 1e-13
    to meet the 1e-10 budget; the projected (default) run uses rtol 1e-12.
    """
    project, rtol = request.param
    s = SolverSettings(rtol=rtol, save_every=20.0, project_invariants=project)
    return evolve(W_LAM, Q0, I_STD, ViscousNutationLaw(KAPPA), T_END, s)


# ---------------------------------------------------------------- torque-free
@pytest.mark.parametrize("w", [W_LAM, W_SAM], ids=["LAM", "SAM"])
def test_torque_free_invariants_over_100_cycles(w):
    """No dissipation, no projection, rtol 1e-12: H_N and T conserved to <= 1e-10 over 100 body-rate periods."""
    P = TorqueFreeMotion.from_state(w, I_STD).period_omega
    s = SolverSettings(rtol=1e-12, save_every=P, project_invariants=False)
    tr = evolve(w, Q0, I_STD, ViscousNutationLaw(0.0), 100 * P, s)
    assert tr.status == "ok"
    assert _rel_HN_error(tr) <= 1e-10  # issue-4 budget at rtol 1e-12 (measured ~4e-11)
    assert_allclose(tr.kinetic_energy, tr.kinetic_energy[0], rtol=1e-10)  # same budget for T


@pytest.mark.parametrize("w", [W_LAM, W_SAM], ids=["LAM", "SAM"])
def test_torque_free_matches_jacobi_solution(w):
    """Body rates follow the rigid engineer's Jacobi-elliptic solution over 20 periods."""
    tf = TorqueFreeMotion.from_state(w, I_STD)
    t = np.linspace(0.0, 20 * tf.period_omega, 101)
    tr = evolve(w, Q0, I_STD, ViscousNutationLaw(0.0), t[-1], SolverSettings(rtol=1e-12), t_save=t)
    # phase error grows ~linearly: 20 periods x ~1e-11 per period, times |omega| (rad/s)
    assert_allclose(tr.omega_BN_B, tf.omega_B(t), atol=1e-8 * np.linalg.norm(w))


def test_dop853_convergence_order_is_eight():
    """Fixed steps h, h/2, h/4 over one period: the error falls by 2^8 per halving (order 7.5-9 accepted)."""
    tf = TorqueFreeMotion.from_state(W_SAM, I_STD)
    P = tf.period_omega
    errs = []
    for n in (20, 40, 80):
        s = SolverSettings(fixed_step=P / n, project_invariants=False)
        tr = evolve(W_SAM, Q0, I_STD, ViscousNutationLaw(0.0), P, s)
        errs.append(np.abs(tr.omega_BN_B[-1] - W_SAM).max())
    order = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    # pre-asymptotic range: measured 8.4, 8.3; an order-7 or -9 slip would fall outside
    assert np.all((order > 7.5) & (order < 9.0)), order


# ---------------------------------------------------------------- with the sink
def test_sink_conserves_H_N(relaxation):
    """Sink on: H_N conserved to <= 1e-10 relative (with and without the invariant projection)."""
    assert relaxation.status == "ok"
    assert _rel_HN_error(relaxation) <= 1e-10  # issue-4 budget at rtol 1e-12


def test_projection_correction_is_small(relaxation):
    """The projection only removes the integrator's own drift: each correction <= 100 rtol."""
    assert relaxation.stats["max_projection"] <= 100 * 1e-12  # measured ~1e-13; 0 when unprojected


def test_kinetic_energy_non_increasing(relaxation):
    """T never rises by more than the noise budget 1e-12 T0 between saves (rtol 1e-12)."""
    T = relaxation.kinetic_energy
    assert np.diff(T).max() <= 1e-12 * T[0]


def test_kinetic_energy_above_major_axis_floor(relaxation):
    """T >= |H|^2/(2 I_max) at every save (minus the 1e-12 noise budget)."""
    H2 = np.sum(relaxation.H_N**2, axis=1)
    assert np.all(relaxation.kinetic_energy - H2 / (2 * I_STD.max()) >= -1e-12 * relaxation.kinetic_energy[0])


def test_energy_ledger_closes(relaxation):
    """T(0) - T(t) = ∫P_d dt (E_diss integrated alongside the state) to 1e-10 T0 (100 x rtol)."""
    T = relaxation.kinetic_energy
    assert_allclose(T[0] - T, relaxation.E_diss, atol=1e-10 * T[0])


def test_final_state_is_major_axis_spin(relaxation):
    """After ~30 relaxation times the body spins about its major axis: theta < 1e-6 rad."""
    assert regime(relaxation.omega_BN_B[-1], I_STD) == "principal"
    assert nutation_angle(relaxation.omega_BN_B[-1], I_STD) < 1e-6  # exp(-30)-level residual nutation


def test_lam_moves_away_crosses_separatrix_then_damps_as_sam(relaxation):
    """An initial LAM first moves away from the long axis, crosses the separatrix once, then damps as a SAM.

    The instantaneous nutation angle of a triaxial body oscillates within a cycle; the cycle's
    closest approach to the long axis, theta_min = arccos(sqrt(I1 (I3 - I_d)/(I_d (I3 - I1)))),
    and in SAM its closest approach to the major axis, arccos(sqrt(I3 (I_d - I1)/(I_d (I3 - I1)))),
    are the invariant measures: the first must grow through the LAM phase, the second shrink in SAM.
    """
    I1, I2, I3 = I_STD
    I_d = relaxation.dynamic_inertia
    reg = regime(relaxation.omega_BN_B, I_STD, tol=0.0)
    is_lam = reg == "LAM"
    n_lam = int(np.argmin(is_lam))
    assert n_lam > 2 and not is_lam[n_lam:].any(), "exactly one LAM -> SAM crossing expected"
    assert np.all(I_d[:n_lam] < I2) and np.all(I_d[n_lam:] > I2)
    th_lam = np.arccos(np.sqrt(I1 * (I3 - I_d[:n_lam]) / (I_d[:n_lam] * (I3 - I1))))
    assert np.all(np.diff(th_lam) > 0), "LAM: the cycle must move away from the long axis"
    sam = I_d[n_lam:]
    sam = sam[I3 - sam > 1e-9 * I3]  # closer to I3 the differences are rounding noise
    th_sam = np.arccos(np.sqrt(np.minimum(1.0, I3 * (sam - I1) / (sam * (I3 - I1)))))
    assert np.all(np.diff(th_sam) < 0), "SAM: the nutation must damp"


def test_explorer1_minor_axis_spinner_flips():
    """A prolate spinner (Explorer-1-like, see below) started 1 deg off its minor axis ends spinning about the major axis.

    Body: roughly Explorer 1's dimensions (about 2 m long, 0.15 m diameter, 14 kg, uniform
    cylinder, slightly triaxial transverse inertias) -- a plausible prolate body, not its
    measured inertias; 75 rpm (a tenth of Explorer 1's 750 rpm, to keep the test short).
    """
    I = np.array([0.0403, 4.80, 4.83])
    spin = 2 * np.pi * 75 / 60
    th0 = np.deg2rad(1.0)
    w0 = np.array([spin * np.cos(th0), spin * np.sin(th0) * I[0] / I[1], 0.0])
    tr = evolve(w0, [1, 0, 0, 0], I, ViscousNutationLaw(5e-3), 4000.0, SolverSettings(rtol=1e-10, save_every=50.0))
    assert tr.status == "ok"
    assert regime(tr.omega_BN_B[0], I) == "LAM"
    H = tr.omega_BN_B[-1] * I
    assert_allclose(abs(H[2]) / np.linalg.norm(H), 1.0, atol=1e-9)  # all momentum on the major axis
    assert _rel_HN_error(tr) <= 1e-10  # projection keeps H_N through the flip


def test_axisymmetric_small_angle_decay_time():
    """Oblate body, theta0 = 0.02 rad: theta(t) decays with tau = H^2 (I_a - I_t)/(kappa I_a I_t)."""
    It, Ia, H, th0, kappa = 1.0, 1.5, 3.0, 0.02, 1e-3
    I = np.array([It, It, Ia])
    w0 = H * np.array([np.sin(th0), 0.0, np.cos(th0)]) / I
    tau = H**2 * (Ia - It) / (kappa * Ia * It)
    tr = evolve(w0, Q0, I, ViscousNutationLaw(kappa), 3 * tau, SolverSettings(rtol=1e-11, save_every=tau / 20))
    slope = np.polyfit(tr.t, np.log(nutation_angle(tr.omega_BN_B, I)), 1)[0]
    # small-angle theory neglects O(theta^2) = 4e-4 terms; measured deviation 3e-5
    assert_allclose(-1.0 / slope, tau, rtol=1e-3)


def test_constant_inertial_torque_changes_H_N_linearly():
    """External seam: a constant inertial torque gives H_N(t) = H_N(0) + tau_N t (sink on, unprojected)."""
    tau_N = np.array([1e-3, -2e-3, 5e-4])
    s = SolverSettings(rtol=1e-12, save_every=50.0, project_invariants=False)
    tr = evolve(W_SAM, Q0, I_STD, ViscousNutationLaw(1e-3), 500.0, s,
                external_torque=ExternalTorque.constant_inertial(tau_N))
    assert_allclose(tr.H_N, tr.H_N[0] + tr.t[:, None] * tau_N, atol=1e-10 * np.linalg.norm(tr.H_N[0]))  # rtol-level drift


def test_max_steps_is_a_status_not_an_exception():
    """Exhausting the step budget returns status 'max_steps' with the states saved so far."""
    tr = evolve(W_SAM, Q0, I_STD, ViscousNutationLaw(0.0), 1000.0, SolverSettings(max_steps=50, save_every=1.0))
    assert tr.status == "max_steps"
    assert 1 <= tr.t.size < 1001 and "max_steps" in tr.message


@pytest.mark.parametrize("kwargs", [
    dict(omega0_B=np.zeros(3)), dict(t_end=-1.0), dict(I_B=np.array([1.0, 1.0, 5.0])),
    dict(q0_BN=np.zeros(4)),
])
def test_bad_inputs_raise_parameter_error(kwargs):
    """Zero spin, negative duration, a non-physical inertia set or a zero quaternion are named errors."""
    args = dict(omega0_B=W_SAM, q0_BN=Q0, I_B=I_STD, law=ViscousNutationLaw(0.0), t_end=10.0)
    args.update(kwargs)
    with pytest.raises(ParameterError):
        evolve(**args)


BODIES = {
    "triaxial-unsorted": (np.array([2.0, 3.0, 1.2]), np.array([0.2, 0.1, 1.0])),
    "oblate": (np.array([1.0, 1.0, 1.6]), np.array([0.5, 0.2, 1.0])),
    "prolate": (np.array([0.5, 1.0, 1.0]), np.array([1.0, 0.3, 0.1])),
}


@pytest.mark.parametrize("method", ["full", "averaged"])
@pytest.mark.parametrize("body", list(BODIES), ids=list(BODIES))
def test_sink_invariants_over_bodies_and_methods(body, method):
    """For any body and either integrator: H_N fixed, T non-increasing, above the floor, ledger closed."""
    I, w0 = BODIES[body]
    s = SolverSettings(method=method, rtol=1e-11, save_every=25.0)
    tr = evolve(w0, Q0, I, ViscousNutationLaw(2e-3), 2000.0, s)
    assert tr.status == "ok"
    T = tr.kinetic_energy
    H2 = np.sum(tr.H_N**2, axis=1)
    assert _rel_HN_error(tr) <= 1e-10  # projection (full) / exact (averaged)
    assert np.diff(T).max() <= 1e-11 * T[0]  # noise budget 10 x rtol
    assert np.all(T - H2 / (2 * I.max()) >= -1e-11 * T[0])
    assert_allclose(T[0] - T, tr.E_diss, atol=1e-9 * T[0])  # 100 x rtol over ~1e4 steps


def test_restart_from_saved_state_continues_the_run():
    """Evolving to t1, then from the saved (omega, q) to t2, matches one run to t2 (runner chunking).

    Not bit for bit (the step sequence restarts), but within the integration tolerance budget.
    """
    law = ViscousNutationLaw(KAPPA)
    s = SolverSettings(rtol=1e-12)
    one = evolve(W_LAM, Q0, I_STD, law, 2000.0, s)
    a = evolve(W_LAM, Q0, I_STD, law, 900.0, s)
    b = evolve(a.omega_BN_B[-1], a.q_BN[-1], I_STD, law, 1100.0, s)
    # ~200 revolutions at rtol 1e-12 through the separatrix region: phase error budget 1e-7
    assert_allclose(b.omega_BN_B[-1], one.omega_BN_B[-1], atol=1e-7 * np.linalg.norm(W_LAM))
    assert_allclose(a.E_diss[-1] + b.E_diss[-1], one.E_diss[-1], rtol=1e-8)

"""The averaged integrator with the solar radiation torque (integrate_averaged, ExternalTorque.solar).

Body: GOES-like facets (array turned 35 deg) on the structure's inertias x 0.01 (the same polhode
shapes, so the same tabulated average as the real body), spinning at a 60-s period: the torque then
changes |H| by tens of percent in ~2000 rotations (1.4 days), a secular change the full integrator
resolves in ~1-2 s while the averaging stays valid (torque x period / |H| ~ 3e-3)."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import simpson
from scipy.optimize import brentq

from spinevo.dissipation.laws import ViscousNutationLaw
from spinevo.environment.facets import facets_from_structure, goes_layout
from spinevo.environment.orbit import KeplerOrbit
from spinevo.environment.solar import SolarTorqueModel
from spinevo.environment.sun import sun_table
from spinevo.errors import ParameterError
from spinevo.evolve import ExternalTorque, SolverSettings, evolve
from spinevo.evolve.averaged import averaged_power
from spinevo.rigid.torquefree import TorqueFreeMotion
from spinevo.rotations import quat_to_dcm
from spinevo.structure.goes import goes_like_satellite

S_N = np.array([0.5, -0.3, 0.81]) / np.linalg.norm([0.5, -0.3, 0.81])
Q0 = np.array([0.9, 0.1, -0.3, 0.3]) / np.linalg.norm([0.9, 0.1, -0.3, 0.3])
PERIOD = 60.0
KAPPA_SUN_RUN = 1e-9
STATES = {"uniform+": (0.0, 0.0, 1.0), "uniform-": (0.0, 0.0, -1.0), "SAM": (0.25, 0.3, 0.92),
          "LAM": (0.95, 0.25, 0.2)}


@pytest.fixture(scope="module")
def body():
    s = goes_like_satellite()
    I_B, _ = s.principal_inertia()
    f = facets_from_structure(s, goes_layout(array_angle_deg=35.0))
    return 0.01 * I_B, f, SolarTorqueModel(f, fixed_sun_N=tuple(S_N))


def _w0(label):
    d = np.asarray(STATES[label])
    return 2 * math.pi / PERIOD * d / np.linalg.norm(d)


@pytest.mark.parametrize("label", list(STATES))
def test_averaged_matches_the_full_integrator_over_a_secular_change(body, label):
    """2000 rotations, Sun fixed, no dissipation: H_N changes by 2-50 % of |H|; the averaged H_N, |H| and I_d
    histories (21 saves) stay within 5e-3 of the full ones (measured <= 2e-3: the table's interpolation ~1e-3 of the
    torque, the default-step full run's secular bias ~1e-3 (ExternalTorque.solar), and the periodic part
    of the full run, ~torque x period / |H| ~ 3e-3 of |H| over one rotation, which the average removes)."""
    I_B, _, model = body
    w0 = _w0(label)
    span = 2000 * PERIOD
    ext = ExternalTorque.solar(model)
    full = evolve(w0, Q0, I_B, ViscousNutationLaw(0.0), span, SolverSettings(rtol=1e-10, save_every=span / 20),
                  external_torque=ext)
    avg = evolve(w0, Q0, I_B, ViscousNutationLaw(0.0), span,
                 SolverSettings(method="averaged", rtol=1e-10, save_every=span / 20), external_torque=ext)
    assert full.status == "ok" and avg.status == "ok", avg.message
    Hf, Ha = np.linalg.norm(full.H_N, axis=1), np.linalg.norm(avg.H_N, axis=1)
    # a secular change, not a periodic wobble
    assert np.linalg.norm(full.H_N[-1] - full.H_N[0]) > 0.02 * Hf[0]
    assert_allclose(Ha, Hf, rtol=5e-3)
    assert_allclose(avg.H_N, full.H_N, atol=5e-3 * Hf.max())
    assert_allclose(avg.dynamic_inertia, full.dynamic_inertia, rtol=5e-3)
    assert avg.stats["separatrix_crossings"] == [] and avg.stats["max_validity_eps"] < 0.05


@pytest.fixture(scope="module")
def sun_run(body):
    """A LAM tumbler under the tabulated Sun, the GOES-8 graveyard orbit and an eclipse season, with a
    viscous sink of the order of the solar power, 10 days saved every 4 h."""
    I_B, f, _ = body
    model = SolarTorqueModel(f, sun=sun_table("2005-03-10T00:00:00", 11 * 86400.0), orbit=KeplerOrbit.goes8_graveyard())
    w0 = _w0("LAM")
    law = ViscousNutationLaw(KAPPA_SUN_RUN)
    tr = evolve(w0, Q0, I_B, law, 10 * 86400.0, SolverSettings(method="averaged", rtol=1e-11, save_every=14400.0),
                external_torque=ExternalTorque.solar(model))
    assert tr.status == "ok", tr.message
    rates = [model.averaged_rates(t, w, H, I_B, n_nodes=16, n_phi=128) for t, w, H in zip(tr.t, tr.omega_BN_B, tr.H_N)]
    tau = np.array([r[0] for r in rates])
    pw = np.array([r[1] for r in rates])
    return tr, tau, pw, law, I_B


def test_H_N_changes_by_the_integral_of_the_averaged_torque(sun_run):
    """H_N(t_end) - H_N(0) equals the Simpson integral of <tau_N> evaluated at the saved states by the
    direct average (SolarTorqueModel.averaged_rates: other quadrature, orbit-mean lit fraction sampled over
    the whole orbit) within 3e-3 of |dH_N| (table interpolation ~1e-3, lit fractions ~3e-4; Simpson over
    4-h samples of a rate that varies over days: negligible)."""
    tr, tau, _, _, _ = sun_run
    dH = tr.H_N[-1] - tr.H_N[0]
    assert np.linalg.norm(dH) > 0.01 * np.linalg.norm(tr.H_N[0])
    assert_allclose(dH, simpson(tau, x=tr.t, axis=0), atol=3e-3 * np.linalg.norm(dH))


def test_energy_rate_is_the_solar_power_minus_the_dissipation(sun_run):
    """T(t_end) - T(0) = int (<omega . tau> - <P_d>) dt and E_diss = int <P_d> dt, with both rates evaluated
    independently at the saved states (direct averages; the sink's cycle average): within 2e-3 of
    int |omega| |<tau>| dt (the table's power error is ~1e-3 of |omega| |<tau>|, and <omega . tau> nearly
    cancels over the cycle), and 1e-6 for E_diss (the same P_d function, Simpson on 4-h samples)."""
    tr, tau, pw, law, I_B = sun_run
    T = tr.kinetic_energy
    Id = tr.dynamic_inertia
    H = np.linalg.norm(tr.H_N, axis=1)
    Pd = np.array([averaged_power(law, h, i, I_B) for h, i in zip(H, Id)])
    gain, loss = simpson(pw, x=tr.t), simpson(Pd, x=tr.t)
    assert loss > 0.1 * abs(gain) and abs(gain) > 0.1 * loss, (gain, loss)       # both terms matter
    # the scale of the power: |omega| |<tau>|, |omega| ~ 2T/|H| (the table's power error is ~1e-3 of it;
    # <omega . tau> itself is ~1e-2 of it)
    scale = simpson(2 * T / H * np.linalg.norm(tau, axis=1), x=tr.t)
    assert_allclose(T[-1] - T[0], gain - loss, atol=2e-3 * scale)
    assert_allclose(tr.E_diss[-1], loss, rtol=1e-6)
    assert_allclose(tr.P_d, Pd, rtol=1e-12)


def test_uniform_rotation_stays_uniform(body):
    """At I_d = I_max the average gives <omega . tau> = (|H|/I_max) h . <tau> exactly (the table's uniform
    row), so dI_d/dt = 0: uniform rotation is an invariant of the averaged flow, here a weakly unstable one
    (an integration error of 1e-16 grows to ~2e-8 in 2000 rotations). Both integrators keep I_d within 1e-6
    of I_max over the span (the full one measured 5e-7), while |H| changes by > 10 %."""
    I_B, _, model = body
    ext = ExternalTorque.solar(model)
    for method in ("averaged", "full"):
        tr = evolve(_w0("uniform+"), Q0, I_B, ViscousNutationLaw(0.0), 2000 * PERIOD,
                    SolverSettings(method=method, rtol=1e-10, save_every=6000.0), external_torque=ext)
        assert_allclose(tr.dynamic_inertia, I_B.max(), rtol=1e-6)
    avg = tr
    H = np.linalg.norm(avg.H_N, axis=1)
    assert abs(H[-1] / H[0] - 1) > 0.1


def test_representative_state_is_on_the_branch_and_maps_H(body):
    """At every save the representative (omega, q) lies on the run's branch (sign of omega on the
    circulation axis) and dcm_NB(q) I omega = H_N (1e-12), so a restart from it continues the same orbit."""
    I_B, _, model = body
    for label in ("uniform-", "LAM", "SAM"):
        tr = evolve(_w0(label), Q0, I_B, ViscousNutationLaw(0.0), 200 * PERIOD,
                    SolverSettings(method="averaged", save_every=2000.0), external_torque=ExternalTorque.solar(model))
        s0 = TorqueFreeMotion.from_state(_w0(label), I_B).sign
        assert tr.stats["branch_sign"] == s0
        for w, q, H in zip(tr.omega_BN_B, tr.q_BN, tr.H_N):
            assert TorqueFreeMotion.from_state(w, I_B).sign == s0
            assert_allclose(quat_to_dcm(q).T @ (I_B * w), H, atol=1e-12 * np.linalg.norm(H))


def test_separatrix_crossing_keeps_the_sign_and_is_reported(body):
    """A LAM tumbler close to the separatrix, drained by a viscous sink much stronger than the torque,
    crosses into SAM once: the crossing time is reported (stats and message), the sign index is kept (the
    stated convention), the dissipated energy grows throughout and the run stays within the averaging's
    validity (the crossing itself is no reason to leave it: the torque is continuous there)."""
    I_B, _, model = body
    I1, I2, I3 = np.sort(I_B)
    H = 2 * math.pi / PERIOD * I3
    m = TorqueFreeMotion.from_invariants(H, I2 - 0.02 * (I2 - I1), I_B, sign=-1)
    tr = evolve(m.omega_B(0.0), Q0, I_B, ViscousNutationLaw(1e-7), 40000.0,
                SolverSettings(method="averaged", save_every=1800.0), external_torque=ExternalTorque.solar(model))
    assert tr.status == "ok", tr.message
    assert len(tr.stats["separatrix_crossings"]) == 1 and "separatrix" in tr.message
    assert tr.dynamic_inertia[0] < I2 < tr.dynamic_inertia[-1]
    end = TorqueFreeMotion.from_state(tr.omega_BN_B[-1], I_B)
    assert end.regime == "SAM" and end.sign == -1
    assert np.all(np.diff(tr.E_diss) > 0) and tr.kinetic_energy[-1] < tr.kinetic_energy[0]


def test_near_resonance_is_flagged(body):
    """On a LAM orbit where P_psi/P_phi is a small-integer ratio (found by root finding), the run reports
    the near-resonance (the average is the incommensurate limit there) in stats and message."""
    I_B, _, model = body
    I1, I2, _ = np.sort(I_B)
    H = 2 * math.pi / PERIOD * I1

    def ratio(I_d):
        mm = TorqueFreeMotion.from_invariants(H, I_d, I_B)
        return mm.period_omega / mm.period_precession

    grid = np.linspace(I1 + 0.05 * (I2 - I1), I2 - 0.05 * (I2 - I1), 40)
    r = np.array([ratio(x) for x in grid])
    target = next(q / p for p in range(1, 5) for q in range(1, 5) if r.min() < q / p < r.max())
    I_d = brentq(lambda x: ratio(x) - target, grid[0], grid[-1]) if np.all(np.diff(r) > 0) or np.all(np.diff(r) < 0) \
        else None
    assert I_d is not None
    w0 = TorqueFreeMotion.from_invariants(H, I_d, I_B).omega_B(0.0)
    tr = evolve(w0, Q0, I_B, ViscousNutationLaw(0.0), 20 * PERIOD, SolverSettings(method="averaged", save_every=PERIOD),
                external_torque=ExternalTorque.solar(model))
    assert tr.stats["near_resonances"] and "resonance" in tr.message


def test_slow_spin_is_outside_the_averaging_validity(body):
    """At a 2-h period the torque changes |H| by ~10 % within one precession: status 'outside_validity', and
    the message names the limit and the remedy (method = 'full')."""
    I_B, _, model = body
    w0 = _w0("LAM") * PERIOD / 7200.0
    tr = evolve(w0, Q0, I_B, ViscousNutationLaw(0.0), 5 * 7200.0, SolverSettings(method="averaged", save_every=7200.0),
                external_torque=ExternalTorque.solar(model))
    assert tr.status == "outside_validity" and "method = 'full'" in tr.message and tr.stats["max_validity_eps"] > 0.05


def test_bad_inputs_get_clear_errors(body):
    I_B, f, model = body
    with pytest.raises(ParameterError, match="sphere"):
        evolve([0.0, 0.0, 0.1], Q0, [3.0, 3.0, 3.0], ViscousNutationLaw(0.0), 100.0,
               SolverSettings(method="averaged"), external_torque=ExternalTorque.solar(model))
    short = SolarTorqueModel(f, sun=sun_table("2005-03-10T00:00:00", 86400.0))
    with pytest.raises(ParameterError, match="t_end"):
        evolve(_w0("LAM"), Q0, I_B, ViscousNutationLaw(0.0), 5 * 86400.0, SolverSettings(method="averaged"),
               external_torque=ExternalTorque.solar(short))

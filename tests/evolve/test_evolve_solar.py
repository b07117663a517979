"""The full integrator with the solar radiation torque: momentum budget, pinwheel spin-up, refusals.

The solar torque is not known in closed form along the motion, so H_N is not projected; instead the
angular impulse J(t) = int tau_N dt is integrated as three extra states and the budget
H_N(t) - H_N(0) - J(t) = 0 checked (the sink never changes H_N).
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import simpson

from spinevo.dissipation.laws import ViscousNutationLaw
from spinevo.environment.bodies import pinwheel, pinwheel_spin_torque
from spinevo.environment.facets import facets_from_structure, goes_layout
from spinevo.environment.optics import Optical
from spinevo.environment.orbit import KeplerOrbit
from spinevo.environment.solar import SolarTorqueModel
from spinevo.environment.srp import P_1AU
from spinevo.environment.sun import sun_table
from spinevo.errors import ParameterError
from spinevo.evolve import ExternalTorque, SolverSettings, evolve
from spinevo.evolve.full import full_rhs
from spinevo.rotations import quat_to_dcm
from spinevo.structure.goes import goes_like_satellite


@pytest.fixture(scope="module")
def goes_solar():
    """GOES-like facets (array turned 35 deg) in the GEO graveyard orbit in the March eclipse season, with
    inertias scaled down 10x so the solar torque changes |H| by tens of percent within a day."""
    s = goes_like_satellite()
    I, _ = s.principal_inertia()
    f = facets_from_structure(s, goes_layout(array_angle_deg=35.0))
    model = SolarTorqueModel(f, sun=sun_table("2005-03-19T00:00:00", 2 * 86400.0),
                             orbit=KeplerOrbit.goes8_graveyard(M0_deg=160.0))
    return I * 0.1, model


def test_momentum_budget_with_solar_torque_and_sink(goes_solar):
    """H_N(t) - H_N(0) - int tau_N dt <= 1e-9 |H_N(0)| over a day (~300 rotations through an eclipse),
    a tumbling start and a viscous sink on: the sink keeps H_N, so only the torque changes it. rtol 1e-12:
    the unprojected H_N drifts like the integration error (~1e-12 per rotation here)."""
    I_B, model = goes_solar
    w0 = 2 * math.pi / 300.0 * np.array([0.3, 0.9, 0.3]) / np.linalg.norm([0.3, 0.9, 0.3])
    tr = evolve(w0, [0.8, 0.2, -0.5, 0.26], I_B, ViscousNutationLaw(1e-7), 86400.0,
                SolverSettings(rtol=1e-12, save_every=300.0), external_torque=ExternalTorque.solar(model))
    assert tr.status == "ok", tr.message
    H0 = np.linalg.norm(tr.H_N[0])
    change = np.linalg.norm(tr.H_N[-1] - tr.H_N[0]) / H0
    assert change > 0.05, f"the torque must matter for the budget to be a test (|dH|/|H| = {change:.2g})"
    budget = np.linalg.norm(tr.H_N - tr.H_N[0] - tr.impulse_N, axis=1).max() / H0
    assert budget <= 1e-9, f"momentum budget {budget:.2e}"
    assert tr.E_diss[-1] > 0
    from spinevo.environment.orbit import shadow_fraction
    nu = shadow_fraction(model.orbit.position(tr.t), model.sun.position(tr.t))
    assert np.any(nu == 0), "the run must cross an umbra"


def test_impulse_states_equal_a_quadrature_of_the_saved_torque(goes_solar):
    """The integrated impulse equals Simpson's rule over tau_N recomputed (numpy) at the saved states every
    5 s; the torque varies on the 300-s rotation, so Simpson's error is ~(2 pi 5/300)^4/180 ~ 4e-6 of the
    impulse scale (plus eclipse kinks): bound 1e-4 of max |J|."""
    I_B, model = goes_solar
    w0 = 2 * math.pi / 300.0 * np.array([0.0, 0.0, 1.0])
    tr = evolve(w0, [1.0, 0.0, 0.0, 0.0], I_B, ViscousNutationLaw(0.0), 6 * 3600.0,
                SolverSettings(rtol=1e-11, save_every=5.0), external_torque=ExternalTorque.solar(model))
    tau_B = model.torque_B(tr.t, tr.q_BN)
    tau_N = np.einsum("nji,nj->ni", quat_to_dcm(tr.q_BN), tau_B)
    J = np.array([simpson(tau_N[: k + 1], x=tr.t[: k + 1], axis=0) for k in range(0, tr.t.size, 360)])
    assert_allclose(tr.impulse_N[::360], J, rtol=0, atol=1e-4 * np.abs(tr.impulse_N).max())


def test_full_rhs_reports_the_inertial_torque(goes_solar):
    I_B, model = goes_solar
    y = np.concatenate([[0.01, 0.02, -0.01], [0.9, 0.1, -0.3, 0.3] / np.linalg.norm([0.9, 0.1, -0.3, 0.3]),
                        [0.0], np.zeros(3)])
    dy = full_rhs(1000.0, y, I_B, ViscousNutationLaw(0.0), ExternalTorque.solar(model))
    tau_B = model.torque_B(1000.0, y[3:7])
    assert_allclose(dy[8:11], quat_to_dcm(y[3:7]).T @ tau_B, rtol=1e-12, atol=1e-12 * np.abs(tau_B).max())
    # Euler: I w_dot = (I w) x w + tau
    assert_allclose(I_B * dy[0:3], np.cross(I_B * y[0:3], y[0:3]) + tau_B, rtol=1e-12)


def test_pinwheel_spins_up_at_its_analytic_rate():
    """A pinwheel (4 vanes canted 20 deg) spinning about its axis of largest inertia with the Sun 30 deg off
    the axis: omega_z changes at <tau_z>/I_z with <tau_z> the analytic rotation average (sign opposite to the
    cant: a -z spin speeds up). Over 40 whole rotations the oscillating part cancels; the transverse torque
    tilts H by ~tau t/H ~ 2e-4 rad over the run, changing <tau_z>(beta) by ~1e-4: bound 1e-3 relative.
    (Inertias of 1e3 kg m^2 keep that tilt small; with 10 kg m^2 it is ~2e-2 rad and the rate is 1 % off.)"""
    front, back = Optical(0.3, 0.25, 0.8), Optical(0.05, 0.1, 0.5)
    model = SolarTorqueModel(pinwheel(4, 2.0, 1.5, 20.0, front, back),
                             fixed_sun_N=(math.sin(math.radians(30)), 0.0, math.cos(math.radians(30))))
    I_B = np.array([800.0, 800.0, 1200.0])
    w = -2 * math.pi / 60.0
    n_rot = 40
    tr = evolve(np.array([0.0, 0.0, w]), [1.0, 0.0, 0.0, 0.0], I_B, ViscousNutationLaw(0.0), n_rot * 60.0,
                SolverSettings(rtol=1e-11), external_torque=ExternalTorque.solar(model))
    assert tr.status == "ok"
    H = tr.H_N
    rate = (H[-1, 2] - H[0, 2]) / (tr.t[-1] - tr.t[0])            # d H_z/dt = <tau_z> (N frame, z = spin axis)
    ana = pinwheel_spin_torque(4, 2.0, 1.5, 20.0, front, back, P_1AU, 30.0)
    assert ana < 0 and rate < 0
    assert abs(tr.omega_BN_B[-1, 2]) > abs(w)                    # spins up
    assert rate == pytest.approx(ana, rel=1e-3)


def test_a_run_longer_than_the_sun_table_is_refused(goes_solar):
    I_B, model = goes_solar
    with pytest.raises(ParameterError, match="within the Sun table"):
        evolve([0.0, 0.0, 0.02], [1, 0, 0, 0], I_B, ViscousNutationLaw(0.0), 5 * 86400.0,
               external_torque=ExternalTorque.solar(model))


def test_solar_kind_needs_a_model():
    with pytest.raises(ParameterError, match="SolarTorqueModel"):
        ExternalTorque(2)


def test_a_one_row_table_is_refused_under_an_external_torque(goes_solar):
    """|H| changes under the solar torque: a table with one |H| row has no |H| dependence."""
    from spinevo.dissipation.laws import TabulatedLaw

    I_B, model = goes_solar
    Id = np.linspace(I_B[0] * 1.01, I_B[2] * 0.99, 5)
    law = TabulatedLaw(np.array([10.0]), Id, np.full((1, 5), 1e-9), I_B)
    with pytest.raises(ParameterError, match="H_grid"):
        evolve([0.0, 0.0, 0.02], [1, 0, 0, 0], I_B, law, 3600.0, external_torque=ExternalTorque.solar(model))

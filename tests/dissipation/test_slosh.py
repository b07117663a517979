"""The fuel-slosh sink (weak-coupling viscous slug) against an explicit slug simulation and closed forms."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from spinevo.dissipation.laws import ViscousNutationLaw
from spinevo.dissipation.slosh import RATIO_LIMIT, SloshLaw, WithSlosh, slosh_cycle_average
from spinevo.errors import ParameterError
from spinevo.evolve import SolverSettings, evolve
from spinevo.evolve.averaged import averaged_power
from spinevo.result import _periods


def _explicit(I, J, c, w0, t_end, n_out=4000):
    """Body + spherical slug with viscous coupling, body-frame equations (independent of the law):
    I w' = -w x I w - c (w - ws),  J (ws' + w x ws) = c (w - ws),  E_diss' = c |w - ws|^2.
    The slug starts at the weak-coupling mean (2T/|H|) h, so only a small transient decays."""
    I = np.asarray(I, float)

    def rhs(t, y):
        w, ws = y[:3], y[3:6]
        d = w - ws
        return np.concatenate([(-np.cross(w, I * w) - c * d) / I, -np.cross(w, ws) + c / J * d, [c * d @ d]])

    H = np.linalg.norm(I * w0)
    T = 0.5 * w0 @ (I * w0)
    y0 = np.concatenate([w0, (2 * T / H) * (I * w0) / H, [0.0]])
    return solve_ivp(rhs, (0, t_end), y0, method="DOP853", rtol=1e-11, atol=1e-14,
                     t_eval=np.linspace(0, t_end, n_out))


@pytest.mark.parametrize("r", [0.05, 0.3, 1.0])
def test_axisymmetric_slug_is_the_low_pass_filter_whose_weak_coupling_limit_is_the_law(r):
    """Oblate axisymmetric body in SAM: omega_perp turns about H at phi_dot = |H|/I_t; the slug's
    steady power is c |omega_perp|^2 / (1 + r^2), r = (c/J)/phi_dot (module docstring)."""
    I = np.array([1000.0, 1000.0, 1500.0])
    J = 0.1  # J/I = 1e-4: the slug's own momentum is negligible
    w0 = np.array([0.3, 0.0, 1.0])
    phidot = np.linalg.norm(I * w0) / I[0]
    c = r * phidot * J
    sol = _explicit(I, J, c, w0, 12.0 / (r * phidot), n_out=10)  # 12 slug times: transient e^-12
    w, ws = sol.y[:3, -1], sol.y[3:6, -1]
    ratio = c * np.sum((w - ws) ** 2) / float(SloshLaw(c, J).power(w, I))
    # 1e-4: J/I = 1e-4 and the transient's e^-12 are the only differences from the filter theory
    assert ratio == pytest.approx(1.0 / (1.0 + r * r), rel=1e-4)


@pytest.mark.parametrize("w0", [[0.2, 0.1, 1.0], [1.0, 0.1, 0.3]], ids=["SAM", "LAM"])
def test_triaxial_slug_dissipates_the_cycle_average_of_the_law(w0):
    """Triaxial body, SAM and LAM: the explicit slug's mean power over 20 slow periods against the
    law's closed-form cycle average at r = 0.03 of the slowest frequency (after 8 slug times: the
    slug starts at the weak-coupling mean, so the decaying transient is small from the start)."""
    I = np.array([1000.0, 1300.0, 1500.0])
    J = 0.1
    w0 = np.asarray(w0, float)
    P_psi, P_phi = (float(p[0]) for p in _periods(w0[None], I))
    w_min = 2 * np.pi / max(P_psi, P_phi)
    c = 0.03 * w_min * J
    assert SloshLaw(c, J).coupling_ratio([P_psi, P_phi]) == pytest.approx(0.03)
    t_settle = 8.0 / (0.03 * w_min)
    sol = _explicit(I, J, c, w0, t_settle + 20 * 2 * np.pi / w_min, n_out=20000)
    sel = sol.t > t_settle
    t, E = sol.t[sel], sol.y[6, sel]
    P_exp = (E[-1] - E[0]) / (t[-1] - t[0])
    w = sol.y[:3, sel]
    H = np.linalg.norm(I[:, None] * w, axis=0).mean()
    T = (0.5 * np.sum(I[:, None] * w ** 2, axis=0)).mean()
    P_law = slosh_cycle_average(c, H, H * H / (2 * T), I)
    # 1e-3: the filter's r^2 = 9e-4 bounds the weak-coupling error (measured 5e-5 and 9e-5: the
    # dominant harmonics are faster than the slowest frequency r is counted from)
    assert P_exp / P_law == pytest.approx(1.0, abs=1e-3)


@settings(max_examples=60, deadline=None)
@given(st.floats(-2, 2), st.floats(-2, 2), st.floats(-2, 2), st.floats(0.1, 3))
def test_kernel_is_c_times_omega_squared_minus_two_T_over_H_squared(w0, w1, w2, c):
    w = np.array([w0, w1, w2])
    if np.linalg.norm(w) < 1e-3:
        return
    I = np.array([700.0, 1100.0, 1600.0])
    H2 = np.sum((I * w) ** 2)
    naive = c * (w @ w - (w @ (I * w)) ** 2 / H2)
    got = float(SloshLaw(c, 1.0).power(w, I))
    assert got >= 0.0
    # the kernel's cross-product form has no cancellation; the naive difference loses ~1e-16 |w|^2
    assert got == pytest.approx(naive, abs=1e-12 * c * (w @ w))


def test_no_power_at_principal_axis_spin():
    law = SloshLaw(2.0, 1.0)
    I = np.array([700.0, 1100.0, 1600.0])
    for axis in np.eye(3):
        assert float(law.power(0.7 * axis, I)) == 0.0


@pytest.mark.parametrize("frac", [0.3, 0.55, 0.75, 0.9, 0.99])
def test_closed_form_cycle_average_matches_the_integrators_quadrature(frac):
    """Two independent averages: complete elliptic integrals vs the compiled Gauss-Legendre rule."""
    I = np.array([700.0, 1100.0, 1600.0])
    I_d = I[0] + frac * (I[2] - I[0])
    law = SloshLaw(1.5, 1.0)
    closed = slosh_cycle_average(1.5, 40.0, I_d, I)
    quad = averaged_power(law, 40.0, I_d, I)
    assert closed > 0
    assert quad == pytest.approx(closed, rel=1e-9)  # both converged far below 1e-9 off the separatrix


def test_with_slosh_adds_the_sink_to_a_base_law_in_both_integrators():
    I = np.array([700.0, 1100.0, 1600.0])
    base = ViscousNutationLaw(3e-3)
    law = WithSlosh(base, SloshLaw(0.4, 1.0))
    rng = np.random.default_rng(3)
    w = rng.normal(size=(20, 3)) * 0.1
    np.testing.assert_allclose(law.power(w, I), base.power(w, I) + SloshLaw(0.4, 1.0).power(w, I), rtol=1e-14)
    H, I_d = 60.0, 1300.0
    assert averaged_power(law, H, I_d, I) == pytest.approx(
        averaged_power(base, H, I_d, I) + slosh_cycle_average(0.4, H, I_d, I), rel=1e-9)


def test_slosh_relaxation_full_and_averaged_agree_and_the_ledger_closes():
    """A law that varies along the torque-free orbit (not a table): the averaged integrator's
    I_d history against the full one is an informative comparison, not one true by construction."""
    I = np.array([700.0, 1100.0, 1600.0])
    law = SloshLaw(0.05, 0.5)
    w0 = np.array([0.05, 0.02, 0.1])
    t_end = 4.0e4
    full = evolve(w0, [1, 0, 0, 0], I, law, t_end, SolverSettings(rtol=1e-10, save_every=2000.0))
    avg = evolve(w0, [1, 0, 0, 0], I, law, t_end, SolverSettings(method="averaged", rtol=1e-10, save_every=2000.0))
    I_d_f, I_d_a = full.dynamic_inertia, avg.dynamic_inertia
    assert I_d_f[-1] > I_d_f[0] + 0.3 * (I[2] - I_d_f[0])  # a real relaxation, not a flat line
    # 2e-3 of the span: the averaged model's error is O(period / relaxation time) ~ 1e-3 here
    assert np.max(np.abs(I_d_f - I_d_a)) < 2e-3 * (I[2] - I[0])
    T = full.kinetic_energy
    # energy ledger: the sink's integral equals the kinetic-energy loss (1e-8: rtol-level bookkeeping)
    assert abs((T[0] - T[-1]) - full.E_diss[-1]) < 1e-8 * T[0]


def test_bad_parameters_are_refused_with_the_name():
    with pytest.raises(ParameterError, match="slosh coupling"):
        SloshLaw(-1.0, 1.0)
    with pytest.raises(ParameterError, match="slug inertia"):
        SloshLaw(1.0, 0.0)
    with pytest.raises(ParameterError, match="a law without a slosh sink"):
        WithSlosh(WithSlosh(ViscousNutationLaw(1.0), SloshLaw(1.0, 1.0)), SloshLaw(1.0, 1.0))
    assert RATIO_LIMIT == 0.1

"""Bouc–Wen admissibility: bounded z (a force history) against a non-negative dissipation rate
(energy accounting), derived in the module docstring of spinevo.hysteresis.boucwen.

The pair beta = 0.25, gamma = 0.75 (A = 1) has bounded z — |z| <= z_max = u_y from a virgin start,
runaway only from beyond z_1 = u_y (A/(gamma - beta)) = 2 u_y — but its dissipation rate
D = (1 - a) k u_y |du/dt| |z/u_y|^(n+1) (beta + gamma sign(z du/dt))/A is negative on every
unloading: the standalone law accepts it, hinges and dissipation tables refuse it.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from spinevo.errors import ParameterError
from spinevo.hysteresis.boucwen import BoucWen

BETA, GAMMA = 0.25, 0.75  # beta < gamma, beta + gamma = 1: z_max = u_y, z_1 = 2 u_y


def _cycles(X=3.0, n_cycles=4, per_cycle=400):
    """u = X sin(2 pi t / 10) sampled on n_cycles periods; (t, u, du/dt)."""
    t = np.linspace(0.0, 10.0 * n_cycles, n_cycles * per_cycle + 1)
    w = 2 * np.pi / 10.0
    return t, X * np.sin(w * t), X * w * np.cos(w * t)


def _time_domain(bw, t, u_of_t, udot_of_t, z0):
    """z(t) from the rate equation dz/dt = bw.z_rate(du/dt, z) in time (independent of the path
    variable and of the closed forms), DOP853 at rtol 1e-11."""
    sol = solve_ivp(lambda tt, z: [float(bw.z_rate(udot_of_t(tt), z[0]))], (t[0], t[-1]), [z0],
                    method="DOP853", t_eval=t, rtol=1e-11, atol=1e-13 * bw.u_y, max_step=0.05)
    assert sol.success
    return sol.y[0]


@pytest.mark.parametrize("n", [1.0, 2.0])
@pytest.mark.parametrize("u_y", [1.0, 0.02])
def test_beta_below_gamma_runs_standalone_with_z_bounded_by_z_max(n, u_y):
    """beta < gamma as a force law: z from a virgin start stays within z_max = u_y (A/(beta+gamma))^(1/n)
    over cycles of 3 u_y amplitude (saturating), and the path-variable solution equals an
    independent time-domain integration of the rate equation."""
    bw = BoucWen(1.0, BETA, GAMMA, n=n, u_y=u_y)
    t, u, _ = _cycles(X=3.0 * u_y)
    z = bw.response(u)
    assert bw.z_bound == pytest.approx(u_y * 2.0 ** (1.0 / n))
    assert np.max(np.abs(z)) <= bw.z_max * (1 + 1e-12)  # the derived bound, to rounding
    assert np.max(np.abs(z)) >= 0.99 * bw.z_max  # precondition: the cycles do reach saturation
    w = 2 * np.pi / 10.0
    ref = _time_domain(bw, t, lambda tt: 3.0 * u_y * np.sin(w * tt), lambda tt: 3.0 * u_y * w * np.cos(w * tt), 0.0)
    # the sampled path is piecewise linear, the reference a sine: they differ by the chord error
    # of 400 samples per cycle inside each reversal (~(2 pi / 400)^2 / 8 of X ~ 1e-4 u_y)
    assert_allclose(z, ref, atol=2e-4 * u_y)


def test_start_inside_the_repelling_point_stays_bounded():
    """From |z0| <= z_1 (here 0.95 z_1, beyond z_max) on an unloading path z rises through 0 to
    +z_max: |z| never exceeds max(|z0|, z_max)."""
    bw = BoucWen(1.0, BETA, GAMMA)
    z0 = -0.95 * bw.z_bound
    u = np.linspace(0.0, 20.0, 2001)  # du > 0 with z < 0: unloading
    z = bw.response(u, z0)
    assert np.max(np.abs(z)) <= abs(z0) * (1 + 1e-12)
    assert_allclose(z[-1], bw.z_max, rtol=1e-6)  # exp(-(beta+gamma) v) after v ~ 19


def test_start_beyond_the_repelling_point_is_refused_and_does_run_away():
    """|z0| > z_1 is refused with a message naming z0 and the bound; the rate equation itself
    (time domain, independent) shows why: z runs away on unloading."""
    bw = BoucWen(1.0, BETA, GAMMA)
    z0 = -1.05 * bw.z_bound
    with pytest.raises(ParameterError, match=r"^z0 = .*u_y \(A/\(gamma - beta\)\)"):
        bw.response(np.linspace(0.0, 1.0, 5), z0)
    with pytest.raises(ParameterError, match="^z0 = "):
        bw.increment(z0, 1.0)
    t = np.linspace(0.0, 60.0, 61)
    z = _time_domain(bw, t, lambda tt: tt, lambda tt: 1.0, z0)  # u = t: unloading from z0 < 0
    assert z[-1] < -10.0 * bw.z_bound  # grows like exp((gamma - beta) u): ~ -2.1 exp(3) here


@pytest.mark.parametrize("n", [1.0, 2.0])
def test_dissipation_rate_goes_negative_for_beta_below_gamma(n):
    """The reason for refusing beta < gamma where energy is accounted: along the exact response,
    the dissipated energy eps - (psi(z) - psi(z0)) *decreases* on each unloading (measured: by 10 %
    (n = 1) and 7 % (n = 2) of a cycle's dissipation), and the formula D agrees with its slope."""
    bw = BoucWen(2.0, BETA, GAMMA, n=n, u_y=0.5)
    t, u, udot = _cycles(X=1.0, per_cycle=4000)
    z = bw.response(u)
    E = bw.dissipated_energy(u, z)
    dE = np.diff(E)
    drop = float(np.max(np.maximum.accumulate(E) - E))  # largest fall of E below its running maximum
    # E falls by a few per cent of a cycle's dissipation E[-1]/4; quadrature errors are ~1e-12 of it
    assert drop > 0.03 * E[-1] / 4
    D = bw.dissipation_rate(udot, z)
    assert D.min() < 0.0
    # slope of E against the rate formula (trapezoid in t, second order: 4000 samples per cycle)
    assert_allclose(dE, 0.5 * (D[1:] + D[:-1]) * np.diff(t), atol=2e-5 * np.abs(dE).max())


@pytest.mark.parametrize("beta, gamma", [(1.0, 0.0), (5.0, -4.0), (0.5, 0.5), (0.75, -0.25)])
@pytest.mark.parametrize("n", [1.0, 2.0])
def test_dissipation_is_non_negative_when_beta_is_at_least_abs_gamma(beta, gamma, n):
    """beta >= |gamma| (incl. the seed's sets and the boundary beta = gamma): the dissipated energy
    never decreases (n = 1: exact terms, rounding only; n = 2: Euler–Maclaurin quadrature
    of the absorbed work, fourth order, ~1e-12 of the total)."""
    bw = BoucWen(2.0, beta, gamma, n=n, u_y=0.5)
    _, u, udot = _cycles(X=1.0, per_cycle=800)
    z = bw.response(u)
    E = bw.dissipated_energy(u, z)
    assert bw.energy_admissible
    assert np.diff(E).min() >= -1e-9 * E[-1]
    assert bw.dissipation_rate(udot, z).min() >= -1e-12 * bw.k * bw.u_y * np.abs(udot).max()


def test_hinge_check_refuses_the_pair_naming_the_dissipation_reason(tmp_path):
    """The same law on a scenario hinge: refused, the message naming beta >= |gamma| and the
    negative dissipation rate (not bounded z, which holds)."""
    from pathlib import Path

    from spinevo.scenario import ScenarioError, load_scenario
    root = Path(__file__).resolve().parents[2]
    base = load_scenario(root / "scenarios" / "seed_asymmetric_600s.toml")
    with pytest.raises(ScenarioError) as info:
        base.with_overrides({"satellite.joint.bouc_wen.beta": BETA, "satellite.joint.bouc_wen.gamma": GAMMA})
    msg = str(info.value)
    assert "beta >= |gamma|" in msg and "non-negative dissipation rate" in msg
    assert "z stays bounded for beta < gamma" in msg


def test_dissipation_table_refuses_the_pair():
    """A dissipation table is energy accounting: build_table refuses a hinge with beta < gamma
    before any node is run, naming the appendage, the quantity and the reason."""
    from spinevo.dissipation.table import build_table
    from spinevo.structure.satellite import JointLaw, seed_satellite
    s = seed_satellite("asymmetric", JointLaw(k=0.0, bouc_wen=BoucWen(2.0, BETA, GAMMA, u_y=2e-3)), n_modes=2)
    I_B = s.principal_inertia()[0]
    with pytest.raises(ParameterError, match=r"^appendages\[0\]\.joint\.bouc_wen: beta - gamma = -0\.5 .*"
                                             r"non-negative dissipation rate.*needed by a dissipation table"):
        build_table(s, [1.0], [0.5 * (I_B[1] + I_B[2])], progress=None)

"""The seed's SDOF stage (eq. 10) from the paper's printed inputs (eqs. 19, 21-25) against the paper
and against independent references (linear-oscillator response, exact Bouc-Wen loop area)."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.errors import ParameterError
from spinevo.hysteresis.boucwen import BoucWen
from spinevo.seed.printed import PRINTED, m_system, natural_period, run_printed_sdof

PERIODS = (600.0, 1800.0, 3600.0)
FAST = dict(steps_per_period=30, max_steps=2500)  # the resolution of `spinevo validate seed-paper --fast`


@pytest.fixture(scope="module")
def energy_runs():
    """The Figs. 27/28 betas (10 asymmetric, 5 symmetric), printed force unscaled."""
    return {(m, P): run_printed_sdof(PRINTED[m, P], 10.0 if m == "asymmetric" else 5.0, **FAST)
            for m in ("asymmetric", "symmetric") for P in PERIODS}


@pytest.mark.parametrize("model", ["asymmetric", "symmetric"])
def test_m_system_is_the_assembled_total_mass(model):
    """Table 4's product n L w t rho equals the FEM's assembled mass (independent: element sums)."""
    from spinevo.structure import seed_model

    assert_allclose(m_system(model), seed_model(model).frame.mass(), rtol=1e-12)  # same numbers, round-off


@pytest.mark.parametrize("scale", [1.0, 100.0])
def test_fig19_loops_are_about_60_s(scale):
    """Paper Fig. 19 (sec. 5.4.1): eq. 19 with K = 0.01, beta = 10 gives loops of 'about 60 s'.
    Tolerance +-5 s: half a unit of the tens digit the paper prints."""
    r = run_printed_sdof(PRINTED["asymmetric", 600.0], 10.0, scale=scale, **FAST)
    assert abs(r.loop_period - 60.0) <= 5.0, r.loop_period


@pytest.mark.parametrize("key", [("asymmetric", 1800.0), ("symmetric", 600.0)])
def test_loops_follow_the_forcing_not_the_resonance(energy_runs, key):
    """Where K != 0.01 (21-s own period) or the fast term is not 60 s (symmetric 2pi/600: 35 s),
    the loop period is the printed forcing period, far from 2 pi sqrt(m/K)."""
    r = energy_runs[key]
    t_force = min(PRINTED[key].forcing_periods)
    assert_allclose(r.loop_period, t_force, rtol=0.02)  # maxima located to one step (< 1/30 period)
    assert abs(r.loop_period / r.natural_period - 1.0) > 0.4


def test_natural_periods_of_the_printed_k_values():
    """2 pi sqrt(m/K): 68 s (K = 0.01), 21 s (K = 0.1), 39 s (K = 0.03)."""
    m = m_system("asymmetric")
    assert_allclose([natural_period(m, k) for k in (0.01, 0.1)], [67.7, 21.4], atol=0.05)
    assert_allclose(natural_period(m_system("symmetric"), 0.03), 38.6, atol=0.05)


@pytest.mark.parametrize("key", [("asymmetric", 1800.0), ("symmetric", 3600.0)])
def test_small_amplitude_response_is_the_linear_oscillator(key):
    """beta = 1, unscaled: X ~ 1e-3 u_y, so x follows m x'' + c x' + k x = f, whose steady amplitude
    is F/|k - m w^2 + i c w|. Tolerance 5e-3: Bouc-Wen stiffness change O(beta X/u_y) ~ 1e-3 plus the
    trapezoidal amplitude error at 30 steps per shortest period."""
    case = PRINTED[key]
    (F, T), = case.terms
    r = run_printed_sdof(case, 1.0, **FAST)
    w = 2 * np.pi / T
    X = F / abs(case.k_system - r.mass * w**2 + 1j * r.c * w)
    assert_allclose(r.amplitude, X, rtol=5e-3)


@pytest.mark.parametrize("key,scale", [(("asymmetric", 1800.0), 1.0), (("symmetric", 3600.0), 100.0)])
def test_single_tone_energy_equals_exact_loop_area(key, scale):
    """Steady energy per loop of the time simulation vs the closed-form n = 1 steady loop area at the
    simulated amplitude (independent). x100 is strongly hysteretic (X/u_y ~ 0.08). Tolerance 1e-2:
    trapezoidal loop quadrature at 30 steps per period (~(2 pi/30)^2/12 ~ 4e-3) plus the memory of
    the start left after 2500 steps (the last-window change, < 3e-3)."""
    case = PRINTED[key]
    beta = 10.0 if key[0] == "asymmetric" else 5.0
    r = run_printed_sdof(case, beta, scale=scale, **FAST)
    # precondition: the last window changed by well under the tolerance (the Bouc-Wen state has
    # forgotten its start)
    assert r.converged < 3e-3
    ref = BoucWen.seed(beta, k=case.k_system).cycle_energy(r.amplitude)
    assert_allclose(r.energy_per_loop, ref, rtol=1e-2)


def test_ledger_closes(energy_runs):
    """Work of f = dT + dV + viscous + absorbed: exact for the scheme (Newton tolerance 1e-11)."""
    for r in energy_runs.values():
        assert r.ledger_residual < 1e-6 * np.max(np.abs(r.absorbed))


def test_fig27_asymmetric_energy_rises_with_spin_rate(energy_runs):
    """Paper Fig. 27 / sec. 5.5: 'higher rotational rate leads to much more absorbed energy' --
    reproduced from eqs. 19, 21, 22, per loop and per spin period."""
    e_loop = [energy_runs["asymmetric", P].energy_per_loop for P in PERIODS]
    e_spin = [energy_runs["asymmetric", P].power * P for P in PERIODS]
    assert e_loop[0] > e_loop[1] > e_loop[2] > 0
    assert e_spin[0] > e_spin[1] > e_spin[2] > 0


@pytest.mark.xfail(strict=True, reason="the paper's own eqs. 23-25 put the most energy at 2pi/1800 "
                   "(per loop, per spin period and per hour): its Fig. 28 trend is not reproduced from "
                   "its printed inputs (validation/seed_paper/REPORT.md)")
def test_fig28_symmetric_energy_rises_with_spin_rate(energy_runs):
    """Paper Fig. 28 / sec. 5.6: 'high spin rate leads to much more absorbed energy'."""
    e_spin = [energy_runs["symmetric", P].power * P for P in PERIODS]
    assert e_spin[0] > e_spin[1] > e_spin[2] > 0


def test_bad_inputs_raise_parameter_errors():
    case = PRINTED["asymmetric", 1800.0]
    with pytest.raises(ParameterError, match="beta"):
        run_printed_sdof(case, -1.0)
    with pytest.raises(ParameterError, match="scale"):
        run_printed_sdof(case, 10.0, scale=0.0)
    with pytest.raises(ParameterError, match="case"):
        run_printed_sdof("asymmetric", 10.0)
    with pytest.raises(ParameterError, match="model"):
        m_system("triangular")

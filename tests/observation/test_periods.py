"""Period analysis (spinevo.observation.periods) against light curves with known truth.

Truth: Fourier series with chosen lines, and the zero-phase brightness of a triaxial ellipsoid
(its projected area) along a uniform rotation or the analytic torque-free motion of
spinevo.rigid.torquefree, whose (P_φ, P_ψ) are exact.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from spinevo.errors import ParameterError
from spinevo.observation.periods import TUMBLING_DELTA_BIC, analyze_periods
from spinevo.rigid.torquefree import TorqueFreeMotion
from spinevo.rotations import quat_to_dcm

AXES = np.array([3.0, 2.0, 1.0])
I_B = np.array([AXES[1] ** 2 + AXES[2] ** 2, AXES[0] ** 2 + AXES[2] ** 2, AXES[0] ** 2 + AXES[1] ** 2]) / 5
U_N = np.array([0.3, 0.5, 0.81]) / np.linalg.norm([0.3, 0.5, 0.81])


def ellipsoid(u_B):
    return math.pi * float(np.prod(AXES)) * np.sqrt(np.sum((u_B / AXES) ** 2, axis=1))


def spin(P, t, aspect_deg=60.0):
    ang = 2 * math.pi * t / P
    a = math.radians(aspect_deg)
    return np.stack([math.sin(a) * np.cos(ang), -math.sin(a) * np.sin(ang), np.full_like(t, math.cos(a))], axis=1)


def harmonics(t, P, amps, phases=None):
    phases = phases or [0.3 * j for j in range(len(amps))]
    return 1.0 + sum(a * np.cos(2 * np.pi * (j + 1) * t / P + p) for j, (a, p) in enumerate(zip(amps, phases)))


T4H = np.arange(0.0, 4 * 3600.0, 5.0)


def test_double_peaked_ellipsoid_rotation_is_twice_the_dominant_line():
    """The ellipsoid's light curve repeats every P/2: dominant line P/2, rotation P by the rule
    (noise-free: 1e-6 relative; the fit's own error is ~1e-9)."""
    r = analyze_periods(T4H, ellipsoid(spin(1500.0, T4H)))
    assert (r.classification, r.period_kind, r.harmonic, r.double_peaked_rule) == ("uniform", "rotation", 2, True)
    np.testing.assert_allclose([r.period, r.dominant_period], [1500.0, 750.0], rtol=1e-6)
    assert r.status == "ok" and r.frame == "synodic"


def test_halves_that_differ_give_the_period_from_the_chi2_check_not_the_rule():
    """Lines at 1/P (weak) and 2/P (strong): the BIC picks the fundamental 1/P itself (k = 2)."""
    y = harmonics(T4H, 1300.0, [0.05, 0.3, 0.04])
    r = analyze_periods(T4H, y)
    assert not r.double_peaked_rule and r.harmonic == 2
    np.testing.assert_allclose(r.period, 1300.0, rtol=1e-6)
    ks = {k: bic for k, _, bic in r.subharmonic_chi2}
    assert ks[2] < ks[1] and ks[2] < ks[4]  # P/2 misses the odd lines, 2P only adds parameters


def test_single_peaked_light_curve_states_the_rule():
    """One maximum per cycle: the fundamental is the data's, the factor 2 is the rule's (flagged)."""
    y = harmonics(T4H, 900.0, [0.3])
    r = analyze_periods(T4H, y)
    assert r.double_peaked_rule and r.harmonic == 2
    np.testing.assert_allclose([r.fundamental_period, r.period], [900.0, 1800.0], rtol=1e-6)


def test_sharp_glints_stay_uniform():
    """A clipped (glint-like) curve has many harmonics of one period: still uniform, not tumbling."""
    P = 1100.0
    y = np.clip(np.cos(2 * np.pi * T4H / P), 0, None) ** 6 + 0.1
    r = analyze_periods(T4H, y)
    assert r.classification == "uniform" and math.isnan(r.delta_bic)
    np.testing.assert_allclose(r.fundamental_period, P, rtol=1e-6)


def glints(t, P, heights, sharpness=8, base=0.1):
    """Glints of unequal heights spread evenly over a rotation of period P (one per face of a
    len(heights)-fold body): the light curve's strongest line is the len(heights)-th harmonic."""
    y = np.full_like(t, base)
    for k, h in enumerate(heights):
        y = y + h * np.clip(np.cos(2 * np.pi * (t / P - k / len(heights))), 0, None) ** sharpness
    return y


def test_three_fold_glints_are_one_period_with_the_third_harmonic_dominant():
    """Three unequal glints per turn: strongest line P/3, weaker lines P, P/2 (the glints differ), which
    no f_dom/k series (k = 1, 2, 4) explains. The two-period fit's pair is P/9, P, commensurate within its
    errors: one period P (noise-free: 1e-6 relative, as above), from the data, not the rule; before the
    commensurability test it came out tumbling (P1 = P/9, P2 = P)."""
    r = analyze_periods(T4H, glints(T4H, 1500.0, [1.0, 0.8, 0.6]))
    assert (r.classification, r.status, r.harmonic, r.double_peaked_rule) == ("uniform", "ok", 3, False), r.summary()
    np.testing.assert_allclose([r.period, r.dominant_period], [1500.0, 500.0], rtol=1e-6)
    assert all(ln.n1 is not None and ln.n2 == 0 for ln in r.lines), r.summary()



@pytest.mark.parametrize("noise", [0.0, 0.01])
def test_a_smooth_curve_whose_third_harmonic_is_strongest_is_one_period(noise):
    """Lines at P, P/2, P/3 (strongest), P/4 of one period: every candidate pair of the two-period search
    is nearly rational, so no pair exists; the strongest line and the strongest unexplained one (P/3, P)
    are 3 : 1 within their errors: uniform, period P, harmonic 3, P within 4 σ_P (noise-free: 1e-6
    relative). Before: uniform with P = 1000 s and lines left unexplained (noise-free), poor_fit (1 %)."""
    y = harmonics(T4H, 1500.0, [0.04, 0.03, 0.3, 0.02])
    s = np.full_like(y, noise) if noise else None
    r = analyze_periods(T4H, y + s * np.random.default_rng(1).normal(size=y.size) if noise else y, s)
    assert (r.classification, r.status, r.harmonic) == ("uniform", "ok", 3), r.summary()
    assert abs(r.period - 1500.0) <= (4 * r.period_err if noise else 1e-6 * 1500.0), r.summary()
    assert all(ln.n1 is not None for ln in r.lines), r.summary()

@pytest.mark.parametrize("noise", [0.0, 0.01])
def test_seven_fold_glints_whose_two_period_fit_is_commensurate_are_uniform(noise):
    """Seven unequal sharp glints per turn: the dominant line is the 7th harmonic, so a residual line
    sends the analysis to the two-period search, whose fitted pair is in a 6 : 5 ratio within its errors
    (before the commensurability test: tumbling, P1 = P/6, P2 = P/5). One period: uniform, P within
    4 σ_P (noise-free: within 1e-6 relative)."""
    y = glints(T4H, 1500.0, [1.0, 0.9, 0.75, 0.95, 0.8, 0.7, 0.85], sharpness=40)
    s = np.full_like(y, noise * float(np.mean(y))) if noise else None
    r = analyze_periods(T4H, y + s * np.random.default_rng(5).normal(size=y.size) if noise else y, s)
    assert (r.classification, r.status, r.harmonic) == ("uniform", "ok", 7) and math.isnan(r.delta_bic), r.summary()
    assert abs(r.period - 1500.0) <= (4 * r.period_err if noise else 1e-6 * 1500.0), r.summary()


@pytest.mark.parametrize("beats", [1.0, 2.0])
def test_a_tumbler_near_three_to_one_is_still_tumbling(beats):
    """f1 = 3 f2 + beats/span (1 % noise): the lines f1, 3 f2 are resolved over the span (one or two beat
    cycles), so the pair is not commensurate within its errors and stays a tumbler; both periods within
    4 σ of the truth (4σ: a 6e-5 two-sided chance of a false failure each)."""
    span = 8 * 3600.0
    t = np.arange(0.0, span, 5.0)
    f2 = 1 / 1500.0
    f1 = 3 * f2 + beats / span
    y = (1 + 0.3 * np.cos(2 * np.pi * f1 * t) + 0.15 * np.cos(2 * np.pi * f2 * t + 0.4)
         + 0.08 * np.cos(2 * np.pi * (f1 + f2) * t + 1.0) + 0.05 * np.cos(2 * np.pi * (f1 - f2) * t + 2.0))
    s = np.full_like(y, 0.01)
    r = analyze_periods(t, y + s * np.random.default_rng(11).normal(size=t.size), s)
    assert r.classification == "tumbling" and r.status == "ok" and r.delta_bic > TUMBLING_DELTA_BIC, r.summary()
    for P, e, truth in zip(r.periods, r.periods_err, (1 / f1, 1 / f2)):
        assert abs(P - truth) <= 4 * e, r.summary()


@pytest.mark.parametrize("noise", [0.01, 0.02])
def test_noise_and_nightly_gaps_period_within_its_error(noise):
    """1–2 % noise, two 6-h nights: |P − P_true| <= 4 σ_P (σ_P from the χ² curvature; 4σ: a 6e-5
    two-sided chance of a false failure), and σ_P is small (< 1e-3 P)."""
    t = np.concatenate([np.arange(0, 6 * 3600.0, 10.0) + 86400.0 * k for k in range(2)])
    y = harmonics(t, 1300.0, [0.05, 0.3, 0.04])
    rng = np.random.default_rng(7)
    s = np.full_like(y, noise)
    r = analyze_periods(t, y + s * rng.normal(size=y.size), s)
    assert r.classification == "uniform" and not r.double_peaked_rule
    assert abs(r.period - 1300.0) <= 4 * r.period_err < 1e-3 * 1300.0 * 4


@pytest.mark.slow
def test_period_error_matches_the_scatter_over_noise_realisations():
    """σ_P from the χ² curvature agrees with the spread of P over 12 noise realisations (within a
    factor 2: the sample standard deviation of 12 values has ~20 % relative error)."""
    t = np.arange(0.0, 3 * 3600.0, 10.0)
    y0 = harmonics(t, 700.0, [0.1, 0.3])
    s = np.full_like(y0, 0.02)
    res = [analyze_periods(t, y0 + s * np.random.default_rng(i).normal(size=t.size), s) for i in range(12)]
    spread = np.std([r.period for r in res], ddof=1)
    sigma = np.mean([r.period_err for r in res])
    assert 0.5 < spread / sigma < 2.0, (spread, sigma)


def tumbler(direction, P_psi=1500.0):
    w = np.asarray(direction, float)
    m = TorqueFreeMotion.from_state(w, I_B)
    return TorqueFreeMotion.from_state(w * m.P_psi / P_psi, I_B)


def tumbler_curve(m, t):
    q = m.attitude(t, np.array([1.0, 0.0, 0.0, 0.0]))
    return ellipsoid(np.einsum("nij,j->ni", quat_to_dcm(q), U_N))


@pytest.mark.parametrize("direction, regime", [([0.5, 0.3, 1.0], "SAM"), ([1.0, 0.5, 0.3], "LAM")])
def test_tumbler_lines_are_combinations_of_the_true_frequencies(direction, regime):
    """Noise-free SAM and LAM: tumbling (ΔBIC > 10); every line is n_φ/P_φ + n_ψ/P_ψ with |n| <= 8,
    and 1/P1, 1/P2 are such combinations to 4σ + 0.01/span (the order-3 model's truncation bias)."""
    m = tumbler(direction)
    assert m.regime == regime
    r = analyze_periods(T4H, tumbler_curve(m, T4H))
    assert r.classification == "tumbling" and r.delta_bic > TUMBLING_DELTA_BIC and r.period_kind == "P1"
    rel = r.relation(m.P_phi, m.P_psi)
    assert rel["all_explained"], rel
    for P, e, key in zip(r.periods, r.periods_err, ("f1", "f2")):
        n = rel[key]
        f_true = abs(n[0] / m.P_phi + n[1] / m.P_psi)
        assert abs(1 / P - f_true) <= 4 * e / P ** 2 + 0.01 / r.span


def test_two_independent_frequencies_give_the_basis_and_the_labels():
    """Lines 2f1, f2, 2f1 + f2, 2(f1 − f2) of two incommensurate frequencies: P1 = 1/(2f1), P2 = 1/f2."""
    f1, f2 = 1 / 900.0, 1 / 1530.0
    t = np.arange(0.0, 4 * 3600.0, 4.0)
    y = (1 + 0.3 * np.cos(2 * np.pi * 2 * f1 * t) + 0.2 * np.cos(2 * np.pi * (2 * f1 + f2) * t + 0.3)
         + 0.1 * np.cos(2 * np.pi * f2 * t) + 0.05 * np.cos(2 * np.pi * 2 * (f1 - f2) * t))
    r = analyze_periods(t, y)
    assert r.classification == "tumbling"
    np.testing.assert_allclose(r.periods, [450.0, 1530.0], rtol=1e-6)
    assert sorted(ln.label() for ln in r.lines) == sorted(["f1", "f2", "f1 + f2", "f1 - 2f2"])


def test_uniform_with_noise_is_not_tumbling():
    t = np.arange(0.0, 4 * 3600.0, 10.0)
    y = harmonics(t, 1100.0, [0.05, 0.3, 0.05])
    s = np.full_like(y, 0.02)
    r = analyze_periods(t, y + s * np.random.default_rng(3).normal(size=t.size), s)
    assert r.classification == "uniform"


def test_short_span_is_flagged():
    """A 900-s rotation seen for 1500 s (1.7 cycles) is below the two cycles a period needs."""
    t = np.arange(0.0, 1500.0, 5.0)
    r = analyze_periods(t, harmonics(t, 900.0, [0.05, 0.3]))
    assert r.status == "short_span" and "observe at least" in r.message


def test_noise_only_is_no_signal():
    t = np.arange(0.0, 3600.0, 5.0)
    r = analyze_periods(t, 1 + 0.01 * np.random.default_rng(0).normal(size=t.size), 0.01)
    assert r.status == "no_signal" and r.classification == "undetermined" and math.isnan(r.period)


def test_sidereal_conversion():
    """f_sid = f_syn + ω_PAB/2π: a bisector turning with the body at 1e-5 rad/s shortens P."""
    r = analyze_periods(T4H, ellipsoid(spin(1500.0, T4H)))
    s = r.to_sidereal(1e-5)
    np.testing.assert_allclose(1 / s.period, 1 / r.period + 1e-5 / (2 * math.pi), rtol=1e-12)
    assert s.frame == "sidereal" and "sidereal rotation period" in s.summary()


def test_bad_input_names_the_parameter():
    with pytest.raises(ParameterError, match="flux"):
        analyze_periods(np.arange(30.0), np.ones(29))
    with pytest.raises(ParameterError, match="sigma"):
        analyze_periods(np.arange(30.0), np.ones(30), -1.0)
    with pytest.raises(ParameterError, match="backend"):
        analyze_periods(np.arange(30.0), np.ones(30), backend="fft")


def test_backends_agree():
    """nifty-ls (when installed) and astropy give the same analysis: the single-term searches only
    seed the least-squares fits, so the periods agree to 1e-9 relative."""
    pytest.importorskip("nifty_ls")
    y = harmonics(T4H, 1300.0, [0.05, 0.3, 0.04])
    a, b = analyze_periods(T4H, y, backend="astropy"), analyze_periods(T4H, y, backend="nifty-ls")
    np.testing.assert_allclose(a.period, b.period, rtol=1e-9)
    assert (a.harmonic, a.classification, b.backend) == (b.harmonic, b.classification, "nifty-ls")
    with pytest.raises(ParameterError, match="at least 20"):
        analyze_periods(np.arange(10.0), np.ones(10))


@settings(max_examples=4)
@given(shift=st.floats(-1e7, 1e7), scale=st.floats(1e-3, 1e3))
def test_period_invariant_under_time_shift_and_flux_scaling(shift, scale):
    """The periods depend neither on the time origin nor on the flux unit (to 1e-7 relative:
    rounding of t + shift at |shift| <= 1e7 s is ~1e-9 s per sample)."""
    t = np.arange(0.0, 3 * 3600.0, 8.0)
    y = harmonics(t, 700.0, [0.1, 0.3, 0.05])
    base = analyze_periods(t, y)
    moved = analyze_periods(t + shift, y * scale)
    np.testing.assert_allclose(moved.period, base.period, rtol=1e-7)
    assert moved.harmonic == base.harmonic and moved.classification == base.classification


def test_a_multiplicative_night_trend_is_divided_out():
    """A 12-h night whose phase function dims the ellipsoid tenfold towards both ends (exactly
    exp(quadratic) in t): read as is, the trend is the strongest line (one cycle per span, status
    short_span); with ``detrend=2`` the ln-flux quadratic divides it out exactly and the rotation
    period is recovered as without a trend (noise-free: 1e-6 relative, as above)."""
    T = 12 * 3600.0
    t = np.arange(0.0, T, 10.0)
    y = ellipsoid(spin(1500.0, t)) * 10 ** (-((t - T / 2) / (T / 2)) ** 2)
    raw = analyze_periods(t, y)
    assert raw.status == "short_span" and raw.period > T / 2, raw.summary()
    r = analyze_periods(t, y, detrend=2)
    assert r.status == "ok" and r.detrend == 2 and (r.classification, r.harmonic) == ("uniform", 2), r.summary()
    np.testing.assert_allclose([r.period, r.dominant_period], [1500.0, 750.0], rtol=1e-6)


def test_detrend_needs_a_flux():
    t = np.arange(0.0, 7200.0, 10.0)
    with pytest.raises(ParameterError, match="detrend"):
        analyze_periods(t, -1.0 - 0.1 * np.cos(2 * np.pi * t / 600.0), detrend=2)
    with pytest.raises(ParameterError, match="detrend"):
        analyze_periods(t, 1.0 + 0.1 * np.cos(2 * np.pi * t / 600.0), detrend=-1)


@pytest.mark.parametrize("omega_B, regime", [([0.00302077, 0.0, 0.00451193], "SAM"),
                                             ([0.00615224, 0.0, 0.00401351], "LAM")])
@pytest.mark.parametrize("seed", [7, 8, 9])
def test_a_tumbler_with_nearly_commensurate_lines_is_not_called_uniform(omega_B, regime, seed):
    """Two tumblers (P_phi/P_psi = 0.370, 0.482) whose 4-h light curves (1 % noise) a single period
    with 12 harmonics nearly explains: read without errors they come out uniform; with the errors
    given, the single-period fit's reduced chi2 rejects it, so the answer is tumbling or, when no
    two-period model wins either, undetermined with status poor_fit, never uniform."""
    m = TorqueFreeMotion.from_state(np.array(omega_B), I_B)
    assert m.regime == regime
    t = np.arange(0.0, 4 * 3600.0, 10.0)
    u = np.einsum("nij,j->ni", quat_to_dcm(m.attitude(t, np.array([1.0, 0, 0, 0]))), U_N)
    y = ellipsoid(u)
    sigma = np.full_like(y, 0.01 * float(np.mean(y)))
    r = analyze_periods(t, y + sigma * np.random.default_rng(seed).normal(size=t.size), sigma)
    assert r.classification != "uniform", r.summary()
    if r.classification == "undetermined":
        assert r.status == "poor_fit" and "reduced chi2" in r.message, r.summary()


def test_a_trend_as_the_strongest_line_is_harmonic_0_not_a_harmonic_of_the_rotation():
    """The night above read as is: its strongest line is the trend (57 ks, 0.76 cycles in the span). It
    is no harmonic of the rotation, so the analysis says "trend" with harmonic 0 (before, the rounding
    f_dom / f_rot of the trend-based 'rotation' gave harmonic 2). Divided out (``detrend=2``), the
    strongest line is the rotation's 2nd harmonic, and the trend's own semi-amplitude is reported: it
    equals (ptp(T)/2) / mean(T) x mean(y / T) for the exact trend T = 10^(-x^2) (the fitted trend is T up
    to a constant, which cancels in its ratio to the line amplitude; 1e-3 relative: the quadratic fitted to
    ln(flux) also takes the projection of ln y's 29 rotation cycles onto it, 3e-4 measured), so that the
    trend dominating the light curve is said too."""
    T = 12 * 3600.0
    t = np.arange(0.0, T, 10.0)
    trend = 10 ** (-((t - T / 2) / (T / 2)) ** 2)
    y0 = ellipsoid(spin(1500.0, t))
    raw = analyze_periods(t, y0 * trend)
    assert (raw.dominant_kind, raw.harmonic) == ("trend", 0), raw.summary()
    assert raw.dominant_period * 2 > raw.span and "trend (harmonic 0)" in raw.summary()
    assert raw.dominant_label().startswith("trend (harmonic 0)")
    r = analyze_periods(t, y0 * trend, detrend=2)
    plain = analyze_periods(t, y0)
    assert (r.dominant_kind, r.harmonic, plain.trend_amplitude, plain.trend_dominates) == ("harmonic", 2, 0.0, False)
    expected = 0.5 * np.ptp(trend) / np.mean(trend) * np.mean(y0) / plain.lines[0].amplitude
    np.testing.assert_allclose(r.trend_amplitude / r.lines[0].amplitude, expected, rtol=1e-3)
    assert r.trend_dominates and r.dominant_label().startswith("trend (harmonic 0): the divided-out degree-2 trend")
    assert "(harmonic 2)" in r.dominant_label()
    assert plain.dominant_label() == "harmonic 2"

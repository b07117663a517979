"""Period analysis of a light curve (public API): a function of (t, flux[, sigma]) alone.

:func:`analyze_periods` works on any light curve — spinevo's synthetic ones, an observer's
photometry, a test signal — and returns a frozen :class:`PeriodAnalysis` that always says which
period it reports. It does what light-curve observers do:

* **Uniform rotator.** A single-term Lomb–Scargle periodogram finds the strongest line f_dom
  (the dominant light-curve period). Harmonic series with fundamental f_dom/k, k = 1, 2, 4 (the
  periods P/2, P, 2P of the double-peaked reading), each with ``k m`` harmonics so that all reach
  the same highest frequency ``m f_dom`` (nested models), are started from astropy's multi-term
  ``LombScargle`` (``nterms = k m >= 2``) and refined by least squares; the lowest Bayesian
  information criterion (BIC) picks the fundamental period (the harmonic-ambiguity check: a
  significant χ² drop at twice the period means the halves of the light curve differ). A strongest
  line at another harmonic of the rotation (the 3rd of a three-fold glint pattern) is found through
  the commensurability test of the tumbler search below: more candidates k here (3, 5, 6 were tried)
  let the denser combs of f_dom/k read nearly commensurate tumblers of a 4-h window (P_φ/P_ψ near
  5 : 2, ~10 cycles) as uniform. Then the
  **double-peaked rule**: a rotating elongated or flat body shows two maxima per rotation, so if
  the fitted light curve shows one maximum per fundamental period, the rotation period is taken
  as twice it (``double_peaked_rule`` says that the rule, not the data, chose the factor 2); two
  or more maxima leave it as is. ``harmonic`` states which harmonic of the rotation the dominant
  line is. Significant residual lines at higher harmonics of the same period (sharp glints) extend
  the series, up to 40 harmonics.
* **Tumbler.** When a significant residual line is not a harmonic, lines are extracted by
  prewhitening: the strongest single-term line of the residual (or one of its spectral-window
  aliases, e.g. ±1/day for nightly windows, whichever fits better) is fitted jointly with the
  previous ones and removed, until the next is not significant or below 1e-3 of the first; all
  line frequencies are then refined together. The two fundamental frequencies f1 >= f2 are the
  pair, built from the lines, their halves and their differences, that explains the most line
  power as n1 f1 + n2 f2 with |n1|, |n2| <= 4 (the simplest integers winning ties), refined by a
  least-squares fit of the two-period Fourier series of order 3 in (f1, f2) to the light curve.
  **Commensurate pairs are one period**: when the fitted f1 : f2 = p : q within their errors
  (|q f1 − p f2| <= 3 sqrt((q σ1)² + (p σ2)²), coprime p >= q, p <= 12) and the common fundamental
  f0 = f1/p = f2/q holds at least two cycles in the span, the two-period series is a harmonic series
  of f0 whose terms coincide in pairs, i.e. the light curve repeats with the single period 1/f0 — a
  uniform rotator whose strongest line is not its 1st, 2nd or 4th harmonic (three glints per turn
  gave the pair P/9, P; seven gave P/6, P/5; the GOES-8 history's 2015 night, detrended, 10.79 s
  and 21.57 s). No two-period model exists then (ΔBIC NaN): the BIC would reward the duplicated
  terms for fitting the night's slow amplitude changes (it did, by ΔBIC > 10, in that night). The
  single-period series at f0, with harmonics up to the highest line (extended as above), replaces
  the uniform model when its BIC is lower. When no pair exists (every candidate pair nearly
  rational: lines at P, P/2, P/3, P/4 with P/3 strongest), the strongest line and the strongest line
  that is no harmonic of the single period are tested in the same way. The 3σ test, not the frequency resolution, decides: two
  frequencies close to 3 : 1 whose lines are resolved over the span (f1 = 3 f2 + 1/span, 1 % noise)
  stay a tumbler. An incommensurate pair lands within 3σ of one of the ratios p/q with chance ~6 σ_r
  times the number of such ratios per unit ratio (σ_r the ratio's error): small for resolved lines,
  not for a slow frequency seen for a few cycles (a SAM with P2 = 4377 ± 19 s over 4 h fell within
  3σ of 11 : 2), which the two-cycle condition on f0 excludes (f0 = 1/8769 s there); with known
  errors, a wrong single period is still rejected by the reduced χ² below. A fit that drives f2
  below half the lowest searched frequency (the night's trend taken as a line) is no two-period
  solution either. This is the two-period analysis of Pravec et al. (2005): a tumbler's light
  curve is a Fourier series in two frequencies 1/P1, 1/P2, which are small-integer combinations
  of the precession and rotation frequencies 1/P_φ, 1/P_ψ; which combination, the light curve
  alone does not say (observers decide it with a physical model): :meth:`PeriodAnalysis.relation`
  expresses every line and 1/P1, 1/P2 in a given (P_φ, P_ψ), and
  :meth:`PeriodAnalysis.dynamical_periods` (:func:`basis_match`) identifies the integer basis
  (1/P1, 1/P2) = M (1/P_φ, 1/P_ψ) at a reference (P_φ, P_ψ) within 3σ and solves (P_φ, P_ψ) from the
  fitted fundamentals, with propagated errors and the look-elsewhere chance of a match
  (:func:`basis_chance`; refused above 1 %).
* **Classification** (stated criterion): tumbling when the two-period model beats the best
  single-period harmonic series by ΔBIC = BIC_uniform − BIC_tumbling > 10 ("very strong"
  evidence, Kass & Raftery 1995); uniform otherwise, including when every detected line is a
  harmonic of the single period or the two frequencies found are commensurate (no two-period model
  exists, ΔBIC reported as NaN) — unless, with
  known errors (``sigma``), that single-period fit is rejected: reduced χ² above 1 + 5 sqrt(2/dof)
  (five standard deviations of a right model's χ²). Then the classification is "undetermined"
  with status ``"poor_fit"``: neither model explains the light curve (e.g. a tumbler whose lines
  are nearly commensurate over the span: a SAM of 14° nutation seen for 4 h was read as uniform
  with reduced χ² 1.8). The residual power fraction left by the best single-period fit is
  reported too.

Uncertainties: every period's 1-σ error comes from the covariance (JᵀJ)⁻¹ of the least-squares
fit of its model (the harmonic series for a rotation period, the joint line fit for the dominant
line, the two-period series for P1, P2), i.e. the curvature of χ² at its minimum (Δχ² = 1, the
Cramér–Rao bound), scaled by the reduced χ² when it exceeds 1 (or always, when no ``sigma`` is
given: then the residual scatter is the noise estimate). A systematic misfit (a truncated
series) is not white noise: its bias can exceed σ for noise-free curves. Periods are **apparent**
(synodic: what the light curve repeats with); :meth:`PeriodAnalysis.to_sidereal` applies the
phase-angle-bisector correction (Harris et al. 1984) for a uniform rotator.

Trend: ``detrend = d`` divides the flux by exp of a degree-d polynomial fitted to ln(flux), the
nightly phase-angle trend of a ground-based light curve (which otherwise is the strongest line,
at about one cycle per span); the lines searched then start at two cycles per span. A trend is
never reported as a harmonic of the rotation: when the strongest line holds fewer than two cycles
in the span, or (uniform) lies below half the rotation frequency, ``dominant_kind`` is ``"trend"``
and ``harmonic`` 0; the divided-out trend's semi-amplitude is ``trend_amplitude``, and
:meth:`PeriodAnalysis.dominant_label` says "trend (harmonic 0)" when it exceeds every line's.

Validity: a reported period needs at least two cycles in the light curve's span; below that
the status is ``"short_span"`` with a message naming the span and the period. No significant
line at all gives status ``"no_signal"`` (Baluev false-alarm probability > 1e-3).

References
----------
.. [1] P. Pravec et al., "Tumbling asteroids", Icarus 173, 108–131, 2005.
.. [2] A. W. Harris et al., Icarus 57, 251–258, 1984: the phase-angle bisector (PAB) and the
   synodic–sidereal difference. Journal, volume, pages and year as the JPL Horizons manual cites
   it ("Phase angle and bisector"); the title could not be checked here and is not given.
.. [3] J. T. VanderPlas, "Understanding the Lomb–Scargle periodogram", ApJS 236, 16, 2018.
.. [4] R. E. Kass, A. E. Raftery, "Bayes factors", J. Am. Stat. Assoc. 90, 773–795, 1995.
.. [5] G. Schwarz, "Estimating the dimension of a model", Ann. Stat. 6, 461–464, 1978 (BIC).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from spinevo.errors import ParameterError, check

__all__ = ["analyze_periods", "PeriodAnalysis", "Line", "BACKENDS", "TUMBLING_DELTA_BIC", "DynamicalPeriods",
           "basis_match", "basis_chance", "BASIS_N_MAX", "BASIS_SIGMAS", "BASIS_CHANCE_MAX"]

#: Periodogram back ends for the single-term searches (the multi-term fits always use astropy):
#: "auto" is nifty-ls when that optional package is installed, astropy otherwise.
BACKENDS = ("auto", "astropy", "nifty-ls")
#: ΔBIC above which the two-period model wins: "very strong" on the Kass & Raftery (1995) scale.
TUMBLING_DELTA_BIC = 10.0
_N_MAX = 4          # largest |n1|, |n2| of a line's combination n1 f1 + n2 f2
_TUMBLER_ORDER = 3  # order of the two-period Fourier series (terms j f1 + k f2 with |j|, k <= 3)
_SUBHARMONICS = (1, 2, 4)  # f_dom / k tried in the ambiguity check: periods P_dom, 2 P_dom, 4 P_dom (P/2, P, 2P)
_COMMENSURATE_MAX = 12  # largest p of a ratio f1 : f2 = p : q (within 3σ) that makes two frequencies one period's harmonics
_FAP = 1e-3         # false-alarm probability below which a line is significant
_MIN_CYCLES = 2.0   # cycles of a reported period the span must hold
_H_MAX = 40         # highest harmonic of a single period the uniform model may need (sharp glints)
_MATCH = 0.2        # a line matches a combination within _MATCH / span + 3 σ_f (a fifth of a resolution element)
_POOR_FIT_SIGMAS = 5.0  # with known errors, a single-period fit whose reduced χ² exceeds 1 by this many of its
                        # standard deviations sqrt(2/dof) is rejected (a 3e-7 chance for a right model)
#: Largest |a|, |b| of a fundamental's combination a/P_φ + b/P_ψ in :func:`basis_match` (the order bound;
#: the same as the lines' |n1|, |n2| <= 4 in (f1, f2)): see :func:`basis_chance` for why 4.
BASIS_N_MAX = 4
#: A fundamental matches a lattice member a/P_φ + b/P_ψ within this many of its 1-σ errors.
BASIS_SIGMAS = 3.0
#: Largest look-elsewhere chance (:func:`basis_chance`) at which a basis match is accepted: above it,
#: unrelated frequencies would match as often as 1 in 100, and the match says nothing.
BASIS_CHANCE_MAX = 0.01


@dataclass(frozen=True)
class Line:
    """One detected periodogram line.

    Attributes
    ----------
    frequency, frequency_err : float
        Line frequency and its 1-σ error, Hz.
    amplitude : float
        Semi-amplitude of the fitted sinusoid, in flux units.
    n1, n2 : int or None
        The line is ``n1 f1 + n2 f2`` (tumbler) or ``n1 f_rot`` with ``n2 = 0`` (uniform
        rotator); None when no small-integer combination explains it.
    """

    frequency: float
    frequency_err: float
    amplitude: float
    n1: int | None = None
    n2: int | None = None

    def label(self) -> str:
        """The combination as text, e.g. ``2 f1 - f2`` (``?`` when unexplained)."""
        if self.n1 is None:
            return "?"
        parts = []
        for n, name in ((self.n1, "f1"), (self.n2, "f2")):
            if n:
                sign = "-" if n < 0 else ("+" if parts else "")
                parts.append(f"{sign}{'' if abs(n) == 1 else abs(n)}{name}" if not parts
                             else f" {sign} {'' if abs(n) == 1 else abs(n)}{name}")
        return "".join(parts) or "0"


@dataclass(frozen=True)
class DynamicalPeriods:
    """(P_φ, P_ψ) solved from a two-period solution (f1, f2) in an integer basis (:func:`basis_match`).

    Attributes
    ----------
    status : str
        ``"ok"``; ``"no_match"`` (no basis of order <= ``n_max`` within ``n_sigma`` errors of both
        fundamentals), ``"ambiguous"`` (a match, but unrelated frequencies would match as often as
        ``chance`` > :data:`BASIS_CHANCE_MAX`: the error bars are too wide for the order bound) or
        ``"not_tumbling"`` (no two-period solution); periods are NaN unless ``"ok"``.
    message : str
        Why, when the status is not ``"ok"``, with the remedy.
    P_phi, P_phi_err, P_psi, P_psi_err : float
        Precession and rotation periods solved from (f1, f2) and their propagated 1-σ errors, s.
    matrix : tuple or None
        ``((a1, b1), (a2, b2))``: f1 = a1/P_φ + b1/P_ψ, f2 = a2/P_φ + b2/P_ψ (the reference's basis);
        also given for ``"ambiguous"``.
    z : tuple of 2 float
        (f_i − a_i/P_φ − b_i/P_ψ) / σ_i of the match at the reference (P_φ, P_ψ) (NaN without one).
    chance : float
        Look-elsewhere probability that an unrelated pair of frequencies with these errors matches some
        basis of this order (:func:`basis_chance`).
    """

    status: str
    message: str
    P_phi: float = math.nan
    P_phi_err: float = math.nan
    P_psi: float = math.nan
    P_psi_err: float = math.nan
    matrix: tuple | None = None
    z: tuple = (math.nan, math.nan)
    chance: float = math.nan

    def label(self) -> str:
        """The basis in words, e.g. ``f1 = 4/P_phi + 4/P_psi, f2 = 2/P_phi (chance 1.3e-04)``."""
        if self.matrix is None:
            return self.status
        text = ", ".join(f"{name} = {_combo_text(a, b)}" for name, (a, b) in zip(("f1", "f2"), self.matrix))
        return text + f" (chance {self.chance:.2g})" + ("" if self.status == "ok" else f": {self.status}")


@dataclass(frozen=True)
class PeriodAnalysis:
    """What :func:`analyze_periods` found, with the statement of which period is reported.

    Attributes
    ----------
    status, message : str
        ``"ok"``, ``"short_span"`` (a reported period has fewer than two cycles in the span),
        ``"poor_fit"`` (with known errors, the single-period fit is rejected and no two-period model
        wins) or ``"no_signal"`` (no significant line), and an explanation naming the limit and remedy.
    classification : str
        ``"uniform"``, ``"tumbling"`` or ``"undetermined"`` (no signal, or a poor fit).
    criterion : str
        The classification criterion, in words.
    delta_bic : float
        BIC_uniform − BIC_tumbling (NaN when no two-period model exists); tumbling if > 10.
    residual_fraction_uniform : float
        Residual power (χ²) left by the best single-period multi-harmonic fit, over the χ² of a
        constant: 0 for a perfect single-period fit, near 1 for no periodic signal.
    period, period_err : float
        The reported period and its 1-σ error, s: the rotation period (uniform), P1 (tumbling).
    period_kind : str
        ``"rotation"`` (uniform, after the double-peaked rule), ``"P1"`` (tumbling; see
        :attr:`periods`) or ``"none"``.
    frame : str
        ``"synodic"`` (apparent, as the light curve repeats) or ``"sidereal"`` (after
        :meth:`to_sidereal`).
    dominant_period, dominant_period_err : float
        Period of the strongest single-harmonic line (``lightcurve_dominant``) and its error, s
        (a trend's when ``dominant_kind`` is ``"trend"``; :meth:`strongest_periodic_line` skips it).
    harmonic : int
        The dominant line is this harmonic of the rotation frequency (uniform; 2 for a
        double-peaked light curve); 0 for a tumbler, and 0 when the dominant line is a trend
        (``dominant_kind == "trend"``), never a harmonic number rounded from a trend.
    fundamental_period : float
        Fundamental period of the single-period model chosen by the χ²/BIC comparison, s.
    double_peaked_rule : bool
        True when the factor 2 between the fundamental and the rotation period was set by the
        double-peaked rule (one maximum per fundamental period), not by the data.
    subharmonic_chi2 : tuple of (int, float, float)
        ``(k, chi2, BIC)`` of the nested models with fundamental f_dom / k.
    periods, periods_err : tuple of 2 float
        (P1, P2) = (1/f1, 1/f2), P1 <= P2, and errors, s (NaN for a uniform rotator).
    lines : tuple of Line
        Detected lines, strongest first, with their identification.
    n_samples : int
        Finite samples used.
    span : float
        Time span of the light curve, s.
    backend : str
        Periodogram back end of the single-term searches.
    detrend : int
        Degree of the polynomial trend removed before the analysis (0: none).
    dominant_kind : str
        What the dominant (strongest) line is: ``"harmonic"`` (of the rotation, uniform),
        ``"combination"`` (tumbler: n1 f1 + n2 f2), ``"trend"`` (fewer than two cycles in the span,
        or below half the rotation frequency: no harmonic of the rotation; ``harmonic`` is 0) or
        ``"none"`` (no signal).
    trend_amplitude : float
        Semi-amplitude of the divided-out trend (``detrend``) in the units of the detrended flux, 0
        without; :attr:`trend_dominates` when it exceeds the strongest line's amplitude.
    """

    status: str
    message: str
    classification: str
    criterion: str
    delta_bic: float
    residual_fraction_uniform: float
    period: float
    period_err: float
    period_kind: str
    frame: str
    dominant_period: float
    dominant_period_err: float
    harmonic: int
    fundamental_period: float
    double_peaked_rule: bool
    subharmonic_chi2: tuple
    periods: tuple
    periods_err: tuple
    lines: tuple
    n_samples: int
    span: float
    backend: str = "astropy"
    bisector_rate: float = field(default=0.0)
    detrend: int = 0
    dominant_kind: str = "harmonic"
    trend_amplitude: float = 0.0

    @property
    def trend_dominates(self) -> bool:
        """True when the divided-out trend's semi-amplitude exceeds the strongest line's: the light curve's
        strongest variation was the trend (harmonic 0), not a line of the rotation."""
        return bool(self.lines) and self.trend_amplitude > self.lines[0].amplitude

    def dominant_label(self) -> str:
        """What the strongest component is, in words: ``"harmonic 2"``, ``"combination 2f1 - f2"``, or
        ``"trend (harmonic 0)"`` — a line of fewer than two cycles or below the rotation's harmonics, or
        the divided-out trend when it is stronger than every line (then the strongest line follows)."""
        if self.dominant_kind == "none" or not self.lines:
            return "none"
        if self.dominant_kind == "trend":
            return f"trend (harmonic 0): a line of {self.dominant_period:.5g} s"
        line = (f"harmonic {self.harmonic}" if self.dominant_kind == "harmonic"
                else f"combination {self.lines[0].label()}")
        if self.trend_dominates:
            return (f"trend (harmonic 0): the divided-out degree-{self.detrend} trend, "
                    f"{self.trend_amplitude / self.lines[0].amplitude:.3g} x the strongest line ({line})")
        return line

    def strongest_periodic_line(self):
        """The strongest line holding at least two cycles in the span (a trend line skipped), or None."""
        return next((ln for ln in self.lines if ln.frequency * self.span >= _MIN_CYCLES), None)

    @property
    def rotation_period(self) -> float:
        """Rotation period of a uniform rotator, s (NaN for a tumbler)."""
        return self.period if self.period_kind == "rotation" else math.nan

    def relation(self, P_phi: float, P_psi: float, *, n_max: int = 2 * _N_MAX, rtol: float | None = None):
        """Express every line and (1/P1, 1/P2) as ``n_φ/P_φ + n_ψ/P_ψ`` with |n| <= ``n_max``.

        Parameters
        ----------
        P_phi, P_psi : float
            Precession and rotation periods, s (e.g. the dynamics' ``period_precession``,
            ``period_omega``).
        rtol : float, optional
            Match tolerance on frequency, relative to the frequency resolution 1/span (default
            0.2, a fifth of a resolution element), plus three line-frequency errors.

        Returns
        -------
        dict
            ``"lines"``: list of ``(frequency, (n_phi, n_psi) or None)``; ``"f1"``, ``"f2"``:
            ``(n_phi, n_psi)`` or None; ``"all_explained"``: bool.
        """
        check(P_phi > 0 and math.isfinite(P_phi), "P_phi", P_phi, "a positive finite period in s")
        check(P_psi > 0 and math.isfinite(P_psi), "P_psi", P_psi, "a positive finite period in s")
        res = (_MATCH if rtol is None else rtol) / self.span
        basis = (1.0 / P_phi, 1.0 / P_psi)
        out = []
        for ln in self.lines:
            out.append((ln.frequency, _combination(ln.frequency, basis, res + 3 * ln.frequency_err, n_max)))
        f12 = [None, None]
        for i, (P, e) in enumerate(zip(self.periods, self.periods_err)):
            if math.isfinite(P):
                f12[i] = _combination(1 / P, basis, res + 3 * e / P ** 2, n_max)
        return {"lines": out, "f1": f12[0], "f2": f12[1],
                "all_explained": all(c is not None for _, c in out)}

    def dynamical_periods(self, P_phi: float, P_psi: float, *, n_max: int = BASIS_N_MAX,
                          n_sigma: float = BASIS_SIGMAS) -> DynamicalPeriods:
        """(P_φ, P_ψ) from this two-period solution, in the integer basis that relates its fundamentals
        to a reference (P_φ, P_ψ), e.g. the dynamics' (:func:`basis_match`; status ``"not_tumbling"``
        without a two-period solution)."""
        if self.period_kind != "P1":
            return DynamicalPeriods("not_tumbling", f"the analysis reports {self.period_kind!r}, not a two-period "
                                    "solution: no (P_phi, P_psi) to solve")
        (P1, P2), (E1, E2) = self.periods, self.periods_err
        return basis_match((1 / P1, 1 / P2), (E1 / P1 ** 2, E2 / P2 ** 2), P_phi, P_psi, n_max=n_max,
                           n_sigma=n_sigma)

    def to_sidereal(self, bisector_rate: float) -> "PeriodAnalysis":
        """The same analysis with the rotation period converted from synodic to sidereal.

        Parameters
        ----------
        bisector_rate : float
            Rate of the phase-angle bisector about the spin axis, rad/s, positive in the sense
            of the rotation (e.g. from L's geometry, ``spinevo.observation``).

        Notes
        -----
        f_sidereal = f_synodic + ω_PAB / (2π): when the bisector turns with the body, the body
        must turn further to show the same face, so the apparent period is longer (Harris et
        al. 1984). Defined for a uniform rotator only; a tumbler's lines need the (P_φ, P_ψ)
        identification first.
        """
        if self.period_kind != "rotation":
            raise ParameterError(f"to_sidereal: the analysis reports {self.period_kind!r}, not a rotation "
                                 "period; the bisector correction is defined for a uniform rotator")
        check(self.frame == "synodic", "frame", self.frame, "a synodic analysis (convert once)")
        check(math.isfinite(bisector_rate), "bisector_rate", bisector_rate, "a finite rate in rad/s")
        f = 1.0 / self.period + bisector_rate / (2 * math.pi)
        check(f > 0, "bisector_rate", bisector_rate,
              f"a rate below the rotation rate 2π/P = {2 * math.pi / self.period:.3g} rad/s in magnitude")
        P = 1.0 / f
        return replace(self, period=P, period_err=self.period_err * (P / self.period) ** 2,
                       frame="sidereal", bisector_rate=float(bisector_rate))

    def summary(self) -> str:
        """A few lines for people: classification, the reported period(s), lines, status."""
        def fmt(P, e):
            return f"{P:.6g} ± {e:.2g} s" if math.isfinite(P) else "n/a"
        trend = f", ln-flux trend of degree {self.detrend} divided out" if self.detrend else ""
        out = [f"period analysis ({self.n_samples} samples over {self.span:.6g} s, {self.backend}{trend}): "
               f"{self.classification}; status {self.status}" + (f" ({self.message})" if self.message else "")]
        out.append(f"  criterion: {self.criterion}; ΔBIC = {self.delta_bic:.4g}, residual fraction after the "
                   f"best single-period fit = {self.residual_fraction_uniform:.3g}")
        out.append(f"  dominant line (lightcurve_dominant, {self.frame}): "
                   f"{fmt(self.dominant_period, self.dominant_period_err)}; strongest component: "
                   f"{self.dominant_label()}")
        if self.period_kind == "rotation":
            rule = " (factor 2 from the double-peaked rule)" if self.double_peaked_rule else ""
            what = ("a trend (harmonic 0), not a harmonic of the rotation" if self.dominant_kind == "trend"
                    else f"harmonic {self.harmonic}")
            out.append(f"  reported: {self.frame} rotation period {fmt(self.period, self.period_err)}; the "
                       f"dominant line is {what}{rule}")
        elif self.period_kind == "P1":
            out.append(f"  reported: {self.frame} two-period solution P1 = {fmt(self.periods[0], self.periods_err[0])}"
                       f", P2 = {fmt(self.periods[1], self.periods_err[1])} (combinations of 1/P_phi, 1/P_psi)")
        if self.lines:
            out.append("  lines: " + ", ".join(f"{1 / ln.frequency:.5g} s [{ln.label()}]" for ln in self.lines))
        return "\n".join(out)


# ----------------------------------------------------------------------------- the analysis
def analyze_periods(t, flux, sigma=None, *, f_min: float | None = None, f_max: float | None = None,
                    nterms: int = 3, oversample: int = 5, max_lines: int = 10,
                    backend: str = "auto", detrend: int = 0) -> PeriodAnalysis:
    """Periods of a light curve: uniform-rotator and tumbler analysis, and the classification.

    Parameters
    ----------
    t : array_like (N,)
        Sample times, s (any origin; unsorted allowed).
    flux : array_like (N,)
        Brightness (flux or any linear brightness unit; magnitudes work too for the periods).
        Non-finite samples (e.g. the object not visible) are dropped.
    sigma : array_like (N,) or float, optional
        1-σ flux errors (> 0). Without it the residual scatter sets the errors.
    f_min, f_max : float, optional
        Frequency range searched for the dominant line, Hz. Defaults: one cycle per span, and
        half the median sampling rate (the pseudo-Nyquist frequency of uneven sampling).
    nterms : int
        Harmonics of the dominant line in the multi-harmonic models (>= 2).
    oversample : int
        Frequency-grid points per resolution element 1/span (>= 3).
    max_lines : int
        Most lines extracted by prewhitening (>= 2).
    backend : {"auto", "astropy", "nifty-ls"}
        Single-term periodogram back end; ``"nifty-ls"`` needs the optional ``nifty-ls`` package
        (a NUFFT periodogram, ~10x faster than astropy's for 1e4 samples, same power); ``"auto"``
        takes it when installed. Results agree between back ends to the frequency grid's rounding.
    detrend : int
        Degree of a polynomial in time fitted to ln(flux) whose exponential divides the flux (and
        ``sigma``) before the analysis, 0 for none; needs a flux (mostly positive samples). A
        ground-based light curve of a satellite carries the night's phase-angle trend (a factor
        of ~10 in flux between phase angles 20 and 110 deg), which multiplies the light curve and
        which a periodogram otherwise reads as a line of about one cycle per span; observers remove
        it the same way (a nightly trend in magnitude). With ``detrend > 0`` the default ``f_min``
        is 2/span: a slower line cannot be told from the trend (and would fail the two-cycle rule).
        The trend is fitted before the analysis, not with its models: over a few cycles it takes
        part of the signal, and dividing by it modulates the light curve (a uniform rotator seen
        for 7 cycles with 0.5 % noise was then classified tumbling); use it on spans of many
        cycles (the test in ``tests/observation/test_periods.py`` has 57).

    Returns
    -------
    PeriodAnalysis
    """
    t, y, dy = _inputs(t, flux, sigma)
    check(isinstance(nterms, int) and nterms >= 2, "nterms", nterms, "an integer >= 2")
    check(isinstance(oversample, int) and oversample >= 3, "oversample", oversample, "an integer >= 3")
    check(isinstance(max_lines, int) and max_lines >= 2, "max_lines", max_lines, "an integer >= 2")
    check(backend in BACKENDS, "backend", backend, f"one of {', '.join(BACKENDS)}")
    check(isinstance(detrend, int) and 0 <= detrend <= 6, "detrend", detrend,
          "a polynomial degree 0..6 (0: no detrending)")
    if backend == "auto":
        try:
            import nifty_ls  # noqa: F401

            backend = "nifty-ls"
        except ImportError:
            backend = "astropy"
    elif backend == "nifty-ls":
        try:
            import nifty_ls  # noqa: F401
        except ImportError:
            raise ParameterError("backend = 'nifty-ls' is invalid: the optional package nifty-ls is not "
                                 "installed (pip install nifty-ls); use backend = 'astropy'") from None
    t = t - t.min()  # periods do not depend on the origin; a small origin keeps the phases accurate
    span = float(t.max())
    n = t.size
    dt = np.diff(np.sort(t))
    trend_amp = 0.0
    if detrend:
        y, dy, trend_amp = _divide_trend(t, y, dy, span, detrend)
    f_lo = (2.0 if detrend else 1.0) / span if f_min is None else float(f_min)
    f_hi = 0.5 / float(np.median(dt[dt > 0])) if f_max is None else float(f_max)
    check(math.isfinite(f_lo) and f_lo > 0, "f_min", f_min, "a positive frequency in Hz")
    check(math.isfinite(f_hi) and f_hi > f_lo, "f_max", f_max, f"a frequency in Hz above f_min = {f_lo:.4g}")
    df = 1.0 / (oversample * span)
    known = sigma is not None
    w = 1.0 / dy ** 2
    chi2_ref = float(np.sum(w * (y - np.sum(w * y) / np.sum(w)) ** 2))
    empty = dict(criterion=_CRITERION, delta_bic=math.nan, residual_fraction_uniform=1.0, frame="synodic",
                 subharmonic_chi2=(), periods=(math.nan, math.nan), periods_err=(math.nan, math.nan),
                 n_samples=n, span=span, backend=backend, detrend=detrend, dominant_kind="none",
                 trend_amplitude=float(trend_amp))
    if chi2_ref <= 0:
        return PeriodAnalysis(status="no_signal", message="the light curve is constant", classification="undetermined",
                              period=math.nan, period_err=math.nan, period_kind="none", dominant_period=math.nan,
                              dominant_period_err=math.nan, harmonic=0, fundamental_period=math.nan,
                              double_peaked_rule=False, lines=(), **empty)

    # --- the dominant line and the significance of the signal
    f_dom, fap = _strongest(t, y, dy, f_lo, f_hi, df, backend, with_fap=True)
    if fap > _FAP:
        return PeriodAnalysis(status="no_signal", message=f"no significant line: the strongest line at "
                              f"{1 / f_dom:.4g} s has false-alarm probability {fap:.2g} > {_FAP:g}; observe "
                              "longer or with less noise", classification="undetermined", period=math.nan,
                              period_err=math.nan, period_kind="none", dominant_period=math.nan,
                              dominant_period_err=math.nan, harmonic=0, fundamental_period=math.nan,
                              double_peaked_rule=False, lines=(), **empty)
    f_dom, f_dom_err, _, _ = _harmonic_fit(t, y, dy, f_dom, 1, df, known)

    # --- uniform rotator: nested sub-harmonic models, BIC choice, double-peaked rule
    sub = []
    for k in _SUBHARMONICS:
        fk, fk_err, chi2k, coef = _harmonic_fit(t, y, dy, f_dom / k, k * nterms, df / k, known)
        p = 2 * k * nterms + 2
        sub.append((k, fk, fk_err, chi2k, _bic(chi2k, chi2_ref, n, p, known), coef))
    k_best, f_fund, f_fund_err, chi2_u, bic_u, coef_u = min(sub, key=lambda s: s[4])
    rule = _maxima_per_cycle(coef_u, k_best * nterms) <= 1
    f_rot = f_fund / 2 if rule else f_fund
    f_rot_err = f_fund_err / 2 if rule else f_fund_err

    # --- higher harmonics of the same period (sharp glints) extend the single-period series; a
    # significant residual line that is not a harmonic sends the analysis to the tumbler search
    res = _MATCH / span
    n_h = k_best * nterms
    f_fund, f_fund_err, chi2_u, coef_u, n_h, unexplained, grown = _grow_series(
        t, y, dy, f_fund, f_fund_err, chi2_u, coef_u, n_h, f_lo, f_hi, df, backend, known, res)
    if grown:
        bic_u = _bic(chi2_u, chi2_ref, n, 2 * n_h + 2, known)
        f_rot = f_fund / 2 if rule else f_fund
        f_rot_err = f_fund_err / 2 if rule else f_fund_err

    # --- tumbler: prewhitened lines, two fundamental frequencies, 2-D Fourier model, ΔBIC
    if unexplained:
        lines = _prewhiten(t, y, dy, f_lo, min(f_hi, (2 * _N_MAX + 1) * f_dom), df, backend, max_lines, span, known)
        lines = lines or _lines_of_series(f_fund, coef_u, n_h, f_fund_err)
        unexplained = any(_combination(f, (f_fund, 0.0), res + 3 * e, _H_MAX) is None for f, e, _ in lines)
    else:
        lines = _lines_of_series(f_fund, coef_u, n_h, f_fund_err)
    delta_bic = math.nan
    common = None
    pair = _two_frequencies(lines, res) if unexplained else None  # all lines harmonics: no second frequency
    if pair is not None:
        (f1, f2), (e1, e2), chi2_t, p_t = _two_period_fit(t, y, dy, *pair[0], _TUMBLER_ORDER, res, known)
        if f2 > f1:
            f1, f2, e1, e2 = f2, f1, e2, e1
        common = _common_fundamental(f1, e1, f2, e2, _COMMENSURATE_MAX)
        bic_t = _bic(chi2_t, chi2_ref, n, p_t, known)
        if f2 < 0.5 * f_lo:  # the fit drove the slower frequency below the searched band: a trend, not a period
            pair, common = None, None
        elif common is not None and common[0] >= _MIN_CYCLES / span:
            # f1 : f2 = p : q within the errors, and f0 = f1 / p holds two cycles: one period's harmonics, not
            # two periods (the two-period series' terms coincide in pairs, and the BIC would reward the
            # duplicates for fitting the night's slow amplitude changes). The single-period series at f0
            # (harmonics up to the highest line, extended as above) replaces the uniform model when its BIC is
            # lower; no two-period model exists (ΔBIC NaN)
            pair = None
        else:
            delta_bic = bic_u - bic_t
    elif unexplained:  # every candidate pair is nearly rational: the strongest line and the strongest unexplained
        # one are then tested in the same way (lines at P, P/2, P/3, P/4 with P/3 strongest gave no pair)
        other = next((ln for ln in lines[1:] if _combination(ln[0], (f_fund, 0.0), res + 3 * ln[1], _H_MAX) is None),
                     None)
        if other is not None:
            (f1, e1, _), (f2, e2, _) = sorted([lines[0], other], reverse=True)
            common = _common_fundamental(f1, e1, f2, e2, _COMMENSURATE_MAX)
    if pair is None and common is not None and common[0] >= _MIN_CYCLES / span:
        f0, e0, chi2_0, coef_0, n0 = _series_at(t, y, dy, common, lines, f_lo, f_hi, df, backend, known, res)
        bic_0 = _bic(chi2_0, chi2_ref, n, 2 * n0 + 2, known)
        if bic_0 < bic_u:
            f_fund, f_fund_err, chi2_u, coef_u, n_h, bic_u = f0, e0, chi2_0, coef_0, n0, bic_0
            rule = _maxima_per_cycle(coef_u, n_h) <= 1
            f_rot = f_fund / 2 if rule else f_fund
            f_rot_err = f_fund_err / 2 if rule else f_fund_err
    tumbling = pair is not None and delta_bic > TUMBLING_DELTA_BIC

    if tumbling:
        basis = (f1, f2)
        ids = [_combination(f, basis, res + 3 * e, _N_MAX) for f, e, _ in lines]
        P, Perr = (1 / f1, 1 / f2), (e1 / f1 ** 2, e2 / f2 ** 2)
        period, period_err, kind, longest = P[0], Perr[0], "P1", P[1]
    else:
        ids = [_combination(f, (f_rot, 0.0), res + 3 * e, 2 * _H_MAX) for f, e, _ in lines]
        P, Perr = (math.nan, math.nan), (math.nan, math.nan)
        period, period_err, kind, longest = 1 / f_rot, f_rot_err / f_rot ** 2, "rotation", 1 / f_rot
    f_dom, f_dom_err = lines[0][0], lines[0][1]  # the strongest line of the joint fit (free of leakage)
    # the strongest line is a trend, not a harmonic of the rotation, when it holds fewer than two cycles in the
    # span (no period can be reported from it) or, for a uniform rotator, lies below half the rotation
    # frequency (below the band of its harmonics): then harmonic 0, said explicitly (dominant_kind "trend")
    if f_dom < _MIN_CYCLES / span or (not tumbling and f_dom < 0.5 * f_rot):
        dominant_kind, harmonic = "trend", 0
    elif tumbling:
        dominant_kind, harmonic = "combination", 0
    else:
        dominant_kind, harmonic = "harmonic", int(round(f_dom / f_rot))
    line_objs = tuple(Line(float(f), float(e), float(a), None if c is None else int(c[0]),
                           None if c is None else int(c[1])) for (f, e, a), c in zip(lines, ids))
    status, message = "ok", ""
    classification = "tumbling" if tumbling else "uniform"
    dof_u = max(n - (2 * n_h + 2), 1)
    if known and not tumbling and chi2_u / dof_u > 1.0 + _POOR_FIT_SIGMAS * math.sqrt(2.0 / dof_u):
        status, classification = "poor_fit", "undetermined"
        message = (f"the best single-period model leaves reduced chi2 = {chi2_u / dof_u:.3g} with the given errors "
                   f"(1 ± {math.sqrt(2.0 / dof_u):.2g} expected) and no two-period model beats it: the light curve "
                   "is neither a resolved uniform rotator nor a resolved tumbler (nearly commensurate lines: "
                   "observe longer; or the errors are too small)")
    if span < _MIN_CYCLES * longest:
        status = "short_span"
        message = (f"the span {span:.4g} s holds {span / longest:.2g} cycles of the reported period {longest:.4g} s "
                   f"(at least {_MIN_CYCLES:g} needed); observe at least {_MIN_CYCLES * longest:.4g} s")
    return PeriodAnalysis(
        status=status, message=message, classification=classification,
        criterion=_CRITERION, delta_bic=float(delta_bic), residual_fraction_uniform=float(chi2_u / chi2_ref),
        period=float(period), period_err=float(period_err), period_kind=kind, frame="synodic",
        dominant_period=float(1 / f_dom), dominant_period_err=float(f_dom_err / f_dom ** 2),
        harmonic=harmonic, dominant_kind=dominant_kind, trend_amplitude=float(trend_amp),
        fundamental_period=float(1 / f_fund),
        double_peaked_rule=bool(rule and not tumbling),
        subharmonic_chi2=tuple((int(k), float(c), float(b)) for k, _, _, c, b, _ in sub),
        periods=tuple(float(x) for x in P), periods_err=tuple(float(x) for x in Perr), lines=line_objs,
        n_samples=n, span=span, backend=backend, detrend=detrend)


_CRITERION = (f"tumbling if a two-period Fourier model (order {_TUMBLER_ORDER}) beats the best single-period "
              f"multi-harmonic model by ΔBIC > {TUMBLING_DELTA_BIC:g}, its two frequencies not in a ratio p : q "
              f"(p <= {_COMMENSURATE_MAX}) within 3 sigma")


# ----------------------------------------------------------------------------- the (P_φ, P_ψ) basis
def _lattice(f_phi, f_psi, n_max):
    """The positive members a f_φ + b f_ψ (|a|, |b| <= n_max) as arrays (a, b, frequency)."""
    a, b = _grid(n_max, True)
    f = a * f_phi + b * f_psi
    keep = f > 0
    return a[keep], b[keep], f[keep]


def basis_chance(f_err, P_phi: float, P_psi: float, *, n_max: int = BASIS_N_MAX,
                 n_sigma: float = BASIS_SIGMAS) -> float:
    """Look-elsewhere probability that unrelated frequencies with errors ``f_err`` match a basis.

    Parameters
    ----------
    f_err : sequence of float
        1-σ errors of the fundamentals, Hz (two for a pair; one gives the single-frequency chance).
    P_phi, P_psi : float
        The reference periods, s.
    n_max, n_sigma : as in :func:`basis_match`.

    Returns
    -------
    float
        The product over the fundamentals of p(σ_i): the chance that a frequency drawn uniformly over
        (0, f_top], f_top = n_max (1/P_φ + 1/P_ψ) the lattice's highest member, lies within n_sigma σ_i of
        some member a/P_φ + b/P_ψ (|a|, |b| <= n_max). It overestimates the chance of a match slightly: a
        match also needs the two members independent (det ≠ 0); the test in
        ``tests/observation/test_basis.py`` measures it by Monte Carlo.

    Notes
    -----
    p(σ) = |∪ [ℓ − n_sigma σ, ℓ + n_sigma σ] ∩ (0, f_top]| / f_top over the ~2 n_max² positive members ℓ:
    about 4 n_max² n_sigma σ / f_top = 4 n_max n_sigma σ / (1/P_φ + 1/P_ψ) while the windows do not overlap,
    so the pair's chance grows as n_max²: the price of a higher order bound. Measured for the GOES-like
    LAM tumbler of ``validation/light_curves`` (P_φ = 3808.5 s, P_ψ = 1169.1 s) at the errors of its
    12-h light curve with the geometry held fixed (σ_f = 1.43e-7, 3.09e-7 Hz): 1.6e-5 at order 1,
    1.2e-4 at 4, 4.1e-4 at 8; with errors ten times larger, 1.2 % at order 4 and 3.6 % at 8. The bound 4
    of :data:`BASIS_N_MAX` is the lowest that holds that body's basis (its four glints per turn put
    the strongest line at 4/P_φ + 4/P_ψ, and f2 = 2/P_φ); higher orders buy no case in hand and
    raise the chance as n_max².
    """
    f_phi, f_psi = 1.0 / float(P_phi), 1.0 / float(P_psi)
    _, _, lat = _lattice(f_phi, f_psi, n_max)
    lat = np.unique(lat)
    top = n_max * (f_phi + f_psi)
    prob = 1.0
    for e in f_err:
        w = n_sigma * float(e)
        lo, hi = np.clip(lat - w, 0.0, top), np.clip(lat + w, 0.0, top)
        covered, end = 0.0, 0.0
        for a, b in zip(lo, hi):  # sorted: the union of the windows
            a = max(a, end)
            if b > a:
                covered += b - a
                end = b
        prob *= covered / top
    return float(prob)


def _combo_text(a, b):
    terms = []
    for n, p in ((a, "P_phi"), (b, "P_psi")):
        if n:
            sign = ("-" if n < 0 else "") if not terms else ("- " if n < 0 else "+ ")
            terms.append(f"{sign}{abs(n)}/{p}")
    return " ".join(terms)


def basis_match(f, f_err, P_phi: float, P_psi: float, *, n_max: int = BASIS_N_MAX,
                n_sigma: float = BASIS_SIGMAS) -> DynamicalPeriods:
    """(P_φ, P_ψ) from two fundamental frequencies in the integer basis that relates them to a reference.

    A torque-free tumbler's light curve is a periodic function of its two phases (precession and
    rotation), so each fundamental (f1, f2) of its two-period solution is an integer combination
    f_i = a_i/P_φ + b_i/P_ψ of the same (P_φ, P_ψ): f = M (1/P_φ, 1/P_ψ), M = [[a1, b1], [a2, b2]] an
    integer matrix with det M ≠ 0 (observers state their solutions so, Pravec et al. 2005). M is the
    simplest (least Σ|a_i| + |b_i|, then least χ²) with |a_i|, |b_i| <= ``n_max`` and
    |f_i − a_i/P_φ − b_i/P_ψ| <= ``n_sigma`` σ_i at the reference (P_φ, P_ψ) (e.g. the run's
    dynamics); the periods are then solved from the measured frequencies, (1/P_φ, 1/P_ψ) = M⁻¹ f, with
    the covariance M⁻¹ diag(σ1², σ2²) M⁻ᵀ (the fundamentals' covariance taken diagonal) and
    σ_P = σ_(1/P) P². With M known the solved periods carry the measurement, not the reference.

    Parameters
    ----------
    f, f_err : sequence of 2 float
        The fundamentals and their 1-σ errors, Hz.
    P_phi, P_psi : float
        The reference precession and rotation periods, s.
    n_max : int
        The order bound: largest |a_i|, |b_i| (default :data:`BASIS_N_MAX`).
    n_sigma : float
        Match tolerance in errors (default :data:`BASIS_SIGMAS`).

    Returns
    -------
    DynamicalPeriods
        Status ``"ok"``, ``"no_match"`` or ``"ambiguous"`` (the match's look-elsewhere chance,
        :func:`basis_chance`, above :data:`BASIS_CHANCE_MAX`).
    """
    check(P_phi > 0 and math.isfinite(P_phi), "P_phi", P_phi, "a positive finite period in s")
    check(P_psi > 0 and math.isfinite(P_psi), "P_psi", P_psi, "a positive finite period in s")
    check(isinstance(n_max, int) and n_max >= 1, "n_max", n_max, "an integer >= 1")
    check(math.isfinite(n_sigma) and n_sigma > 0, "n_sigma", n_sigma, "a positive number of errors")
    f, f_err = np.asarray(f, float).reshape(-1), np.asarray(f_err, float).reshape(-1)
    check(f.size == 2 and np.all(np.isfinite(f)) and np.all(f > 0), "f", f, "two positive frequencies in Hz")
    check(f_err.size == 2 and np.all(np.isfinite(f_err)) and np.all(f_err >= 0), "f_err", f_err,
          "two finite errors >= 0 in Hz")
    f_phi, f_psi = 1.0 / P_phi, 1.0 / P_psi
    a, b, lat = _lattice(f_phi, f_psi, n_max)
    err = np.maximum(f_err, 1e-12 * f)  # a noise-free fit's zero error: rounding sets the scale
    z = (f[:, None] - lat[None, :]) / err[:, None]                  # (2, members)
    chance = basis_chance(err, P_phi, P_psi, n_max=n_max, n_sigma=n_sigma)
    i1, i2 = (np.flatnonzero(np.abs(z[k]) <= n_sigma) for k in (0, 1))
    best = None
    for j in i1:
        for k in i2:
            if a[j] * b[k] - b[j] * a[k] == 0:
                continue
            key = (int(abs(a[j]) + abs(b[j]) + abs(a[k]) + abs(b[k])), float(z[0, j] ** 2 + z[1, k] ** 2))
            if best is None or key < best[0]:
                best = (key, j, k)
    if best is None:
        near = [float(np.min(np.abs(z[k]))) for k in (0, 1)]
        return DynamicalPeriods("no_match", f"no basis f = M (1/P_phi, 1/P_psi) with |a|, |b| <= {n_max} within "
                                f"{n_sigma:g} sigma of both fundamentals (the nearest members lie {near[0]:.3g} and "
                                f"{near[1]:.3g} sigma away; P_phi = {P_phi:.6g} s, P_psi = {P_psi:.6g} s): the light "
                                "curve's fundamentals are not those of this tumbler", chance=chance)
    _, j, k = best
    M = np.array([[a[j], b[j]], [a[k], b[k]]], dtype=float)
    matrix = ((int(a[j]), int(b[j])), (int(a[k]), int(b[k])))
    zz = (float(z[0, j]), float(z[1, k]))
    if chance > BASIS_CHANCE_MAX:
        return DynamicalPeriods("ambiguous", f"the basis {matrix} matches, but unrelated frequencies with these "
                                f"errors would match some basis of order <= {n_max} with chance {chance:.2g} "
                                f"(> {BASIS_CHANCE_MAX:g}): a longer or less noisy light curve narrows the "
                                "fundamentals", matrix=matrix, z=zz, chance=chance)
    Minv = np.linalg.inv(M)
    x = Minv @ f
    cov = Minv @ np.diag(f_err ** 2) @ Minv.T
    if not np.all(x > 0):
        return DynamicalPeriods("no_match", f"the basis {matrix} gives a non-positive frequency {x.tolist()} Hz",
                                matrix=matrix, z=zz, chance=chance)
    P = 1.0 / x
    Perr = np.sqrt(np.diag(cov)) * P ** 2
    return DynamicalPeriods("ok", "", float(P[0]), float(Perr[0]), float(P[1]), float(Perr[1]), matrix, zz, chance)


# ----------------------------------------------------------------------------- helpers
def _inputs(t, flux, sigma):
    try:
        t = np.asarray(t, dtype=float).reshape(-1)
        y = np.asarray(flux, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError("t, flux are invalid: expected 1-D arrays of numbers (s, flux units)") from None
    check(t.size == y.size, "flux", f"{y.size} samples", f"as many samples as t ({t.size})")
    if sigma is None:
        dy = np.ones_like(y)
    else:
        try:
            dy = np.broadcast_to(np.asarray(sigma, dtype=float), y.shape).astype(float)
        except (TypeError, ValueError):
            raise ParameterError(f"sigma is invalid: expected a positive number or {y.size} positive errors") from None
    keep = np.isfinite(t) & np.isfinite(y) & np.isfinite(dy)
    check(bool(np.all(dy[keep] > 0)), "sigma", "values <= 0", "positive flux errors")
    order = np.argsort(t[keep], kind="stable")  # sorted: nifty-ls assumes it, and it costs nothing
    t, y, dy = t[keep][order], y[keep][order], dy[keep][order]
    check(t.size >= 20, "t", f"{t.size} finite samples", "at least 20 finite samples")
    check(float(np.ptp(t)) > 0, "t", "a zero span", "samples at different times")
    return t, y, dy


def _divide_trend(t, y, dy, span, degree):
    """Flux and errors divided by exp(p(t)), p the least-squares polynomial of ``degree`` (Legendre,
    in the scaled time in [-1, 1]) fitted to ln(flux) over the positive samples.

    A phase-angle trend multiplies the whole light curve (the phase function), so it is removed by
    division, and it is smooth in magnitude (ln flux), where a low-order polynomial holds it.
    """
    pos = y > 0
    check(int(pos.sum()) > max(2 * (degree + 1), y.size // 2), "detrend", degree,
          "a light curve in flux (mostly positive samples): the trend is fitted to ln(flux)")
    V = np.polynomial.legendre.legvander(2.0 * t / span - 1.0, degree)
    c = np.linalg.lstsq(V[pos], np.log(y[pos]), rcond=None)[0]
    trend = np.exp(V @ c)
    y_out = y / trend
    # the trend's own variation in the units of the divided curve: y = trend x y_out, so the trend alone
    # (y_out at its mean) moves the flux by mean(y_out) (trend - mean trend), i.e. relative to the mean trend
    amp = 0.5 * float(np.ptp(trend)) / float(np.mean(trend)) * abs(float(np.mean(y_out)))
    return y_out, dy / trend, amp


def _single_power(t, y, dy, f_lo, df, nf, backend):
    """Single-term standard-normalised power on the regular grid f_lo + df * arange(nf)."""
    if backend == "nifty-ls":
        import nifty_ls

        return nifty_ls.lombscargle(t, y, dy, fmin=f_lo, fmax=f_lo + df * (nf - 1), Nf=nf).power
    from astropy.timeseries import LombScargle

    # NUFFT tolerance 1e-5: power to ~1e-7 of its peak, ~2x faster than the default; the power only
    # locates a peak (refined by least squares) and enters the false-alarm probability
    return LombScargle(t, y, dy).power(f_lo + df * np.arange(nf), method="fast", assume_regular_frequency=True,
                                       method_kwds={"trig_sum_kwds": {"eps": 1e-5}})


def _strongest(t, y, dy, f_lo, f_hi, df, backend, with_fap=False):
    nf = int(math.floor((f_hi - f_lo) / df)) + 1
    p = _single_power(t, y, dy, f_lo, df, nf, backend)
    i = int(np.argmax(p))
    f = f_lo + df * i
    if 0 < i < nf - 1:  # vertex of the parabola through the peak and its neighbours
        den = p[i - 1] - 2 * p[i] + p[i + 1]
        if den < 0:
            f += df * 0.5 * (p[i - 1] - p[i + 1]) / den
    if not with_fap:
        return f, float(p[i])
    from astropy.timeseries import LombScargle

    fap = float(LombScargle(t, y, dy).false_alarm_probability(p[i], minimum_frequency=f_lo, maximum_frequency=f_hi))
    return f, fap


def _fourier_fit(t, y, dy, C, g0, known_sigma, max_nfev=20):
    """Weighted nonlinear least squares of a constant and sinusoids at the frequencies ``C @ g``.

    ``C`` (L, B) is an integer matrix (the identity for independent lines, a column of 1..m for a
    harmonic series, the (j, k) pairs of a 2-D Fourier series) and ``g`` the B base frequencies,
    with the 2L + 1 linear coefficients solved exactly at each g (variable projection, Golub &
    Pereyra 1973; Levenberg–Marquardt on g with Kaufman's Jacobian, started at ``g0``).

    Returns
    -------
    g : (B,) fitted base frequencies, Hz; g_err : (B,) their 1-σ errors from (JᵀJ)⁻¹ scaled by the
    reduced χ² (when it exceeds 1, or always without known errors); chi2 : float; coef : (2L+1,)
    [c0, a_1..a_L, b_1..b_L] of ``c0 + Σ a_l sin 2π f_l t + b_l cos 2π f_l t``.
    """
    import scipy.linalg
    from scipy.optimize import least_squares

    C = np.asarray(C, dtype=float)
    L, B = C.shape
    g0 = np.asarray(g0, dtype=float)
    tw = 2 * np.pi * t
    inv = 1.0 / dy

    Ci = np.rint(C).astype(int)
    lo = Ci.min(axis=0)
    cache = {}

    def design(g):
        # exp(i 2π (C g) t) as products of integer powers of the B base exponentials: one complex
        # exponential per base frequency instead of one sine and cosine per term
        key = g.tobytes()
        if key not in cache:
            cache.clear()
            z = np.ones((t.size, L), dtype=complex)
            for b in range(B):
                e = np.exp(1j * tw * g[b])
                n_lo, n_hi = min(int(lo[b]), 0), max(int(Ci[:, b].max()), 0)
                powers = np.empty((t.size, n_hi - n_lo + 1), dtype=complex)
                powers[:, -n_lo] = 1.0
                for n in range(1, n_hi + 1):
                    powers[:, -n_lo + n] = powers[:, -n_lo + n - 1] * e
                ec = np.conj(e)
                for n in range(1, -n_lo + 1):
                    powers[:, -n_lo - n] = powers[:, -n_lo - n + 1] * ec
                z *= powers[:, Ci[:, b] - n_lo]
            cache[key] = (z.imag, z.real)
        return cache[key]

    yw = y * inv
    state = {}

    def project(g):
        """Variable projection: the linear coefficients solved exactly for the frequencies g."""
        key = g.tobytes()
        if state.get("key") != key:
            s, c = design(g)
            X = np.concatenate([np.ones((t.size, 1)), s, c], axis=1) * inv[:, None]
            A = X.T @ X
            try:
                cho = scipy.linalg.cho_factor(A, check_finite=False)
                coef = scipy.linalg.cho_solve(cho, X.T @ yw, check_finite=False)
            except np.linalg.LinAlgError:  # (nearly) coincident frequencies: a rank-revealing solve
                cho, coef = None, scipy.linalg.lstsq(X, yw, lapack_driver="gelsy")[0]
            state.update(key=key, s=s, c=c, X=X, cho=cho, coef=coef)
        return state

    def resid(g):
        st = project(g)
        return yw - st["X"] @ st["coef"]

    def jac(g):
        # Kaufman's Jacobian of the projected residual: −(I − X X⁺) ∂(X β)/∂g
        st = project(g)
        a, b = st["coef"][1:L + 1], st["coef"][L + 1:]
        D = ((st["c"] * a - st["s"] * b) * tw[:, None]) @ C * inv[:, None]  # ∂(model)/∂g_b, weighted
        XtD = st["X"].T @ D
        proj = (scipy.linalg.cho_solve(st["cho"], XtD, check_finite=False) if st["cho"] is not None
                else scipy.linalg.lstsq(st["X"], D, lapack_driver="gelsy")[0])
        return -(D - st["X"] @ proj)

    sol = least_squares(resid, g0, jac=jac, method="lm", x_scale="jac", max_nfev=max_nfev, ftol=1e-10, xtol=1e-10)
    g = sol.x
    r = resid(g)
    coef = project(g)["coef"]
    chi2 = float(r @ r)
    dof = max(t.size - (2 * L + 1 + B), 1)
    J = jac(g)
    try:  # the reduced problem's (JᵀJ)⁻¹ is the marginal covariance of g (Golub & Pereyra 1973)
        cov = np.linalg.pinv(J.T @ J)
    except np.linalg.LinAlgError:
        cov = np.full((B, B), np.inf)
    w = inv ** 2
    chi2_ref = float(np.sum(w * (y - np.sum(w * y) / np.sum(w)) ** 2))
    chi2_floor = max(chi2, 1e-12 * chi2_ref)  # a noise-free fit: rounding, not zero, sets the scale
    scale = max(chi2_floor / dof, 1.0) if known_sigma else chi2_floor / dof
    g_err = np.sqrt(np.abs(np.diag(cov)) * scale)
    return g, g_err, chi2, coef


def _grow_series(t, y, dy, f_fund, f_fund_err, chi2_u, coef_u, n_h, f_lo, f_hi, df, backend, known, res):
    """Extend a single-period series by the significant higher harmonics of its fundamental.

    Residual lines that are harmonics beyond the series (sharp glints) add every harmonic whose
    amplitude is significant, then the whole series is refitted (its fundamental too); the loop
    stops at the first significant residual line that is not a harmonic (``unexplained``: the
    tumbler search follows) or when nothing significant is left.

    Returns (f_fund, f_fund_err, chi2, coef, n_h, unexplained, grown).
    """
    n = t.size
    f_top_h = min(f_hi, (_H_MAX + 0.5) * f_fund)
    unexplained = False
    grown = False
    for _ in range(3):
        resid_u = y - _series(t, f_fund, coef_u, n_h)
        # the residual's rms below 1e-4 of the light curve's range is rounding, not a line
        if math.sqrt(float(np.mean(resid_u ** 2))) < 1e-4 * float(np.ptp(y)):
            break
        f_res, fap_res = _strongest(t, resid_u, dy, f_lo, f_top_h, df, backend, with_fap=True)
        if fap_res > _FAP:
            break
        c = _combination(f_res, (f_fund, 0.0), res + 0.5 * df, _H_MAX)
        if c is None or abs(c[0]) <= n_h:
            unexplained = c is None
            break
        # a harmonic beyond the series: take at once every harmonic whose amplitude is significant
        # (> 4 σ_amp, σ_amp = sqrt(2 χ²_red / Σw) of a linear fit, and > 1e-3 of the largest)
        j_max = max(min(_H_MAX, int(f_hi / f_fund)), abs(c[0]))
        chi2_all, coef_all = _linear_fit(t, y, dy, f_fund * np.arange(1, j_max + 1))
        amps = np.hypot(coef_all[1:j_max + 1], coef_all[j_max + 1:])
        s_amp = math.sqrt(2 * chi2_all / max(n - 2 * j_max - 1, 1) / float(np.sum(1 / dy ** 2)))
        sig = np.flatnonzero(amps > max(4 * s_amp, 1e-3 * float(amps.max())))
        n_h, grown = max(n_h, abs(c[0]), int(sig.max()) + 1 if sig.size else 0), True
        coef_u = _linear_fit(t, y, dy, f_fund * np.arange(1, n_h + 1))[1]
    if grown:
        g, g_err, chi2_u, coef_u = _fourier_fit(t, y, dy, np.arange(1, n_h + 1, dtype=float)[:, None], [f_fund],
                                                known)
        f_fund, f_fund_err = float(g[0]), float(g_err[0])
    return f_fund, f_fund_err, chi2_u, coef_u, n_h, unexplained, grown


def _harmonic_fit(t, y, dy, f0, nterms, df, known_sigma):
    """Best fundamental near f0 of an ``nterms``-harmonic series: start from astropy's multi-term
    periodogram on a local grid (± df), refine by :func:`_fourier_fit`. Returns (f, σ_f, χ², coef)."""
    from astropy.timeseries import LombScargle

    grid = f0 + df * np.linspace(-1.0, 1.0, 9)
    grid = grid[grid > 0]
    p = LombScargle(t, y, dy, nterms=nterms).power(grid, method="chi2")
    f_start = float(grid[int(np.argmax(p))])
    C = np.arange(1, nterms + 1, dtype=float)[:, None]
    g, g_err, chi2, coef = _fourier_fit(t, y, dy, C, [f_start], known_sigma)
    if not abs(g[0] - f_start) <= 2 * df:  # the fit left the local grid (e.g. a trend pulled it to 0):
        chi2, coef = _linear_fit(t, y, dy, f_start * np.arange(1, nterms + 1))  # keep the grid's best,
        g, g_err = np.array([f_start]), np.array([df])                          # its error the grid step
    return float(g[0]), float(g_err[0]), chi2, coef


def _bic(chi2, chi2_ref, n, p, known_sigma):
    """BIC = χ² + p ln N (known errors) or N ln(RSS/N) + p ln N (errors from the scatter).

    The residual is floored at 1e-12 of the constant model's χ², so that the rounding error
    of a noise-free curve does not rank models.
    """
    chi2 = max(chi2, 1e-12 * chi2_ref)
    return (chi2 if known_sigma else n * math.log(chi2 / n)) + p * math.log(n)


def _maxima_per_cycle(coef, nterms):
    """Number of maxima per cycle of a fitted harmonic series (prominence > 5 % of its range)."""
    from scipy.signal import find_peaks

    x = np.linspace(0.0, 2 * np.pi, 721)[:-1]
    j = np.arange(1, nterms + 1)
    m = np.sin(np.outer(x, j)) @ coef[1:nterms + 1] + np.cos(np.outer(x, j)) @ coef[nterms + 1:]
    rng = float(np.ptp(m))
    if rng <= 0:
        return 0
    ext = np.concatenate([m, m, m])  # periodic: a peak across the wrap is seen once in the middle copy
    peaks, _ = find_peaks(ext, prominence=0.05 * rng)
    return int(np.sum((peaks >= m.size) & (peaks < 2 * m.size)))


def _series(t, f, coef, nterms):
    """The harmonic series ``c0 + Σ_j a_j sin 2π j f t + b_j cos 2π j f t`` at times t."""
    th = 2 * np.pi * np.outer(t, f * np.arange(1, nterms + 1))
    return coef[0] + np.sin(th) @ coef[1:nterms + 1] + np.cos(th) @ coef[nterms + 1:2 * nterms + 1]


def _lines_of_series(f, coef, nterms, f_err, rel_floor=1e-3):
    """The harmonics j f of a fitted series as lines (f, σ_f, amplitude), strongest first, those above
    ``rel_floor`` of the strongest."""
    amps = np.hypot(coef[1:nterms + 1], coef[nterms + 1:])
    keep = [i for i in np.argsort(-amps) if amps[i] >= rel_floor * amps.max()]
    return [((i + 1) * f, (i + 1) * f_err, float(amps[i])) for i in keep]


def _window_aliases(t, span, f_hi):
    """Frequency offsets (Hz) of the spectral window's sidelobes higher than half its main peak.

    Gaps (nightly windows) copy every line to f ± these offsets (1/day for one site); a
    prewhitening step that picked an alias is corrected by trying them (:func:`_prewhiten`).
    """
    from astropy.timeseries import LombScargle
    from scipy.signal import find_peaks

    d = np.diff(np.sort(t))
    gap = float(d.max()) if d.size else 0.0
    if gap < 5.0 * float(np.median(d)):  # no real gap: sidelobes are the span's own (≈ 1.43/span, ≤ 0.05)
        return []
    top = min(f_hi, 4.0 / gap)  # aliases of interest are within a few inverse gap lengths
    grid = np.arange(0.0, top, 0.1 / span)
    w = np.abs(np.exp(2j * np.pi * np.outer(grid, t[:: max(1, t.size // 2000)])).mean(axis=1)) ** 2
    peaks, _ = find_peaks(w, height=0.5)
    return [float(grid[i]) for i in peaks if grid[i] > 1.0 / span]


def _linear_fit(t, y, dy, freqs):
    """Joint weighted linear least squares of a constant and sinusoids at fixed ``freqs``: χ², coef."""
    th = 2 * np.pi * np.outer(t, freqs)
    inv = 1.0 / dy
    X = np.concatenate([np.ones((t.size, 1)), np.sin(th), np.cos(th)], axis=1) * inv[:, None]
    coef = np.linalg.lstsq(X, y * inv, rcond=None)[0] if len(freqs) > 20 else _normal_solve(X, y * inv)
    r = y * inv - X @ coef
    return float(r @ r), coef


def _normal_solve(X, b):
    import scipy.linalg

    import warnings

    try:  # normal equations: columns of O(1) sinusoids at resolved frequencies are well conditioned; an
        # ill-conditioned system (harmonics of a fundamental below 1/span) goes to the rank-revealing solve
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("error", scipy.linalg.LinAlgWarning)
            return scipy.linalg.solve(X.T @ X, X.T @ b, assume_a="pos", check_finite=False)
    except (np.linalg.LinAlgError, ValueError, scipy.linalg.LinAlgWarning):
        return scipy.linalg.lstsq(X, b, lapack_driver="gelsy")[0]


def _prewhiten(t, y, dy, f_lo, f_hi, df, backend, max_lines, span, known_sigma):
    """Lines (f, σ_f, amplitude), strongest first.

    Each step takes the strongest single-term line of the residual (the parabola vertex of its
    periodogram peak), keeps the candidate among it and its window aliases f ± δ whose joint linear
    fit with the lines found so far has the lowest χ², and removes that joint fit. At the end all
    frequencies and coefficients are refined together (:func:`_fourier_fit`), which removes the
    bias each line's leakage left on the others; lines weaker than 1e-3 of the strongest after
    that fit (what the search picked from the leakage of a noise-free curve), and lines the joint fit
    drove below half the lowest searched frequency (a trend, not a line), are dropped; a line the
    joint fit pulls within half a resolution element of an earlier one is removed and the rest
    refitted (the two would cancel each other with huge amplitudes).
    """
    freqs = []
    resid = y - np.sum(y / dy ** 2) / np.sum(1 / dy ** 2)
    rms0 = float(np.sqrt(np.mean(resid ** 2)))
    aliases = _window_aliases(t, span, f_hi)
    first_amp = None
    for _ in range(max_lines):
        f, fap = _strongest(t, resid, dy, f_lo, f_hi, df, backend, with_fap=True)
        if fap > _FAP or any(abs(f - h) < 0.5 / span for h in freqs):
            break
        best = None
        for fc in [f] + [f + s * d for d in aliases for s in (-1, 1) if f + s * d > f_lo]:
            if any(abs(fc - h) < 0.5 / span for h in freqs):
                continue
            chi2, coef = _linear_fit(t, y, dy, freqs + [fc])
            if best is None or chi2 < best[0]:
                best = (chi2, fc, coef)
        if best is None:
            break
        _, fc, coef = best
        L = len(freqs) + 1
        amp = float(np.hypot(coef[L], coef[2 * L]))
        first_amp = amp if first_amp is None else first_amp
        if amp < 1e-3 * first_amp:
            break
        freqs.append(fc)
        th = 2 * np.pi * np.outer(t, freqs)
        resid = y - coef[0] - np.sin(th) @ coef[1:L + 1] - np.cos(th) @ coef[L + 1:]
        if float(np.sqrt(np.mean(resid ** 2))) < 1e-4 * rms0:
            break
    if not freqs:
        return []
    while True:
        g, g_err, _, coef = _fourier_fit(t, y, dy, np.eye(len(freqs)), freqs, known_sigma, max_nfev=12)
        close = [j for j in range(1, len(freqs)) if np.min(np.abs(g[:j] - g[j])) < 0.5 / span]
        if not close:
            break
        # two lines the joint fit pulled together: their amplitudes cancel (the fit is degenerate);
        # the later (weaker) one of the first such pair is dropped and the rest refitted
        freqs = freqs[:close[0]] + freqs[close[0] + 1:]
    L = len(freqs)
    amps = np.hypot(coef[1:L + 1], coef[L + 1:])
    out = []
    for i in np.argsort(-amps):  # two fitted lines within half a resolution element are one line
        if g[i] < 0.5 * f_lo:  # the joint fit drove it below the searched band: a trend, not a line
            continue
        if amps[i] >= 1e-3 * amps.max() and all(abs(g[i] - f) >= 0.5 / span for f, _, _ in out):
            out.append((float(g[i]), float(g_err[i]), float(amps[i])))
    return out


def _combination(f, basis, tol, n_max):
    """Smallest-|n| integers (n1, n2), |n_i| <= n_max, with |f − n1 b1 − n2 b2| <= tol, or None."""
    n1, n2 = _grid(n_max, basis[1] > 0)
    d = np.abs(f - n1 * basis[0] - n2 * basis[1])
    ok = np.flatnonzero(d <= tol)
    if ok.size == 0:
        return None
    i = ok[np.lexsort((d[ok], np.abs(n1[ok]) + np.abs(n2[ok])))[0]]
    return int(n1[i]), int(n2[i])


def _grid(n_max, two):
    """Integer pairs (n1, n2) ≠ (0, 0) with |n_i| <= n_max (n2 = 0 when not ``two``)."""
    r = np.arange(-n_max, n_max + 1)
    n1, n2 = np.meshgrid(r, r if two else np.array([0]), indexing="ij")
    n1, n2 = n1.ravel(), n2.ravel()
    keep = (n1 != 0) | (n2 != 0)
    return n1[keep], n2[keep]


def _two_frequencies(lines, res):
    """The pair (f1 >= f2) explaining the most line power as n1 f1 + n2 f2, refined by least squares.

    Returns ``((f1, f2), (σ1, σ2))`` or None when no pair explains a line the other cannot.
    """
    fs = [f for f, _, _ in lines]
    cands = set()
    for i, fi in enumerate(fs):
        for a in (1, 2):
            cands.add(fi / a)
        for fj in fs[:i]:
            cands.add(abs(fi - fj))
    cands = sorted(c for c in cands if c > 2 * res)
    power = np.array([a ** 2 for _, _, a in lines])
    F = np.array(fs)[:, None]
    tol = res + 3 * np.array([e for _, e, _ in lines])[:, None]
    n1, n2 = _grid(_N_MAX, True)
    cplx = (np.abs(n1) + np.abs(n2))[None, :]
    best = None
    for i, g1 in enumerate(cands):
        for g2 in cands[:i]:
            if _nearly_rational(g1, g2, res):
                continue
            d = np.abs(F - n1 * g1 - n2 * g2)                           # (lines, combinations)
            cost = np.where(d <= tol, cplx + d / tol, np.inf)           # simplest matching combination
            j = np.argmin(cost, axis=1)
            hit = np.isfinite(cost[np.arange(len(fs)), j])
            if not (np.any(hit & (n1[j] != 0)) and np.any(hit & (n2[j] != 0))):
                continue  # the pair must use both frequencies
            key = (round(float(power[hit].sum() / power.sum()), 6), -int(cplx[0, j[hit]].sum()))
            if best is None or key > best[0]:
                best = (key, [(int(n1[k]), int(n2[k])) if h else None for k, h in zip(j, hit)])
    if best is None:
        return None
    ids = best[1]
    rows = [(c, f, e) for c, (f, e, _) in zip(ids, lines) if c is not None]
    A = np.array([[c[0], c[1]] for c, _, _ in rows], dtype=float)
    b = np.array([f for _, f, _ in rows])
    wts = 1.0 / np.array([max(e, 1e-3 * res) for _, _, e in rows])
    sol, *_ = np.linalg.lstsq(A * wts[:, None], b * wts, rcond=None)
    if np.linalg.matrix_rank(A) < 2:
        return None
    cov = np.linalg.inv((A * wts[:, None]).T @ (A * wts[:, None]))
    if len(rows) > 2:  # scale by the scatter of the fit when it exceeds the line errors
        r = (A @ sol - b) * wts
        cov = cov * max(float(r @ r) / (len(rows) - 2), 1.0)
    f1, f2 = float(sol[0]), float(sol[1])
    e1, e2 = math.sqrt(cov[0, 0]), math.sqrt(cov[1, 1])
    if f1 < 0 or f2 < 0:
        return None
    if f2 > f1:
        f1, f2, e1, e2 = f2, f1, e2, e1
    return (f1, f2), (e1, e2)


def _common_fundamental(f1, e1, f2, e2, n_max):
    """The common fundamental of two frequencies in a small-integer ratio within their errors.

    Returns ``(f0, σ0, p, q)`` for the coprime p >= q, p <= ``n_max``, of smallest p + q with
    |q f1 − p f2| <= 3 sqrt((q σ1)² + (p σ2)²) (f1 >= f2), f0 the weighted mean of f1/p and f2/q and
    σ0 its error; None when no such ratio exists.
    """
    e1, e2 = max(e1, 1e-15 * f1), max(e2, 1e-15 * f2)  # a noise-free fit's zero error: rounding sets the scale
    best = None
    for p in range(1, n_max + 1):
        for q in range(1, p + 1):
            if math.gcd(p, q) == 1 and abs(q * f1 - p * f2) <= 3.0 * math.hypot(q * e1, p * e2):
                if best is None or p + q < sum(best):
                    best = (p, q)
    if best is None:
        return None
    p, q = best
    w1, w2 = (p / e1) ** 2, (q / e2) ** 2  # f1/p has error σ1/p, f2/q has σ2/q
    return (w1 * f1 / p + w2 * f2 / q) / (w1 + w2), 1.0 / math.sqrt(w1 + w2), p, q


def _series_at(t, y, dy, common, lines, f_lo, f_hi, df, backend, known, res):
    """The single-period series at a common fundamental ``common = (f0, σ0, p, q)``: harmonics up to
    the highest line (at least p), fitted with its fundamental, then extended by :func:`_grow_series`.

    Returns (f0, σ0, χ², coef, number of harmonics)."""
    f0 = common[0]
    n0 = min(_H_MAX, max([common[2]] + [int(round(f / f0)) for f, _, _ in lines]))
    g, g_err, chi2_0, coef_0 = _fourier_fit(t, y, dy, np.arange(1, n0 + 1, dtype=float)[:, None], [f0], known)
    f0, e0, chi2_0, coef_0, n0, _, _ = _grow_series(t, y, dy, float(g[0]), float(g_err[0]), chi2_0, coef_0, n0,
                                                    f_lo, f_hi, df, backend, known, res)
    return f0, e0, chi2_0, coef_0, n0


def _nearly_rational(g1, g2, res):
    """True when q g1 − p g2 (p <= 2 _N_MAX, q <= _N_MAX) is unresolved from 0: one frequency, not two."""
    for q in range(1, _N_MAX + 1):
        for p in range(1, 2 * _N_MAX + 1):
            if abs(q * g1 - p * g2) <= res:
                return True
    return False


def _two_period_fit(t, y, dy, f1, f2, order, res, known_sigma):
    """The two-period Fourier series in (f1, f2) (as in Pravec et al. 2005), frequencies fitted.

    Returns ((f1, f2), (σ1, σ2), χ², number of parameters)."""
    rows = [(j, 0) for j in range(1, order + 1)]
    for k in range(1, order + 1):
        for j in range(-order, order + 1):
            if abs(j * f1 + k * f2) > res:
                rows.append((j, k))
    g, g_err, chi2, _ = _fourier_fit(t, y, dy, np.array(rows, dtype=float), [f1, f2], known_sigma)
    return (float(g[0]), float(g[1])), (float(g_err[0]), float(g_err[1])), chi2, 2 * len(rows) + 3

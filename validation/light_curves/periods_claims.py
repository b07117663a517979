"""Validation claims: periods recovered from synthetic light curves with known truth.

:func:`claims` returns ``(name, check)`` pairs; each ``check()`` raises ``AssertionError`` when its
claim fails (``run.py`` of this folder runs them). The light curves come from spinevo's own
dynamics and a brightness model with a closed form, so the truth is known exactly:

* attitude: uniform rotation about the major axis, or the analytic torque-free motion of a
  triaxial body (:class:`spinevo.rigid.torquefree.TorqueFreeMotion`, Jacobi elliptic functions) for
  SAM and LAM tumblers, with the truth (P_φ, P_ψ) = (``P_phi``, ``P_psi``) of that motion;
* brightness: a homogeneous triaxial ellipsoid (semi-axes 3 : 2 : 1, the inertia that goes with
  it) observed with the Sun behind the observer (zero phase angle). A Lommel–Seeliger surface is
  then exactly as bright as its projected area, πabc·sqrt((u_x/a)² + (u_y/b)² + (u_z/c)²) for the
  unit observer direction u in body axes; optionally a flat Lambertian plate (brightness ∝
  max(0, n·u)² at zero phase) that makes the two halves of a rotation differ. L's photometry
  (``spinevo.observation.lightcurve``) can replace this model; the claims only need the truth.

Claims: uniform rotators (the ellipsoid, whose strongest line is at P/2; the ellipsoid with a
plate, whose halves differ; a plate alone, single-peaked), SAM and LAM tumblers and a SAM close to
the separatrix, noise-free and with 1–2 % noise and nightly gaps. Tolerances are stated per claim.
"""

from __future__ import annotations

import math

import numpy as np

from spinevo.observation.periods import analyze_periods
from spinevo.rigid.torquefree import TorqueFreeMotion
from spinevo.rotations import quat_to_dcm

AXES = np.array([3.0, 2.0, 1.0])                                     # ellipsoid semi-axes (a > b > c), m
I_B = np.array([AXES[1] ** 2 + AXES[2] ** 2, AXES[0] ** 2 + AXES[2] ** 2, AXES[0] ** 2 + AXES[1] ** 2]) / 5
U_N = np.array([0.3, 0.5, 0.81]) / np.linalg.norm([0.3, 0.5, 0.81])  # observer (= Sun) direction, inertial


def brightness(u_B, plate: float = 0.0, plate_normal=(0.0, 1.0, 0.0)) -> np.ndarray:
    """Zero-phase brightness (N,) [m² of equivalent area] for observer directions ``u_B`` (N, 3)."""
    area = math.pi * float(np.prod(AXES)) * np.sqrt(np.sum((u_B / AXES) ** 2, axis=1))
    if plate:
        area = area + plate * np.clip(u_B @ np.asarray(plate_normal), 0.0, None) ** 2
    return area


def uniform_light_curve(P: float, t, *, aspect_deg: float = 60.0, plate: float = 0.0, ellipsoid: bool = True):
    """Uniform rotation about the body z axis (major axis) with period P [s]; observer at ``aspect_deg``
    from the spin axis. Returns the brightness at times ``t`` [s]."""
    ang = 2 * math.pi * np.asarray(t) / P
    a = math.radians(aspect_deg)
    u_B = np.stack([math.sin(a) * np.cos(ang), -math.sin(a) * np.sin(ang), np.full_like(ang, math.cos(a))], axis=1)
    y = brightness(u_B, plate) if ellipsoid else plate * np.clip(u_B @ np.array([0.0, 1.0, 0.0]), 0.0, None) ** 2
    return y


def tumbler(omega_dir, P_psi: float):
    """Torque-free motion through the body-rate direction ``omega_dir`` scaled so that P_ψ = ``P_psi`` [s]."""
    w = np.asarray(omega_dir, dtype=float)
    m = TorqueFreeMotion.from_state(w, I_B)
    return TorqueFreeMotion.from_state(w * m.P_psi / P_psi, I_B)


def tumbler_light_curve(motion: TorqueFreeMotion, t) -> np.ndarray:
    """Brightness of the ellipsoid along ``motion`` (q_BN(0) = identity) at times ``t`` [s]."""
    q = motion.attitude(np.asarray(t, dtype=float), np.array([1.0, 0.0, 0.0, 0.0]))
    u_B = np.einsum("nij,j->ni", quat_to_dcm(q), U_N)
    return brightness(u_B)


def nightly(nights: int, night_h: float = 8.0, cadence_s: float = 10.0) -> np.ndarray:
    """Sample times [s] of ``nights`` observing windows of ``night_h`` hours, one per 24 h."""
    one = np.arange(0.0, night_h * 3600.0, cadence_s)
    return np.concatenate([one + 86400.0 * k for k in range(nights)])


def noisy(y, rel: float, seed: int):
    """``y`` with Gaussian noise of ``rel`` times the mean brightness, and the σ array."""
    sigma = np.full_like(y, rel * float(np.mean(y)))
    return y + np.random.default_rng(seed).normal(size=y.size) * sigma, sigma


# ----------------------------------------------------------------------------- claims
def _uniform_double_peaked(fast):
    """The ellipsoid's light curve repeats every P/2 (its central symmetry): the strongest line is
    2/P, the data cannot tell the halves apart, and the double-peaked rule gives P. Noise-free:
    the rotation period within 1e-6 relative (the fit's own error is ~1e-9 here)."""
    P = 1500.0
    t = np.arange(0.0, (4 if fast else 8) * 3600.0, 5.0)
    r = analyze_periods(t, uniform_light_curve(P, t))
    assert r.status == "ok" and r.classification == "uniform", r.summary()
    assert r.harmonic == 2 and r.double_peaked_rule, r.summary()
    assert abs(r.period - P) < 1e-6 * P, r.summary()
    assert abs(r.dominant_period - P / 2) < 1e-6 * P, r.summary()


def _uniform_asymmetric_noisy_gaps(fast):
    """A plate on one side makes the halves differ: the χ²/BIC check (not the rule) finds P, the
    dominant line is still 2/P. 1 % noise, nightly windows: |P − P_true| <= 4 σ_P (σ_P from the χ²
    curvature; 4 σ: a two-sided 6e-5 chance of a false failure) and σ_P < 1e-3 P."""
    P = 1500.0
    t = nightly(2 if fast else 3, night_h=6.0)
    y, s = noisy(uniform_light_curve(P, t, plate=6.0), 0.01, seed=3)
    r = analyze_periods(t, y, s)
    assert r.status == "ok" and r.classification == "uniform", r.summary()
    assert r.harmonic == 2 and not r.double_peaked_rule, r.summary()
    assert abs(r.period - P) <= 4 * r.period_err and r.period_err < 1e-3 * P, r.summary()


def _single_peaked_rule_stated(fast):
    """A lone plate shows one maximum per rotation: the data give the fundamental P, and the result
    must say that the double-peaked rule doubled it (a single-peaked light curve is ambiguous)."""
    P = 1500.0
    t = np.arange(0.0, 4 * 3600.0, 5.0)
    y, s = noisy(uniform_light_curve(P, t, plate=1.0, ellipsoid=False) + 0.2, 0.01, seed=5)
    r = analyze_periods(t, y, s)
    assert r.classification == "uniform" and r.double_peaked_rule, r.summary()
    assert abs(r.fundamental_period - P) < 1e-3 * P and abs(r.period - 2 * P) < 2e-3 * P, r.summary()


def _tumbler_claim(motion, t, y, sigma, regime):
    """Tumbling detected; every line is n_φ/P_φ + n_ψ/P_ψ (|n| <= 8); 1/P1, 1/P2 are such
    combinations, each within 4 σ_f + 0.01/span of its true value (4 σ: the statistical error; a
    hundredth of the resolution 1/span: the bias an order-3 two-period Fourier model leaves on a
    light curve with higher orders, which σ_f from a white-noise χ² does not hold)."""
    r = analyze_periods(t, y, sigma)
    assert motion.regime == regime, motion.regime
    assert r.status == "ok" and r.classification == "tumbling", r.summary()
    rel = r.relation(motion.P_phi, motion.P_psi)
    assert rel["all_explained"], (rel, r.summary())
    for P, e, key in zip(r.periods, r.periods_err, ("f1", "f2")):
        n = rel[key]
        assert n is not None, (key, rel, r.summary())
        f_true = abs(n[0] / motion.P_phi + n[1] / motion.P_psi)
        assert abs(1 / P - f_true) <= 4 * e / P ** 2 + 0.01 / r.span, (key, n, P, 1 / f_true, e, r.summary())
    return r


def _sam(fast):
    m = tumbler([0.5, 0.3, 1.0], 1500.0)
    t = np.arange(0.0, (4 if fast else 6) * 3600.0, 5.0)
    _tumbler_claim(m, t, tumbler_light_curve(m, t), None, "SAM")


def _lam_noisy_gaps(fast):
    m = tumbler([1.0, 0.5, 0.3], 1500.0)
    t = nightly(2 if fast else 3, night_h=6.0)
    y, s = noisy(tumbler_light_curve(m, t), 0.02, seed=11)
    _tumbler_claim(m, t, y, s, "LAM")


def _near_separatrix(fast):
    m = tumbler([0.6, 0.5, 0.7], 1500.0)
    assert abs(m.I_d - I_B[1]) / I_B[1] < 0.1, m.I_d  # the precondition: within 10 % of I_2
    t = nightly(2 if fast else 3, night_h=6.0)
    y, s = noisy(tumbler_light_curve(m, t), 0.01, seed=13)
    _tumbler_claim(m, t, y, s, "SAM")


def _uniform_not_tumbling(fast):
    """Specificity: a uniform rotator with 2 % noise and gaps is not classified as tumbling."""
    t = nightly(2, night_h=6.0)
    y, s = noisy(uniform_light_curve(1100.0, t, plate=3.0), 0.02, seed=17)
    r = analyze_periods(t, y, s)
    assert r.classification == "uniform", r.summary()


def claims(fast: bool) -> list:
    """``(name, check)`` pairs; ``check()`` raises AssertionError when the claim fails."""
    return [
        ("uniform ellipsoid: strongest line at P/2, rotation P by the double-peaked rule", lambda: _uniform_double_peaked(fast)),
        ("uniform, halves differ, 1 % noise, nightly gaps: P from the χ² check within 4σ", lambda: _uniform_asymmetric_noisy_gaps(fast)),
        ("single-peaked plate: fundamental P, the rule's doubling stated", lambda: _single_peaked_rule_stated(fast)),
        ("uniform, 2 % noise, gaps: not classified tumbling", lambda: _uniform_not_tumbling(fast)),
        ("SAM tumbler, noise-free: lines and P1, P2 as n_phi/P_phi + n_psi/P_psi", lambda: _sam(fast)),
        ("LAM tumbler, 2 % noise, nightly gaps: lines and P1, P2 identified", lambda: _lam_noisy_gaps(fast)),
        ("SAM near the separatrix, 1 % noise, gaps: lines and P1, P2 identified", lambda: _near_separatrix(fast)),
    ]


if __name__ == "__main__":  # pragma: no cover
    import time

    for name, check in claims(fast=False):
        t0 = time.perf_counter()
        check()
        print(f"PASS ({time.perf_counter() - t0:.1f} s) {name}")

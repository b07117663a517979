"""The seed paper's SDOF stage (eqs. 10-15) run from the inputs it *prints*: eqs. 19, 21-25.

The paper's pipeline (its Fig. 13) ends in a single-DOF Bouc-Wen oscillator (eq. 10) driven by
a fitted force. That stage is the only one the paper specifies completely: it prints the fitted
forces (eqs. 19, 21-25), the K_system values (sec. 5.4-5.6), says ``m_system`` is the total mass
(sec. 5.4.1; Table 4 fixes it, see :func:`m_system`) and gives c, A, beta, gamma, n, a (Table 3).
This module runs exactly that, independent of our FEM stage, so its loops and energies can be put
beside the paper's Figs. 18-28.

Reading of the printed inputs (also in ``validation/seed_paper/REPORT.md``):

* ``c = 0.1`` (Table 3, "c (Damping)") is the eq. 10 coefficient in N s/m (kg/s).
* ``u_y = 1`` (units of x, m): the seed's normalisation A/(beta+gamma) = 1 (eq. 14).
* Start from rest (x = v = g = 0); the free transient decays as exp(-c t / 2m) (e-folding ~23 s)
  and is discarded: ``t_settle = 12 * 2m/c`` (transient below 1e-5 of the steady amplitude).
* Energies are taken over windows of one common period of the printed terms (the least common
  multiple of their integer periods, e.g. 600 s for 60 s + 600 s, 4200 s for 35 s + 600 s): the
  forced response is periodic with it, so a steady window's loop is closed. The Bouc-Wen state
  forgets its start only over a path ~u_y/(beta+gamma), many cycles when X << u_y, so windows
  follow one another until that memory is below e^-12 or a step cap is reached; the last window
  is the steady value and its change from the one before is reported (``converged``).
* Sec. 5.4.1 scales the fit by 1e2 "to express the hysteresis loop clearly" (Fig. 18): ``scale``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from spinevo.errors import check

__all__ = [
    "PRINTED",
    "PRINTED_DAMPING",
    "TABLE4",
    "PrintedCase",
    "PrintedSdofRun",
    "m_system",
    "natural_period",
    "run_printed_sdof",
]

PRINTED_DAMPING = 0.1
"""Seed Table 3 "c (Damping) 0.1", the eq. 10 coefficient, N s/m."""

TABLE4 = dict(element_length={"asymmetric": 0.35, "symmetric": 0.31}, thickness=0.002,
              width=0.02, density=2857.4, n_elements={"asymmetric": 29, "symmetric": 32})
"""Seed Table 4 and sec. 2.2: element length (m), strip section (m), density (kg/m^3), counts."""


@dataclass(frozen=True)
class PrintedCase:
    """One printed SDOF input set.

    Attributes
    ----------
    model : str; period_s : float s -- spin period 2 pi/omega0 of the FEM run the fit came from.
    terms : tuple of (amplitude N, period s) -- ``f(t) = sum A sin(2 pi t / T)``, as printed.
    k_system : float N/m -- as printed.
    equation : str -- the paper's equation number of the fit.
    figures : tuple of int -- the paper's figures drawn from this case.
    """

    model: str
    period_s: float
    terms: tuple
    k_system: float
    equation: str
    figures: tuple

    def force(self, t, scale=1.0):
        """The printed fit ``scale * sum A sin(2 pi t / T)``, N."""
        t = np.asarray(t, float)
        return scale * sum(A * np.sin(2.0 * np.pi * t / T) for A, T in self.terms)

    @property
    def forcing_periods(self):
        return tuple(float(T) for _, T in self.terms)

    @property
    def common_period(self):
        """Least common multiple of the (integer) printed periods, s."""
        return float(math.lcm(*(int(round(T)) for T in self.forcing_periods)))


PRINTED = {
    ("asymmetric", 600.0): PrintedCase("asymmetric", 600.0, ((1.8e-5, 60.0), (5e-6, 600.0)), 0.01,
                                       "19", (18, 19, 20)),
    ("asymmetric", 1800.0): PrintedCase("asymmetric", 1800.0, ((7e-5, 250.0),), 0.1, "21", (23, 24)),
    ("asymmetric", 3600.0): PrintedCase("asymmetric", 3600.0, ((2e-6, 480.0),), 0.1, "22", (25, 26)),
    ("symmetric", 600.0): PrintedCase("symmetric", 600.0, ((1.5e-5, 600.0), (1e-5, 35.0)), 0.01, "23", (28,)),
    ("symmetric", 1800.0): PrintedCase("symmetric", 1800.0, ((4e-5, 120.0),), 0.03, "24", (28,)),
    ("symmetric", 3600.0): PrintedCase("symmetric", 3600.0, ((2.5e-5, 350.0),), 0.03, "25", (28,)),
}
"""The paper's printed fits and K_system (eqs. 19, 21-25; sec. 5.4.1-5.4.2, 5.6)."""


def m_system(model):
    """Total mass of a seed model from Table 4, kg: every element has the same strip section.

    ``n_elements * L * width * thickness * density`` (29 x 0.35 m, 32 x 0.31 m): 1.1601 kg and
    1.1338 kg. It does not depend on the (unprinted) connectivity.
    """
    check(model in TABLE4["n_elements"], "model", model, "'asymmetric' or 'symmetric'")
    return (TABLE4["n_elements"][model] * TABLE4["element_length"][model] * TABLE4["width"]
            * TABLE4["thickness"] * TABLE4["density"])


def natural_period(mass, k):
    """Small-amplitude undamped period of eq. 10, ``2 pi sqrt(m/k)``, s.

    The Bouc-Wen restoring force has tangent ``a k + (1-a) k A = k`` at small amplitude.
    """
    return 2.0 * np.pi * np.sqrt(mass / k)


@dataclass(frozen=True)
class PrintedSdofRun:
    """Eq. 10 driven by a printed fit: history, loops and absorbed energy (eq. 15).

    Attributes
    ----------
    case : PrintedCase; beta, scale, mass (kg), c (N s/m), k (N/m), a : run parameters.
    t, x, g, force : (nt,) s, m, m, N -- history; ``force`` the restoring force F (eq. 13).
    absorbed : (nt,) J -- eq. 15, ``(1-a) k int g dx`` from t = 0.
    i_steady : int -- first sample of the last window (the steady state).
    natural_period : float s -- ``2 pi sqrt(m/k)``.
    loop_period : float s -- median spacing of the maxima of x in the last window (the period
        of the loops the paper divides its hysteresis into, Figs. 19, 24).
    loop_starts : (nl,) int -- sample indices of the maxima of x over the whole run.
    loop_energies : (nl-1,) J -- ``(1-a) k int (g - A x) dx`` between successive maxima (Fig. 20).
    amplitude : float m -- half the peak-to-peak x in the last window.
    window_energies : (nw,) J -- dissipation over each common period after the viscous transient;
        the last is the steady value, the change between the last two measures convergence
        (the Bouc-Wen state forgets its start over a path ~u_y/(beta+gamma)).
    window_energy : float J -- the last of them: the loop area over one common period.
    power : float W -- ``window_energy`` / common period.
    energy_per_loop : float J -- ``power * loop_period``.
    converged : float -- ``|E_w[-1] - E_w[-2]| / E_w[-1]``.
    ledger_residual : float J -- max |work - (dT + dV + viscous + absorbed)|.
    """

    case: PrintedCase
    beta: float
    scale: float
    mass: float
    c: float
    k: float
    a: float
    t: np.ndarray
    x: np.ndarray
    g: np.ndarray
    force: np.ndarray
    absorbed: np.ndarray
    i_steady: int
    natural_period: float
    loop_period: float
    loop_starts: np.ndarray
    loop_energies: np.ndarray
    amplitude: float
    window_energies: np.ndarray
    window_energy: float
    power: float
    energy_per_loop: float
    converged: float
    ledger_residual: float


def _schedule(case, m, c, scale, u_y, steps_per_period, max_steps):
    """Step, viscous settling steps, steps per common period and number of common periods.

    The Bouc-Wen state contracts toward its steady loop at a rate >= (beta + gamma)/u_y = 1/u_y
    per unit of path, so the run lasts until the quasi-static path 4 X_i per cycle of each term
    adds up to 12 u_y (memory below e^-12), capped at ``max_steps``, and at least 2 windows.
    """
    t_n = natural_period(m, case.k_system)
    h = min(min(case.forcing_periods), t_n) / int(steps_per_period)
    n_settle = int(np.ceil(12.0 * 2.0 * m / c / h))
    window = case.common_period
    n_window = int(round(window / h))
    h = window / n_window  # a window is a whole number of steps
    path = sum(4.0 * scale * A / case.k_system * window / T for A, T in case.terms)
    n_w = int(np.ceil(12.0 * u_y / path))
    n_w = max(2, min(n_w, (int(max_steps) - n_settle) // n_window))
    return h, n_settle, n_window, n_w


def run_printed_sdof(case, beta, scale=1.0, mass=None, c=PRINTED_DAMPING, a=0.5, u_y=1.0,
                     steps_per_period=100, max_steps=20000):
    """Integrate eq. 10 with a printed fit, K_system and m_system; loops and absorbed energy.

    Parameters
    ----------
    case : PrintedCase
        One of :data:`PRINTED`.
    beta : float
        Bouc-Wen beta (gamma = 1 - beta, A = 1, n = 1; seed 1, 5, 10, 20).
    scale : float
        Factor on the printed force (1, or the 1e2 of sec. 5.4.1 / Fig. 18).
    mass : float, kg, optional
        Default :func:`m_system` of the case's model.
    c : float, N s/m
        Eq. 10 damping coefficient (Table 3: 0.1).
    a : float
        Elastic ratio (Table 3: 0.5).
    u_y : float, m
        Yield scale (seed normalisation: 1).
    steps_per_period : int
        Trapezoidal steps per the shortest of the printed periods and the natural period.
    max_steps : int
        Cap on the run length (see :func:`_schedule`); :attr:`PrintedSdofRun.converged` tells
        whether the cap cut the memory decay short.

    Returns
    -------
    PrintedSdofRun
    """
    from spinevo.hysteresis.boucwen import BoucWen
    from spinevo.seed.fem_dynamics import HystereticFEM, integrate
    from spinevo.seed.pipeline import loop_energy

    check(isinstance(case, PrintedCase), "case", type(case).__name__, "a PrintedCase (see PRINTED)")
    check(np.isfinite(scale) and scale > 0, "scale", scale, "a force factor > 0")
    check(np.isfinite(c) and c > 0, "c", c, "a damping coefficient > 0 N s/m")
    check(int(steps_per_period) >= 20, "steps_per_period", steps_per_period, "an integer >= 20")
    m = m_system(case.model) if mass is None else float(mass)
    check(m > 0, "mass", mass, "> 0 kg")
    k = case.k_system
    BoucWen.seed(beta, k=k, u_y=u_y)  # validates beta, gamma, u_y
    h, n_settle, n_window, n_w = _schedule(case, m, c, scale, u_y, steps_per_period, max_steps)
    nt = n_settle + n_w * n_window + 1
    t = np.arange(nt) * h
    sysm = HystereticFEM(M=np.array([[m]]), C=np.array([[c]]), K=np.array([[k]]), a=a, A=1.0,
                         beta=beta, gamma=1.0 - beta, u_y=u_y)
    traj = integrate(sysm, np.ones((1, 1)), case.force(t, scale)[:, None], h, observe=np.ones((1, 1)))
    x, g = traj.r[:, 0], traj.g[:, 0]
    bounds = n_settle + n_window * np.arange(n_w + 1)
    e_w = np.array([loop_energy(x[i:j + 1], g[i:j + 1], k, a) for i, j in zip(bounds[:-1], bounds[1:])])
    peaks = np.nonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]))[0] + 1
    last = peaks[peaks >= bounds[-2]]
    loop_period = float(np.median(np.diff(t[last]))) if len(last) >= 2 else case.common_period
    e_loops = np.array([loop_energy(x[i:j + 1], g[i:j + 1], k, a) for i, j in zip(peaks[:-1], peaks[1:])])
    power = float(e_w[-1] / case.common_period)
    return PrintedSdofRun(case=case, beta=float(beta), scale=float(scale), mass=m, c=float(c), k=k,
                          a=float(a), t=t, x=x, g=g, force=traj.obs_force[:, 0],
                          absorbed=traj.hysteretic, i_steady=int(bounds[-2]),
                          natural_period=natural_period(m, k), loop_period=loop_period,
                          loop_starts=peaks, loop_energies=e_loops,
                          amplitude=float(0.5 * np.ptp(x[bounds[-2]:])), window_energies=e_w,
                          window_energy=float(e_w[-1]), power=power,
                          energy_per_loop=power * loop_period,
                          converged=float(abs(e_w[-1] - e_w[-2]) / abs(e_w[-1])),
                          ledger_residual=float(np.max(np.abs(traj.ledger_residual()))))

"""Benchmark ``spinevo bench seed``: one seed run with our integrator against the obvious baseline.

Case: asymmetric model, FEM + Bouc-Wen (eq. 17), 3 spin periods at omega0 = 2 pi/600, beta = 10,
u_y = 1, from the same quasi-static initial state. Ours: trapezoidal rule + exact n = 1 Bouc-Wen
increments, analytic Jacobian factorised once (:func:`spinevo.seed.fem_dynamics.integrate`),
400 steps per period. Baseline: dense matrices, ``scipy.integrate.solve_ivp`` (BDF, the stiff
default choice) on the plain Python right-hand side :func:`spinevo.seed.fem_dynamics.eq17_rhs`
with a finite-difference Jacobian. The baseline's steps are set by the kHz axial modes
(~1e-5 s, whatever the forcing), so it cannot finish 1800 s of simulated time here: it runs a
short window, its cost per simulated second is measured, and the full-run time is extrapolated
linearly (stated as such in the output). Ours runs the whole case; the two are also compared
on the common window (final displacement difference). Also times the full seed figure set's compute (2 models x 3 spin rates x
4 betas) unless ``quick``.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from spinevo.seed.fem_dynamics import eq17_rhs
from spinevo.seed.pipeline import SEED_BETAS, analyse_case, fem_setup, load_coefficients, run_fem


def _baseline(setup, period_s, beta, n_periods, r0, g0, rtol=1e-6):
    omega0 = 2 * np.pi / period_s
    basis = setup.load_basis

    def load(t):
        return load_coefficients(np.array([t]), omega0)[0] @ basis

    n = setup.K.shape[0]
    y0 = np.concatenate([r0, np.zeros(n), g0])
    scale = np.max(np.abs(r0))
    atol = np.concatenate([np.full(n, 1e-6 * scale), np.full(n, 1e-6 * scale * omega0), np.full(n, 1e-6 * scale)])
    return solve_ivp(eq17_rhs, (0.0, n_periods * period_s), y0, method="BDF", rtol=rtol, atol=atol,
                     args=(np.linalg.inv(setup.M), setup.C, setup.K, 0.5, 1.0, beta, 1.0 - beta, 1.0, load))


def main(quick=False):
    """Print the benchmark (``quick``: shorter windows and no figure-set timing)."""
    n_periods = 0.25 if quick else 3.0
    window = 0.01 if quick else 0.05  # s of simulated time for the baseline
    setup = fem_setup("asymmetric")
    t0 = time.perf_counter()
    ours = run_fem(setup, 600.0, beta=10.0, n_periods=n_periods, steps_per_period=400)
    t_ours = time.perf_counter() - t0
    r0, g0 = ours.trajectory.r[0], ours.trajectory.g[0]
    t0 = time.perf_counter()
    base = _baseline(setup, 600.0, 10.0, window / 600.0, r0, g0)
    t_base = time.perf_counter() - t0
    t_sim = n_periods * 600.0
    t_base_full = t_base * t_sim / window
    n = setup.K.shape[0]
    # ours on the same short window, with a step that resolves it, for the agreement check
    short = run_fem(setup, 600.0, beta=10.0, h=window / 50, n_periods=window / 600.0)
    diff = np.max(np.abs(base.y[:n, -1] - short.trajectory.r[-1])) / np.max(np.abs(short.trajectory.r[-1]))
    print(f"seed run: asymmetric, FEM + Bouc-Wen, {n_periods:g} periods at 2pi/600 ({t_sim:g} s), beta = 10")
    print(f"  ours     trapezoidal + exact BW, {len(ours.t) - 1} steps, "
          f"{ours.trajectory.newton_iterations} Newton its, {ours.trajectory.factorizations} LU: {t_ours:9.3f} s")
    print(f"  baseline solve_ivp BDF, Python RHS, {window:g} s window: {t_base:.2f} s "
          f"({len(base.t) - 1} steps, {base.nfev} RHS calls, {base.njev} Jacobians, status {base.status})")
    print(f"  baseline extrapolated to {t_sim:g} s: {t_base_full:9.3g} s")
    print(f"  speed-up baseline/ours (extrapolated): {t_base_full / t_ours:9.3g}x")
    print(f"  agreement on the window (max |r_base - r_ours| / max |r|): {diff:.2e}")
    if quick:
        return
    t0 = time.perf_counter()
    for model in ("asymmetric", "symmetric"):
        s = fem_setup(model)
        for P in (600.0, 1800.0, 3600.0):
            for beta in SEED_BETAS:
                analyse_case(s, P, beta)
    print(f"full seed set compute (2 models x 3 spin rates x 4 betas, FEM + fit + SDOF): "
          f"{time.perf_counter() - t0:.1f} s (target < 300 s)")

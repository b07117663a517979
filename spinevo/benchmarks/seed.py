"""Benchmark ``spinevo bench seed``: one seed run with our integrator against measured baselines.

Case: asymmetric model, FEM + Bouc-Wen (eq. 17), 3 spin periods at omega0 = 2 pi/600 (1800 s),
beta = 10, u_y = 1, from the quasi-static initial state of :func:`spinevo.seed.pipeline.run_fem`
(``r`` in equilibrium, ``v = 0``). Ours: trapezoidal rule + exact n = 1 Bouc-Wen increments,
analytic Jacobian factorised once (:func:`spinevo.seed.fem_dynamics.integrate`), 400 steps per
period.

Every baseline is timed, never extrapolated. Each runs the same dense problem with
``scipy.integrate`` stepped one step at a time (the loop inside ``solve_ivp``) until it reaches the
end or its wall budget is spent; a baseline stopped by the budget has used that much wall time and
was not finished, so ``its wall time / ours`` is a measured LOWER BOUND of the speed-up (printed
"≥"). The simulated time it reached and its last step size are printed as facts.

1. *Obvious* (the issue's baseline): dense matrices, ``BDF`` (the stiff default) on the plain
   Python right-hand side :func:`spinevo.seed.fem_dynamics.eq17_rhs`, finite-difference
   Jacobian; budget 60 s (``quick``: 10 s). Its state at the time it reached is compared with ours
   on the same interval (resolved step), to show both solve the same problem.
2. *Stiff with the analytic Jacobian*: ``Radau`` (L-stable) with
   :func:`spinevo.seed.fem_dynamics.eq17_jacobian`, same problem; budget a quarter of (1).
3. *Fair, finishing*: the same case started on the quasi-static state including its velocity
   (``v0 = K_e^+ df/dt``, ``r0``, ``g0`` as above), so there is no start-up ringing of the
   lightly damped elastic modes (2 Hz to 6 kHz, decay rate 0.05 1/s) for an error-controlled
   solver to resolve;
   ``Radau`` + analytic Jacobian, ``rtol = 1e-3``; ours on exactly that problem and start.
   Budget 120 s (it needs ~1-10 s here, mostly its ~40 dense LU pairs of size 3N, whose cost
   swings with the machine's load). A real ratio, and the agreement of the two on the 1800 s.
   Because that LU cost is dominated by multi-threaded BLAS contending for a loaded machine, the
   pair is also run in a child process with ``OPENBLAS_NUM_THREADS=1`` (ours and the baseline
   both in it, so the ratio is still measured in one process); on the 2-core box the
   single-threaded ratio is the fair one.

Unless ``quick``, also times the full seed figure set's compute (2 models x 3 spin rates x 4
betas; target < 300 s).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np
from scipy.integrate import BDF, Radau

from spinevo.benchmarks import Row
from spinevo.seed.fem_dynamics import HystereticFEM, eq17_jacobian, eq17_rhs, integrate
from spinevo.seed.pipeline import SEED_BETAS, analyse_case, fem_setup, load_coefficients, run_fem

PERIOD_S = 600.0
BETA = 10.0
N_PERIODS = 3.0
STEPS_PER_PERIOD = 400
FAIR_BUDGET_S = 120.0  # wall budget of the finishing baseline (quick or not)


def _problem(setup, a, beta):
    """``(fun, jac)`` of eq. 17 for the dense matrices of ``setup`` (load of eq. 6 at 2 pi/600)."""
    omega0 = 2 * np.pi / PERIOD_S
    basis = setup.load_basis

    def load(t):
        return load_coefficients(np.array([t]), omega0)[0] @ basis

    args = (np.linalg.inv(setup.M), setup.C, setup.K, a, 1.0, beta, 1.0 - beta, 1.0, load)
    return (lambda t, y: eq17_rhs(t, y, *args)), (lambda t, y: eq17_jacobian(t, y, *args))


def _atol(n, scale, omega0, rel):
    """Absolute tolerances for (r, v, g): ``rel`` of the displacement scale (velocity: times omega0)."""
    return np.concatenate([np.full(n, rel * scale), np.full(n, rel * scale * omega0), np.full(n, rel * scale)])


def _step_until(solver, budget_s, t_eval=None):
    """Step an ``OdeSolver`` until it finishes or ``budget_s`` of wall time is spent.

    Returns ``(wall_s, samples)``: ``samples`` are the dense-output states at the ``t_eval``
    times passed (shape (len, 3N)), or None.
    """
    out = []
    j = 0
    t0 = time.perf_counter()
    while solver.status == "running" and time.perf_counter() - t0 < budget_s:
        t_old = solver.t
        solver.step()
        if t_eval is not None and j < len(t_eval) and t_eval[j] <= solver.t:
            sol = solver.dense_output()
            while j < len(t_eval) and t_old <= t_eval[j] <= solver.t:
                out.append(sol(t_eval[j]))
                j += 1
    wall = time.perf_counter() - t0
    return wall, (np.array(out) if t_eval is not None else None)


def _describe(name, solver, wall, t_end, t_ours):
    done = solver.status == "finished"
    head = (f"  {name}: {wall:7.2f} s wall, reached t = {solver.t:.4g} s of {t_end:g} s "
            f"({solver.nfev} RHS calls, {solver.njev} Jacobians, {solver.nlu} LU; last step "
            f"{solver.step_size:.3g} s)")
    if done:
        return head + f"\n    finished: speed-up baseline/ours {wall / t_ours:.3g}x (measured)"
    return head + (f"\n    NOT finished within its budget: speed-up >= {wall / t_ours:.3g}x "
                   "(measured lower bound: it used this wall time and was not done)")


def _quasi_static_velocity(setup, omega0, eps=1e-3):
    """``v0 = K_e^+ df/dt(0)``: velocity of the quasi-static response (elastic modes).

    ``df/dt`` by a central difference over ``eps`` s (relative error ~(omega0 eps)^2 ~ 1e-10).
    """
    c = load_coefficients(np.array([eps, -eps]), omega0)
    fdot = (c[0] - c[1]) @ setup.load_basis / (2 * eps)
    Phi_e, om_e = setup.Phi[:, 6:], setup.omega[6:]
    return Phi_e @ ((Phi_e.T @ fdot) / om_e**2)


def _fair_pair(setup, r0, g0):
    """Baseline 3 and ours on the same case from the full quasi-static state ``(r0, v0, g0)``; prints."""
    omega0 = 2 * np.pi / PERIOD_S
    t_end = N_PERIODS * PERIOD_S
    n = setup.K.shape[0]
    fun, jac = _problem(setup, 0.5, BETA)
    v0 = _quasi_static_velocity(setup, omega0)
    nt = int(round(N_PERIODS * STEPS_PER_PERIOD)) + 1
    h = PERIOD_S / STEPS_PER_PERIOD
    coeffs = load_coefficients(np.arange(nt) * h, omega0)
    sysm = HystereticFEM(M=setup.M, C=setup.C, K=setup.K, a=0.5, A=1.0, beta=BETA, gamma=1.0 - BETA, u_y=1.0)
    W = setup.observe[3:6]  # panel sums (eqs. 8-9)
    t0 = time.perf_counter()
    ours_c = integrate(sysm, setup.load_basis, coeffs, h, r0=r0, v0=v0, g0=g0, observe=W)
    t_ours_c = time.perf_counter() - t0
    t_eval = ours_c.t_obs
    rad_c = Radau(fun, 0.0, np.concatenate([r0, v0, g0]), t_end, rtol=1e-3,
                  atol=_atol(n, np.max(np.abs(r0)), omega0, 1e-3), jac=jac)
    wall_c, ys = _step_until(rad_c, FAIR_BUDGET_S, t_eval=t_eval)
    print("  fair pair: the same case started from the quasi-static r, g AND v (no start-up ringing):")
    print(f"    ours: {len(t_eval) - 1} steps, {ours_c.newton_iterations} Newton its: {t_ours_c:.3f} s wall")
    print(_describe(f"  baseline 3, Radau + analytic Jacobian, rtol 1e-3, budget {FAIR_BUDGET_S:g} s",
                    rad_c, wall_c, t_end, t_ours_c))
    if rad_c.status == "finished" and len(ys) == len(t_eval):
        F_ours = ours_c.obs_force
        F_base = (W @ (setup.K @ (0.5 * ys[:, :n] + 0.5 * ys[:, 2 * n:]).T)).T
        axis = int(np.argmax(np.std(F_ours, axis=0)))
        amp = np.ptp(F_ours[:, axis]) / 2
        dev = np.max(np.abs(F_base[:, axis] - F_ours[:, axis])) / amp
        print(f"    agreement over {t_end:g} s: max |F_base - F_ours| / oscillating amplitude of the "
              f"panel force = {dev:.2e}")


def main(quick=False) -> dict:
    """Print the benchmark (``quick``: 10-s budget for the obvious baseline, no figure-set timing);
    returns its dashboard rows."""
    budget = 10.0 if quick else 60.0
    omega0 = 2 * np.pi / PERIOD_S
    t_end = N_PERIODS * PERIOD_S
    setup = fem_setup("asymmetric")
    n = setup.K.shape[0]
    print(f"seed run: asymmetric, FEM + Bouc-Wen, {N_PERIODS:g} periods at 2pi/600 ({t_end:g} s), "
          f"beta = {BETA:g}, {3 * n} states")
    t0 = time.perf_counter()
    ours = run_fem(setup, PERIOD_S, beta=BETA, n_periods=N_PERIODS, steps_per_period=STEPS_PER_PERIOD)
    t_ours = time.perf_counter() - t0
    tr = ours.trajectory
    print(f"  ours: trapezoidal + exact BW, {len(ours.t) - 1} steps, {tr.newton_iterations} Newton its, "
          f"{tr.factorizations} LU: {t_ours:.3f} s wall")

    r0, g0 = tr.r[0], tr.g[0]
    y0 = np.concatenate([r0, np.zeros(n), g0])
    atol = _atol(n, np.max(np.abs(r0)), omega0, 1e-6)
    fun, jac = _problem(setup, 0.5, BETA)

    # 1. the obvious baseline: BDF, finite-difference Jacobian
    base = BDF(fun, 0.0, y0, t_end, rtol=1e-6, atol=atol)
    wall, _ = _step_until(base, budget)
    wall_base = wall
    print(_describe(f"baseline 1, BDF + finite-difference Jacobian, rtol 1e-6, budget {budget:g} s",
                    base, wall, t_end, t_ours))
    # same interval with ours, resolved (50 steps), from the same state: same problem?
    t_hit = base.t
    if t_hit > 0:
        short = run_fem(setup, PERIOD_S, beta=BETA, h=t_hit / 50, n_periods=t_hit / PERIOD_S)
        r_ours = short.trajectory.r[-1]
        diff = np.max(np.abs(base.y[:n] - r_ours)) / np.max(np.abs(r_ours))
        print(f"    agreement with ours at t = {t_hit:.4g} s (h = {t_hit / 50:.3g} s): "
              f"max |r_base - r_ours| / max |r| = {diff:.2e}")

    # 2. the same problem, L-stable Radau with the analytic Jacobian
    rad = Radau(fun, 0.0, y0, t_end, rtol=1e-6, atol=atol, jac=jac)
    wall, _ = _step_until(rad, budget / 4)
    print(_describe(f"baseline 2, Radau + analytic Jacobian, rtol 1e-6, budget {budget / 4:g} s",
                    rad, wall, t_end, t_ours))

    # 3. fair and finishing: the same case from the full quasi-static state (r, v, g), here and
    # in a child process with single-threaded BLAS (its LU cost under load is the largest effect)
    _fair_pair(setup, r0, g0)
    if os.environ.get("OPENBLAS_NUM_THREADS") != "1":
        env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
        child = subprocess.run([sys.executable, "-m", "spinevo.benchmarks.seed", "--fair-pair"], env=env,
                               capture_output=True, text=True, timeout=10 * FAIR_BUDGET_S)
        print("  the same fair pair in a child process with single-threaded BLAS (OPENBLAS_NUM_THREADS=1;"
              " both integrators there):")
        print("\n".join("  " + line for line in child.stdout.splitlines()) if child.returncode == 0
              else f"    child failed (rc {child.returncode}): {child.stderr.strip()[-300:]}")
    # unfinished within its budget, the baseline's wall time is a measured lower bound of its cost
    done = base.status == "finished"
    rows = [Row("seed", f"seed FEM + Bouc-Wen run, {N_PERIODS:g} periods at 2pi/600", t_ours, "s",
                "BDF + finite-difference Jacobian" + ("" if done else " (unfinished: ratio is a lower bound)"),
                wall_base / t_ours)]
    if quick:
        return {"rows": rows}
    t0 = time.perf_counter()
    for model in ("asymmetric", "symmetric"):
        s = fem_setup(model)
        for P in (600.0, 1800.0, 3600.0):
            for beta in SEED_BETAS:
                analyse_case(s, P, beta)
    print(f"full seed set compute (2 models x 3 spin rates x 4 betas, FEM + fit + SDOF): "
          f"{time.perf_counter() - t0:.1f} s (target < 300 s)")
    t_set = time.perf_counter() - t0
    rows.append(Row("seed", "full seed figure set (2 models x 3 spin rates x 4 betas)", t_set, "s", target="< 300 s",
                    met=t_set < 300.0))
    return {"rows": rows}


if __name__ == "__main__":
    if "--fair-pair" in sys.argv[1:]:  # the child process of main(): baseline 3 with its own BLAS setting
        _setup = fem_setup("asymmetric")
        _tr = run_fem(_setup, PERIOD_S, beta=BETA, n_periods=4.0 / STEPS_PER_PERIOD,
                      steps_per_period=STEPS_PER_PERIOD).trajectory
        _fair_pair(_setup, _tr.r[0], _tr.g[0])
    else:
        main(quick="--quick" in sys.argv[1:])

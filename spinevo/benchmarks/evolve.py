"""Benchmark ``spinevo bench evolve``: a GOES-sized body relaxing LAM -> SAM over 10 simulated years.

Prints the wall time of the full (compiled DOP853) and averaged integrators, revolutions per
wall-second, and the ratio against a baseline measured in the same process: scipy ``solve_ivp``
(DOP853, same tolerances) with a plain-Python/numpy right-hand side of the same equations. The
baseline runs on a shorter span and is extrapolated per revolution (stated in the output). Also
prints the per-call speed-up of the compiled right-hand side over the Python one and the
agreement of the averaged I_d(t) with the full one.

Body (hypothetical, GOES-sized): principal inertias (1500, 2800, 3200) kg m^2, 5-minute spin
period, started as a LAM; viscous law with kappa chosen so the relaxation takes a few years.
"""

from __future__ import annotations

import time

import numba
import numpy as np
from scipy.integrate import solve_ivp

from spinevo.benchmarks import Row
from spinevo.dissipation.laws import ViscousNutationLaw
from spinevo.evolve import SolverSettings, evolve
from spinevo.evolve.kernels import spin_rhs_nb
from spinevo.evolve.sink import attitude_correction, sink_torque
from spinevo.rigid.euler import euler_rhs
from spinevo.rotations import quat_rate

YEAR = 365.25 * 86400.0
I_B = np.array([1500.0, 2800.0, 3200.0])
SPIN_PERIOD = 300.0
KAPPA = 3.0e-9  # W/rad^2: separatrix crossed after ~1.5 yr, near major-axis spin by 10 yr
RTOL = 1e-10


def initial_state():
    """LAM 0.6 rad from the long axis, |omega| = 2 pi / 5 min."""
    d = np.array([np.cos(0.6), np.sin(0.6) * 0.8, np.sin(0.6) * 0.6])
    return 2 * np.pi / SPIN_PERIOD * d, np.array([1.0, 0.0, 0.0, 0.0])


def python_rhs(law):
    """The same equations as the compiled kernel, written with the numpy reference functions."""
    def rhs(t, y):
        w = y[0:3]
        q = y[3:7]
        P = float(law.power(w, I_B))
        tau = sink_torque(w, I_B, P)
        dw = euler_rhs(w, I_B, tau)
        dq = quat_rate(q, w + attitude_correction(tau, I_B * w))
        return np.concatenate([dw, dq, [P]])
    return rhs


@numba.njit(cache=True)
def _rhs_loop(n, y, I_B, kind, params, H_grid, Id_grid, P_table, ext_params, dy):
    acc = 0.0
    for i in range(n):
        acc += spin_rhs_nb(0.0, y, I_B, kind, params, H_grid, Id_grid, P_table, 0, ext_params, dy)
    return acc


def main(quick: bool = False) -> dict:
    span = (0.05 if quick else 10.0) * YEAR
    base_span = (20 if quick else 300) * SPIN_PERIOD
    law = ViscousNutationLaw(KAPPA)
    w0, q0 = initial_state()
    y0 = np.concatenate([w0, q0, [0.0]])
    save_every = 86400.0 if not quick else 3600.0

    # warm-up (loads the numba cache / compiles once; not timed)
    evolve(w0, q0, I_B, law, 10 * SPIN_PERIOD, SolverSettings(rtol=RTOL))
    evolve(w0, q0, I_B, law, 10 * SPIN_PERIOD, SolverSettings(method="averaged", rtol=RTOL))
    spec = law.numba_spec()
    dy = np.empty(8)
    _rhs_loop(10, y0, I_B, spec.kind, spec.params, spec.H_grid, spec.Id_grid, spec.P_table, np.zeros(3), dy)

    # right-hand side per call
    n_calls = 200_000 if not quick else 20_000
    t0 = time.perf_counter()
    _rhs_loop(n_calls, y0, I_B, spec.kind, spec.params, spec.H_grid, spec.Id_grid, spec.P_table, np.zeros(3), dy)
    rhs_nb = (time.perf_counter() - t0) / n_calls
    prhs = python_rhs(law)
    n_py = 5000 if not quick else 1000
    t0 = time.perf_counter()
    for _ in range(n_py):
        prhs(0.0, y0)
    rhs_py = (time.perf_counter() - t0) / n_py

    # baseline: solve_ivp + Python RHS on a short span, extrapolated per revolution
    t0 = time.perf_counter()
    sol = solve_ivp(prhs, (0.0, base_span), y0, method="DOP853", rtol=RTOL, atol=1e-12 * np.abs(y0).max())
    base_wall = time.perf_counter() - t0
    base_rev = np.trapezoid(np.linalg.norm(sol.y[0:3], axis=0), sol.t) / (2 * np.pi)

    full = evolve(w0, q0, I_B, law, span, SolverSettings(rtol=RTOL, save_every=save_every))
    avg = evolve(w0, q0, I_B, law, span, SolverSettings(method="averaged", rtol=RTOL, save_every=save_every))

    rev = full.stats["n_rotations"]
    full_rate = rev / full.stats["wall_s"]
    base_rate = base_rev / base_wall
    dI = np.abs(avg.dynamic_inertia - full.dynamic_inertia).max()
    H_err = np.linalg.norm(full.H_N - full.H_N[0], axis=1).max() / np.linalg.norm(full.H_N[0])
    years = span / YEAR
    print(f"spinevo bench evolve{' (quick)' if quick else ''}: I_B = {I_B.tolist()} kg m^2, spin period "
          f"{SPIN_PERIOD / 60:.0f} min, viscous kappa = {KAPPA:g} W/rad^2, rtol = {RTOL:g}, span {years:g} yr")
    print(f"  I_d: {full.dynamic_inertia[0]:.1f} -> {full.dynamic_inertia[-1]:.4f} kg m^2 (I_int = {I_B[1]:.0f}, "
          f"I_max = {I_B[2]:.0f}); status full={full.status}, averaged={avg.status}")
    print(f"  RHS per call: compiled {rhs_nb * 1e9:.0f} ns, python/numpy {rhs_py * 1e6:.1f} us "
          f"-> speed-up {rhs_py / rhs_nb:.0f}x")
    print(f"  full     : {full.stats['wall_s']:.2f} s wall, {full.stats['n_steps']} steps, {rev:.3g} revolutions, "
          f"{full_rate:.3g} rev/s; max |dH_N|/|H| = {H_err:.1e}")
    print(f"  averaged : {avg.stats['wall_s']:.3f} s wall ({avg.stats['n_rhs']} cycle averages), "
          f"{avg.stats['n_rotations'] / max(avg.stats['wall_s'], 1e-12):.3g} rev/s; "
          f"max |I_d,avg - I_d,full| = {dI:.2e} kg m^2")
    print(f"  baseline : solve_ivp DOP853 + python RHS over {base_rev:.0f} revolutions in {base_wall:.2f} s "
          f"= {base_rate:.3g} rev/s; extrapolated to the full span: {rev / base_rate:.0f} s")
    print(f"  ratio full/baseline (per revolution): {full_rate / base_rate:.0f}x faster; "
          f"averaged/full: {full.stats['wall_s'] / max(avg.stats['wall_s'], 1e-12):.0f}x faster")
    if not quick:
        ok = full.stats["wall_s"] <= 60 and avg.stats["wall_s"] <= 1 and full_rate / base_rate >= 20
        print(f"  targets (full <= 60 s, averaged <= 1 s, full >= 20x baseline): {'met' if ok else 'NOT met'}")
    span_txt = f"{years:g} yr viscous, rtol {RTOL:g}"
    judged = None if quick else True  # the targets are stated for the 10-yr span
    base_txt = "solve_ivp DOP853 + Python RHS"
    rows = [Row("evolve", f"full integrator, {span_txt}", full.stats["wall_s"], "s", base_txt, full_rate / base_rate,
                "<= 60 s and >= 20x baseline",
                None if judged is None else full.stats["wall_s"] <= 60 and full_rate / base_rate >= 20),
            Row("evolve", f"averaged integrator, {span_txt}", avg.stats["wall_s"], "s", "full integrator",
                full.stats["wall_s"] / max(avg.stats["wall_s"], 1e-12), "<= 1 s",
                None if judged is None else avg.stats["wall_s"] <= 1),
            Row("evolve", "compiled right-hand side per call", rhs_nb * 1e9, "ns", "Python/numpy RHS", rhs_py / rhs_nb)]
    return {"full_wall_s": full.stats["wall_s"], "averaged_wall_s": avg.stats["wall_s"],
            "ratio_vs_baseline": full_rate / base_rate, "rhs_speedup": rhs_py / rhs_nb,
            "max_dI_d": dI, "max_rel_dH_N": H_err, "rows": rows}


if __name__ == "__main__":  # pragma: no cover
    main()

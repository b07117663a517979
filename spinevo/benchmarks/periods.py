"""Benchmark ``spinevo bench periods``: period analysis of 1e4-sample light curves, uniform and tumbling.

Times :func:`spinevo.observation.periods.analyze_periods` on a uniform rotator (ellipsoid plus a
plate, 1 % noise) and on a SAM tumbler (the ellipsoid along the analytic torque-free motion,
1 % noise), 1e4 samples over 4 h each, against a baseline measured in the same process on the
same data: one plain single-term astropy Lomb–Scargle periodogram over the same frequency grid.
With the optional ``nifty-ls`` installed, the analysis and the baseline are timed with it too.
The target (issue 14): <= 1 s per analysis. Wall and CPU (process) times are printed with the
load average: the machine is shared, so the ratio to the baseline is the robust figure. Nothing
is asserted.
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from spinevo.benchmarks import Row
from spinevo.observation.periods import analyze_periods
from spinevo.rigid.torquefree import TorqueFreeMotion
from spinevo.rotations import quat_to_dcm

AXES = np.array([3.0, 2.0, 1.0])
I_B = np.array([AXES[1] ** 2 + AXES[2] ** 2, AXES[0] ** 2 + AXES[2] ** 2, AXES[0] ** 2 + AXES[1] ** 2]) / 5


def _brightness(u_B, plate=0.0):
    return np.sqrt(np.sum((u_B / AXES) ** 2, axis=1)) + plate * np.clip(u_B[:, 1], 0.0, None) ** 2


def light_curves(n: int):
    """(t, uniform flux, tumbler flux, sigma, truth) with ``n`` samples over 4 h."""
    t = np.linspace(0.0, 4 * 3600.0, n)
    ang = 2 * math.pi * t / 1500.0
    u = np.stack([0.87 * np.cos(ang), -0.87 * np.sin(ang), np.full_like(t, 0.5)], axis=1)
    y_u = _brightness(u, plate=0.5)
    w = np.array([0.5, 0.3, 1.0])
    m = TorqueFreeMotion.from_state(w, I_B)
    m = TorqueFreeMotion.from_state(w * m.P_psi / 1500.0, I_B)
    u_N = np.array([0.3, 0.5, 0.81]) / np.linalg.norm([0.3, 0.5, 0.81])
    y_t = _brightness(np.einsum("nij,j->ni", quat_to_dcm(m.attitude(t, np.array([1.0, 0, 0, 0]))), u_N))
    rng = np.random.default_rng(1)
    s_u, s_t = 0.01 * y_u.mean(), 0.01 * y_t.mean()
    return (t, y_u + s_u * rng.normal(size=n), y_t + s_t * rng.normal(size=n), (s_u, s_t),
            {"P_rot": 1500.0, "P_phi": m.P_phi, "P_psi": m.P_psi})


def _timed(fn, repeat):
    best_wall, best_cpu, out = math.inf, math.inf, None
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        best_wall = min(best_wall, time.perf_counter() - w0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    return best_wall, best_cpu, out


def main(quick: bool = False) -> dict:
    from astropy.timeseries import LombScargle

    n = 2000 if quick else 10_000
    repeat = 1 if quick else 3
    t, y_u, y_t, (s_u, s_t), truth = light_curves(n)
    span = float(t[-1] - t[0])
    df = 1.0 / (5 * span)
    freq = np.arange(1.0 / span, 0.5 / float(np.median(np.diff(t))), df)
    backends = ["astropy"]
    try:
        import nifty_ls

        backends.append("nifty-ls")
    except ImportError:
        nifty_ls = None
    analyze_periods(t[:400], y_u[:400], s_u)  # warm-up: imports, not timed
    print(f"spinevo bench periods{' (quick)' if quick else ''}: {n} samples over {span / 3600:.0f} h, "
          f"{freq.size} frequencies per single-term periodogram; best of {repeat}; load average "
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"  truth: uniform P_rot = {truth['P_rot']:.1f} s; SAM tumbler P_phi = {truth['P_phi']:.2f} s, "
          f"P_psi = {truth['P_psi']:.2f} s")
    out = {}
    rows = []
    for name, y, s in (("uniform", y_u, s_u), ("tumbler", y_t, s_t)):
        base_w, base_c, _ = _timed(lambda: LombScargle(t, y, s).power(freq, method="fast",
                                                                      assume_regular_frequency=True), repeat)
        print(f"  {name}: baseline single-term astropy periodogram {base_w:.3f} s wall ({base_c:.3f} s CPU)")
        if nifty_ls is not None:
            nw, nc, _ = _timed(lambda: nifty_ls.lombscargle(t, y, np.full_like(y, s), fmin=freq[0], fmax=freq[-1],
                                                            Nf=freq.size), repeat)
            print(f"  {name}: baseline single-term nifty-ls periodogram {nw:.3f} s wall ({nc:.3f} s CPU)")
        for backend in backends:
            wall, cpu, r = _timed(lambda: analyze_periods(t, y, s, backend=backend), repeat)
            got = (f"rotation {r.period:.2f} ± {r.period_err:.2g} s" if r.period_kind == "rotation"
                   else f"P1, P2 = {r.periods[0]:.2f}, {r.periods[1]:.2f} s")
            print(f"  {name}: analyze_periods ({backend}) {wall:.3f} s wall ({cpu:.3f} s CPU), "
                  f"{wall / base_w:.1f}x the astropy baseline; {r.classification}, {got}, {len(r.lines)} lines"
                  + ("" if quick else "; ")
                  + ("" if quick else f"target <= 1 s: {'met' if wall <= 1.0 else 'NOT met'} "
                                      f"(CPU {'met' if cpu <= 1.0 else 'NOT met'})"))
            out[(name, backend)] = {"wall_s": wall, "cpu_s": cpu, "ratio": wall / base_w}
            rows.append(Row("periods", f"analyze_periods, {n} samples, {name} ({backend})", wall, "s",
                            "one single-term astropy periodogram", base_w / wall, "<= 1 s",
                            None if quick else wall <= 1.0))
        out[(name, "baseline")] = {"wall_s": base_w, "cpu_s": base_c}
    if nifty_ls is None:
        print("  nifty-ls is not installed (optional: pip install nifty-ls): only the astropy back end timed")
    out["rows"] = rows
    return out


if __name__ == "__main__":  # pragma: no cover
    main()

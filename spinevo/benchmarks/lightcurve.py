"""Benchmark ``spinevo bench lightcurve``: a 4-hour, 1-s cadence light curve of the ~30-facet GOES-like body.

Prints the wall time of :func:`spinevo.observation.lightcurve.light_curve` for 14 401 samples of a
tumbling GOES-like satellite (32 facets: the GOES-like layout with a 22-sided boom prism) seen from
Anderson Mesa (site geometry, Sun, orbit, Earth's shadow and the facet sum), of its facet sum alone
(:func:`spinevo.observation.photometry.reflected_flux`), and the baseline measured in the same
process: the same facet sum called one sample at a time in a Python loop over the first 600
samples, extrapolated to the whole curve; then their ratio. Target (issue 14): <= 0.1 s for the
whole light curve. Nothing is asserted: machines here are shared and noisy.
"""

from __future__ import annotations

import math
import time

import numpy as np

from spinevo.benchmarks import Row
from spinevo.environment.facets import facets_from_structure, goes_layout
from spinevo.environment.orbit import KeplerOrbit
from spinevo.observation.lightcurve import light_curve
from spinevo.observation.photometry import reflected_flux
from spinevo.structure.goes import goes_like_satellite

EPOCH = "2015-03-01T00:00:00"
SPAN_S = 4 * 3600.0
CADENCE_S = 1.0


def _best(fn, repeat: int) -> float:
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _attitude(t):
    """A tumble: a 97-s rotation about a body axis that precesses about N z every 11 min (closed form)."""
    from scipy.spatial.transform import Rotation

    r = Rotation.from_rotvec(np.outer(2 * math.pi * t / 660.0, [0, 0, 1.0])) * Rotation.from_rotvec(
        np.outer(2 * math.pi * t / 97.0, [0.3, 0.2, 0.93] / np.linalg.norm([0.3, 0.2, 0.93])))
    xyzw = r.inv().as_quat()                      # q_BN maps N into B: the inverse of the body's rotation
    return np.column_stack([xyzw[:, 3], xyzw[:, :3]])


def main(quick: bool = False) -> dict:
    facets = facets_from_structure(goes_like_satellite(), goes_layout(array_angle_deg=35.0, boom_sides=22))
    t = np.arange(0.0, SPAN_S + CADENCE_S / 2, CADENCE_S)
    q = _attitude(t)
    kw = dict(facets=facets, epoch_utc=EPOCH, orbit=KeplerOrbit.goes8_graveyard(), site="lowell_anderson_mesa")
    light_curve(t[:100], q[:100], **kw)           # warm-up: astropy's IERS tables, the site registry (not timed)
    repeat = 3 if quick else 7
    whole = _best(lambda: light_curve(t, q, **kw), repeat)
    ds = light_curve(t, q, **kw)
    rng = np.random.default_rng(0)
    s_B = rng.normal(size=(t.size, 3))
    o_B = rng.normal(size=(t.size, 3))
    E = np.full(t.size, 1361.0)
    d = np.full(t.size, 3.8e7)
    kernel = _best(lambda: reflected_flux(facets, s_B, o_B, E, d), repeat)
    n_loop = 200 if quick else 600
    loop = _best(lambda: [reflected_flux(facets, s_B[i], o_B[i], E[i], d[i]) for i in range(n_loop)], 1)
    loop_total = loop * t.size / n_loop
    print(f"spinevo bench lightcurve{' (quick)' if quick else ''}: {t.size} samples ({SPAN_S / 3600:g} h at "
          f"{CADENCE_S:g} s), {facets.n} facets (GOES-like layout), site lowell_anderson_mesa, "
          f"GOES-8 graveyard orbit, from {EPOCH} UTC ({int(ds['visible'].sum())} samples visible)")
    print(f"  light_curve (geometry + Sun + shadow + facet sum): {whole * 1e3:.1f} ms "
          f"(target <= 100 ms: {'met' if whole <= 0.1 else 'NOT met'})")
    print(f"  facet sum alone (compiled, one pass):             {kernel * 1e3:.1f} ms")
    print(f"  baseline, per-sample Python loop ({n_loop} samples, extrapolated): {loop_total * 1e3:.0f} ms")
    print(f"  ratio baseline / compiled facet sum: {loop_total / kernel:.0f}x; "
          f"baseline / whole light curve: {loop_total / whole:.0f}x")
    rows = [Row("lightcurve", f"light curve, {t.size} samples x {facets.n} facets", whole, "s",
                "per-sample Python loop (extrapolated)", loop_total / whole, "<= 0.1 s", whole <= 0.1)]
    return {"light_curve_s": whole, "kernel_s": kernel, "loop_s": loop_total, "n": int(t.size), "facets": facets.n,
            "rows": rows}


if __name__ == "__main__":  # pragma: no cover
    main()

"""Benchmark: wall seconds per simulated second of the flexible satellite (issue 3).

Both start from the quasi-static state (as ``dissipated_power`` does). Cases: the GOES-like satellite (one 600-s tumbling period, GA rho_inf = 1, dt = 0.2 s) and
the seed's asymmetric model (GA, dt = 0.05 s), each with the Bouc–Wen hinge law as a
Python callback and as the exudyn.symbolic fast path, and the ratio between them measured
in the same process. The target (issue 3) is one 600-s period of the GOES-like satellite in
<= 2 s wall (>= 300x real time) with the energy ledger closing.

Run: ``spinevo bench flexible [--quick]``.
"""

from __future__ import annotations

import numpy as np

from spinevo.flexible import FlexibleSettings, quasi_static_initial, reduce_satellite, run_flexible
from spinevo.hysteresis import BoucWen
from spinevo.structure.goes import goes_like_satellite
from spinevo.structure.satellite import JointLaw, seed_satellite

AXIS = np.array([0.3, 0.8, 0.5]) / np.linalg.norm([0.3, 0.8, 0.5])


def _case(label, structure, omega_B, t_end, dt, repeats, callbacks=("python", "symbolic")):
    red = reduce_satellite(structure)
    init = quasi_static_initial(structure, omega_B, transient=1, reduced=red)  # production start
    out = {}
    for cb in callbacks:
        best = None
        for _ in range(repeats):
            run = run_flexible(structure, omega_B, t_end=t_end, reduced=red, initial=init,
                               settings=FlexibleSettings(dt=dt, newton_tolerance=1e-8, joint_callback=cb))
            if best is None or run.wall_time < best.wall_time:
                best = run
        out[cb] = best
        led = np.max(np.abs(best.ledger))
        print(f"{label:28s} {cb:8s} dt={dt:<5} {best.wall_time / t_end * 1e3:8.3f} ms wall/sim-s "
              f"({t_end / best.wall_time:7.0f}x real time)  status={best.status}  "
              f"ledger={led / best.energy[0]:.1e} E0 = {led / max(best.E_diss[-1], 1e-300):.1e} E_diss",
              flush=True)
    if len(out) == 2:
        ratio = out["python"].wall_time / out["symbolic"].wall_time
        print(f"{label:28s} python/symbolic wall ratio = {ratio:.2f}", flush=True)
    return out


def main(quick: bool = False) -> dict:
    """Print the benchmark table; returns the runs (best of the repeats) per case."""
    repeats = 1 if quick else 3
    goes = goes_like_satellite(joint=JointLaw(k=0.0, bouc_wen=BoucWen.seed(5.0, k=2000.0, u_y=1e-5)))
    seed = seed_satellite("asymmetric", JointLaw(k=0.0, bouc_wen=BoucWen.seed(5.0, k=2.0, u_y=2e-4)), n_modes=4)
    t_goes = 120.0 if quick else 600.0
    results = {
        "goes": _case("GOES-like, 600-s tumble", goes, 2 * np.pi / 600.0 * AXIS, t_goes, 0.2, repeats),
        "seed": _case("seed asymmetric, 60-s tumble", seed, 2 * np.pi / 60.0 * AXIS, 60.0 if quick else 120.0,
                      0.05, repeats),
    }
    # the same period at a 4x finer step: how far the ledger (and so the accuracy of a directly
    # measured P_d in this weakly dissipating state) improves, at what cost
    results["goes_fine"] = _case("GOES-like, dt = 0.05 check", goes, 2 * np.pi / 600.0 * AXIS, t_goes, 0.05, 1,
                                 callbacks=("symbolic",))
    best = min(r.wall_time for r in results["goes"].values()) * 600.0 / t_goes
    print(f"target: one 600-s period of the GOES-like satellite in <= 2 s wall -> {best:.2f} s "
          f"({'met' if best <= 2.0 else 'NOT met'})", flush=True)
    return results


if __name__ == "__main__":
    main()

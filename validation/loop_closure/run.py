"""Validation: the dissipation feedback closes the loop (see source.md for the claim).

A small flexible satellite (the seed's asymmetric beam model: rigid bus + one hinged flexible
panel with a strong, soft Bouc–Wen hinge) tumbles at a 10-s spin period from a long-axis mode
(LAM) near the separatrix. Two models run from the same initial body rate:

- *direct*: the free-floating Exudyn flexible model (``spinevo.flexible.run_flexible``), its
  panel started on the quasi-static steady loop, run to relaxation;
- *long-horizon*: the rigid body with the undeformed principal inertia, driven by the
  Bouc–Wen-derived law of the same structure (``spinevo.dissipation_table.bouc_wen_law``)
  through ``spinevo.evolve.evolve`` (full integrator; averaged one on the plot too). The full
  run's law is tabulated from short direct Exudyn runs at each node (``method="direct"``, same GA
  step as the direct run); the quasi-static table is run too and reported as a comparison. Fast
  mode uses the quasi-static table only (no direct table build).

Compared: I_d(t)/I_max, the separatrix crossing (I_d = I_int) and the time to reach
I_d = 0.99 I_max. The direct model's I_d is given three ways (REPORT.md explains why they
differ): energy-equivalent H0^2 / (2 (T0 - E_diss(t))) with the rigid H0, T0 (the asserted
comparison: it isolates the dissipation law), bus-rate I_d with the undeformed inertia, and
|H_N|^2 / (2 T_kin) of the deformed assembly.

``main(fast=False, out=None)`` writes ``loop_closure.png``, ``REPORT.md`` and ``summary.json``
into ``out`` (default ``validation/loop_closure/output/``); the full run also writes REPORT.md and
the figure next to this file (committed). Raises AssertionError if the claim fails. Fast mode
(< 60 s) runs the first 900 s (through the separatrix crossing) with a coarser table.
"""

from __future__ import annotations

import dataclasses
import json
import math
import shutil
import sys
import time
from typing import NamedTuple
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from spinevo.dissipation_table import (TableOptions, bouc_wen_law, build_table,  # noqa: E402
                                       state_from_invariants)
from spinevo.evolve import SolverSettings, evolve  # noqa: E402
from spinevo.hysteresis import BoucWen  # noqa: E402
from spinevo.structure.satellite import JointLaw, seed_satellite  # noqa: E402

HERE = Path(__file__).resolve().parent


class Case(NamedTuple):
    """The loop-closure regime (all SI; a NamedTuple: the CLI loads this file without registering it as a module)."""

    bw_k: float = 2.0            # Bouc–Wen hinge stiffness [N m/rad] (soft: first mode 0.5 Hz)
    bw_beta: float = 20.0        # strong hysteresis (seed's largest beta), gamma = 1 - beta
    u_y: float = 2e-3            # yield rotation [rad] (small: loops yield at the wobble amplitude)
    n_modes: int = 4             # clamped panel modes
    spin_period: float = 10.0    # 2 pi I_max / |H| [s]
    lam_depth: float = 0.05      # I_d0 = I_int - lam_depth (I_int - I_min): LAM near the separatrix
    t_end: float = 12000.0       # [s]
    dt: float = 0.00625          # Exudyn GA step [s]: 0.025 s inflates the flap response by ~20 % within
    #                              300 s (vs RK44 at 2 ms, which 0.00625 s matches to 0.3 %); 0.05 s: Newton fails
    qs_transient: int = 16       # shakedown cycles of the direct run's (and direct table nodes') quasi-static start
    table_discard: int = 1       # direct table: Exudyn cycles discarded before averaging
    table_cycles: int = 2        # direct table: Exudyn cycles averaged (short: the state relaxes during a node run)
    level: float = 0.99          # I_d / I_max threshold
    smooth_window: float = 100.0  # centred running mean of the direct I_d [s] (~4 body-rate cycles)


def satellite(case: Case):
    return seed_satellite("asymmetric", JointLaw(k=0.0, bouc_wen=BoucWen.seed(case.bw_beta, k=case.bw_k, u_y=case.u_y)),
                          n_modes=case.n_modes)


def id_grid(I_B, fast: bool) -> np.ndarray:
    """LAM nodes between the start and the separatrix, SAM nodes clustered toward I_max."""
    Imin, Iint, Imax = I_B
    lam = Iint - (Iint - Imin) * np.geomspace(0.08, 0.005, 3 if fast else 6)
    sam = Imax - (Imax - Iint) * np.geomspace(0.97, 0.003, 6 if fast else 16)
    return np.sort(np.concatenate([lam, sam]))


def crossing(t, y, level) -> float:
    """First time y reaches ``level`` (linear interpolation), NaN if never."""
    ok = np.isfinite(y)
    t, y = t[ok], y[ok]
    i = int(np.argmax(y >= level))
    if y[i] < level:
        return float("nan")
    if i == 0:
        return float(t[0])
    return float(t[i - 1] + (level - y[i - 1]) * (t[i] - t[i - 1]) / (y[i] - y[i - 1]))


def running_mean(t, y, window) -> np.ndarray:
    """Centred running mean over ``window`` seconds (uniform t); NaN where the window is cut."""
    n = max(1, int(round(window / (t[1] - t[0]))) // 2)
    k = np.ones(2 * n + 1) / (2 * n + 1)
    out = np.convolve(y, k, mode="same")
    out[:n] = np.nan
    out[-n:] = np.nan
    return out


def relaxation_exponent(structure, reduced, I_B, periods=(20.0, 14.142, 10.0)):
    """tau(omega) from I_d = I_max - 0.5 w to I_max - 0.1 w (w = I_max - I_int); fitted slope."""
    w = I_B[2] - I_B[1]
    nodes = I_B[2] - w * np.geomspace(0.6, 0.05, 8)
    Hs = np.sort(I_B[2] * 2 * math.pi / np.asarray(periods))
    law = build_table(structure, Hs, nodes, TableOptions(steps_per_cycle=300), progress=None, reduced=reduced).law
    taus = []
    for H in Hs:
        tr = evolve(state_from_invariants(I_B, H, I_B[2] - 0.5 * w), [1.0, 0, 0, 0], I_B, law, 1e9,
                    SolverSettings(method="averaged"), t_save=np.geomspace(1e-3, 1e9, 4000))
        taus.append(float(np.interp(I_B[2] - 0.1 * w, tr.dynamic_inertia, tr.t)))
    omega = Hs / I_B[2]
    slope = float(np.polyfit(np.log(omega), np.log(taus), 1)[0])
    return slope, omega, np.array(taus)


def sam_control(case: Case, structure, reduced, I_B, law, H0, frac=0.93, t_end=9000.0, law_qs=None):
    """Control run from a SAM state (no LAM flips, no separatrix crossing): t(0.99 I_max) and the
    direct power against the table (bus-rate label) at a few times."""
    from spinevo.flexible import FlexibleSettings, run_flexible
    from spinevo.flexible.power import quasi_static_initial
    Imax = I_B[2]
    w0 = state_from_invariants(I_B, H0, frac * Imax)
    full = evolve(w0, [1.0, 0, 0, 0], I_B, law, t_end, SolverSettings(method="full", save_every=5.0))
    full_qs = None if law_qs is None else evolve(w0, [1.0, 0, 0, 0], I_B, law_qs, t_end,
                                                  SolverSettings(method="full", save_every=5.0))
    init = quasi_static_initial(structure, w0, case.qs_transient, 2000, reduced)
    run = run_flexible(structure, w0, t_end=t_end, settings=FlexibleSettings(dt=case.dt, ledger_tolerance=1e-3,
                       momentum_tolerance=1e-3), save_every=5.0, initial=init, reduced=reduced)
    assert run.ok, f"SAM control run failed: {run.status}: {run.message}"
    wb = run.omega_B
    Id_bus = running_mean(run.t, np.einsum("ni,i,ni->n", wb, I_B**2, wb) / np.einsum("ni,i,ni->n", wb, I_B, wb),
                          case.smooth_window)
    Id_E = H0**2 / (2.0 * (float(full.kinetic_energy[0]) - run.E_diss))
    ratio = []
    for tc in (500.0, 1000.0, 3000.0, 5000.0):
        i0, i1, ic = (int(np.searchsorted(run.t, x)) for x in (tc - case.smooth_window, tc + case.smooth_window, tc))
        P_dir = float((run.E_diss[i1] - run.E_diss[i0]) / (run.t[i1] - run.t[i0]))
        ratio.append((tc, P_dir / float(law.power_at(H0, Id_bus[ic])), P_dir / float(law.power_at(H0, Id_E[ic]))))
    return dict(I_d0_over_Imax=frac, t99_rigid=crossing(full.t, full.dynamic_inertia / Imax, case.level),
                t99_direct_E=crossing(run.t, Id_E / Imax, case.level),
                t99_direct_bus=crossing(run.t, Id_bus / Imax, case.level), P_ratio=ratio,
                t99_rigid_qs=(float("nan") if full_qs is None
                              else crossing(full_qs.t, full_qs.dynamic_inertia / Imax, case.level)))


def node_checks(case: Case, structure, reduced, I_B, H0, law_qs, fracs=(0.9362, 0.9566, 0.9863, 0.9957, 0.9991)):
    """Direct table nodes re-run: their labels (energy-equivalent and bus-rate window means) and
    the sensitivity of P_d to a longer run (3 discarded + 4 averaged cycles) and to dt / 2."""
    from spinevo.dissipation_table import node_power
    base = direct_table_options(case)
    longer = dataclasses.replace(base, n_cycles=4, direct_discard=3)
    fine = dataclasses.replace(base, dt=case.dt / 2)
    qs = TableOptions(steps_per_cycle=600)
    rows = []
    for f in fracs:
        Id = f * I_B[2]
        a = node_power(structure, H0, Id, base, reduced=reduced)
        b = node_power(structure, H0, Id, longer, reduced=reduced)
        c = node_power(structure, H0, Id, fine, reduced=reduced)
        rows.append(dict(Id=f, P=a.P_d, ok=a.converged, label_E=float(a.I_d_label / I_B[2]), label_bus=float(a.I_d_bus_label / I_B[2]),
                         P_longer=b.P_d, label_E_longer=float(b.I_d_label / I_B[2]), P_fine=c.P_d,
                         P_qs_node=float(law_qs.power_at(H0, Id)),
                         P_qs_label_bus=float(node_power(structure, H0, a.I_d_bus_label, qs, reduced=reduced).P_d)))
    return rows


def direct_table_options(case: Case) -> TableOptions:
    """Direct-run table nodes at the direct run's GA step and quasi-static start."""
    return TableOptions(method="direct", dt=case.dt, transient=case.qs_transient, n_cycles=case.table_cycles,
                        direct_discard=case.table_discard, steps_per_cycle=2000)


def main(fast: bool = False, out=None, case: Case | None = None):
    """Run the validation; ``case`` (default: the committed regime) is for scratch studies —
    a non-default case never overwrites the committed REPORT.md / figure."""
    from spinevo.flexible import FlexibleSettings, reduce_satellite, run_flexible
    from spinevo.flexible.power import first_appendage_frequency, quasi_static_initial

    out = Path(out) if out is not None else HERE / "output"
    out.mkdir(parents=True, exist_ok=True)
    committed = case is None
    if case is None:
        case = Case(t_end=900.0, qs_transient=8) if fast else Case()
    log = sys.stderr
    wall0 = time.perf_counter()
    s = satellite(case)
    red = reduce_satellite(s)
    I_B = np.asarray(s.principal_inertia()[0], dtype=float)
    Imin, Iint, Imax = I_B
    H0 = Imax * 2 * math.pi / case.spin_period
    Id0 = Iint - case.lam_depth * (Iint - Imin)
    w0 = state_from_invariants(I_B, H0, Id0)
    w_mode = first_appendage_frequency(s, red)

    # -- the law, from the same structure --------------------------------------------------------
    opts = TableOptions(steps_per_cycle=300 if fast else 600)
    grid = id_grid(I_B, fast)
    t_tab = time.perf_counter()
    law_qs = bouc_wen_law(s, [H0], grid, opts, cache_dir=(out / "cache") if fast else None, progress=log)
    t_tab_qs = time.perf_counter() - t_tab
    if fast:
        law, law_method = law_qs, "quasi-static"
    else:
        law, law_method = bouc_wen_law(s, [H0], grid, direct_table_options(case), progress=log), "direct"
    t_tab = time.perf_counter() - t_tab

    # -- long-horizon model ----------------------------------------------------------------------
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    full = evolve(w0, q0, I_B, law, case.t_end, SolverSettings(method="full", save_every=5.0))
    avg = evolve(w0, q0, I_B, law, case.t_end, SolverSettings(method="averaged", save_every=5.0))
    full_qs = full if law is law_qs else evolve(w0, q0, I_B, law_qs, case.t_end,
                                                SolverSettings(method="full", save_every=5.0))
    T0 = float(full.kinetic_energy[0])

    # -- direct flexible model -------------------------------------------------------------------
    print(f"loop-closure: direct Exudyn run of {case.t_end:.0f} s (dt = {case.dt} s) ...", file=log, flush=True)
    init = quasi_static_initial(s, w0, case.qs_transient, 2000, red)
    settings = FlexibleSettings(dt=case.dt, ledger_tolerance=1e-3, momentum_tolerance=1e-3)
    run = run_flexible(s, w0, t_end=case.t_end, settings=settings, save_every=5.0, initial=init, reduced=red)
    assert run.ok, f"direct flexible run failed: {run.status}: {run.message}"
    wb = run.omega_B
    Id_bus = np.einsum("ni,i,ni->n", wb, I_B**2, wb) / np.einsum("ni,i,ni->n", wb, I_B, wb)
    Id_ke = run.dynamic_inertia
    Id_E = H0**2 / (2.0 * (T0 - run.E_diss))
    Id_bus_s = running_mean(run.t, Id_bus, case.smooth_window)
    Id_ke_s = running_mean(run.t, Id_ke, case.smooth_window)

    # -- comparison ------------------------------------------------------------------------------
    r_full = full.dynamic_inertia / Imax
    r = {"energy-equivalent": Id_E / Imax, "bus-rate": Id_bus_s / Imax, "|H_N|^2/2T_kin": Id_ke_s / Imax}
    sep = {"rigid (full)": crossing(full.t, r_full, Iint / Imax), "rigid (averaged)":
           crossing(avg.t, avg.dynamic_inertia / Imax, Iint / Imax)}
    t99 = {"rigid (full)": crossing(full.t, r_full, case.level), "rigid (averaged)":
           crossing(avg.t, avg.dynamic_inertia / Imax, case.level)}
    if full_qs is not full:
        sep["rigid (full), quasi-static table"] = crossing(full_qs.t, full_qs.dynamic_inertia / Imax, Iint / Imax)
        t99["rigid (full), quasi-static table"] = crossing(full_qs.t, full_qs.dynamic_inertia / Imax, case.level)
    for k, v in r.items():
        sep["direct, " + k] = crossing(run.t, v, Iint / Imax)
        t99["direct, " + k] = crossing(run.t, v, case.level)
    r_full_on_direct = np.interp(run.t, full.t, r_full)
    shape_err = float(np.nanmax(np.abs(r["energy-equivalent"] - r_full_on_direct)))
    span = 1.0 - Id0 / Imax
    Edir, Erig = float(run.E_diss[-1]), float(full.E_diss[-1])
    # local dissipated power of the direct run (E_diss slope over one smoothing window) against
    # the table at the direct state, labelled by the energy-equivalent and the bus-rate I_d
    p_rows = []
    for tc in (300.0, 1000.0, 2000.0, 3000.0, 5000.0, 8000.0, 11000.0):
        if tc + case.smooth_window > run.t[-1]:
            continue
        i0, i1, ic = (int(np.searchsorted(run.t, x)) for x in (tc - case.smooth_window, tc + case.smooth_window, tc))
        P_dir = float((run.E_diss[i1] - run.E_diss[i0]) / (run.t[i1] - run.t[i0]))
        p_rows.append(dict(t=tc, P_direct=P_dir, Id_E=float(Id_E[ic] / Imax), Id_bus=float(Id_bus_s[ic] / Imax),
                           P_table_E=float(law.power_at(H0, Id_E[ic])), P_table_bus=float(law.power_at(H0, Id_bus_s[ic])),
                           P_qs_E=float(law_qs.power_at(H0, Id_E[ic])), P_qs_bus=float(law_qs.power_at(H0, Id_bus_s[ic]))))
    nodes = [dict(Id=float(x / Imax), P_law=float(law.power_at(H0, x)), P_qs=float(law_qs.power_at(H0, x)))
             for x in grid]
    spin_ratio = (H0 / Imax) / w_mode
    summary = dict(case=case._asdict(), fast=fast, I_B=I_B.tolist(), H0=H0, I_d0=Id0, T0=T0,
                   first_mode_rad_s=w_mode, spin_over_first_mode=spin_ratio,
                   direct_H0=float(np.linalg.norm(run.H_N[0])), direct_E0=float(run.energy[0]),
                   direct_Id_ke0=float(Id_ke[0] / Imax), direct_Id_ke_end=float(np.nanmean(Id_ke[-40:]) / Imax),
                   direct_Id_bus_end=float(np.nanmean(Id_bus[-40:]) / Imax),
                   separatrix_s=sep, t99_s=t99, shape_max_abs_dId_over_Imax=shape_err,
                   shape_rel_to_span=shape_err / span, E_diss_direct=Edir, E_diss_rigid=Erig,
                   ledger_drift=run.ledger_drift(), momentum_drift=run.momentum_drift(),
                   wall_direct_s=run.wall_time, wall_table_s=t_tab, wall_table_qs_s=t_tab_qs,
                   wall_full_s=full.stats.get("wall_s"), law_method=law_method,
                   table_options=(direct_table_options(case) if law_method == "direct" else opts).key(),
                   table_nodes=len(grid), nodes=nodes, power_along_run=p_rows,
                   E_diss_rigid_qs=float(full_qs.E_diss[-1]))
    if not fast:
        slope, om, taus = relaxation_exponent(s, red, I_B)
        summary["relaxation_exponent"] = dict(slope=slope, omega=om.tolist(), tau_s=taus.tolist())
        print("loop-closure: direct node checks ...", file=log, flush=True)
        summary["node_checks"] = node_checks(case, s, red, I_B, H0, law_qs)
        print("loop-closure: SAM control run ...", file=log, flush=True)
        summary["sam_control"] = sam_control(case, s, red, I_B, law, H0, law_qs=law_qs)
    summary["wall_total_s"] = time.perf_counter() - wall0

    # -- figure ----------------------------------------------------------------------------------
    fig, ax = plt.subplots(figsize=(7.5, 4.2), dpi=100)
    ax.plot(run.t, r["|H_N|^2/2T_kin"], color="0.7", lw=1, label=r"direct: $|H_N|^2/2T_{kin}$ (deformed)")
    ax.plot(run.t, r["bus-rate"], color="tab:orange", lw=1, label="direct: bus rates, undeformed $I_B$")
    ax.plot(run.t, r["energy-equivalent"], color="tab:red", lw=2, label=r"direct: $H_0^2/2(T_0-E_{diss})$")
    ax.plot(full.t, r_full, "k--", lw=1.5, label=f"long-horizon (full), {law_method} Bouc–Wen table")
    ax.plot(avg.t, avg.dynamic_inertia / Imax, "b:", lw=1.5, label="long-horizon (averaged)")
    if full_qs is not full:
        ax.plot(full_qs.t, full_qs.dynamic_inertia / Imax, color="tab:green", ls="--", lw=1,
                label="long-horizon (full), quasi-static table")
    ax.axhline(Iint / Imax, color="0.5", lw=0.8, ls="-.")
    ax.text(case.t_end * 0.98, Iint / Imax, "separatrix", ha="right", va="bottom", fontsize=8, color="0.4")
    ax.axhline(case.level, color="0.5", lw=0.8, ls=":")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"$I_d / I_{max}$")
    ax.set_title("Loop closure: direct Exudyn flexible model vs long-horizon model")
    ax.legend(fontsize=7.5, loc="center right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "loop_closure.png")
    plt.close(fig)

    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=float))
    (out / "REPORT.md").write_text(report(summary))
    if not fast and committed:
        shutil.copy(out / "loop_closure.png", HERE / "loop_closure.png")
        shutil.copy(out / "REPORT.md", HERE / "REPORT.md")

    # -- claims ----------------------------------------------------------------------------------
    a, b = sep["direct, energy-equivalent"], sep["rigid (full)"]
    assert np.isfinite(a) and np.isfinite(b), f"no separatrix crossing within {case.t_end} s (direct {a}, rigid {b})"
    assert abs(a - b) <= 0.10 * b, f"separatrix crossing: direct {a:.0f} s vs long-horizon {b:.0f} s (> 10 %)"
    assert shape_err <= 0.10 * span, (f"I_d history: max |dI_d|/I_max = {shape_err:.4f} > 10 % of the relaxation span "
                                      f"{span:.4f}")
    if not fast:
        a, b = t99["direct, energy-equivalent"], t99["rigid (full)"]
        assert abs(a - b) <= 0.10 * b, f"time to {case.level} I_max: direct {a:.0f} s vs long-horizon {b:.0f} s (> 10 %)"
    return summary


def _f(x, fmt=".0f"):
    return "never" if x is None or not np.isfinite(x) else format(x, fmt)


def _pct(a, b) -> str:
    return "n/a" if not (np.isfinite(a) and np.isfinite(b)) else format((a - b) / b * 100, "+.1f") + " %"


def _rng(xs, fmt=".2f") -> str:
    xs = [x for x in xs if np.isfinite(x)]
    return "n/a" if not xs else f"{format(min(xs), fmt)}-{format(max(xs), fmt)}"


def report(S) -> str:
    """REPORT.md text from the summary (every number is computed by the run, except the ones
    marked as scratch results with the command that reproduces them)."""
    c = S["case"]
    Imax = S["I_B"][2]
    rig = S["t99_s"]["rigid (full)"]
    law = S.get("law_method", "quasi-static")
    rows = "\n".join(f"| {k} | {_f(S['separatrix_s'][k])} | {_f(v)} | "
                     f"{_pct(v, rig) if k != 'rigid (full)' else ''} |" for k, v in S["t99_s"].items())
    prow = "\n".join(f"| {r['t']:.0f} | {r['P_direct']:.3e} | {r['Id_E']:.4f} | {r['P_direct'] / r['P_table_E']:.2f} | "
                     f"{r['P_direct'] / r['P_qs_E']:.2f} | {r['Id_bus']:.4f} | {r['P_direct'] / r['P_table_bus']:.2f} | "
                     f"{r['P_direct'] / r['P_qs_bus']:.2f} |" for r in S["power_along_run"])
    nrow = "\n".join(f"| {n['Id']:.4f} | {n['P_law']:.3e} | {n['P_qs']:.3e} | {n['P_law'] / n['P_qs']:.3f} |"
                     for n in S.get("nodes", []))
    a_sep, b_sep = S["separatrix_s"]["direct, energy-equivalent"], S["separatrix_s"]["rigid (full)"]
    a99 = S["t99_s"]["direct, energy-equivalent"]
    checks = [("separatrix crossing within 10 %", abs(a_sep - b_sep) <= 0.1 * b_sep),
              ("I_d history within 10 % of the span", S["shape_rel_to_span"] <= 0.1)]
    if not S["fast"]:
        checks.append(("time to 0.99 I_max within 10 %", bool(np.isfinite(a99) and abs(a99 - rig) <= 0.1 * rig)))
    verdict = "**Claims:** " + "; ".join(f"{n}: {'PASS' if ok else 'FAIL'}" for n, ok in checks) + "."
    sc = S.get("sam_control")
    sam_txt = ("SAM control: not run in fast mode" if sc is None else
               f"SAM control (start at I_d = {sc['I_d0_over_Imax']} I_max, no LAM phase, no separatrix crossing): "
               f"t(0.99 I_max) long-horizon {_f(sc['t99_rigid'])} s ({law} table; quasi-static table "
               f"{_f(sc.get('t99_rigid_qs', float('nan')))} s), direct energy-equivalent {_f(sc['t99_direct_E'])} s "
               f"({_pct(sc['t99_direct_E'], sc['t99_rigid'])}), direct bus-rate {_f(sc['t99_direct_bus'])} s "
               f"({_pct(sc['t99_direct_bus'], sc['t99_rigid'])}); direct P_d / {law} table at the "
               "bus-rate (energy-equivalent) label: " + ", ".join(f"{r[1]:.2f} ({r[2]:.2f}) at {r[0]:.0f} s"
                                                                   for r in sc["P_ratio"]))
    ex = S.get("relaxation_exponent")
    ex_txt = ("not computed in fast mode" if ex is None else
              f"tau ~ omega^{ex['slope']:.2f} (spin rates {', '.join(f'{w:.3f}' for w in ex['omega'])} rad/s, "
              f"tau = {', '.join(f'{t:.0f}' for t in ex['tau_s'])} s; quasi-static table)")
    nc = S.get("node_checks")
    nc_txt = "" if not nc else (
        "\n- Direct table nodes re-run (window means over the node run's averaged cycles; P_qs(bus label) = "
        "quasi-static node at the bus-rate label):\n\n"
        "| node I_d/I_max | P_d node run [W] | energy-eq. label | bus-rate label | P_d 3+4 cycles / 1+2 | "
        "its energy-eq. label | P_d dt/2 / dt | P_d / P_qs(node) | P_d / P_qs(bus label) |\n"
        "|---|---|---|---|---|---|---|---|---|\n" + "\n".join(
            f"| {r['Id']:.4f} | {r['P']:.3e} | {r['label_E']:.5f} | {r['label_bus']:.5f} | {r['P_longer'] / r['P']:.3f} | "
            f"{r['label_E_longer']:.5f} | {r['P_fine'] / r['P']:.4f} | {r['P'] / r['P_qs_node']:.3f} | "
            f"{r['P'] / r['P_qs_label_bus']:.3f} |" for r in nc) + "\n")
    law_txt = (f"direct-run table (`TableOptions(method='direct')`: each node a free-floating Exudyn run from the "
               f"node's rigid body rates, panel on the quasi-static loop after {c['qs_transient']} shakedown cycles, "
               f"GA dt = {c['dt']} s, {c.get('table_discard', 1)} cycle(s) discarded, {c.get('table_cycles', 2)} "
               "averaged; the quasi-static table is run as a comparison)" if law == "direct" else
               "quasi-static table (fast mode: no direct table build)")
    return f"""# Loop closure: direct flexible model vs long-horizon model ({'FAST' if S['fast'] else 'full'} run)

Generated by `validation/loop_closure/run.py` (`spinevo validate loop-closure`). Figure:
`loop_closure.png`.

{verdict} (Asserted reading: the energy-equivalent direct I_d against the long-horizon model on
the {law} table.)

## Case
- Structure: seed asymmetric beam model split into a rigid bus + one hinged flexible panel
  ({c['n_modes']} clamped modes), hinge = pure Bouc–Wen: k = {c['bw_k']} N m/rad, beta = {c['bw_beta']},
  gamma = {1 - c['bw_beta']}, a = 0.5, n = 1, u_y = {c['u_y']} rad.
- Undeformed principal inertia I_B = {', '.join(f'{x:.5f}' for x in S['I_B'])} kg m^2.
- Initial state: |H| = {S['H0']:.5f} kg m^2/s (spin period {c['spin_period']} s at I_max),
  I_d0 = {S['I_d0']:.5f} kg m^2 = {S['I_d0'] / Imax:.4f} I_max (LAM, separatrix at
  {S['I_B'][1] / Imax:.4f} I_max).
- First appendage mode (bus fixed, initial hinge stiffness): {S['first_mode_rad_s']:.3f} rad/s;
  spin rate / first mode = {S['spin_over_first_mode']:.3f}.
- Direct run: Exudyn generalized-alpha, rho_inf = 1, dt = {c['dt']} s, {c['t_end']:.0f} s simulated,
  panel started on the quasi-static steady loop ({c['qs_transient']} shakedown cycles);
  wall {S['wall_direct_s']:.0f} s; energy ledger drift {S['ledger_drift']:.2e} E(0),
  |H_N| drift {S['momentum_drift']:.2e}.
- Long-horizon: rigid I_B + {law_txt}; {S['table_nodes']} I_d nodes, one |H| node (internal
  dissipation conserves |H|); full integrator (rtol 1e-10) and averaged.

## Results
| I_d definition | separatrix crossing [s] | t(I_d = {c['level']} I_max) [s] | vs long-horizon ({law} table) |
|---|---|---|---|
{rows}

- Max |Delta I_d|/I_max between the energy-equivalent direct history and the long-horizon one:
  {S['shape_max_abs_dId_over_Imax']:.4f} ({S['shape_rel_to_span'] * 100:.1f} % of the relaxation span 1 - I_d0/I_max).
- The two tables at their nodes ({law} / quasi-static):

| I_d/I_max | P_d {law} [W] | P_d quasi-static [W] | ratio |
|---|---|---|---|
{nrow}

- Direct dissipated power (E_diss slope over +-{c['smooth_window']:.0f} s) over the tables at the direct state:

| t [s] | P_d direct [W] | I_d/I_max energy-eq. | / {law} table | / quasi-static | I_d/I_max bus-rate | / {law} table | / quasi-static |
|---|---|---|---|---|---|---|---|
{prow}
{nc_txt}
- Dissipated energy by t_end: direct {S['E_diss_direct']:.4e} J, long-horizon {S['E_diss_rigid']:.4e} J
  ({law} table), {S.get('E_diss_rigid_qs', float('nan')):.4e} J (quasi-static table).
- Inertia of the deformed assembly: with the same bus rates the direct model starts with
  |H_N| = {S['direct_H0']:.5f} (rigid {S['H0']:.5f}) and E = {S['direct_E0']:.5f} J (rigid T0 = {S['T0']:.5f} J);
  |H_N|^2/2T_kin starts at {S['direct_Id_ke0']:.4f} I_max (rigid {S['I_d0'] / Imax:.4f}) and ends at
  {S['direct_Id_ke_end']:.5f} I_max; the bus-rate I_d ends at {S['direct_Id_bus_end']:.5f} I_max.
- Bouc–Wen-derived relaxation-time exponent (this structure, averaged integrator on a 3-|H| table,
  from I_d = I_max - 0.5 (I_max - I_int) to I_max - 0.1 (I_max - I_int)): {ex_txt}.
  Limits (DESIGN §4, derived in tests/test_dissipation_table.py): omega^-5 for wobble amplitude
  << u_y (loop area ~ X^3), omega^-1 for fully yielded loops; constant-Q gives omega^-3.
- {sam_txt}
- Wall: tables {S['wall_table_s']:.0f} s (quasi-static {S.get('wall_table_qs_s', float('nan')):.0f} s; 0 if cached),
  total {S['wall_total_s']:.0f} s.

{discussion(S)}
"""


def discussion(S) -> str:
    """The discussion, from computed values; scratch results are marked with their command."""
    if S["fast"]:
        return ("## Discussion\n\nFast mode: the first {:.0f} s (through the separatrix crossing) on the quasi-static "
                "table only; the time to 0.99 I_max and the direct-run table are checked by the full run "
                "(see the committed REPORT.md).".format(S["case"]["t_end"]))
    t, law, Imax = S["t99_s"], S.get("law_method", "quasi-static"), S["I_B"][2]
    rig, rig_qs = t["rigid (full)"], t.get("rigid (full), quasi-static table", float("nan"))
    tE, tB, tK = t["direct, energy-equivalent"], t["direct, bus-rate"], t["direct, |H_N|^2/2T_kin"]
    ok = [abs(x - rig) <= 0.1 * rig for x in (tE, tB)]
    nodes = S.get("nodes", [])
    Iint = S["I_B"][1] / S["I_B"][2]
    body = [n["P_law"] / n["P_qs"] for n in nodes if Iint + 0.03 < n["Id"] < 0.99]
    tail = [n["P_law"] / n["P_qs"] for n in nodes if n["Id"] >= 0.99]
    near = [n["P_law"] / n["P_qs"] for n in nodes if abs(n["Id"] - Iint) < 0.01]
    pr = S["power_along_run"]
    late = [r for r in pr if r["t"] >= 2000]
    nc = S.get("node_checks") or []
    sc = S.get("sam_control") or {}
    d_bus = [(r["label_bus"] - r["Id"]) * 100 for r in nc]
    d_E = [(r["label_E"] - r["Id"]) * 100 for r in nc]
    r_bus = [r["P"] / r["P_qs_label_bus"] for r in nc]
    r_qs = [r["P"] / r["P_qs_node"] for r in nc]
    r_long = [r["P_longer"] / r["P"] for r in nc]
    r_fine = [abs(r["P_fine"] / r["P"] - 1) * 100 for r in nc]
    same_state = ("" if not r_qs else
                  ": compared *at the same state* the quasi-static solve is not ~20 % low, so the excess of the "
                  "long direct run over the table at its bus-rate label (earlier attributed to the quasi-static "
                  "solve) is mostly a labelling effect (item 1 below)." if max(abs(x - 1) for x in r_qs) < 0.1 else
                  ": the quasi-static solve differs from the direct model at the same state by this much.")
    scr = ("`/work/venv/bin/python -c \"import runpy; m = runpy.run_path('validation/loop_closure/run.py'); "
           "m['main'](out='/tmp/lc20', case=m['Case'](spin_period=20.0, t_end=130000.0))\"`")
    return f"""## Discussion

**Verdict.** With the law tabulated from direct flexible runs the time to 0.99 I_max
{'meets' if all(ok) else 'does **not** meet'} the 10 % target: energy-equivalent reading
{_pct(tE, rig)}, bus-rate reading {_pct(tB, rig)} (|H_N|^2/2T_kin of the deformed assembly
{_pct(tK, rig)}, not a state of the rigid model, see 3.). On the quasi-static table the
long-horizon time is {_f(rig_qs)} s against {_f(rig)} s on the direct table
({_pct(rig, rig_qs)}): that is how far replacing the law moves the long-horizon model.

**Direct-run table vs quasi-static table.** At the SAM nodes between the
separatrix and 0.99 I_max the two tables differ by a factor {_rng(body, '.3f')}; closer to I_max
the direct nodes are {_rng(tail, '.2f')} times the quasi-static ones (the node runs relax during
their few cycles, and P_d falls steeply there). Next to the separatrix (|I_d/I_max - {Iint:.4f}| <
0.01) the direct nodes are {_rng(near, '.2f')} times the quasi-static ones: the body-rate period
is long there and a node run relaxes toward (or across) the separatrix while it runs (estimated
from P_d and the period, not checked node by node), so those direct nodes are not clean. The node values are converged in the GA step (dt/2 changes them by
{_rng(r_fine, '.2f')} %); a longer node run (3 + 4 instead of 1 + 2 cycles) gives
{_rng(r_long, '.3f')} times the power, at an energy-equivalent label further from the node (the
1 + 2 nodes carry this much start-up and drift uncertainty). At the re-run nodes the direct
power is {_rng(r_qs, '.3f')} times the quasi-static node{same_state}

**Why the time to 0.99 I_max differs: the reading of the deformed assembly, not the law.** The
rigid model can only be compared with the flexible assembly through a reading of its I_d, and
the readings disagree by more than the two laws do:

1. *Bus-rate reading.* In the node runs the window mean of the bus-rate I_d already sits
   {_rng(d_bus, '.3f')} % of I_max above the node it started from (the energy-equivalent label,
   which moves only by the relaxation during the run, {_rng(d_E, '.3f')} %). Where P_d falls
   steeply toward I_max this offset alone puts the table at the bus-rate label below the power:
   node-run power / quasi-static node at the node run's own bus-rate label = {_rng(r_bus, '.2f')},
   against the long direct run over the table at its bus-rate label
   ({_rng([r['P_direct'] / r['P_table_bus'] for r in pr], '.2f')} along the run;
   {_rng([x[1] for x in sc.get('P_ratio', [])], '.2f')} in the SAM control). The bus-rate I_d
   therefore runs ahead of the long-horizon model ({_pct(tB, rig)} in t99).
2. *Energy-equivalent reading.* H0^2/2(T0 - E_diss) maps the dissipated energy through the rigid
   H0, T0, but the deformed assembly's inertia is state dependent (with the same bus rates the
   direct model starts with {(S['direct_H0'] / S['H0'] - 1) * 100:.2f} % more |H| and
   {(S['direct_E0'] / S['T0'] - 1) * 100:.2f} % more energy than the rigid state), so along the run
   this label drifts away from the state: from t = 2000 s on the direct power is
   {_rng([r['P_direct'] / r['P_table_E'] for r in late], '.2f')} times the table at the
   energy-equivalent label, and the energy-equivalent I_d lags ({_pct(tE, rig)} in t99).
3. *Deformed-inertia reading.* |H_N|^2/2T_kin starts {(S['direct_Id_ke0'] - S['I_d0'] / Imax) * 100:.2f} %
   of I_max above the rigid I_d0 ({_pct(tK, rig)} in t99).

A long-horizon model with the undeformed rigid inertia cannot remove this: closing t99 to 10 % at
spin / first mode = {S['spin_over_first_mode']:.2f} needs a consistent map between the deformed
assembly and the rigid state (e.g. a spin-dependent deformed inertia in the long-horizon model,
with the table nodes labelled the same way) — a model change, not done. What agrees: the
separatrix crossing (energy-equivalent reading
{_pct(S['separatrix_s']['direct, energy-equivalent'], S['separatrix_s']['rigid (full)'])}), the
history within {S['shape_rel_to_span'] * 100:.1f} % of the relaxation span at every time, and
the dissipated energy by t_end ({_pct(S['E_diss_direct'], S['E_diss_rigid'])}).

**Shakedown.** Table nodes sit on steady loops: `spinevo.dissipation_table` iterates the
quasi-static history until the cycle energy converges, and the direct nodes start from that
loop; `spinevo.flexible.power.quasi_static_power` (default transient = 1) does not.

**Scratch results (not recomputed by this script).**
- Integration step (earlier investigation): GA at dt = 0.025 s inflated the flap-hinge response
  by ~20 % within 300 s against RK44 at 2 ms, GA at 6.25 ms agreed with RK44 to 0.3 %; this run
  and its direct table use dt = {S['case']['dt']} s (the node check above repeats the dt/2 part).
- Second regime, spin / first mode = 0.1, run by the previous version of this script on the
  quasi-static law ({scr}; 21 min wall then; the same command now also builds the direct table):
  t99 long-horizon 91730 s, direct energy-equivalent +1.5 %, bus-rate -5.6 % (within the
  target); separatrix crossing 13-18 % early there, not investigated.
"""


if __name__ == "__main__":
    main(fast="--fast" in sys.argv)

"""Validation: the dissipation feedback closes the loop (see source.md for the claim).

A small flexible satellite (the seed's asymmetric beam model: rigid bus + one hinged flexible
panel with a strong, soft Bouc–Wen hinge) tumbles at a 10-s spin period from a long-axis mode
(LAM) near the separatrix. Two models run from the same initial body rate:

- *direct*: the free-floating Exudyn flexible model (``spinevo.flexible.run_flexible``), its
  panel started on the quasi-static steady loop, run to relaxation;
- *long-horizon*: the rigid body with the undeformed principal inertia, driven by the
  Bouc–Wen-derived law of the same structure (``spinevo.dissipation_table.bouc_wen_law``)
  through ``spinevo.evolve.evolve`` (full integrator; averaged one on the plot too).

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
    qs_transient: int = 16       # shakedown cycles of the direct run's quasi-static start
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


def sam_control(case: Case, structure, reduced, I_B, law, H0, frac=0.93, t_end=9000.0):
    """Control run from a SAM state (no LAM flips, no separatrix crossing): t(0.99 I_max) and the
    direct power against the table (bus-rate label) at a few times."""
    from spinevo.flexible import FlexibleSettings, run_flexible
    from spinevo.flexible.power import quasi_static_initial
    Imax = I_B[2]
    w0 = state_from_invariants(I_B, H0, frac * Imax)
    full = evolve(w0, [1.0, 0, 0, 0], I_B, law, t_end, SolverSettings(method="full", save_every=5.0))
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
                t99_direct_bus=crossing(run.t, Id_bus / Imax, case.level), P_ratio=ratio)


def main(fast: bool = False, out=None):
    from spinevo.flexible import FlexibleSettings, reduce_satellite, run_flexible
    from spinevo.flexible.power import first_appendage_frequency, quasi_static_initial

    out = Path(out) if out is not None else HERE / "output"
    out.mkdir(parents=True, exist_ok=True)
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
    law = bouc_wen_law(s, [H0], grid, opts, cache_dir=(out / "cache") if fast else None, progress=log)
    t_tab = time.perf_counter() - t_tab

    # -- long-horizon model ----------------------------------------------------------------------
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    full = evolve(w0, q0, I_B, law, case.t_end, SolverSettings(method="full", save_every=5.0))
    avg = evolve(w0, q0, I_B, law, case.t_end, SolverSettings(method="averaged", save_every=5.0))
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
                           P_table_E=float(law.power_at(H0, Id_E[ic])), P_table_bus=float(law.power_at(H0, Id_bus_s[ic]))))
    spin_ratio = (H0 / Imax) / w_mode
    summary = dict(case=case._asdict(), fast=fast, I_B=I_B.tolist(), H0=H0, I_d0=Id0, T0=T0,
                   first_mode_rad_s=w_mode, spin_over_first_mode=spin_ratio,
                   direct_H0=float(np.linalg.norm(run.H_N[0])), direct_E0=float(run.energy[0]),
                   direct_Id_ke0=float(Id_ke[0] / Imax), direct_Id_ke_end=float(np.nanmean(Id_ke[-40:]) / Imax),
                   direct_Id_bus_end=float(np.nanmean(Id_bus[-40:]) / Imax),
                   separatrix_s=sep, t99_s=t99, shape_max_abs_dId_over_Imax=shape_err,
                   shape_rel_to_span=shape_err / span, E_diss_direct=Edir, E_diss_rigid=Erig,
                   ledger_drift=run.ledger_drift(), momentum_drift=run.momentum_drift(),
                   wall_direct_s=run.wall_time, wall_table_s=t_tab, wall_full_s=full.stats.get("wall_s"),
                   table_nodes=len(grid), power_along_run=p_rows)
    if not fast:
        slope, om, taus = relaxation_exponent(s, red, I_B)
        summary["relaxation_exponent"] = dict(slope=slope, omega=om.tolist(), tau_s=taus.tolist())
        print("loop-closure: SAM control run ...", file=log, flush=True)
        summary["sam_control"] = sam_control(case, s, red, I_B, law, H0)
    summary["wall_total_s"] = time.perf_counter() - wall0

    # -- figure ----------------------------------------------------------------------------------
    fig, ax = plt.subplots(figsize=(7.5, 4.2), dpi=100)
    ax.plot(run.t, r["|H_N|^2/2T_kin"], color="0.7", lw=1, label=r"direct: $|H_N|^2/2T_{kin}$ (deformed)")
    ax.plot(run.t, r["bus-rate"], color="tab:orange", lw=1, label="direct: bus rates, undeformed $I_B$")
    ax.plot(run.t, r["energy-equivalent"], color="tab:red", lw=2, label=r"direct: $H_0^2/2(T_0-E_{diss})$")
    ax.plot(full.t, r_full, "k--", lw=1.5, label="long-horizon (full), Bouc–Wen table")
    ax.plot(avg.t, avg.dynamic_inertia / Imax, "b:", lw=1.5, label="long-horizon (averaged)")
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
    if not fast:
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


def report(S) -> str:
    """REPORT.md text from the summary (numbers only; the discussion is in source.md terms)."""
    c = S["case"]
    rig = S["t99_s"]["rigid (full)"]
    rows = "\n".join(f"| {k} | {_f(S['separatrix_s'][k])} | {_f(v)} | "
                     f"{'' if not np.isfinite(v) or not np.isfinite(rig) else format((v - rig) / rig * 100, '+.1f') + ' %'} |"
                     for k, v in S["t99_s"].items())
    prow = "\n".join(f"| {r['t']:.0f} | {r['P_direct']:.3e} | {r['Id_E']:.4f} | {r['P_table_E']:.3e} | "
                      f"{r['Id_bus']:.4f} | {r['P_table_bus']:.3e} |" for r in S["power_along_run"])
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
               f"t(0.99 I_max) long-horizon {_f(sc['t99_rigid'])} s, direct energy-equivalent "
               f"{_f(sc['t99_direct_E'])} s, direct bus-rate {_f(sc['t99_direct_bus'])} s; direct P_d / table at the "
               "bus-rate (energy-equivalent) label: " + ", ".join(f"{r[1]:.2f} ({r[2]:.2f}) at {r[0]:.0f} s"
                                                                   for r in sc["P_ratio"]))
    ex = S.get("relaxation_exponent")
    ex_txt = ("not computed in fast mode" if ex is None else
              f"tau ~ omega^{ex['slope']:.2f} (spin rates {', '.join(f'{w:.3f}' for w in ex['omega'])} rad/s, "
              f"tau = {', '.join(f'{t:.0f}' for t in ex['tau_s'])} s)")
    return f"""# Loop closure: direct flexible model vs long-horizon model ({'FAST' if S['fast'] else 'full'} run)

Generated by `validation/loop_closure/run.py` (`spinevo validate loop-closure`). Figure:
`loop_closure.png`.

{verdict}

## Case
- Structure: seed asymmetric beam model split into a rigid bus + one hinged flexible panel
  ({c['n_modes']} clamped modes), hinge = pure Bouc–Wen: k = {c['bw_k']} N m/rad, beta = {c['bw_beta']},
  gamma = {1 - c['bw_beta']}, a = 0.5, n = 1, u_y = {c['u_y']} rad.
- Undeformed principal inertia I_B = {', '.join(f'{x:.5f}' for x in S['I_B'])} kg m^2.
- Initial state: |H| = {S['H0']:.5f} kg m^2/s (spin period {c['spin_period']} s at I_max),
  I_d0 = {S['I_d0']:.5f} kg m^2 = {S['I_d0'] / S['I_B'][2]:.4f} I_max (LAM, separatrix at
  {S['I_B'][1] / S['I_B'][2]:.4f} I_max).
- First appendage mode (bus fixed, initial hinge stiffness): {S['first_mode_rad_s']:.3f} rad/s;
  spin rate / first mode = {S['spin_over_first_mode']:.3f}.
- Direct run: Exudyn generalized-alpha, rho_inf = 1, dt = {c['dt']} s, {c['t_end']:.0f} s simulated,
  panel started on the quasi-static steady loop ({c['qs_transient']} shakedown cycles);
  wall {S['wall_direct_s']:.0f} s; energy ledger drift {S['ledger_drift']:.2e} E(0),
  |H_N| drift {S['momentum_drift']:.2e}.
- Long-horizon: rigid I_B + table law ({S['table_nodes']} I_d nodes, one |H| node since internal
  dissipation conserves |H|), full integrator (rtol 1e-10) and averaged.

## Results
| I_d definition | separatrix crossing [s] | t(I_d = {c['level']} I_max) [s] | vs long-horizon |
|---|---|---|---|
{rows}

- Max |Delta I_d|/I_max between the energy-equivalent direct history and the long-horizon one:
  {S['shape_max_abs_dId_over_Imax']:.4f} ({S['shape_rel_to_span'] * 100:.1f} % of the relaxation span 1 - I_d0/I_max).
- Direct dissipated power (E_diss slope over +-{c['smooth_window']:.0f} s) vs the table at the direct state:

| t [s] | P_d direct [W] | I_d/I_max energy-eq. | table there [W] | I_d/I_max bus-rate | table there [W] |
|---|---|---|---|---|---|
{prow}

- Dissipated energy by t_end: direct {S['E_diss_direct']:.4e} J, long-horizon {S['E_diss_rigid']:.4e} J.
- Inertia of the deformed assembly: with the same bus rates the direct model starts with
  |H_N| = {S['direct_H0']:.5f} (rigid {S['H0']:.5f}) and E = {S['direct_E0']:.5f} J (rigid T0 = {S['T0']:.5f} J);
  |H_N|^2/2T_kin starts at {S['direct_Id_ke0']:.4f} I_max (rigid {S['I_d0'] / S['I_B'][2]:.4f}) and ends at
  {S['direct_Id_ke_end']:.5f} I_max; the bus-rate I_d ends at {S['direct_Id_bus_end']:.5f} I_max.
- Bouc–Wen-derived relaxation-time exponent (this structure, averaged integrator on a 3-|H| table,
  from I_d = I_max - 0.5 (I_max - I_int) to I_max - 0.1 (I_max - I_int)): {ex_txt}.
  Limits (DESIGN §4, derived in tests/test_dissipation_table.py): omega^-5 for wobble amplitude
  << u_y (loop area ~ X^3), omega^-1 for fully yielded loops; constant-Q gives omega^-3.
- {sam_txt}
- Wall: table {S['wall_table_s']:.0f} s (0 if cached), total {S['wall_total_s']:.0f} s.

{DISCUSSION}
"""


DISCUSSION = """## Discussion

**Verdict.** The separatrix crossing and the shape of the history agree; the time to reach
0.99 I_max does **not** meet the 10 % target: the two readings of the direct I_d that the rigid
model can be compared with bracket the long-horizon time at -17 % (bus rates) and +18 %
(energy-equivalent). The cause is identified (item 1); the fix is left open (see the end).

**What agrees.** Separatrix crossing within 1.1 % (energy-equivalent I_d), the LAM phase
(t = 300 s: direct P_d within 3 % of the table at the energy-equivalent state), the history within
5 % of the relaxation span at every time, and the total dissipated energy by t_end within 2 %.

**Why the time to 0.99 I_max differs.**

1. *Quasi-static error at spin/first-mode = 0.2.* Along the SAM phase the direct model dissipates
   7-26 % more than the table at its bus-rate state (table above), and 19-22 % more in the SAM
   control run, a steady excess after the first ~20 cycles. This is the error of the
   quasi-static solve itself: repeating the SAM control at a 20-s spin period (spin/first mode
   = 0.1) the excess drops to 3-6 % (scratch runs: direct P_d / quasi-static node P_d at the
   bus-rate state = 1.11, 1.14, 1.17, 1.18, 1.19 over 225-1275 s at 10 s; 1.03, 1.03, 1.05, 1.05,
   1.06 over 450-2550 s at 20 s), i.e. it scales roughly as (omega / omega_mode)^2: the
   rotating-frame terms the quasi-static solve omits (centrifugal softening and Coriolis coupling
   of the hinge modes, and the lower tangent stiffness a k_bw of the yielded hinge) raise the
   wobble amplitude X by a few per cent, and the loop area grows like X^2.5-3. The bus-rate I_d
   therefore relaxes faster than the long-horizon model (-17 % in t99).
2. *Deformed inertia (the energy-equivalent reading).* The panel's centrifugal deflection (about
   1.4e-2 rad at the lag hinge) makes the assembly's inertia larger than I_B: with the same bus
   rates the direct model carries 0.6 % more |H| and kinetic energy, and |H_N|^2/2T_kin starts
   0.8 % of I_max above the rigid I_d0 (-35 % in t99 for that reading). Mapping E_diss through
   the rigid H0, T0 removes the offset at t = 0 but not the state dependence of the deformed
   inertia: near I_max the energy-equivalent label is 0.4 % of I_max below the bus-rate one,
   where P_d falls steeply (d ln P_d / d(I_d/I_max) ~ 30-100), so the table at that label is
   1.2-2.3x the direct power late and the energy-equivalent I_d lags (+18 % in t99).
3. *Integration step (fixed here, not a residual).* GA at dt = 0.025 s — ledger closing to
   1e-5 E(0) — inflates the flap-hinge response by ~20 % within 300 s (RK44 at 2 ms and GA at
   6.25 ms agree to 0.3 %), which earlier made the energy-equivalent t99 look like +6 %. All runs
   here use dt = 6.25 ms. A closed energy ledger does not certify the hinge response.
4. *Not ringing, not the LAM history.* High-pass (> 0.25 Hz) hinge motion has rms ~1e-4 rad and
   ~4e-8 J of energy; the SAM control (no LAM flips, no separatrix crossing) shows the same
   excess as the LAM run.

**Shakedown.** The quasi-static table must be built on steady loops: near the major axis a
one-cycle transient from the virgin state overestimates P_d up to 16x (z ratchets toward the loop
centre over tens of cycles). `spinevo.dissipation_table` iterates until the cycle energy converges;
`spinevo.flexible.power.quasi_static_power` (default transient = 1) does not (the scenario law
'bouc_wen' now builds through `spinevo.dissipation_table`).

**Second regime (scratch run, not repeated by this script: 21 min wall).** The same case with
`Case(spin_period=20.0)` (spin/first mode = 0.1), GA dt = 6.25 ms, 130000 s simulated, ledger
2.5e-7 E(0): time to 0.99 I_max long-horizon 91730 s, direct energy-equivalent 93089 s (+1.5 %),
direct bus-rate 86579 s (-5.6 %) — within the 10 % target, as item 1 predicts. The separatrix
crossing, however, is early there: 3804 s (energy-equivalent, -13 %) and 3586 s (bus-rate, -18 %)
against 4393 s, i.e. the direct model dissipates more in the slow LAM phase near the separatrix at
that spin rate; not investigated.

**Open / next step.** Either build the table from direct flexible runs at each node
(`TableOptions(method="direct")`, about a minute per node here) or add the rotating-frame terms to
the quasi-static solve, or choose a regime with spin/first-mode <= 0.1 (relaxation ~13x longer:
about 1e5 s simulated, ~30 min wall with GA). The long-horizon model with the undeformed rigid
inertia cannot reproduce the deformed-inertia offset of item 2; a deformed (spin-dependent)
inertia would be a model change, not done.
"""


if __name__ == "__main__":
    main(fast="--fast" in sys.argv)

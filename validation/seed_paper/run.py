"""Reproduce the seed paper (AMOS 2019) end to end: figures and a claim-by-claim REPORT.md.

``spinevo validate seed-paper`` runs :func:`main`; ``--fast`` runs a reduced version that still
asserts the key claims: both models, three spin rates, two betas, 2 periods at 100 steps each (the
claims); figures for the asymmetric model only; two of the side runs behind the report's
explanations (Euler term, start from rest) skipped. See source.md.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from spinevo.seed import figures
from spinevo.seed.pipeline import (
    SEED_BETAS,
    Spectrum,
    analyse_case,
    fem_setup,
    peak_frequencies,
    run_fem,
    spectrum,
)

HERE = Path(__file__).resolve().parent
PERIODS = (600.0, 1800.0, 3600.0)
MODELS = ("asymmetric", "symmetric")

# The paper's quantitative statements (seed sec. 5.4-5.6, eqs. 19-25).
PAPER = {
    ("asymmetric", 600.0): dict(peaks_hz=(1 / 600, 1 / 60), fit="1.8e-5 sin(2 pi t/60) + 5e-6 sin(2 pi t/600)",
                                amp=1.8e-5, k=0.01),
    ("asymmetric", 1800.0): dict(peaks_hz=(0.004,), fit="7e-5 sin(2 pi t/250)", amp=7e-5, k=0.1),
    ("asymmetric", 3600.0): dict(peaks_hz=(1 / 480,), fit="2e-6 sin(2 pi t/480)", amp=2e-6, k=0.1),
    ("symmetric", 600.0): dict(peaks_hz=(1 / 600, 1 / 35), fit="1.5e-5 sin(2 pi t/600) + 1e-5 sin(2 pi t/35)",
                               amp=1.5e-5, k=0.01),
    ("symmetric", 1800.0): dict(peaks_hz=(1 / 120,), fit="4e-5 sin(2 pi t/120)", amp=4e-5, k=0.03),
    ("symmetric", 3600.0): dict(peaks_hz=(1 / 350,), fit="2.5e-5 sin(2 pi t/350)", amp=2.5e-5, k=0.03),
}
FIG_NUMBERS = {600.0: dict(fft=15, fit=16, loops=18, per=19), 1800.0: dict(fft=21, fit=22, loops=23, per=24),
               3600.0: dict(fft=25, fit=26, loops=23, per=24)}
ENERGY_BETA = {"asymmetric": 10.0, "symmetric": 5.0}  # paper Figs 27 and 28
FAST_FIGURE_MODEL = "asymmetric"  # --fast draws this model's figures only


def main(fast=False, out=None):
    """Run the reproduction; write figures, results.json and the report into ``out``.

    Parameters
    ----------
    fast : bool
        Reduced version (2-12 s measured on the shared 2-core machine): betas (1, 10), 2 periods at
        100 steps per run, SDOF 2 cycles at 100 steps; four figures of the asymmetric model;
        the Euler-term and from-rest side runs skipped (they read nan in REPORT_fast.md).
    out : pathlib.Path or None
        Output folder (default ``validation/seed_paper/output/``). The full run also writes
        ``validation/seed_paper/REPORT.md``.

    Raises
    ------
    AssertionError
        If a claim we reproduce fails (dominant FFT peak at the spin frequency, energy monotone
        in spin rate and beta, loop opening growing with beta, energy ledgers closing).
    """
    out = Path(out) if out is not None else HERE / "output"
    out.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    betas = (1.0, 10.0) if fast else SEED_BETAS
    # fast: the resolution of the pipeline tests (their claims hold there, tests/seed/test_seed_pipeline.py)
    opts = dict(n_periods=2.0, steps_per_period=100, sdof_cycles=2, sdof_steps=100) if fast else \
        dict(n_periods=3.0, steps_per_period=400, sdof_cycles=4, sdof_steps=400)
    cases, setups, linear = {}, {}, {}
    for model in MODELS:
        setups[model] = fem_setup(model)
        if not fast or model == FAST_FIGURE_MODEL:
            linear[model] = run_fem(setups[model], 600.0, a=1.0, n_periods=opts["n_periods"],
                                    steps_per_period=opts["steps_per_period"])
        for P in PERIODS:
            for beta in betas:
                cases[model, P, beta] = analyse_case(setups[model], P, beta, **opts)
    t_compute = time.perf_counter() - t_start
    evidence = _evidence(setups, fast)
    _figures(out, cases, linear, betas, fast)
    t_total = time.perf_counter() - t_start
    checks = _check_claims(cases, betas)
    summary = _summary(cases, betas, evidence, setups, t_compute, t_total, fast)
    (out / "results.json").write_text(json.dumps(summary, indent=2))
    report = _report(summary, checks, fast)
    (out / ("REPORT_fast.md" if fast else "REPORT.md")).write_text(report)
    if not fast and out.resolve() == (HERE / "output").resolve():
        (HERE / "REPORT.md").write_text(report)
    failed = [c for c in checks if not c["ok"]]
    print(f"seed-paper: {len(cases)} cases, {t_total:.1f} s; {len(checks) - len(failed)}/{len(checks)} "
          f"claims reproduced; output in {out}")
    assert not failed, "seed-paper claims failed: " + "; ".join(c["claim"] + " -> " + c["ours"] for c in failed)
    return summary


def _evidence(setups, fast):
    """Side runs that back the report's explanations of the differences."""
    ev = {}
    for model, s in setups.items():
        ev[model] = dict(f_modes_hz=[float(w / (2 * np.pi)) for w in s.omega[6:10]])
        r_force = run_fem(s, 600.0, a=1.0, n_periods=1.0, steps_per_period=100)
        r_field = run_fem(fem_setup(model, load="field"), 600.0, a=1.0, n_periods=1.0, steps_per_period=100)
        ev[model]["static_panel_force_N"] = float(np.max(np.abs(r_force.panel_force.mean(axis=0))))
        ev[model]["static_panel_force_field_reading"] = float(np.max(np.abs(r_field.panel_force.mean(axis=0))))
        ev[model]["all_node_force_max_N"] = float(np.max(np.abs(r_force.all_force)))
        ev[model]["panel_force_max_N"] = float(np.max(np.abs(r_force.panel_force)))
        if fast:  # the Euler-term and from-rest side runs skipped: their explanations read nan
            ev[model].update(euler_term_amplitude_change=float("nan"), rest_start_transient_peak_hz=float("nan"))
            continue
        # the Euler term -omega_dot x r that eq. 6 omits (same order as its oscillating entries)
        amp = []
        for euler in (False, True):
            r_e = run_fem(s, 600.0, a=1.0, n_periods=1.0, steps_per_period=100, euler=euler)
            amp.append(float(np.ptp(r_e.total_force) / 2))
        ev[model]["euler_term_amplitude_change"] = amp[1] / amp[0] - 1.0
        # a start from rest, resolved in time: the transient rings at the structural modes
        rest = run_fem(s, 600.0, a=1.0, start="rest", h=0.02, n_periods=60.0 / 600.0)
        sp = spectrum(rest.t, rest.total_force)
        hi = sp.freq > 0.2  # above the record's own 1/T bins: the ringing, not the decay
        pk, _ = peak_frequencies(Spectrum(sp.freq[hi], sp.amplitude[hi]), n_peaks=1)
        ev[model]["rest_start_transient_peak_hz"] = float(pk[0]) if len(pk) else float("nan")
    return ev


def _figures(out, cases, linear, betas, fast):
    ref_beta = 10.0
    for model, num in (("asymmetric", (6, 7, 11)), ("symmetric", (8, 9, 12))):
        if fast and model != FAST_FIGURE_MODEL:
            continue
        figures.displacement(linear[model], out / f"fig{num[0]:02d}_displacement_{model}.png")
        if fast:
            continue
        figures.displacement_3d(linear[model], out / f"fig{num[1]:02d}_displacement3d_{model}.png")
        figures.fem_hysteresis(linear[model], out / f"fig{num[2]:02d}_fem_hysteresis_{model}.png")
    for model in MODELS:
        if fast and model != FAST_FIGURE_MODEL:
            continue
        for P in PERIODS:
            if fast and P != 600.0:
                continue
            n = FIG_NUMBERS[P]
            c = cases[model, P, ref_beta]
            tag = f"{model}_P{P:.0f}"
            figures.fft({b: cases[model, P, b].spectrum for b in betas}, P, out / f"fig{n['fft']:02d}_fft_{tag}.png",
                        title=f"{model}: FFT of total restoring force, P = {P:g} s",
                        paper_peaks_hz=PAPER[model, P]["peaks_hz"])
            figures.fit(c.run, c.fit, out / f"fig{n['fit']:02d}_fit_{tag}.png")
            if fast:
                continue
            if P == 600.0:
                figures.history(c.run, out / f"fig14_history_{tag}.png")
                figures.k_system_history(c.run, c.k_system, out / f"fig17_ksystem_{tag}.png")
                figures.energy_per_period(c.sdof, out / f"fig20_energy_per_period_{tag}.png",
                                          title=f"{model}: absorbed energy per period, P = {P:g} s, beta = 10")
            figures.bw_loops({b: cases[model, P, b].sdof for b in betas}, c.k_system, 0.5,
                             out / f"fig{n['loops']:02d}_bw_loops_{tag}.png",
                             title=f"{model}: SDOF Bouc-Wen loops, P = {P:g} s (u_y = 1)")
            figures.loops_per_period(c.sdof, c.k_system, 0.5, out / f"fig{n['per']:02d}_loops_per_period_{tag}.png",
                                     title=f"{model}: loops per period, P = {P:g} s, beta = 10")
    for model, num in (("asymmetric", 27), ("symmetric", 28)):
        if fast and model != FAST_FIGURE_MODEL:
            continue
        table = {b: (PERIODS, [cases[model, P, b].energy_sdof for P in PERIODS]) for b in betas}
        figures.energy_vs_spin(table, out / f"fig{num}_energy_vs_spin_{model}.png",
                               highlight_beta=ENERGY_BETA[model] if ENERGY_BETA[model] in betas else None,
                               title=f"{model}: absorbed energy per cycle vs spin rate")


def _check_claims(cases, betas):
    checks = []

    def add(claim, ok, ours):
        checks.append(dict(claim=claim, ok=bool(ok), ours=ours))

    c = cases["asymmetric", 600.0, betas[-1]]
    f0 = 1 / 600.0
    add("asymmetric 2pi/600: dominant FFT peak at the spin frequency", abs(c.peaks_hz[0] / f0 - 1) < 0.05,
        f"dominant peak {c.peaks_hz[0]:.5g} Hz = {c.peaks_hz[0] / f0:.3f} x 1/600")
    for model in MODELS:
        for b in betas:
            e = [cases[model, P, b].energy_sdof for P in PERIODS]
            add(f"{model} beta={b:g}: SDOF energy per cycle rises with spin rate", e[0] > e[1] > e[2] > 0,
                ", ".join(f"{x:.3g}" for x in e) + " J (P = 600, 1800, 3600)")
            e = [cases[model, P, b].energy_fem for P in PERIODS]
            add(f"{model} beta={b:g}: FEM hysteretic energy per period rises with spin rate",
                e[0] > e[1] > e[2] > 0, ", ".join(f"{x:.3g}" for x in e) + " J")
        for P in PERIODS:
            e = [cases[model, P, b].energy_sdof for b in betas]
            add(f"{model} P={P:g}: SDOF energy per cycle rises with beta", all(np.diff(e) > 0),
                ", ".join(f"{x:.3g}" for x in e) + " J")
            w = [cases[model, P, b].loop_opening for b in betas]
            add(f"{model} P={P:g}: loop opening grows with beta", all(np.diff(w) > 0),
                ", ".join(f"{x:.3g}" for x in w) + " N")
    worst = 0.0
    for case in cases.values():
        tr = case.run.trajectory
        scale = max(np.max(np.abs(tr.elastic)), np.max(np.abs(tr.kinetic)), np.max(np.abs(tr.work)))
        worst = max(worst, float(np.max(np.abs(tr.ledger_residual())) / scale))
    # the ledger is an algebraic identity of the scheme: only round-off (cond(K) ~ 1e8) and the
    # Newton tolerance (1e-11 relative) remain
    add("FEM+BW energy ledger closes (every case)", worst < 1e-8, f"max |residual| / energy scale = {worst:.2e}")
    return checks


def _summary(cases, betas, evidence, setups, t_compute, t_total, fast):
    rows = {}
    for (model, P, b), c in cases.items():
        rows[f"{model}|{P:g}|{b:g}"] = dict(
            model=model, period_s=P, beta=b, peaks_hz=c.peaks_hz.tolist(),
            peak_amplitudes_N=c.peak_amplitudes.tolist(), fit=c.fit.describe(),
            fit_amplitudes_N=c.fit.amplitudes.tolist(), fit_freqs_hz=c.fit.freqs.tolist(),
            static_force_N=float(np.max(np.abs(c.run.panel_force.mean(axis=0)))), k_system=c.k_system, k_ratio_max=c.k_ratio_max,
            energy_sdof_J=c.energy_sdof, energy_fem_J=c.energy_fem, loop_opening_N=c.loop_opening,
            sdof_period_s=c.sdof.cycle_period, disp_amplitude_m=float(np.ptp(c.run.total_disp) / 2),
            node1_max_m=float(np.max(np.abs(c.run.node1))), mass_kg=c.run.mass)
    slopes = {}
    for model in MODELS:
        for b in betas:
            e = np.array([cases[model, P, b].energy_sdof for P in PERIODS])
            w0 = 2 * np.pi / np.array(PERIODS)
            slopes[f"{model}|{b:g}"] = float(np.polyfit(np.log(w0), np.log(e), 1)[0])
    return dict(fast=fast, betas=list(betas), cases=rows, energy_slope_vs_omega=slopes,
                evidence=evidence, seconds_compute=t_compute, seconds_total=t_total)


def _report(s, checks, fast):
    C = s["cases"]
    ev = s["evidence"]
    bref = 10.0

    def case(model, P, b=bref):
        return C[f"{model}|{P:g}|{b:g}"]

    def peaks(model, P):
        return ", ".join(f"{f:.4g} Hz (1/{1 / f:.0f} s)" for f in case(model, P)["peaks_hz"])

    a600 = case("asymmetric", 600.0)
    L = []
    L.append("# Seed paper reproduction: claim by claim\n")
    L.append(f"Generated by `spinevo validate seed-paper{' --fast' if fast else ''}` "
             f"({len(C)} FEM + Bouc-Wen cases, {s['seconds_compute']:.0f} s compute, "
             f"{s['seconds_total']:.0f} s with figures). Figures are in the output folder; the numbers "
             "in `results.json`. Paper: AMOS 2019 seed paper (its section, equation and figure "
             "numbers are cited).\n")
    if fast:
        L.append("**--fast**: reduced resolution (2 periods x 100 steps, SDOF 2 x 100), betas "
                 f"{', '.join(f'{b:g}' for b in s['betas'])}, figures of the {FAST_FIGURE_MODEL} model only; "
                 "the Euler-term and from-rest side runs are skipped and read nan below. The full run "
                 "writes the complete REPORT.md.\n")
    L.append("## Choices where the paper is ambiguous\n")
    L.append(
        "* **Load units.** `f` in eq. 3 is a force, `f = M a`: the consistent nodal load of the eq. 6 field "
        "(eq. 4 divides `f` by `M`, so the field enters as an acceleration). With it the static total "
        f"restoring force on the panel is {ev['asymmetric']['static_panel_force_N']:.2g} N (asymmetric), "
        "the order of the paper's fit amplitudes (2e-6 ... 7e-5); the other reading (`f` = the field "
        f"itself) gives {ev['asymmetric']['static_panel_force_field_reading']:.2g} (in m/s^2 x nodes), "
        f"{ev['asymmetric']['static_panel_force_field_reading'] / ev['asymmetric']['static_panel_force_N']:.0f} "
        "times larger and outside the paper's range.\n"
        "* **C = 0.1** is `C = 0.1 M` (mass-proportional, `C/M = 0.1 1/s` as eq. 4's `-C/M` entry reads); "
        "the eq. 10 SDOF uses `c = 0.1 m_system`. `C = 0.1 I` would give rotational DOFs (inertia "
        "~1e-9 kg m^2) damping rates ~1e8 1/s.\n"
        "* **Restraint.** The structure floats free. The load's rigid-body part (net force/torque; "
        "eq. 6 is not the torque-free motion of our inertia) is removed by inertia relief "
        "(`P = I - M Phi_r Phi_r^T`), so rigid-body coordinates stay at rest: the elastic response in "
        "mean axes.\n"
        "* **Start.** Quasi-static equilibrium at t = 0, `g` on its virgin curve (the lowest elastic "
        f"mode is {ev['asymmetric']['f_modes_hz'][0]:.3g} Hz asymmetric / {ev['symmetric']['f_modes_hz'][0]:.3g} Hz "
        "symmetric, the forcing mHz: the response is quasi-static). A start from rest (resolved, h = "
        f"0.02 s) adds a transient ringing at {ev['asymmetric']['rest_start_transient_peak_hz']:.3g} Hz "
        "(asymmetric) that decays as exp(-0.05 t).\n"
        "* **Node 1** is the bus corner at min (x, y, z) (structure module's `node1`).\n"
        "* **Totals (eqs. 8-9).** Summed over *all* nodes the restoring force of a free structure is "
        f"identically zero (`1^T K = 0`; ours: max {ev['asymmetric']['all_node_force_max_N']:.1e} N against "
        f"{ev['asymmetric']['panel_force_max_N']:.1e} N on the panel), so it cannot be what the paper plots. "
        "We sum over the nodes of the first (+Y) panel: the net internal force the bus exerts on the "
        "panel through its root, and the summed panel displacements; the scalar is the component with "
        "the largest oscillation (Z, the flap direction; the static centrifugal part is along Y).\n"
        "* **Fits.** We FIT ours (least squares, amplitude + phase + offset, frequencies refined) at "
        "the peaks of our FFT (Hann window, mean removed); the SDOF is driven by the oscillating part.\n"
        "* **K_system (eq. 20)** is the least-squares slope cov(F, x)/var(x); the paper's 'maximum of "
        "the ratio history' is also listed (it is ill-defined near the zeros of x).\n"
        "* **u_y = 1** (the seed case, in m and rad). Displacements are ~1e-9 m, so `g ~ r`, loops are "
        "almost straight lines, and the dissipation is minute (it scales as beta X^3 / u_y). We report "
        "the numbers as they are.\n")
    L.append("## The paper's statements against ours\n")
    L.append("| paper (section / eq.) | paper's number | ours | agree? | reason for a difference |")
    L.append("|---|---|---|---|---|")
    f_modes = ev["asymmetric"]["f_modes_hz"][0]
    L.append(f"| FFT peaks, asym 2pi/600 (5.4.1) | 1/600 and 1/60 Hz | {peaks('asymmetric', 600.0)} | "
             f"1/600: yes; 1/60: no | Our load has only the spin frequency (and 2x at alpha^2); the lowest "
             f"elastic mode is {f_modes:.3g} Hz; nothing in the model is at 1/60 Hz (see below). |")
    L.append(f"| FFT peak, asym 2pi/1800 (5.4.2) | 0.004 Hz | {peaks('asymmetric', 1800.0)} | no | 0.004 Hz = "
             f"{0.004 * 1800:.1f} x the spin frequency, not a harmonic; our response follows the forcing. |")
    L.append(f"| FFT peak, asym 2pi/3600 (5.4.2) | 1/480 Hz | {peaks('asymmetric', 3600.0)} | no | 1/480 Hz = "
             "7.5 x the spin frequency; same reason. |")
    for P, txt in ((600.0, "1/600 and 1/35 Hz"), (1800.0, "1/120 Hz"), (3600.0, "1/350 Hz")):
        L.append(f"| FFT/fit, sym 2pi/{P:.0f} (5.6, eqs. 23-25) | {txt} | {peaks('symmetric', P)} | "
                 f"{'1/600: yes; 1/35: no' if P == 600.0 else 'no'} | Only the forcing frequency exists in a "
                 "quasi-static linear response. |")
    for model in ("asymmetric", "symmetric"):
        for P in PERIODS:
            c = case(model, P)
            p = PAPER[model, P]
            L.append(f"| fit amplitude, {model[:4]} 2pi/{P:.0f} (eqs. 19, 21-25) | {p['fit']} | "
                     f"{c['fit']}; static (centrifugal, along Y) {c['static_force_N']:.3g} N | no (magnitude) | Our "
                     "oscillating force is ~alpha x the static one and both scale as omega0^2; the paper's "
                     "amplitudes have the size of our static load at 2pi/600 but do not scale with spin "
                     "rate (7e-5 at 2pi/1800 > 1.8e-5 at 2pi/600). |")
    for model in ("asymmetric", "symmetric"):
        ks = ", ".join(f"{case(model, P)['k_system']:.3g}" for P in PERIODS)
        kr = ", ".join(f"{case(model, P)['k_ratio_max']:.3g}" for P in PERIODS)
        pk = ", ".join(f"{PAPER[model, P]['k']:g}" for P in PERIODS)
        L.append(f"| K_system, {model} (eq. 20) | {pk} | {ks} N/m (max of ratio: {kr}) | no | A linear "
                 "structure has one load-deflection stiffness, independent of spin rate; for 1e-5 N the "
                 "paper's 0.01-0.1 N/m needs 1e-4-1e-3 m of summed displacement, 1e4-1e6 x our elastic "
                 "deflections (static ~5e-10 m, oscillating ~1e-8 m): only rigid-body drift (no "
                 "restoring force) is that large, i.e. an unrestrained model. |")
    m_tot = a600["mass_kg"]
    L.append(f"| SDOF loop period (Fig. 19) | about 60 s | {a600['sdof_period_s']:.0f} s (the fit's period) | no | "
             f"With the paper's K_system = 0.01 N/m and m = {m_tot:.2f} kg the SDOF's own period is "
             f"2 pi sqrt(m/K) = {2 * np.pi * np.sqrt(m_tot / 0.01):.0f} s: the paper's 60-s loops are that "
             "resonance, not a structural frequency. |")
    b = s["betas"]
    for model in ("asymmetric", "symmetric"):
        w = ", ".join(f"{C[f'{model}|600|{x:g}']['loop_opening_N']:.3g}" for x in b)
        L.append(f"| loop width grows with beta (5.4.1), {model} | qualitative | opening at 2pi/600 for beta = "
                 f"{', '.join(f'{x:g}' for x in b)}: {w} N | yes | - |")
    for model in ("asymmetric", "symmetric"):
        bb = ENERGY_BETA[model] if ENERGY_BETA[model] in b else b[-1]
        e = ", ".join(f"{C[f'{model}|{P:g}|{bb:g}']['energy_sdof_J']:.3g}" for P in PERIODS)
        slope = s["energy_slope_vs_omega"][f"{model}|{bb:g}"]
        L.append(f"| absorbed energy rises steeply with spin rate (5.5-5.6), {model}, beta = {bb:g} | "
                 f"'decays exponentially' as spin slows | {e} J per cycle (P = 600, 1800, 3600 s); "
                 f"E ~ omega0^{slope:.2f} | rises: yes; exponential: no | Loop area ~ beta X^3/u_y with "
                 "X ~ omega0^2 gives a power law omega0^6, not an exponential. |")
    L.append("\n## Claims asserted by the run\n")
    L.append("| claim | ours | holds |")
    L.append("|---|---|---|")
    for c in checks:
        L.append(f"| {c['claim']} | {c['ours']} | {'yes' if c['ok'] else '**NO**'} |")
    L.append("\n## Notes\n")
    L.append(
        "* The 1/60 Hz (and 1/35, 1/120, 1/250, 1/350, 1/480 Hz) peaks cannot be a physical response of "
        "these models: the forcing contains only omega0 and 2 omega0, the elastic modes start at "
        f"{ev['asymmetric']['f_modes_hz'][0]:.3g} Hz (asymmetric) and {ev['symmetric']['f_modes_hz'][0]:.3g} Hz "
        "(symmetric), and a quasi-static linear structure responds at the forcing frequencies. A start "
        "from rest rings at the structural modes, which decay in ~100 s with C = 0.1 M; a coarsely "
        "sampled record of that ringing can alias to arbitrary mHz frequencies, which is one way such "
        "peaks arise; a much softer model (e.g. without the panel's cross members) is another.\n"
        "* The general field a = -omega_dot x r - omega x (omega x r) adds the Euler term that eq. 6 "
        "omits; for the seed's omega(t) it changes the oscillating panel force by "
        f"{100 * ev['asymmetric']['euler_term_amplitude_change']:+.2f} % (asymmetric) and "
        f"{100 * ev['symmetric']['euler_term_amplitude_change']:+.2f} % (symmetric); the reproduction uses eq. 6 "
        "as printed (`euler=False`).\n"
        "* The FEM per-DOF Bouc-Wen energy (seed eq. 17) and the SDOF energy (eqs. 10, 15) follow the "
        "same laws (proportional to beta, to omega0^6); absolute values depend on the reduction and "
        "on u_y, which the paper leaves at 1.\n")
    return "\n".join(L) + "\n"


if __name__ == "__main__":
    main()

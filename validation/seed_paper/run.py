"""The seed paper (AMOS 2019) stage by stage: figures and a claim-by-claim REPORT.md.

Three parts: (1) our whole pipeline (FEM + Bouc-Wen, totals, FFT, fit, K_system, SDOF) beside the
paper's FEM-stage numbers; (2) the SDOF stage alone from the paper's *printed* inputs
(eqs. 19, 21-25, its K_system and m_system) beside its Figs. 18-28, with the "60-s loops = SDOF
resonance" question computed; (3) the readings of its FEM stage (restraint, load units) that
could give its K_system and mHz peaks, each computed.

``spinevo validate seed-paper`` runs :func:`main`; ``--fast`` runs a reduced version that still
asserts every claim: both models, three spin rates, two betas, 2 periods at 100 steps each; the
printed-input SDOF at the Figs. 27/28 betas (x1; x100 only for eq. 19) at 30 steps per period;
all hypotheses at 2 periods x 100 steps; figures for the asymmetric model only; two of the side
runs behind the report's explanations (Euler term, start from rest) skipped. See source.md.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from spinevo.hysteresis.boucwen import BoucWen
from spinevo.seed import figures
from spinevo.seed.hypotheses import PAPER_PEAKS_HZ, VARIANTS, printed_interval, run_variant
from spinevo.seed.pipeline import (
    SEED_BETAS,
    Spectrum,
    analyse_case,
    fem_setup,
    peak_frequencies,
    run_fem,
    spectrum,
)
from spinevo.seed.printed import PRINTED, m_system, run_printed_sdof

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
SWEEP_CASES = (("asymmetric", 600.0), ("asymmetric", 1800.0))  # Figs 18, 23: beta from 1 to 20
FIG19_PERIOD_S, FIG19_TOL_S = 60.0, 5.0  # "The period is about 60 [sec]": +-5 s, half its tens digit


def main(fast=False, out=None):
    """Run the reproduction; write figures, results.json and the report into ``out``.

    Parameters
    ----------
    fast : bool
        Reduced version (~20 s measured on the shared 2-core machine): betas (1, 10), 2 periods at
        100 steps per run, SDOF 2 cycles at 100 steps; the printed-input SDOF and the hypotheses
        reduced as in the module docstring; figures of the asymmetric model; the Euler-term and
        from-rest side runs skipped (they read nan in REPORT_fast.md).
    out : pathlib.Path or None
        Output folder (default ``validation/seed_paper/output/``). The full run also writes
        ``validation/seed_paper/REPORT.md``.

    Raises
    ------
    AssertionError
        If a claim fails: dominant FFT peak at the spin frequency, SDOF energy ~ omega0^6, the
        printed eq. 19 loops at 60 +- 5 s (Fig. 19), printed single-tone loop energy = exact
        Bouc-Wen loop area, energy ledgers closing; or a consistency check (energy monotone in
        spin rate and beta, loop opening growing with beta) -- these follow from E ~ beta X^3.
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
    printed = _printed_stage(fast)
    variants = _hypotheses(fast)
    t_compute = time.perf_counter() - t_start
    evidence = _evidence(setups, fast)
    _figures(out, cases, linear, betas, fast)
    _printed_figures(out, printed, fast)
    t_total = time.perf_counter() - t_start
    checks = _check_claims(cases, betas) + _check_printed(printed)
    summary = _summary(cases, betas, evidence, setups, t_compute, t_total, fast)
    summary["printed"] = _printed_summary(printed)
    summary["printed_damping_sensitivity"] = _damping_sensitivity(fast)
    summary["hypotheses"] = _hypotheses_summary(variants)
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


def _printed_stage(fast):
    """Eq. 10 from the paper's printed fits, K_system and m_system (its Figs. 18-28)."""
    opts = dict(steps_per_period=30, max_steps=2500) if fast else dict(steps_per_period=40, max_steps=6000)
    runs = {}
    for key, case in PRINTED.items():
        scales = (1.0, 100.0) if (not fast or key == ("asymmetric", 600.0)) else (1.0,)
        betas = SEED_BETAS if (not fast and key in SWEEP_CASES) else (ENERGY_BETA[key[0]],)
        for scale in scales:
            for beta in betas:
                runs[key + (beta, scale)] = run_printed_sdof(case, beta, scale=scale, **opts)
    return runs


def _damping_sensitivity(fast):
    """Eq. 19, beta = 10, x1 with c = 0.1 m_system (our FEM-stage reading) instead of 0.1 N s/m."""
    if fast:
        return None
    case = PRINTED["asymmetric", 600.0]
    r = run_printed_sdof(case, 10.0, c=0.1 * m_system("asymmetric"), steps_per_period=40, max_steps=6000)
    return dict(c=r.c, energy_per_loop_J=r.energy_per_loop, loop_period_s=r.loop_period, amplitude_m=r.amplitude)


def _hypotheses(fast):
    """Every restraint/load reading of VARIANTS through eqs. 17, 8-9, 18, 20 (linear FEM)."""
    opts = dict(n_periods=2.0, steps_per_period=100) if fast else dict(n_periods=3.0, steps_per_period=400)
    out = {}
    for name, (restraint, load, _) in VARIANTS.items():
        for model in MODELS:
            s = fem_setup(model, load=load, restraint=restraint)
            for P in PERIODS:
                out[name, model, P] = run_variant(name, model, P, setup=s, **opts)
    return out


def _printed_figures(out, runs, fast):
    for model, P in PRINTED:
        b = ENERGY_BETA[model]
        n = FIG_NUMBERS[P]
        tag = f"{model}_P{P:.0f}"
        for scale in (1.0, 100.0):
            r = runs.get((model, P, b, scale))
            if r is None or (fast and (model, P) != ("asymmetric", 600.0)):
                continue
            st = f"printed eq. {r.case.equation}, x{scale:g}"
            figures.printed_loops_per_period(r, out / f"printed_fig{n['per']:02d}_loops_{tag}_x{scale:g}.png",
                                             title=f"{model}, P = {P:g} s, beta = {b:g}: {st}")
            if P == 600.0 and model == "asymmetric":
                figures.printed_energy_per_loop(r, out / f"printed_fig20_energy_per_loop_{tag}_x{scale:g}.png",
                                                title=f"{model}, P = {P:g} s, beta = {b:g}: {st}")
            sweep = {beta: runs[model, P, beta, scale] for beta in SEED_BETAS if (model, P, beta, scale) in runs}
            if len(sweep) > 1:
                figures.printed_loops(sweep, out / f"printed_fig{n['loops']:02d}_loops_beta_{tag}_x{scale:g}.png",
                                      title=f"{model}, P = {P:g} s: {st}")
    for model, num in (("asymmetric", 27), ("symmetric", 28)):
        b = ENERGY_BETA[model]
        rs = [runs[model, P, b, 1.0] for P in PERIODS]
        table = {"per loop": (PERIODS, [r.energy_per_loop for r in rs]),
                 "per spin period": (PERIODS, [r.power * P for r, P in zip(rs, PERIODS)]),
                 "per hour": (PERIODS, [r.power * 3600.0 for r in rs])}
        figures.printed_energy_vs_spin(table, out / f"printed_fig{num}_energy_vs_spin_{model}.png",
                                       title=f"{model}, beta = {b:g}: from the printed eqs. (x1)")


def _check_printed(runs):
    """Claims of the printed-input SDOF stage that can fail (independent references)."""
    checks = []

    def add(claim, ok, ours):
        checks.append(dict(claim=claim, ok=bool(ok), ours=ours))

    for scale in (1.0, 100.0):
        r = runs.get(("asymmetric", 600.0, 10.0, scale))
        if r is not None:
            add(f"printed eq. 19 x{scale:g}, beta = 10: loops of about 60 s (paper Fig. 19, +-{FIG19_TOL_S:g} s)",
                abs(r.loop_period - FIG19_PERIOD_S) <= FIG19_TOL_S,
                f"median loop period {r.loop_period:.2f} s (natural period 2 pi sqrt(m/K) = {r.natural_period:.1f} s)")
    worst, worst_key = 0.0, None
    for key, r in runs.items():
        if len(r.case.terms) != 1 or r.converged > 1e-3:
            continue
        ref = BoucWen.seed(r.beta, k=r.k).cycle_energy(r.amplitude)
        err = abs(r.energy_per_loop / ref - 1.0)
        if err >= worst:
            worst, worst_key = err, key
    # 30-40 steps per shortest period: trapezoidal loop-area error ~ (2 pi/N)^2/12 ~ 3e-3, plus the
    # Bouc-Wen memory left when the step cap ends the run (beta = 1 forgets slowest)
    add("printed single-tone cases: steady energy per loop = exact Bouc-Wen loop area at the simulated amplitude",
        worst < 1e-2, f"worst relative difference {worst:.1e} ({worst_key})")
    led = max(r.ledger_residual / max(np.max(np.abs(r.absorbed)), 1e-300) for r in runs.values())
    add("printed SDOF energy ledger closes (every run)", led < 1e-6,
        f"max |residual| / absorbed energy = {led:.1e}")
    return checks


def _printed_summary(runs):
    return {f"{m}|{P:g}|{b:g}|{sc:g}": dict(
        model=m, period_s=P, beta=b, scale=sc, equation=r.case.equation, k_system=r.k, mass_kg=r.mass,
        forcing_periods_s=list(r.case.forcing_periods), natural_period_s=r.natural_period,
        loop_period_s=r.loop_period, amplitude_m=r.amplitude, energy_per_loop_J=r.energy_per_loop,
        power_W=r.power, energy_per_spin_period_J=r.power * P, energy_per_hour_J=r.power * 3600.0,
        loop_opening_N=float(np.max(np.abs((1 - r.a) * r.k * (r.g[r.i_steady:] - r.x[r.i_steady:])))),
        first_loop_energy_J=float(r.loop_energies[0]) if len(r.loop_energies) else float("nan"),
        converged=r.converged, n_windows=len(r.window_energies))
        for (m, P, b, sc), r in runs.items()}


def _hypotheses_summary(variants):
    return {f"{v}|{m}|{P:g}": dict(
        variant=v, model=m, period_s=P, k_panel=r.k_panel, k_all=r.k_all, k_ratio_max=r.k_ratio_max,
        peaks_hz=r.peaks_hz.tolist(), disp_amplitude_m=r.disp_amplitude, f_lowest_hz=r.f_lowest_hz,
        k_matches=r.k_matches(PRINTED[m, P].k_system),
        peaks_found=r.peaks_found(PAPER_PEAKS_HZ[m, P]))
        for (v, m, P), r in variants.items()}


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

    def add(claim, ok, ours, consistency=False):
        checks.append(dict(claim=claim, ok=bool(ok), ours=ours, consistency=consistency))

    c = cases["asymmetric", 600.0, betas[-1]]
    f0 = 1 / 600.0
    add("asymmetric 2pi/600: dominant FFT peak at the spin frequency", abs(c.peaks_hz[0] / f0 - 1) < 0.05,
        f"dominant peak {c.peaks_hz[0]:.5g} Hz = {c.peaks_hz[0] / f0:.3f} x 1/600")
    for model in MODELS:
        for b in betas:
            e = [cases[model, P, b].energy_sdof for P in PERIODS]
            add(f"{model} beta={b:g}: SDOF energy per cycle rises with spin rate", e[0] > e[1] > e[2] > 0,
                ", ".join(f"{x:.3g}" for x in e) + " J (P = 600, 1800, 3600)", True)
            slope = np.polyfit(np.log(2 * np.pi / np.array(PERIODS)), np.log(e), 1)[0]
            # small-amplitude Bouc-Wen loop area ~ X^3 and quasi-static X ~ omega0^2; corrections O(X/u_y)
            add(f"{model} beta={b:g}: SDOF energy per cycle ~ omega0^6 (quasi-static X ~ omega0^2, area ~ X^3)",
                abs(slope - 6.0) < 0.01, f"exponent {slope:.4f}")
            e = [cases[model, P, b].energy_fem for P in PERIODS]
            add(f"{model} beta={b:g}: FEM hysteretic energy per period rises with spin rate",
                e[0] > e[1] > e[2] > 0, ", ".join(f"{x:.3g}" for x in e) + " J", True)
        for P in PERIODS:
            e = [cases[model, P, b].energy_sdof for b in betas]
            add(f"{model} P={P:g}: SDOF energy per cycle rises with beta", all(np.diff(e) > 0),
                ", ".join(f"{x:.3g}" for x in e) + " J", True)
            w = [cases[model, P, b].loop_opening for b in betas]
            add(f"{model} P={P:g}: loop opening grows with beta", all(np.diff(w) > 0),
                ", ".join(f"{x:.3g}" for x in w) + " N", True)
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


def _fmt_list(xs, f="{:.3g}"):
    return ", ".join(f.format(x) for x in xs)


def _monotone_desc(values):
    return all(a > b for a, b in zip(values[:-1], values[1:]))


def _exp_slopes(energies):
    """d ln E / d omega0 between (600, 1800) and (1800, 3600) s: equal for an exponential in omega0."""
    w = 2 * np.pi / np.array(PERIODS)
    le = np.log(np.asarray(energies, float))
    return (le[0] - le[1]) / (w[0] - w[1]), (le[1] - le[2]) / (w[1] - w[2])


def _report_printed(s, fast):
    P_ = s["printed"]
    C = s["cases"]

    def pr(model, P, b=None, sc=1.0):
        return P_.get(f"{model}|{P:g}|{(ENERGY_BETA[model] if b is None else b):g}|{sc:g}")

    L = ["## The SDOF stage from the paper's printed inputs (Figs. 18-28)\n"]
    L.append(
        "The last stage of the paper (eq. 10 with eqs. 11-15) is the only one it specifies completely. "
        "We run it from its printed numbers, independent of our FEM stage: the fitted forces of eqs. 19, "
        "21-25 (pure sines, as printed), its K_system (0.01, 0.1, 0.1 asymmetric; 0.01, 0.03, 0.03 symmetric), "
        f"m_system = total mass from Table 4 ({m_system('asymmetric'):.4f} kg and {m_system('symmetric'):.4f} kg: "
        "n_elements x L x 0.02 m x 0.002 m x 2857.4 kg/m^3, whatever the connectivity), c = 0.1 N s/m (Table 3), "
        "A = 1, n = 1, a = 0.5, gamma = 1 - beta, u_y = 1 m (eq. 14), start from rest. Loops and energies are "
        "taken over one common period of the printed terms after the transient (viscous and Bouc-Wen "
        "memory, see `spinevo.seed.printed`); `x100` is the paper's 'scaled by 10^2' of sec. 5.4.1 (Fig. 18). "
        "The stored paper text has no figure images: 'paper shows' is what its text and captions state. "
        "Energies are eq. 15's dissipated part, (1-a) k oint g dx over closed loops. 'Exponential' is tested "
        "as equal slopes d ln E/d omega0 (within a factor 2) between 2pi/600-2pi/1800 and 2pi/1800-2pi/3600.\n")
    L.append("| fig. | paper shows | spinevo from the printed inputs | agree? | why |")
    L.append("|---|---|---|---|---|")
    a1, a100 = pr("asymmetric", 600.0, 10.0, 1.0), pr("asymmetric", 600.0, 10.0, 100.0)
    sw = [pr("asymmetric", 600.0, b, 100.0) for b in SEED_BETAS]
    if all(sw):
        w = [x["loop_opening_N"] for x in sw]
        L.append(f"| 18 (asym 2pi/600, beta 1-20, fit x1e2) | 'increasing beta increases the width of the loop' | "
                 f"loop opening max|(1-a)k(g-x)| = {_fmt_list(w)} N for beta = 1, 5, 10, 20 (x100) | "
                 f"{'yes' if all(np.diff(w) > 0) else 'no'} | at X/u_y ~ 0.2 the opening grows with beta and "
                 "saturates (z -> 1 faster for large beta) |")
    else:
        L.append("| 18 | loop width grows with beta | (beta sweep not run in --fast) | - | - |")
    L.append(f"| 19 (asym 2pi/600, beta = 10, divided loops) | 'The period is about 60 [sec]' | loops between maxima of x: "
             f"{a1['loop_period_s']:.1f} s (x1), {a100['loop_period_s']:.1f} s (x100); amplitude "
             f"{a1['amplitude_m']:.3g} m (x1), {a100['amplitude_m']:.3g} m (x100) | "
             f"{'yes' if abs(a1['loop_period_s'] - FIG19_PERIOD_S) <= FIG19_TOL_S else 'no'} | the response follows "
             "the 60-s term of eq. 19 (its largest); see the resonance table below |")
    alt = s.get("printed_damping_sensitivity")
    if alt:
        L.append(f"| 19, reading of c | c = 0.1 (Table 3) | with c = 0.1 m_system = {alt['c']:.3f} N s/m instead: "
                 f"loops {alt['loop_period_s']:.1f} s, amplitude {alt['amplitude_m']:.3g} m, energy per loop "
                 f"{alt['energy_per_loop_J']:.3g} J ({100 * (alt['energy_per_loop_J'] / a1['energy_per_loop_J'] - 1):+.0f} %) "
                 "| - | the damping reading moves the energy, not the loop period |")
    L.append(f"| 20 (asym 2pi/600, beta = 10, energy over many periods) | a history; no value in the text | steady "
             f"{a1['energy_per_loop_J']:.3g} J per 60-s loop (x1), {a100['energy_per_loop_J']:.3g} J (x100); "
             f"first loop from rest {a1['first_loop_energy_J']:.3g} J (x1) | no number to compare | - |")
    for P, fig_fft, fig_fit in ((1800.0, 21, 22),):
        c = C.get(f"asymmetric|{P:g}|10")
        pk = PAPER_PEAKS_HZ["asymmetric", P][0]
        ours = f"{c['peaks_hz'][0]:.4g} Hz (1/{1 / c['peaks_hz'][0]:.0f} s)" if c else "-"
        L.append(f"| {fig_fft} (FFT asym 2pi/{P:.0f}) | peak {pk:.3g} Hz = 1/{1 / pk:.0f} s | our FEM stage: {ours}; "
                 f"the printed fit eq. {PRINTED['asymmetric', P].equation} is itself at 1/{PRINTED['asymmetric', P].forcing_periods[0]:.0f} Hz | "
                 "no (FEM stage) | see the FEM table and the hypotheses below |")
        L.append(f"| {fig_fit} (fit asym 2pi/{P:.0f}) | eq. {PRINTED['asymmetric', P].equation}: {PAPER['asymmetric', P]['fit']} | "
                 f"our FEM fit: {c['fit'] if c else '-'} | no (FEM stage) | as above |")
    sw = [pr("asymmetric", 1800.0, b, 100.0) for b in SEED_BETAS]
    if all(sw):
        w = [x["loop_opening_N"] for x in sw]
        L.append(f"| 23 (asym 2pi/1800, beta 1-20) | loops widen with beta (as Fig. 18) | opening {_fmt_list(w)} N (x100) | "
                 f"{'yes' if all(np.diff(w) > 0) else 'no'} | - |")
    r24 = pr("asymmetric", 1800.0, 10.0, 1.0)
    L.append(f"| 24 (asym 2pi/1800, beta = 10, divided loops) | no period in the text | loops of {r24['loop_period_s']:.1f} s "
             f"(natural period {r24['natural_period_s']:.1f} s) | no number to compare | the loop period is the 250-s "
             "forcing of eq. 21 |")
    for P, fig_fft, fig_fit in ((3600.0, 25, 26),):
        c = C.get(f"asymmetric|{P:g}|10")
        pk = PAPER_PEAKS_HZ["asymmetric", P][0]
        ours = f"{c['peaks_hz'][0]:.4g} Hz (1/{1 / c['peaks_hz'][0]:.0f} s)" if c else "-"
        L.append(f"| {fig_fft} (FFT asym 2pi/{P:.0f}) | peak {pk:.3g} Hz = 1/{1 / pk:.0f} s | our FEM stage: {ours}; "
                 f"the printed fit eq. {PRINTED['asymmetric', P].equation} is itself at 1/{PRINTED['asymmetric', P].forcing_periods[0]:.0f} Hz | "
                 "no (FEM stage) | see the FEM table and the hypotheses below |")
        L.append(f"| {fig_fit} (fit asym 2pi/{P:.0f}) | eq. {PRINTED['asymmetric', P].equation}: {PAPER['asymmetric', P]['fit']} | "
                 f"our FEM fit: {c['fit'] if c else '-'} | no (FEM stage) | as above |")
    for model, fig in (("asymmetric", 27), ("symmetric", 28)):
        b = ENERGY_BETA[model]
        rs = [pr(model, P) for P in PERIODS]
        per_loop = [r["energy_per_loop_J"] for r in rs]
        per_spin = [r["energy_per_spin_period_J"] for r in rs]
        per_hour = [r["energy_per_hour_J"] for r in rs]
        mono = {k: _monotone_desc(v) for k, v in (("per loop", per_loop), ("per spin period", per_spin),
                                                  ("per hour", per_hour))}
        sl = _exp_slopes(per_spin)
        exp_ok = 0.5 < sl[0] / sl[1] < 2.0
        agree = "yes" if all(mono.values()) else ("partly" if any(mono.values()) else "no")
        L.append(f"| {fig} ({model}, beta = {b:g}, energy vs spin rate) | 'higher rotational rate leads to much more "
                 f"absorbed energy'; 'decays exponentially' as the rate slows | P = 600, 1800, 3600 s: per loop "
                 f"{_fmt_list(per_loop)} J; per spin period {_fmt_list(per_spin)} J; per hour {_fmt_list(per_hour)} J "
                 f"(x1); d ln E/d omega0 per spin period {sl[0]:.0f} and {sl[1]:.0f} s/rad | rises: {agree} "
                 f"({', '.join(k for k, v in mono.items() if v) or 'no measure'} monotone); exponential: "
                 f"{'yes' if exp_ok else 'no'} | the energy follows (1-a)k (4 beta/3) X^3 with X ~ printed "
                 "amplitude / K_system: it inherits the printed numbers, which do not scale with spin rate |")
    return L


def _report_resonance(s):
    P_ = s["printed"]
    L = ["\n## Is the 60-s loop the SDOF resonance? (computed)\n"]
    L.append("The eq. 10 oscillator with the printed K_system and m_system has its own period 2 pi sqrt(m/K). "
             "The argument that the paper's 60-s loops are that resonance needs the loop period (measured: "
             "median spacing of the maxima of x in the steady window, beta as Figs. 27/28, x1) to be close to it.\n")
    L.append("| case | K_system [N/m] | m [kg] | 2 pi sqrt(m/K) [s] | printed forcing periods [s] | loop period [s] | "
             "= a forcing period (2 %)? | = resonance (15 %)? |")
    L.append("|---|---|---|---|---|---|---|---|")
    holds = []
    for model, P in PRINTED:
        r = P_[f"{model}|{P:g}|{ENERGY_BETA[model]:g}|1"]
        Tl, Tn = r["loop_period_s"], r["natural_period_s"]
        forced = any(abs(Tl / T - 1) < 0.02 for T in r["forcing_periods_s"])
        res = abs(Tl / Tn - 1) < 0.15
        if res:
            holds.append(f"{model} 2pi/{P:.0f}")
        L.append(f"| {model} 2pi/{P:.0f} (eq. {r['equation']}) | {r['k_system']:g} | {r['mass_kg']:.4f} | {Tn:.1f} | "
                 f"{_fmt_list(r['forcing_periods_s'], '{:.0f}')} | {Tl:.1f} | {'yes' if forced else 'no'} | "
                 f"{'yes' if res else 'no'} |")
    rows = {(m, P): P_[f"{m}|{P:g}|{ENERGY_BETA[m]:g}|1"] for m, P in PRINTED}
    forced_all = all(any(abs(r["loop_period_s"] / T - 1) < 0.02 for T in r["forcing_periods_s"])
                     for r in rows.values())
    fails = "; ".join(f"{m} 2pi/{P:.0f}: own period {r['natural_period_s']:.0f} s (K = {r['k_system']:g}), "
                      f"loops {r['loop_period_s']:.0f} s" for (m, P), r in rows.items()
                      if f"{m} 2pi/{P:.0f}" not in holds)
    L.append(f"\nThe resonance reading holds only for: {', '.join(holds) or 'none'}. It fails for {fails}. "
             + ("In every case the loop period is a printed forcing period: the oscillator follows its drive, "
                "so the 60-s loops of Fig. 19 are the 60-s term of eq. 19; where that term came from is the "
                "FEM-stage question below.\n" if forced_all else
                "The loop period is not a printed forcing period in every case (see the table).\n"))
    return L


def _report_hypotheses(s):
    H = s["hypotheses"]
    L = ["## Hypotheses for the paper's FEM numbers (computed)\n"]
    L.append("Each reading of the FEM stage is run through eqs. 3, 8-9, 18 and 20 (`spinevo.seed.hypotheses`; the "
             "linear FEM, which at u_y = 1 equals eq. 17 for these displacements). K_panel: eq. 20 on the +Y panel "
             "sums (our totals); K_all: on the all-node sums (only where they do not vanish identically); "
             "K_ratio: the paper's 'maximum' of the point-wise ratio. A printed K_system (one significant figure) "
             "is matched when a computed K_panel or K_all lies in its interval (0.01 -> [0.005, 0.015), 0.03 -> "
             "[0.025, 0.035), 0.1 -> [0.05, 0.15)); a printed peak is found when a computed FFT peak (>= 5 % of "
             "the largest) lies within 1/record of it.\n")
    L.append("| variant | model | K_panel (600, 1800, 3600 s) [N/m] | K_all | K_ratio | paper K | K matched | "
             "lowest mode [Hz] | FFT peaks (600 s case) | paper peaks found |")
    L.append("|---|---|---|---|---|---|---|---|---|---|")
    reproduces_k, reproduces_peaks = [], []
    for v, (_, _, desc) in VARIANTS.items():
        k_all_ok, pk_all_ok = True, True
        for model in MODELS:
            rows = [H[f"{v}|{model}|{P:g}"] for P in PERIODS]
            km = [r["k_matches"] for r in rows]
            # the spin frequency is in every record; the question is the other printed peaks
            found = [f for r, P in zip(rows, PERIODS) for f, ok in zip(PAPER_PEAKS_HZ[model, P], r["peaks_found"])
                     if ok and abs(f * P - 1) > 0.05]
            missing = [f"1/{1 / f:.0f}" for r, P in zip(rows, PERIODS)
                       for f, ok in zip(PAPER_PEAKS_HZ[model, P], r["peaks_found"]) if not ok]
            k_all_ok &= all(km)
            pk_all_ok &= not missing
            L.append(f"| {v}: {desc} | {model} | {_fmt_list([r['k_panel'] for r in rows])} | "
                     f"{_fmt_list([r['k_all'] for r in rows])} | {_fmt_list([r['k_ratio_max'] for r in rows])} | "
                     f"{_fmt_list([PRINTED[model, P].k_system for P in PERIODS], '{:g}')} | "
                     f"{sum(km)}/3 | {rows[0]['f_lowest_hz']:.3g} | "
                     f"{_fmt_list(rows[0]['peaks_hz'], '{:.4g}')} Hz | "
                     f"{'all' if not missing else ('none' if not found else 'some')} "
                     f"(missing: {', '.join(missing) or '-'}) |")
        if k_all_ok:
            reproduces_k.append(v)
        if pk_all_ok:
            reproduces_peaks.append(v)
    lo, hi = printed_interval(0.01)[0], printed_interval(0.1)[1]

    def krange(names, key="k_panel"):
        ks = [abs(H[f"{v}|{m}|{P:g}"][key]) for v in names for m in MODELS for P in PERIODS]
        return f"{min(ks):.2g}-{max(ks):.2g} N/m"

    drift = [v for v in VARIANTS if VARIANTS[v][0] == "free"]
    falls = all(H[f"{v}|{m}|600"]["k_ratio_max"] > H[f"{v}|{m}|3600"]["k_ratio_max"] for v in drift for m in MODELS)
    f_low = [H[f"{v}|{m}|600"]["f_lowest_hz"] for v in VARIANTS for m in MODELS]
    L.append(f"\n**Verdict.** Paper's K_system range ({lo:g}-{hi:g} N/m in all six cases) reproduced by: "
             f"{', '.join(reproduces_k) or 'no variant'}. Paper's mHz peaks reproduced by: "
             f"{', '.join(reproduces_peaks) or 'no variant'}. Restrained (node 1, bus): |K| "
             f"{krange(['node1', 'bus'])}; field read as a force: {krange(['field'])}; without inertia relief "
             f"the summed displacement is rigid-body drift against the same elastic force: |K_panel| "
             f"{krange(drift)}, K_ratio {krange(drift, 'k_ratio_max')}"
             f"{', falling as the spin slows (the paper: 0.01 -> 0.1, rising)' if falls else ''}. Every variant is "
             f"linear with lowest modes {min(f_low):.2g}-{max(f_low):.2g} Hz, so its response is quasi-static "
             "and its spectrum holds only the forcing frequencies.\n")
    return L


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
    L.append("# Seed paper, stage by stage: claim by claim\n")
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
                 "deflections (static ~5e-10 m, oscillating ~1e-8 m). Restraints, load units and rigid-body "
                 "drift are tested below (hypotheses table): none gives 0.01-0.1 N/m. |")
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
    L.append("")
    L += _report_printed(s, fast)
    L += _report_resonance(s)
    L += _report_hypotheses(s)
    L.append("## Claims asserted by the run\n")
    L.append("Claims that can fail (an analytic or independent reference, or a number the paper prints):\n")
    L.append("| claim | ours | holds |")
    L.append("|---|---|---|")
    for c in checks:
        if not c.get("consistency"):
            L.append(f"| {c['claim']} | {c['ours']} | {'yes' if c['ok'] else '**NO**'} |")
    L.append("\nConsistency checks: for a quasi-static linear response with u_y = 1 the energy is "
             "(1-a) k (4 beta/3) X^3 with X ~ omega0^2, so it rises with spin rate and with beta by "
             "construction; these rows catch a broken pipeline, they are not evidence about the paper.\n")
    L.append("| check | ours | holds |")
    L.append("|---|---|---|")
    for c in checks:
        if c.get("consistency"):
            L.append(f"| {c['claim']} | {c['ours']} | {'yes' if c['ok'] else '**NO**'} |")
    L.append("\n## Notes\n")
    L.append(
        "* The 1/60 Hz (and 1/35, 1/120, 1/250, 1/350, 1/480 Hz) peaks cannot be a physical response of "
        "these models: the forcing contains only omega0 and 2 omega0, the elastic modes start at "
        f"{ev['asymmetric']['f_modes_hz'][0]:.3g} Hz (asymmetric) and {ev['symmetric']['f_modes_hz'][0]:.3g} Hz "
        "(symmetric), and a quasi-static linear structure responds at the forcing frequencies. A start "
        "from rest rings at the structural modes, which decay in ~100 s with C = 0.1 M. The readings "
        "the paper leaves open (restraint, load units) are computed in the hypotheses table; two more "
        "mechanisms are *not* tested, because the paper gives neither its time step nor its connectivity: "
        "a coarsely sampled record of that ringing aliasing to mHz frequencies, and a much softer "
        "structure than its printed sizes and section give.\n"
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

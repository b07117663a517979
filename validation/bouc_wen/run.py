"""Bouc–Wen hysteresis: seed loops, the small-amplitude X^(n+2) law, step-size convergence.

Claims (see ``source.md``):

1. Seed loops (Table 3: A = 1, gamma = 1 - beta, n = 1, a = 0.5, u_y = 1): for
   beta in {1, 5, 10, 20} the steady loops of u = X sin(w t) stay within |z| <= 1, and at every
   amplitude the dissipated energy per cycle grows with beta (the seed: "increasing beta
   increases the width of the loop").  The closed-form cycle energy equals an independent
   time-domain DOP853 solution run to steady state.
2. Small-amplitude law: the loop area grows as X^(n+2); the fitted log-log slope for n = 1, 2, 3
   over X in [1e-4, 1e-3] u_y equals n + 2 within 1e-3, and the energy tends to
   (1-a) k u_y^2 4 beta A^n (X/u_y)^(n+2)/(n+2); at large X it tends to the saturated
   rectangle 4 (1-a) k z_max X.
3. Step-size convergence: with samples that hit the tips, exact segment energies (n = 1) are
   exact at any sampling; the trapezoid loop area converges as N^-2 (order 1.9–2.1); the
   slope-corrected trapezoid used for n != 1 converges as N^-4 for n = 3 (order 3.9–4.1; for
   n = 2 the jump of d3z/du3 where z crosses 0 makes the rate irregular: shown, not asserted);
   samples that miss the tips by half a step converge as N^-2 (the path's amplitude is
   clipped).

Writes into ``out``: ``loops_seed.png``, ``small_amplitude.png``, ``convergence.png``,
``summary.md``, ``summary.json``.  Raises AssertionError with a message if a claim fails.
Fast mode: fewer amplitudes and sample counts (a few seconds).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from spinevo.hysteresis.boucwen import BoucWen  # noqa: E402

SEED_BETAS = (1.0, 5.0, 10.0, 20.0)
LOOP_AMPLITUDES = (0.2, 1.0, 3.0)  # in units of u_y (the seed case u_y = 1)
TOL_TIME_DOMAIN = 1e-9  # DOP853 rtol 1e-12 accumulated over 10 cycles (measured ~1e-11)
TOL_SLOPE = 1e-3  # correction is relative O((beta X^n)^2) <= 2.5e-5 over the fit range
TOL_ASYMPTOTE = 1e-6  # at X = 1e-5 the correction is ~0.2 (beta X^n)^2 <= 5e-10


def _time_domain_cycle_energy(bw, X, n_cycles=10):
    """Last-cycle energy of u = X sin(t) from rest, integrating dz/dt and d eps/dt in time."""
    c = (1.0 - bw.a) * bw.k

    def rhs(t, y):
        u_dot = X * math.cos(t)
        return [float(bw.z_rate(u_dot, y[0])), c * y[0] * u_dot]

    T = 2.0 * math.pi
    sol = solve_ivp(rhs, (0.0, n_cycles * T), [0.0, 0.0], method="DOP853", rtol=1e-12,
                    atol=1e-15, dense_output=True)
    assert sol.success, sol.message
    return float(sol.sol(n_cycles * T)[1] - sol.sol((n_cycles - 1) * T)[1])


def _order(N, err):
    return float(-np.polyfit(np.log(N), np.log(err), 1)[0])


def claim_loops(out, fast):
    fig, axes = plt.subplots(1, len(LOOP_AMPLITUDES), figsize=(13, 4.2))
    rows = []
    for ax, X in zip(axes, LOOP_AMPLITUDES):
        energies = []
        for beta in SEED_BETAS:
            bw = BoucWen.seed(beta)
            u, z = bw.steady_loop(X, n_points=401 if not fast else 201)
            assert np.all(np.abs(z) <= bw.z_max * (1 + 1e-14)), (
                f"|z| exceeded z_max for beta={beta}, X={X}: max {np.abs(z).max()}")
            e = bw.cycle_energy(X)
            energies.append(e)
            ax.plot(u, bw.force(u, z), label=f"β = {beta:g}, E = {e:.4g}")
        assert np.all(np.diff(energies) > 0), (
            f"cycle energy not increasing with beta at X = {X}: {energies}")
        rows.append({"X": X, "energies": energies})
        ax.set_title(f"seed normalisation, X = {X:g} u_y")
        ax.set_xlabel("u / u_y")
        ax.set_ylabel("F / (k u_y)")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "loops_seed.png", dpi=110)
    plt.close(fig)

    checks = []
    betas = SEED_BETAS if not fast else (1.0, 20.0)
    for beta in betas:
        bw = BoucWen.seed(beta, k=10.0)
        X = 1.0  # the start-up transient shrinks >= 7x per half cycle: steady after 10 cycles
        exact = bw.cycle_energy(X)
        ode = _time_domain_cycle_energy(bw, X)
        rel = abs(exact - ode) / ode
        assert rel < TOL_TIME_DOMAIN, (
            f"closed-form cycle energy {exact} differs from time-domain DOP853 {ode} "
            f"(rel {rel:.2e}) for beta={beta}")
        checks.append({"beta": beta, "X": X, "closed_form": exact, "time_domain": ode,
                       "rel_diff": rel})
    return {"loops": rows, "time_domain_checks": checks}


def claim_small_amplitude(out, fast):
    X_all = np.geomspace(1e-4, 1e2, 13 if fast else 31)
    X_fit = np.geomspace(1e-4, 1e-3, 5)
    beta, gamma, A = 5.0, -4.0, 1.0
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    fits = {}
    for n in (1.0, 2.0, 3.0):
        bw = BoucWen(1.0, beta, gamma, A=A, n=n)
        E = bw.cycle_energy(X_all)
        c = (1.0 - bw.a) * bw.k
        small = c * 4.0 * beta * A**n * X_all ** (n + 2) / (n + 2)
        line, = ax.loglog(X_all, E, "o-", ms=3, label=f"n = {n:g}")
        ax.loglog(X_all, small, ":", color=line.get_color(), lw=1)
        slope = float(np.polyfit(np.log(X_fit), np.log(bw.cycle_energy(X_fit)), 1)[0])
        assert abs(slope - (n + 2)) < TOL_SLOPE, (
            f"small-amplitude slope {slope:.6f} differs from n+2 = {n + 2:g} (n = {n:g})")
        x0 = 1e-5
        ratio = bw.cycle_energy(x0) / (c * 4.0 * beta * A**n * x0 ** (n + 2) / (n + 2))
        assert abs(ratio - 1.0) < TOL_ASYMPTOTE, (
            f"small-amplitude coefficient off by {ratio - 1:.2e} (n = {n:g})")
        big = E[-1] / (4.0 * c * bw.z_max * X_all[-1])
        assert 0.97 < big <= 1.0 + 1e-12, (
            f"large-X energy / saturated rectangle = {big:.4f}, expected just below 1")
        fits[f"n={n:g}"] = {"slope": slope, "coefficient_ratio_at_1e-5": float(ratio),
                            "rectangle_ratio_at_X_max": float(big)}
    ax.loglog(X_all, 4.0 * 0.5 * X_all, "k--", lw=1, label="4 (1-a) k z_max X (saturated)")
    ax.set_xlabel("amplitude X / u_y")
    ax.set_ylabel("energy per cycle / (k u_y²)")
    ax.set_title(f"β = {beta:g}, γ = {gamma:g}, A = {A:g}; dotted: 4βAⁿXⁿ⁺²/(n+2)·(1-a)k")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(out / "small_amplitude.png", dpi=110)
    plt.close(fig)
    return fits


def claim_convergence(out, fast):
    X = 0.8
    bw1 = BoucWen.seed(10.0, k=2.0, u_y=1.0)
    bw2 = BoucWen(2.0, 3.0, -1.0, n=2.0)
    bw3 = BoucWen(2.0, 3.0, -1.0, n=3.0)
    N = np.array([16, 32, 64, 128, 256] + ([] if fast else [512, 1024]))
    exact1, exact2, exact3 = (bw.cycle_energy(X) for bw in (bw1, bw2, bw3))
    Z1, Z2, Z3 = (bw.steady_amplitude(X) for bw in (bw1, bw2, bw3))
    err = {"n=1 exact segments": [], "n=1 trapezoid loop area": [],
           "n=3 corrected trapezoid": [], "n=2 corrected trapezoid": [],
           "n=1 tips missed by half a step": []}
    for m in N:
        u = -X * np.cos(2.0 * np.pi * np.arange(m + 1) / m)
        z = bw1.response(u, -Z1)
        err["n=1 exact segments"].append(abs(bw1.absorbed_energy(u, z)[-1] - exact1) / exact1)
        err["n=1 trapezoid loop area"].append(
            abs(bw1.cycle_energy(X, n_per_cycle=int(m)) - exact1) / exact1)
        if m <= 256:  # beyond this the ODE tolerance (1e-12), not the sampling, limits n != 1
            for label, bw, Z, ex in (("n=2 corrected trapezoid", bw2, Z2, exact2),
                                     ("n=3 corrected trapezoid", bw3, Z3, exact3)):
                eps = bw.absorbed_energy(u, bw.response(u, -Z))
                err[label].append(abs(eps[-1] - ex) / ex)
        # tips missed: 3 cycles of the offset sampling from the true loop's state, last cycle
        j = np.arange(3 * m + 1)
        u_off = -X * np.cos(2.0 * np.pi * (j + 0.5) / m)
        z_start = float(bw1.increment(-Z1, u_off[0] + X))
        eps = bw1.absorbed_energy(u_off, bw1.response(u_off, z_start))
        err["n=1 tips missed by half a step"].append(abs(eps[-1] - eps[2 * m] - exact1) / exact1)
    orders = {}
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    for label, e in err.items():
        e = np.array(e)
        Nm = N[: e.size]
        floor = np.maximum(e, 1e-17)
        ax.loglog(Nm, floor, "o-", label=label)
        if label != "n=1 exact segments":
            orders[label] = _order(Nm, e)
    ax.set_xlabel("samples per cycle N")
    ax.set_ylabel("relative error of the cycle energy")
    ax.set_title("sampling-density convergence (X = 0.8 u_y)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(out / "convergence.png", dpi=110)
    plt.close(fig)
    worst_exact = float(max(err["n=1 exact segments"]))
    assert worst_exact < 1e-12, f"exact segment energy not exact: worst rel err {worst_exact}"
    for label, lo, hi in (("n=1 trapezoid loop area", 1.9, 2.1),
                          ("n=1 tips missed by half a step", 1.9, 2.1),
                          ("n=3 corrected trapezoid", 3.9, 4.1)):
        assert lo <= orders[label] <= hi, (
            f"{label}: measured order {orders[label]:.3f} outside [{lo}, {hi}]")
    return {"N": N.tolist(), "errors": {k: list(map(float, v)) for k, v in err.items()},
            "orders": orders, "exact_segments_worst": worst_exact}


def main(fast=False, out=None):
    """Run the Bouc–Wen validation; write figures and summaries into ``out``."""
    out = Path(out) if out is not None else Path(__file__).resolve().parent / "output"
    out.mkdir(parents=True, exist_ok=True)
    result = {"fast": bool(fast), "loops": claim_loops(out, fast),
              "small_amplitude": claim_small_amplitude(out, fast),
              "convergence": claim_convergence(out, fast)}
    (out / "summary.json").write_text(json.dumps(result, indent=2))
    lines = ["# Bouc–Wen validation summary", "", f"fast mode: {bool(fast)}", "",
             "## Seed loops: energy per cycle (k = 1, u_y = 1)", "",
             "| X / u_y | " + " | ".join(f"β = {b:g}" for b in SEED_BETAS) + " |",
             "|---|" + "---|" * len(SEED_BETAS)]
    for row in result["loops"]["loops"]:
        lines.append(f"| {row['X']:g} | " + " | ".join(f"{e:.6g}" for e in row["energies"])
                     + " |")
    lines += ["", "## Closed form vs time-domain DOP853 (k = 10, X = u_y)", "",
              "| β | closed form | time domain | rel. diff |", "|---|---|---|---|"]
    for c in result["loops"]["time_domain_checks"]:
        lines.append(f"| {c['beta']:g} | {c['closed_form']:.12g} | {c['time_domain']:.12g} | "
                     f"{c['rel_diff']:.1e} |")
    lines += ["", "## Small amplitude (β = 5, γ = -4, A = 1)", "",
              "| n | fitted slope (expect n+2) | E / asymptote at X = 1e-5 | E / rectangle at X = 100 |",
              "|---|---|---|---|"]
    for k, v in result["small_amplitude"].items():
        lines.append(f"| {k[2:]} | {v['slope']:.6f} | {v['coefficient_ratio_at_1e-5']:.10f} | "
                     f"{v['rectangle_ratio_at_X_max']:.6f} |")
    lines += ["", "## Convergence orders (fitted over N)", ""]
    for k, v in result["convergence"]["orders"].items():
        lines.append(f"- {k}: {v:.3f}")
    lines.append(f"- n=1 exact segments: worst relative error "
                 f"{result['convergence']['exact_segments_worst']:.1e} (rounding)")
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    return result


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fast", action="store_true")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    main(fast=args.fast, out=args.out)

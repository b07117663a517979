"""Validation: relaxation of a dissipating free rigid body (see source.md for the claims).

1. LAM -> SAM relaxation of a triaxial body with the viscous law, whose power varies along each
   torque-free orbit: full and averaged integrators on one plot; the averaged I_d(t) follows the
   full one (max difference <= 1% of I_max - I_min, times to reach four I_d levels within 0.5%).
   The full integrator, run again without its per-step H_N projection, keeps H_N and the energy
   ledger to rtol x (revolutions) — the drift the projection hides.
   Not checks (exact by construction, reported as such): full vs averaged on a cycle-averaged
   table law (P_d constant along each orbit), the averaged integrator's H_N and ledger, the
   projected full run's H_N.
2. Explorer-1-like prolate spinner started 1 deg off its minor axis flips to major-axis spin.
3. Axisymmetric small-angle decay with the viscous law: fitted tau equals
   H^2 (I_a - I_t) / (kappa I_a I_t) within 0.1%.
4. Constant-Q law: relaxation time vs spin rate, full and averaged integrators; fitted exponent
   -3 within 0.03 (Burns & Safronov 1973).

``main(fast=False, out=None)`` writes ``relaxation.png`` and ``summary.txt`` into ``out``
(default ``validation/relaxation/output/``) and raises AssertionError if a claim fails.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from spinevo.dissipation.laws import ConstantQLaw, ViscousNutationLaw  # noqa: E402
from spinevo.evolve import SolverSettings, evolve  # noqa: E402
from spinevo.rigid.euler import nutation_angle, regime  # noqa: E402

I_STD = np.array([1.0, 2.0, 3.0])
Q0 = np.array([0.9, 0.1, 0.3, 0.2])


def _crossing_times(t, I_d, levels):
    out = []
    for lev in levels:
        i = int(np.argmax(I_d >= lev))
        if I_d[i] < lev or i == 0:
            raise AssertionError(f"I_d never reached {lev} kg m^2 within the run (max {I_d.max():.6g})")
        out.append(t[i - 1] + (lev - I_d[i - 1]) * (t[i] - t[i - 1]) / (I_d[i] - I_d[i - 1]))
    return np.array(out)


def lam_to_sam(fast):
    kappa = 5e-4 if fast else 2.5e-4
    t_end = 16000.0 if fast else 32000.0
    w0 = np.array([1.0, 0.15, 0.1])
    law = ViscousNutationLaw(kappa)
    full = evolve(w0, Q0, I_STD, law, t_end, SolverSettings(rtol=RTOL_FULL, save_every=10.0))
    avg = evolve(w0, Q0, I_STD, law, t_end, SolverSettings(method="averaged", rtol=1e-10, save_every=10.0))
    # the full integrator restores H_N after every step (SolverSettings.project_invariants): its
    # H_N error is then zero by construction; the same run without the projection shows the drift
    free = evolve(w0, Q0, I_STD, law, t_end, SolverSettings(rtol=RTOL_FULL, save_every=10.0,
                                                            project_invariants=False))
    levels = np.array([1.5, 2.0, 2.5, 2.9])
    tf = _crossing_times(full.t, full.dynamic_inertia, levels)
    ta = _crossing_times(avg.t, avg.dynamic_inertia, levels)
    dI = float(np.abs(avg.dynamic_inertia - full.dynamic_inertia).max())
    return dict(full=full, avg=avg, free=free, levels=levels, t_full=tf, t_avg=ta, max_dI=dI, kappa=kappa,
                free_dH=_H_drift(free), free_ledger=_ledger(free), full_ledger=_ledger(full),
                free_dI=float(np.abs(free.dynamic_inertia - full.dynamic_inertia).max()))


#: Relative tolerance of the full integrator in claim 1.
RTOL_FULL = 1e-11


def _H_drift(tr):
    """max_t |H_N(t) - H_N(0)| / |H_N(0)| of a trajectory."""
    return float(np.max(np.linalg.norm(tr.H_N - tr.H_N[0], axis=1)) / np.linalg.norm(tr.H_N[0]))


def _ledger(tr):
    """max_t |T(0) - T(t) - E_diss(t)| / T(0): the energy ledger's residual."""
    T = tr.kinetic_energy
    return float(np.max(np.abs(T[0] - T - tr.E_diss)) / T[0])


def explorer1(fast):
    I = np.array([0.0403, 4.80, 4.83])
    spin = 2 * np.pi * 75 / 60
    th0 = np.deg2rad(1.0)
    w0 = np.array([spin * np.cos(th0), spin * np.sin(th0) * I[0] / I[1], 0.0])
    tr = evolve(w0, [1, 0, 0, 0], I, ViscousNutationLaw(5e-3), 4000.0, SolverSettings(rtol=1e-10, save_every=5.0))
    H = tr.omega_BN_B * I
    frac_major = np.abs(H[:, 2]) / np.linalg.norm(H, axis=1)
    frac_minor = np.abs(H[:, 0]) / np.linalg.norm(H, axis=1)
    return dict(tr=tr, I=I, frac_major=frac_major, frac_minor=frac_minor)


def axisymmetric(fast):
    It, Ia, H, th0, kappa = 1.0, 1.5, 3.0, 0.02, 1e-3
    I = np.array([It, It, Ia])
    w0 = H * np.array([np.sin(th0), 0.0, np.cos(th0)]) / I
    tau = H**2 * (Ia - It) / (kappa * Ia * It)
    tr = evolve(w0, Q0, I, ViscousNutationLaw(kappa), 3 * tau, SolverSettings(rtol=1e-11, save_every=tau / 50))
    theta = nutation_angle(tr.omega_BN_B, I)
    slope = np.polyfit(tr.t, np.log(theta), 1)[0]
    return dict(tr=tr, theta=theta, tau=tau, tau_fit=-1.0 / slope, th0=th0)


def constant_q(fast):
    law = ConstantQLaw(Q=50.0, rigidity=1e9, density=2000.0, radius=3.0)
    rates = np.array([1.0, 1.5, 2.0, 3.0]) if fast else np.array([1.0, 1.4, 2.0, 2.8, 4.0])
    shape = np.array([0.3, 1.0, 0.2])
    target = 0.99 * I_STD.max()
    out = {"rates": rates, "full": [], "avg": []}
    for s in rates:
        t_end = 1.2e4 / s**3  # reaches 0.99 I_max at ~5e3 / s^3
        ts = np.linspace(0.0, t_end, 2001)
        for method in ("full", "averaged"):
            tr = evolve(s * shape, Q0, I_STD, law, t_end, SolverSettings(method=method, rtol=1e-10), t_save=ts)
            out["full" if method == "full" else "avg"].append(_crossing_times(tr.t, tr.dynamic_inertia, [target])[0])
    omega = rates * np.linalg.norm(shape)
    for k in ("full", "avg"):
        out[k] = np.array(out[k])
        out[k + "_slope"] = float(np.polyfit(np.log(omega), np.log(out[k]), 1)[0])
    out["omega"] = omega
    return out


def bouc_wen_exponent(cache_dir=None):
    """Relaxation-time exponent of a Bouc-Wen-derived table law (reported, not asserted).

    GOES-like structure (spinevo.structure.goes) with pure Bouc-Wen hinges (k_bw = 2000 N m/rad,
    beta = 5, gamma = -4, a = 0.5, yield rotation 1e-4 rad); <P_d>(H, I_d) from the flexible
    engineer's quasi-static solve, tabulated and cached by the structure digest; the averaged
    integrator then gives the time from I_d0 (35% of the way from I_min to I_int) to 80% of the way,
    for spin periods of 20, 10, 5 min.
    """
    from spinevo.appendage.model import reduce_satellite
    from spinevo.appendage.quasistatic import quasi_static_power
    from spinevo.dissipation.laws import TabulatedLaw
    from spinevo.evolve.averaged import phase0_rates
    from spinevo.hysteresis.boucwen import BoucWen
    from spinevo.structure.goes import goes_like_satellite
    from spinevo.structure.satellite import JointLaw

    bw = BoucWen(2000.0, 5.0, -4.0, a=0.5, u_y=1e-4)
    st = goes_like_satellite(joint=JointLaw(k=0.0, bouc_wen=bw))
    I, _ = st.principal_inertia()
    periods = np.array([1200.0, 600.0, 300.0])
    Id0 = I[0] + 0.35 * (I[1] - I[0])
    w_per_H = np.linalg.norm(phase0_rates(1.0, Id0, I)[0])  # |omega| (rad/s) per unit H at phase 0
    H_of = lambda P: (2 * np.pi / P) / w_per_H
    H_grid = np.geomspace(0.8 * H_of(periods[0]), 1.25 * H_of(periods[-1]), 5)
    Id_grid = np.concatenate([np.linspace(Id0 - 0.05 * (I[1] - I[0]), I[1], 8)[:-1],
                              [I[1] - 1e-6 * I[1], I[1] + 1e-6 * I[1]], [0.5 * (I[1] + I[2])]])

    def build():
        red = reduce_satellite(st)
        fn = lambda H, Id: quasi_static_power(red, phase0_rates(H, Id, I)[0], steps_per_cycle=400).P_d
        return TabulatedLaw.from_callable(fn, H_grid, Id_grid, I, digest=st.digest())

    law = TabulatedLaw.cached(build, st.digest() + "/relaxation-validation-v2", cache_dir)
    # near the separatrix the cycle lingers at the intermediate axis, where the quasi-static load
    # hardly varies and Bouc-Wen dissipates little: compare the times to 80% of the way there
    Id1 = I[0] + 0.8 * (I[1] - I[0])
    times = []
    for P in periods:
        H = H_of(P)
        w0 = phase0_rates(H, Id0, I)[0]
        t_end = 1e12
        tr = evolve(w0, [1, 0, 0, 0], I, law, t_end, SolverSettings(method="averaged", rtol=1e-9),
                    t_save=np.geomspace(1.0, t_end, 4000))
        times.append(_crossing_times(tr.t, tr.dynamic_inertia, [Id1])[0])
    omega = 2 * np.pi / periods
    slope = float(np.polyfit(np.log(omega), np.log(times), 1)[0])
    P_slope = float(np.polyfit(np.log(H_grid), np.log(law.P_table[:, 2]), 1)[0])
    return dict(I=I, omega=omega, times=np.array(times), slope=slope, P_slope=P_slope)


def main(fast: bool = False, out=None) -> dict:
    out = Path(out) if out is not None else Path(__file__).resolve().parent / "output"
    out.mkdir(parents=True, exist_ok=True)
    a = lam_to_sam(fast)
    b = explorer1(fast)
    c = axisymmetric(fast)
    d = constant_q(fast)

    fig, ax = plt.subplots(2, 2, figsize=(12, 9))
    x = ax[0, 0]
    x.plot(a["full"].t, a["full"].dynamic_inertia, lw=0.8, label="full (DOP853, every rotation)")
    x.plot(a["avg"].t, a["avg"].dynamic_inertia, "--", lw=1.5, label="averaged (cycle-averaged P_d)")
    x.axhline(I_STD[1], color="k", lw=0.5, ls=":", label="separatrix I_int")
    x.set(xlabel="t [s]", ylabel="I_d [kg m²]", title=f"LAM → SAM, viscous κ={a['kappa']:g} W/rad², I=(1,2,3)",
          xlim=(0.0, 1.5 * a["t_full"][-1]))
    x.legend(fontsize=8)
    x = ax[0, 1]
    tr = b["tr"]
    x.plot(tr.t, b["frac_minor"], label="|H·e_minor|/|H|")
    x.plot(tr.t, b["frac_major"], label="|H·e_major|/|H|")
    x.set(xlabel="t [s]", ylabel="fraction of H", title="Explorer-1-like prolate spinner: minor → major axis")
    x.legend(fontsize=8)
    x = ax[1, 0]
    x.semilogy(c["tr"].t, c["theta"], label="full integrator")
    x.semilogy(c["tr"].t, c["th0"] * np.exp(-c["tr"].t / c["tau"]), "--", label="θ₀ exp(−t/τ), τ = H²(I_a−I_t)/(κ I_a I_t)")
    x.set(xlabel="t [s]", ylabel="nutation angle [rad]",
          title=f"axisymmetric decay: τ_fit/τ − 1 = {c['tau_fit'] / c['tau'] - 1:.1e}")
    x.legend(fontsize=8)
    x = ax[1, 1]
    x.loglog(d["omega"], d["full"], "o", label=f"full: slope {d['full_slope']:.3f}")
    x.loglog(d["omega"], d["avg"], "x", label=f"averaged: slope {d['avg_slope']:.3f}")
    x.loglog(d["omega"], d["full"][0] * (d["omega"] / d["omega"][0]) ** -3, ":", label="ω⁻³")
    x.set(xlabel="|ω₀| [rad/s]", ylabel="time to I_d = 0.99 I_max [s]", title="constant-Q law (Burns & Safronov)")
    x.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "relaxation.png", dpi=110)
    plt.close(fig)

    rel_t = (a["t_avg"] - a["t_full"]) / a["t_full"]
    lines = [
        f"relaxation validation ({'fast' if fast else 'full'} mode)",
        f"1. LAM->SAM (kappa={a['kappa']:g}): max |I_d,avg - I_d,full| = {a['max_dI']:.4f} kg m^2 "
        f"({a['max_dI'] / 2.0:.2%} of I_max - I_min; limit 1%)",
        "   times to I_d = " + ", ".join(f"{lv:g}: full {tf:.1f} s / avg {ta:.1f} s ({r:+.2%})"
                                        for lv, tf, ta, r in zip(a["levels"], a["t_full"], a["t_avg"], rel_t)),
        f"   full: {a['full'].stats['n_steps']} steps, {a['full'].stats['wall_s']:.2f} s; "
        f"averaged: {a['avg'].stats['n_rhs']} cycle averages, {a['avg'].stats['wall_s']:.2f} s",
        "   (the viscous law's power varies along each torque-free orbit, so this agreement tests the averaging)",
        f"   full integrator without the H_N projection (rtol {RTOL_FULL:g}, {a['free'].stats['n_rotations']:.0f} "
        f"revolutions): max |H_N(t) - H_N(0)|/|H_N| = {a['free_dH']:.2e}, energy ledger "
        f"max |T0 - T - E_diss|/T0 = {a['free_ledger']:.2e} (limit rtol x revolutions = "
        f"{RTOL_FULL * a['free'].stats['n_rotations']:.1e}); I_d differs from the projected run by at most "
        f"{a['free_dI']:.1e} kg m^2; the projected run's largest per-step correction is "
        f"{a['full'].stats['max_projection']:.1e} and its ledger {a['full_ledger']:.2e}",
        "   exact by construction, hence not reported as agreement: with a cycle-averaged table law (TabulatedLaw)",
        "   P_d(|H|, I_d) is constant along each torque-free orbit, so full and averaged integrators integrate the",
        "   same dT/dt and agree to their tolerances whatever the law; the averaged integrator holds H_N fixed and",
        "   steps T and E_diss with opposite rates (H_N and ledger errors zero to rounding); the projected full run's",
        "   H_N is restored every step.",
        f"2. Explorer-1-like flip: regime {regime(tr.omega_BN_B[0], b['I'])} -> {regime(tr.omega_BN_B[-1], b['I'])}, "
        f"final |H_major|/|H| = {b['frac_major'][-1]:.12f}",
        f"3. axisymmetric decay: tau = {c['tau']:.3f} s, fitted {c['tau_fit']:.3f} s "
        f"(rel. {c['tau_fit'] / c['tau'] - 1:+.2e}; limit 1e-3)",
        f"4. constant-Q relaxation time vs |omega|: full slope {d['full_slope']:.4f}, averaged {d['avg_slope']:.4f} "
        f"(expected -3 +- 0.03)",
    ]
    if not fast:
        e = bouc_wen_exponent()
        lines.append(f"5. Bouc-Wen-derived table law (GOES-like structure, quasi-static <P_d>): P_d ~ H^{e['P_slope']:.2f} "
                     f"at fixed I_d; LAM relaxation time (I_d from 35% to 80% of [I_min, I_int]) ~ |omega|^{e['slope']:.2f} "
                     f"(constant-Q: -3); times {', '.join(f'{t / 86400:.3g} d' for t in e['times'])} "
                     f"for spin periods 20, 10, 5 min (reported, not asserted)")
    (out / "summary.txt").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))

    assert a["full"].status == "ok" and a["avg"].status == "ok", "an integrator did not reach t_end"
    assert a["max_dI"] <= 0.01 * 2.0, f"averaged I_d deviates from full by {a['max_dI']:.4f} kg m^2 (> 1% of range)"
    assert np.all(np.abs(rel_t) <= 5e-3), f"crossing times differ by {rel_t} (> 0.5%)"
    # a global error growing linearly in time: at most rtol per revolution
    bound = RTOL_FULL * a["free"].stats["n_rotations"]
    assert a["free"].status == "ok" and a["free_dH"] <= bound, f"unprojected H_N drift {a['free_dH']:.2e} > {bound:.1e}"
    assert a["free_ledger"] <= bound, f"unprojected ledger residual {a['free_ledger']:.2e} > {bound:.1e}"
    assert regime(tr.omega_BN_B[0], b["I"]) == "LAM" and b["frac_major"][-1] > 1 - 1e-9, "Explorer-1-like body did not flip"
    assert abs(c["tau_fit"] / c["tau"] - 1) <= 1e-3, f"axisymmetric tau off by {c['tau_fit'] / c['tau'] - 1:.2e}"
    for k in ("full_slope", "avg_slope"):
        assert abs(d[k] + 3.0) <= 0.03, f"constant-Q {k} = {d[k]:.4f}, expected -3"
    return {"max_dI": a["max_dI"], "crossing_rel": rel_t, "unprojected_H_drift": a["free_dH"],
            "unprojected_ledger": a["free_ledger"], "tau_rel": c["tau_fit"] / c["tau"] - 1,
            "slope_full": d["full_slope"], "slope_avg": d["avg_slope"]}


if __name__ == "__main__":  # pragma: no cover
    main()

"""Torque-free rigid body: numerical integration against the Jacobi-elliptic solution.

Claims (see ``source.md``):

1. For a LAM and a SAM state of a GOES-sized body, the DOP853 integration of Euler's
   equations + quaternion kinematics equals ``TorqueFreeMotion``: body rates ω(t), attitude
   q_BN(t), the body-frame period P_ψ (measured from successive upward zero crossings of the
   intermediate-axis rate) and the precession period P_φ (measured from the turning of the
   circulation axis about H_N).
2. Across the whole range I_min < I_d < I_max, the measured P_ψ and P_φ follow the analytic
   curves; P_ψ diverges logarithmically at the separatrix, P_φ stays finite (→ 2π I_int/H).
3. A perturbation of intermediate-axis spin grows at σ = ω √((I2−I1)(I3−I2)/(I1 I3)).

Writes into ``out``: ``omega_lam_sam.png``, ``polhodes.png``, ``periods.png``, ``summary.md``,
``summary.json``. Raises AssertionError with a message if a claim fails. Fast mode: fewer
periods and sample points (a few seconds).
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from spinevo.rigid.euler import angular_momentum_N, euler_rhs  # noqa: E402
from spinevo.rigid.torquefree import TorqueFreeMotion  # noqa: E402
from spinevo.rotations import quat_normalise, quat_rate, quat_to_dcm  # noqa: E402

# Illustrative GOES-sized principal inertias (kg m²), deliberately not sorted; spin of minutes.
I_B = np.array([3500.0, 1000.0, 3000.0])
SPIN_PERIOD = 240.0  # s, |ω| of the two showcase states
RTOL, ATOL = 1e-12, 1e-16  # DOP853 tolerances of every reference integration
# Pass thresholds: integration error grows ~linearly with the number of periods; 1e-8 relative
# leaves a margin of ~10 over the worst case seen over 20 periods (see summary.md).
TOL_OMEGA, TOL_ATT, TOL_PPSI, TOL_PPHI, TOL_SIGMA = 1e-8, 1e-8, 1e-9, 1e-8, 1e-7


def _rhs(_, y):
    return np.concatenate([euler_rhs(y[:3], I_B), quat_rate(y[3:7], y[:3])])


def _state(direction):
    d = np.asarray(direction, dtype=float)
    return d / np.linalg.norm(d) * 2.0 * np.pi / SPIN_PERIOD


def _circulation_axis(m):
    k = int(np.argmax(I_B)) if m._branch == "SAM" else int(np.argmin(I_B))
    return np.eye(3)[k]


def _measure(m, w0, q0, n_periods, n_t):
    """Integrate n_periods body periods; return measured P_ψ, P_φ and the max deviations."""
    i_int = int(np.argsort(I_B)[1])
    T_end = n_periods * m.period_omega

    def crossing(_, y):
        return y[i_int]

    crossing.direction = 1.0
    t = np.linspace(0.0, T_end, n_t)
    sol = solve_ivp(_rhs, (0.0, T_end), np.concatenate([w0, q0]), method="DOP853", rtol=RTOL, atol=ATOL,
                    t_eval=t, events=crossing)
    assert sol.success, f"reference integration failed: {sol.message}"
    w, q = sol.y[:3].T, sol.y[3:].T
    t_up = sol.t_events[0]
    t_up = t_up[t_up > 1e-6 * m.period_omega]
    P_psi_num = float(np.mean(np.diff(t_up))) if len(t_up) >= 2 else np.nan
    # Precession: angle of the circulation axis about H_N, over an integer number of periods.
    C = quat_to_dcm(q)
    e_N = np.einsum("nji,j->ni", C, _circulation_axis(m))
    H_N = angular_momentum_N(q0, w0, I_B)
    h = H_N / np.linalg.norm(H_N)
    x = np.cross(h, [0.3, 0.5, 0.8])
    x /= np.linalg.norm(x)
    y = np.cross(h, x)
    ang = np.unwrap(np.arctan2(e_N @ y, e_N @ x))
    P_phi_num = float(2.0 * np.pi * T_end / (ang[-1] - ang[0]))
    err_w = float(np.max(np.linalg.norm(w - m.omega_B(t), axis=1)) / np.linalg.norm(w0))
    err_q = float(np.max(np.abs(quat_to_dcm(m.attitude(t, q0)) - C)))
    H_drift = float(np.max(np.linalg.norm(angular_momentum_N(q, w, I_B) - H_N, axis=1)) / np.linalg.norm(H_N))
    return dict(t=t, w=w, P_psi_num=P_psi_num, P_phi_num=P_phi_num, err_omega=err_w, err_attitude=err_q,
                H_N_drift=H_drift)


def _growth_rate():
    I1, I2, I3 = np.sort(I_B)
    i_int = int(np.argsort(I_B)[1])
    w = 2.0 * np.pi / SPIN_PERIOD
    sigma = w * np.sqrt((I2 - I1) * (I3 - I2) / (I1 * I3))
    # Perturbation 1e-15 ω, measured between σt = 10 and 20: the decaying mode biases the
    # log-amplitudes by O(e^{-20}) and the perturbation stays < 1e-6 ω (linear regime).
    w0 = np.full(3, 1e-15 * w)
    w0[i_int] = w
    t1, t2 = 10.0 / sigma, 20.0 / sigma
    sol = solve_ivp(lambda _, x: euler_rhs(x, I_B), (0.0, t2), w0, method="DOP853", rtol=RTOL, atol=1e-30,
                    dense_output=True)
    others = [k for k in range(3) if k != i_int]

    def amp(t):
        return np.hypot(*(sol.sol(t)[others] * np.sqrt(I_B[others])))

    measured = float(np.log(amp(t2) / amp(t1)) / (t2 - t1))
    return dict(sigma_analytic=float(sigma), sigma_measured=float(measured),
                rel_err=float(abs(measured / sigma - 1.0)))


def main(fast: bool = False, out: Path | None = None) -> dict:
    """Run the torque-free validation; return the summary dict (also written to ``out``)."""
    out = Path(out) if out is not None else Path(__file__).parent / "output"
    out.mkdir(parents=True, exist_ok=True)
    n_periods = 3 if fast else 50
    q0 = quat_normalise([0.8, 0.1, -0.4, 0.3])
    showcase = {"LAM": _state([0.15, 1.0, 0.2]), "SAM": _state([1.0, 0.15, 0.35])}
    summary = {"I_B_kg_m2": I_B.tolist(), "solver": f"DOP853 rtol={RTOL}, atol={ATOL}", "cases": {}}
    failures = []
    runs = {}
    for name, w0 in showcase.items():
        m = TorqueFreeMotion.from_state(w0, I_B)
        assert m.regime == name, f"showcase state {name} classified as {m.regime}"
        r = _measure(m, w0, q0, n_periods, 200 * n_periods + 1)
        runs[name] = (m, r)
        rec = dict(regime=m.regime, k2=m.k2, I_d=m.I_d, P_psi=m.P_psi, P_psi_measured=r["P_psi_num"],
                   P_phi=m.P_phi, P_phi_measured=r["P_phi_num"], max_rel_err_omega=r["err_omega"],
                   max_err_attitude_dcm=r["err_attitude"], H_N_rel_drift=r["H_N_drift"], n_periods=n_periods)
        summary["cases"][name] = rec
        for key, val, tol in [("omega", r["err_omega"], TOL_OMEGA), ("attitude", r["err_attitude"], TOL_ATT),
                              ("P_psi", abs(r["P_psi_num"] / m.P_psi - 1), TOL_PPSI),
                              ("P_phi", abs(r["P_phi_num"] / m.P_phi - 1), TOL_PPHI)]:
            if not val <= tol:
                failures.append(f"{name}: {key} error {val:.3g} > {tol:g}")

    # Periods across the I_d range at fixed H (analytic curve, numerical markers).
    H = float(np.linalg.norm(I_B * showcase["SAM"]))
    I1, I2, I3 = np.sort(I_B)
    x_curve = np.concatenate([np.linspace(I1, I2, 400)[1:-1], np.linspace(I2, I3, 400)[1:-1]])
    curve = [TorqueFreeMotion.from_invariants(H, x, I_B) for x in x_curve]
    x_pts = np.concatenate([I2 - (I2 - I1) * np.array([0.7, 0.05] if fast else [0.9, 0.6, 0.3, 0.05, 1e-4]),
                            I2 + (I3 - I2) * np.array([0.05, 0.7] if fast else [1e-4, 0.05, 0.3, 0.6, 0.9])])
    pts = []
    for x in x_pts:
        # Start away from a zero crossing of the intermediate-axis rate (sn u = 0 at t = 0).
        m = TorqueFreeMotion.from_invariants(H, x, I_B)
        w0 = m.omega_B(0.3 * m.P_psi)
        m = TorqueFreeMotion.from_state(w0, I_B)
        r = _measure(m, w0, q0, 3, 1201)
        pts.append((x, m.P_psi, r["P_psi_num"], m.P_phi, r["P_phi_num"]))
        for key, a, b, tol in [("P_psi", m.P_psi, r["P_psi_num"], TOL_PPSI), ("P_phi", m.P_phi, r["P_phi_num"], TOL_PPHI)]:
            if not abs(b / a - 1) <= tol:
                failures.append(f"I_d = {x:.6g}: {key} measured {b:.12g} vs analytic {a:.12g}")
    pts = np.array(pts)
    summary["period_scan"] = [dict(I_d=p[0], P_psi=p[1], P_psi_measured=p[2], P_phi=p[3], P_phi_measured=p[4])
                              for p in pts]
    summary["P_phi_separatrix_limit"] = 2 * np.pi * I2 / H

    g = _growth_rate()
    summary["intermediate_axis_growth"] = g
    if not g["rel_err"] <= TOL_SIGMA:
        failures.append(f"growth rate measured {g['sigma_measured']:.9g} vs {g['sigma_analytic']:.9g}")

    _plot_omega(runs, out / "omega_lam_sam.png")
    _plot_polhodes(runs, H, out / "polhodes.png")
    _plot_periods(x_curve, curve, pts, I2, H, out / "periods.png")
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    (out / "summary.md").write_text(_markdown(summary, failures))
    assert not failures, "torque-free validation failed: " + "; ".join(failures)
    return summary


def _plot_omega(runs, path):
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=False)
    for ax, (name, (m, r)) in zip(axes, runs.items()):
        for k, c in enumerate("rgb"):
            ax.plot(r["t"], r["w"][:, k] * 1e3, c, lw=2, alpha=0.35, label=f"ω{k + 1} DOP853" if k == 0 else None)
            ax.plot(r["t"], m.omega_B(r["t"])[:, k] * 1e3, c + "--", lw=1, label=f"ω{k + 1} elliptic" if k == 0 else None)
        ax.set_title(f"{name}: k² = {m.k2:.3f}, P_ψ = {m.P_psi:.1f} s, P_φ = {m.P_phi:.1f} s, "
                     f"max |Δω|/|ω| = {r['err_omega']:.1e}")
        ax.set_ylabel("ω_B [mrad/s]")
        ax.legend(loc="upper right", fontsize=7)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _plot_polhodes(runs, H, path):
    """Polhodes as paths of the unit vector H_B/H on the momentum sphere (two views)."""
    I1, I2, I3 = np.sort(I_B)
    order = np.argsort(I_B)
    fig, axes = plt.subplots(1, 2, figsize=(10, 5))
    for x in np.concatenate([np.linspace(I1, I2, 7)[1:-1], [I2], np.linspace(I2, I3, 7)[1:-1]]):
        for sgn in (1, -1):
            m = TorqueFreeMotion.from_invariants(H, x, I_B, sign=sgn)
            if np.isfinite(m.period_omega):
                t = np.linspace(0.0, m.period_omega, 300)
            else:
                t = np.linspace(-60.0, 60.0, 300) / m.omega_p
            h = (I_B * m.omega_B(t) / H)[:, order]
            col = "k" if x == I2 else ("tab:blue" if x < I2 else "tab:red")
            for ax, (a, b) in zip(axes, [(0, 1), (2, 1)]):
                front = h[:, 3 - a - b] >= 0
                ax.plot(np.where(front, h[:, a], np.nan), np.where(front, h[:, b], np.nan), color=col, lw=0.8)
    for name, (m, r) in runs.items():
        h = (I_B * r["w"] / m.H)[:, order]
        for ax, (a, b) in zip(axes, [(0, 1), (2, 1)]):
            front = h[:, 3 - a - b] >= 0
            ax.plot(h[front, a][::7], h[front, b][::7], "o", ms=3, mfc="none", label=f"{name} DOP853")
    labels = ["ĥ·e_min", "ĥ·e_int", "ĥ·e_max"]
    for ax, (a, b) in zip(axes, [(0, 1), (2, 1)]):
        ax.set_aspect("equal")
        ax.set_xlabel(labels[a])
        ax.set_ylabel(labels[b])
        ax.add_patch(plt.Circle((0, 0), 1.0, fill=False, color="0.7"))
    axes[0].set_title("viewed from +e_max (LAM blue, SAM red, separatrix black)")
    axes[1].set_title("viewed from +e_min")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _plot_periods(x_curve, curve, pts, I2, H, path):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.semilogy(x_curve / I2, [c.P_psi for c in curve], "b-", label="P_ψ = 4K/λ (analytic)")
    ax.semilogy(x_curve / I2, [c.P_phi for c in curve], "r-", label="P_φ = 2π/<φ̇> (analytic)")
    ax.semilogy(pts[:, 0] / I2, pts[:, 2], "bo", mfc="none", label="P_ψ measured (DOP853)")
    ax.semilogy(pts[:, 0] / I2, pts[:, 4], "rs", mfc="none", label="P_φ measured (DOP853)")
    ax.axvline(1.0, color="k", lw=0.8, ls=":")
    ax.axhline(2 * np.pi * I2 / H, color="r", lw=0.8, ls=":", label="2π I_int/H (separatrix limit of P_φ)")
    ax.set_xlabel("I_d / I_int   (LAM < 1 < SAM)")
    ax.set_ylabel("period [s]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _markdown(s, failures):
    lines = ["# torque_free — results", "", f"Body I_B = {s['I_B_kg_m2']} kg m², solver {s['solver']}.", "",
             "| case | k² | P_ψ analytic [s] | P_ψ measured | P_φ analytic [s] | P_φ measured | max Δω/|ω| | max ΔDCM | H_N drift |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, c in s["cases"].items():
        lines.append(f"| {name} | {c['k2']:.4f} | {c['P_psi']:.9f} | {c['P_psi_measured']:.9f} | {c['P_phi']:.9f} | "
                     f"{c['P_phi_measured']:.9f} | {c['max_rel_err_omega']:.1e} | {c['max_err_attitude_dcm']:.1e} | "
                     f"{c['H_N_rel_drift']:.1e} |")
    lines += ["", "Period scan (fixed H):", "",
              "| I_d [kg m²] | P_ψ analytic [s] | P_ψ rel. error | P_φ analytic [s] | P_φ rel. error |",
              "|---|---|---|---|---|"]
    for p in s["period_scan"]:
        lines.append(f"| {p['I_d']:.6f} | {p['P_psi']:.6f} | {abs(p['P_psi_measured'] / p['P_psi'] - 1):.1e} | "
                     f"{p['P_phi']:.6f} | {abs(p['P_phi_measured'] / p['P_phi'] - 1):.1e} |")
    g = s["intermediate_axis_growth"]
    lines += ["", f"Intermediate-axis growth rate: analytic {g['sigma_analytic']:.9e} 1/s, measured "
              f"{g['sigma_measured']:.9e} 1/s (relative error {g['rel_err']:.1e}).", "",
              "Result: " + ("PASS" if not failures else "FAIL: " + "; ".join(failures)), ""]
    return "\n".join(lines)


if __name__ == "__main__":
    main()

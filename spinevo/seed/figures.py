"""The seed paper's figure set, redrawn from our runs (matplotlib, Agg; no pyplot state).

Each function takes results from :mod:`spinevo.seed.pipeline` and writes one PNG; the file names
follow the paper's figure numbers (``fig06_displacement_asymmetric.png`` ...). Figures are built
on :class:`matplotlib.figure.Figure` directly, so nothing here opens a window or touches global
pyplot state.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

_AXES = "xyz"


def _save(fig, path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def displacement(run, path):
    """Figs 6/8: node-1 displacement components against time."""
    fig = Figure(figsize=(7, 6))
    for c in range(3):
        ax = fig.add_subplot(3, 1, c + 1)
        ax.plot(run.t, run.node1[:, c], lw=1)
        ax.set_ylabel(f"u_{_AXES[c]} [m]")
        ax.grid(alpha=0.3)
    ax.set_xlabel("t [s]")
    fig.suptitle(f"{run.model}: node 1 displacement, P = {run.period_s:g} s, linear FEM (eq. 3)")
    return _save(fig, path)


def displacement_3d(run, path):
    """Figs 7/9: node-1 displacement path in 3D."""
    fig = Figure(figsize=(6, 5))
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    d = run.node1
    ax.plot(d[:, 0], d[:, 1], d[:, 2], lw=1)
    ax.set_xlabel("u_x [m]")
    ax.set_ylabel("u_y [m]")
    ax.set_zlabel("u_z [m]")
    ax.set_title(f"{run.model}: node 1 path, P = {run.period_s:g} s")
    return _save(fig, path)


def fem_hysteresis(run, path):
    """Figs 11/12: total restoring force against total displacement (panel sums, eqs. 8-9)."""
    fig = Figure(figsize=(6, 4.5))
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(run.total_disp, run.total_force, lw=1)
    ax.set_xlabel(f"total displacement (panel, {_AXES[run.axis]}) [m]")
    ax.set_ylabel("total restoring force [N]")
    ax.set_title(f"{run.model}: FEM 'hysteresis', P = {run.period_s:g} s, a = {run.a:g}")
    ax.grid(alpha=0.3)
    return _save(fig, path)


def history(run, path):
    """Fig 14 (left): summed displacement and total restoring force against time."""
    fig = Figure(figsize=(7, 5))
    ax = fig.add_subplot(2, 1, 1)
    ax.plot(run.t, run.total_disp, lw=1)
    ax.set_ylabel("total displacement [m]")
    ax.grid(alpha=0.3)
    ax = fig.add_subplot(2, 1, 2)
    ax.plot(run.t, run.total_force, lw=1, label="total")
    ax.plot(run.t, run.elastic_force, lw=1, ls="--", label="elastic a K r")
    ax.plot(run.t, run.hysteretic_force, lw=1, ls=":", label="hysteretic (1-a) K g")
    ax.set_ylabel("restoring force [N]")
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.suptitle(f"{run.model}: P = {run.period_s:g} s, beta = {run.beta:g}")
    return _save(fig, path)


def fft(spectra, period_s, path, title="", paper_peaks_hz=()):
    """Figs 15/21/25: normalised FFT of the total restoring force, one curve per beta."""
    fig = Figure(figsize=(7, 4.5))
    ax = fig.add_subplot(1, 1, 1)
    for beta, spec in spectra.items():
        ax.plot(spec.freq, spec.normalised(), lw=1, label=f"beta = {beta:g}")
    ax.axvline(1.0 / period_s, color="k", ls=":", lw=1, label="spin frequency")
    for f in paper_peaks_hz:
        ax.axvline(f, color="r", ls="--", lw=0.8)
    if paper_peaks_hz:
        ax.plot([], [], "r--", lw=0.8, label="paper's peaks")
    ax.set_xlim(0, max(25.0 / period_s, 1.2 * max(paper_peaks_hz, default=0)))
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("normalised amplitude")
    ax.set_title(title or f"FFT of total restoring force, P = {period_s:g} s")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def fit(run, sinusoid_fit, path):
    """Figs 16/22/26: total restoring force (mean removed) and the fitted sinusoid sum."""
    fig = Figure(figsize=(7, 4))
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(run.t, run.total_force - np.mean(run.total_force), lw=1.5, label="total restoring force - mean")
    ax.plot(run.t, sinusoid_fit(run.t), lw=1, ls="--", label="fit: " + sinusoid_fit.describe())
    ax.set_xlabel("t [s]")
    ax.set_ylabel("force [N]")
    ax.set_title(f"{run.model}: fit, P = {run.period_s:g} s, beta = {run.beta:g}")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def k_system_history(run, k, path):
    """Fig 17: point-wise ratio of total force to total displacement, and our LSQ K_system."""
    F = run.total_force - np.mean(run.total_force)
    x = run.total_disp - np.mean(run.total_disp)
    ok = np.abs(x) > 0.2 * np.max(np.abs(x))  # the ratio is meaningless near the zeros of x
    fig = Figure(figsize=(7, 4))
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(run.t[ok], F[ok] / x[ok], ".", ms=2, label="sum F / sum x (|x| > 0.2 max)")
    ax.axhline(k, color="r", lw=1, label=f"K_system (LSQ) = {k:.4g} N/m")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("K_system [N/m]")
    ax.set_title(f"{run.model}: K_system, P = {run.period_s:g} s")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def bw_loops(sdofs, k, a, path, title=""):
    """Figs 18/23: SDOF Bouc-Wen loops for each beta; right panel: the loop opening F - k x."""
    fig = Figure(figsize=(10, 4.2))
    ax1 = fig.add_subplot(1, 2, 1)
    ax2 = fig.add_subplot(1, 2, 2)
    for beta, s in sdofs.items():
        last = slice(-(len(s.t) // len(s.energy_per_period)) - 1, None)
        ax1.plot(s.x[last], s.force[last], lw=1, label=f"beta = {beta:g}")
        ax2.plot(s.x[last], (1.0 - a) * k * (s.g[last] - s.x[last]), lw=1, label=f"beta = {beta:g}")
    ax1.set_xlabel("x [m]")
    ax1.set_ylabel("F = a k x + (1-a) k g [N]")
    ax2.set_xlabel("x [m]")
    ax2.set_ylabel("(1-a) k (g - x) [N]")
    ax2.set_title("hysteretic deviation (loop opening)")
    ax1.legend(fontsize=8)
    ax2.legend(fontsize=8)
    ax1.grid(alpha=0.3)
    ax2.grid(alpha=0.3)
    fig.suptitle(title)
    return _save(fig, path)


def loops_per_period(sdof, k, a, path, title=""):
    """Figs 19/24: the loop opening of each period, one curve per period."""
    fig = Figure(figsize=(6, 4.5))
    ax = fig.add_subplot(1, 1, 1)
    n = len(sdof.energy_per_period)
    spc = (len(sdof.t) - 1) // n
    for i in range(n):
        sl = slice(i * spc, (i + 1) * spc + 1)
        ax.plot(sdof.x[sl], (1.0 - a) * k * (sdof.g[sl] - sdof.x[sl]), lw=1, label=f"period {i + 1}")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("(1-a) k (g - x) [N]")
    ax.set_title(title or f"loops per period ({sdof.cycle_period:.4g} s)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def energy_per_period(sdof, path, title=""):
    """Fig 20: absorbed energy in each period."""
    fig = Figure(figsize=(6, 4))
    ax = fig.add_subplot(1, 1, 1)
    idx = np.arange(1, len(sdof.energy_per_period) + 1)
    ax.plot(idx, sdof.energy_per_period, "o-")
    ax.set_xlabel("period number")
    ax.set_ylabel("absorbed energy per period [J]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def energy_vs_spin(table, path, highlight_beta=None, title=""):
    """Figs 27/28: absorbed energy per cycle against spin rate, log-log (a power law is a line).

    ``table`` maps beta -> (periods_s, energies_J).
    """
    fig = Figure(figsize=(6.5, 4.5))
    ax = fig.add_subplot(1, 1, 1)
    for beta, (periods, energies) in table.items():
        w0 = 2 * np.pi / np.asarray(periods, float)
        lw = 2.5 if beta == highlight_beta else 1
        ax.loglog(w0, energies, "o-", lw=lw, label=f"beta = {beta:g}")
    ax.set_xlabel("spin rate omega_0 [rad/s]")
    ax.set_ylabel("absorbed energy per cycle [J]")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    return _save(fig, path)


# ------------------------------------------------ the SDOF stage from the paper's printed inputs
def printed_loops(runs, path, title=""):
    """Figs 18/23 from the printed inputs: steady F-x loops (last common period) for each beta.

    ``runs`` maps beta -> :class:`spinevo.seed.printed.PrintedSdofRun`.
    """
    fig = Figure(figsize=(10, 4.2))
    ax1 = fig.add_subplot(1, 2, 1)
    ax2 = fig.add_subplot(1, 2, 2)
    for beta, r in runs.items():
        w = slice(r.i_steady, None)
        ax1.plot(r.x[w], r.force[w], lw=1, label=f"beta = {beta:g}")
        ax2.plot(r.x[w], (1.0 - r.a) * r.k * (r.g[w] - r.x[w]), lw=1, label=f"beta = {beta:g}")
    ax1.set_xlabel("x [m]")
    ax1.set_ylabel("F = a k x + (1-a) k g [N]")
    ax2.set_xlabel("x [m]")
    ax2.set_ylabel("(1-a) k (g - x) [N]")
    ax2.set_title("hysteretic deviation (loop opening)")
    for ax in (ax1, ax2):
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    return _save(fig, path)


def printed_loops_per_period(run, path, title="", n_max=12):
    """Figs 19/24 from the printed inputs: the loops between successive maxima of x, from t = 0.

    Transient loops (before the steady window) are drawn thin; at most ``n_max`` loops.
    """
    fig = Figure(figsize=(6.5, 4.5))
    ax = fig.add_subplot(1, 1, 1)
    starts = run.loop_starts
    for i, (a0, a1) in enumerate(zip(starts[:n_max], starts[1:n_max + 1])):
        sl = slice(a0, a1 + 1)
        lw = 1.5 if a0 >= run.i_steady else 0.7
        ax.plot(run.x[sl], run.force[sl], lw=lw, label=f"loop {i + 1} ({run.t[a1] - run.t[a0]:.0f} s)")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("F [N]")
    ax.set_title(title or f"loops between maxima of x (median {run.loop_period:.4g} s)")
    ax.legend(fontsize=6, ncol=2)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def printed_energy_per_loop(run, path, title=""):
    """Fig 20 from the printed inputs: dissipated energy in each loop from t = 0 (and the steady value)."""
    fig = Figure(figsize=(6, 4))
    ax = fig.add_subplot(1, 1, 1)
    idx = np.arange(1, len(run.loop_energies) + 1)
    ax.plot(idx, run.loop_energies, "o-", ms=3, label="per loop (between maxima of x)")
    ax.axhline(run.energy_per_loop, color="r", lw=1, label=f"steady {run.energy_per_loop:.3g} J")
    ax.set_xlabel("loop number")
    ax.set_ylabel("dissipated energy per loop [J]")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def printed_energy_vs_spin(table, path, title=""):
    """Figs 27/28 from the printed inputs: energy against spin rate, one line per measure.

    ``table`` maps a label -> (periods_s, values_J).
    """
    fig = Figure(figsize=(6.5, 4.5))
    ax = fig.add_subplot(1, 1, 1)
    for label, (periods, values) in table.items():
        ax.semilogy(2 * np.pi / np.asarray(periods, float), values, "o-", label=label)
    ax.set_xlabel("spin rate omega_0 [rad/s] (an exponential in omega_0 is a line)")
    ax.set_ylabel("absorbed energy [J]")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    return _save(fig, path)

"""Standard PNG figures of a run, drawn from a Result dataset (matplotlib, Agg back end).

Each ``plot_*`` function takes the dataset of a :class:`spinevo.result.Result` and returns a
matplotlib Figure; :func:`write_standard_plots` writes all of them into a folder. Nothing here
recomputes dynamics: the figures show what the Result holds, except the reference polhodes
(the intersections of the unit momentum sphere with energy ellipsoids), which are analytic.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: the figures are files, never windows

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from spinevo.units import time_unit  # noqa: E402


def time_axis(t_s: np.ndarray) -> tuple[np.ndarray, str]:
    """Time values converted to :func:`time_unit` of their span, and the unit name."""
    t_s = np.asarray(t_s, dtype=float)
    span = float(np.nanmax(t_s) - np.nanmin(t_s)) if t_s.size else 0.0
    name, scale = time_unit(span)
    return t_s / scale, name


def _title(ds: xr.Dataset, what: str) -> str:
    name = ds.attrs.get("scenario_name", "")
    return f"{what} — {name}" if name else what


def plot_inertia_nutation(ds: xr.Dataset) -> plt.Figure:
    """I_d / I_max and E/E0 (left axis) and the nutation angle (right axis) against time."""
    t, unit = time_axis(ds["time"].values)
    I_max = float(np.max(ds["I_B"].values))
    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    ax.plot(t, ds["I_d"].values / I_max, color="tab:blue", label="I_d / I_max")
    ax.plot(t, ds["E_over_E0"].values, color="tab:cyan", ls="--", label="E / E0 = I_max / I_d")
    ax.set_xlabel(f"time [{unit}]")
    ax.set_ylabel("ratio [-]")
    ax2 = ax.twinx()
    ax2.plot(t, np.degrees(ds["nutation_angle"].values), color="tab:red", label="nutation angle")
    ax2.set_ylabel("nutation angle θ [deg]", color="tab:red")
    lines = ax.get_lines() + ax2.get_lines()
    ax.legend(lines, [ln.get_label() for ln in lines], loc="best")
    ax.set_title(_title(ds, "Dynamic inertia, energy ratio and nutation angle"))
    ax.grid(alpha=0.3)
    return fig


def plot_periods(ds: xr.Dataset) -> plt.Figure:
    """Torque-free periods P_ψ (body-frame ω) and P_φ (precession) against time."""
    t, unit = time_axis(ds["time"].values)
    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    p_omega = ds["period_omega"].values / 60.0
    p_prec = ds["period_precession"].values / 60.0
    ax.plot(t, p_omega, label="P_ψ: body-frame ω period")
    ax.plot(t, p_prec, label="P_φ: precession period about H")
    finite = np.concatenate([p_omega[np.isfinite(p_omega)], p_prec[np.isfinite(p_prec)]])
    if finite.size and np.all(finite > 0) and finite.max() / finite.min() > 30:
        ax.set_yscale("log")
    ax.set_xlabel(f"time [{unit}]")
    ax.set_ylabel("period [min]")
    ax.set_title(_title(ds, "Spin and precession periods"))
    ax.legend(loc="best")
    ax.grid(alpha=0.3)
    return fig


def plot_power(ds: xr.Dataset) -> plt.Figure:
    """Dissipated power P_d against time (log scale when positive over decades)."""
    t, unit = time_axis(ds["time"].values)
    P = ds["P_d"].values
    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    ax.plot(t, P, color="tab:purple")
    pos = P[P > 0]
    if pos.size > 1 and pos.max() / pos.min() > 100:
        ax.set_yscale("log")
    ax.set_xlabel(f"time [{unit}]")
    ax.set_ylabel("dissipated power P_d [W]")
    ax.set_title(_title(ds, "Dissipated power"))
    ax.grid(alpha=0.3)
    return fig


def reference_polhode(I_B: np.ndarray, I_d: float, n: int = 361) -> list[np.ndarray]:
    """Closed curves of h = H_B/|H| on the unit sphere for a dynamic inertia I_d.

    Parameters
    ----------
    I_B : (3,) principal inertias [kg m2].
    I_d : dynamic inertia strictly between min(I_B) and max(I_B), not equal to an inertia [kg m2].
    n : points per curve.

    Returns
    -------
    list of two (n, 3) arrays (the curve and its mirror image through the pole's plane).

    Notes
    -----
    |h| = 1 and Σ h_i²/I_i = 2T/H² = 1/I_d give Σ a_i h_i² = 0 with a_i = 1/I_i − 1/I_d. One a_p has
    the sign opposite to the other two (the pole axis p, around which the polhode circulates);
    with s the common scale, h_j = s cos φ/√|a_j|, h_k = s sin φ/√|a_k|, h_p = ±s/√|a_p|, and s
    fixed by |h| = 1.
    """
    I_B = np.asarray(I_B, dtype=float)
    a = 1.0 / I_B - 1.0 / I_d
    signs = np.sign(a)
    pole = int(np.argmax(signs != np.median(signs)))
    j, k = [i for i in range(3) if i != pole]
    phi = np.linspace(0.0, 2.0 * np.pi, n)
    base = np.zeros((n, 3))
    base[:, j] = np.cos(phi) / np.sqrt(abs(a[j]))
    base[:, k] = np.sin(phi) / np.sqrt(abs(a[k]))
    base[:, pole] = 1.0 / np.sqrt(abs(a[pole]))
    base /= np.linalg.norm(base, axis=1, keepdims=True)
    mirror = base.copy()
    mirror[:, pole] *= -1.0
    return [base, mirror]


def plot_polhode(ds: xr.Dataset, n_reference: int = 7) -> plt.Figure:
    """The trajectory of H_B/|H| on the unit momentum sphere with reference polhodes.

    The reference curves are intersections of the sphere with energy ellipsoids for dynamic
    inertias spread over (I_min, I_max); the separatrix (I_d = I_int) is drawn dashed.
    """
    I_B = ds["I_B"].values
    H_B = ds["omega_BN_B"].values * I_B
    h = H_B / np.linalg.norm(H_B, axis=1, keepdims=True)
    fig = plt.figure(figsize=(7, 7), constrained_layout=True)
    ax = fig.add_subplot(projection="3d")
    u, v = np.mgrid[0:2 * np.pi:40j, 0:np.pi:20j]
    ax.plot_wireframe(np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v),
                      color="0.85", linewidth=0.4)
    I_sorted = np.sort(I_B)
    eps = 1e-3 * (I_sorted[2] - I_sorted[0])
    levels = np.linspace(I_sorted[0] + eps, I_sorted[2] - eps, n_reference + 2)[1:-1]
    for I_d in levels:
        if abs(I_d - I_sorted[1]) < eps:
            continue
        for curve in reference_polhode(I_B, I_d):
            ax.plot(*curve.T, color="0.55", linewidth=0.7)
    for I_d in (I_sorted[1] - eps, I_sorted[1] + eps):
        for curve in reference_polhode(I_B, I_d):
            ax.plot(*curve.T, color="k", linewidth=0.8, ls="--")
    # Points, not a line: saves are often coarser than a rotation, and chords between them would
    # cut through the sphere; the colour shows the progression in time.
    t, unit = time_axis(ds["time"].values)
    pts = ax.scatter(*h.T, c=t, cmap="viridis", s=4, depthshade=False, label="H_B/|H| (run)")
    ax.scatter(*h[0], color="tab:red", s=40, marker="^", label="start")
    ax.scatter(*h[-1], color="k", s=40, marker="s", label="end")
    fig.colorbar(pts, ax=ax, shrink=0.6, pad=0.08, label=f"time [{unit}]")
    ax.set_xlabel("h_x [-]")
    ax.set_ylabel("h_y [-]")
    ax.set_zlabel("h_z [-]")
    ax.set_box_aspect((1, 1, 1))
    ax.legend(loc="upper left")
    ax.set_title(_title(ds, "Polhode on the unit momentum sphere"))
    return fig


def plot_energy_ledger(ds: xr.Dataset) -> plt.Figure:
    """Energy ledger: T(0) − T(t) and E_diss(t) (top) and their difference (bottom)."""
    t, unit = time_axis(ds["time"].values)
    T = ds["T"].values
    lost = T[0] - T
    E = ds["E_diss"].values
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, constrained_layout=True,
                                  gridspec_kw={"height_ratios": [2, 1]})
    ax.plot(t, lost, label="T(0) − T(t)")
    ax.plot(t, E, ls="--", label="E_diss(t)")
    ax.set_ylabel("energy [J]")
    ax.legend(loc="best")
    ax.grid(alpha=0.3)
    ax.set_title(_title(ds, "Energy ledger"))
    ax2.plot(t, lost - E, color="tab:red")
    ax2.set_ylabel("T(0) − T − E_diss [J]")
    ax2.set_xlabel(f"time [{unit}]")
    ax2.grid(alpha=0.3)
    return fig


#: file stem -> figure function, in the order they are written.
STANDARD_PLOTS = {
    "inertia_nutation": plot_inertia_nutation,
    "periods": plot_periods,
    "dissipated_power": plot_power,
    "polhode": plot_polhode,
    "energy_ledger": plot_energy_ledger,
}


def plot_light_curves(ds: xr.Dataset) -> plt.Figure:
    """Per light-curve window: apparent magnitude against time, and folded on its dynamical period.

    Observed samples (noise, gaps) as points, the noise-free model as a line; the fold period is
    the window's ``fold_period`` attribute (P_ψ for a tumbler, P_φ for principal-axis spin, see
    :func:`spinevo.observation.lightcurve.fold_period`).
    """
    from spinevo.observation.lightcurve import extract_light_curves
    from spinevo.observation.photometry import apparent_magnitude

    curves = extract_light_curves(ds)
    n = max(1, len(curves))
    fig, axes = plt.subplots(n, 2, figsize=(11, 3.2 * n), constrained_layout=True, squeeze=False)
    for row, c in zip(axes, curves):
        t = c["time"].values
        t0 = float(c.attrs.get("start", t[0]))
        tt, unit = time_axis(t - t0)
        model = apparent_magnitude(c["flux_model"].values)
        row[0].plot(tt, model, color="0.6", lw=0.8, label="model (noise-free, no gaps)")
        row[0].plot(tt, c["mag"].values, ".", ms=2, color="tab:blue", label="observed")
        row[0].invert_yaxis()
        epoch = c.attrs.get("window_epoch_utc") or f"t = {t0:.6g} s"
        row[0].set(xlabel=f"time since window start [{unit}]", ylabel="magnitude",
                   title=f"window {c.attrs.get('window', '?')}: {c.attrs.get('site_name', '')}, {epoch}")
        if not c["visible"].values.any():
            row[0].text(0.5, 0.5, "no visible sample: the site is in daylight or the satellite below\n"
                        "the elevation limit (gaps); the line is the model", transform=row[0].transAxes,
                        ha="center", va="center", fontsize=8, color="tab:red")
        row[0].legend(fontsize=7, loc="best")
        P = float(c.attrs.get("fold_period", np.nan))
        if np.isfinite(P) and P > 0:
            phase = np.mod((t - t0) / P, 1.0)
            row[1].plot(phase, c["mag"].values, ".", ms=2, color="tab:blue")
            row[1].plot(phase, model, ".", ms=1, color="0.6")
            row[1].invert_yaxis()
            row[1].set(xlabel=f"phase (folded on {c.attrs.get('fold_on', 'P')} = {P:.6g} s)", ylabel="magnitude",
                       title="phase-folded")
        for ax in row:
            ax.grid(alpha=0.3)
    if not curves:
        axes[0, 0].set_title("no light curves in this result")
    fig.suptitle(_title(ds, "Synthetic light curves"))
    return fig


def write_standard_plots(ds: xr.Dataset, out_dir, *, dpi: int = 110) -> list[Path]:
    """Write every figure of :data:`STANDARD_PLOTS` as ``out_dir/<name>.png`` (and
    ``light_curves.png`` when the dataset holds light curves); return the paths.

    A GOES-like run whose epoch and span overlap GOES-8's documented spin history also gets
    ``goes8_history.png`` (:func:`spinevo.view.history.plot_goes8_history`).
    """
    from spinevo.view.history import overlaps_timeline, plot_goes8_history

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    plots = dict(STANDARD_PLOTS)
    if "light_curves" in ds.attrs:
        plots["light_curves"] = plot_light_curves
    if overlaps_timeline(ds):
        plots["goes8_history"] = plot_goes8_history
    for name, fn in plots.items():
        fig = fn(ds)
        path = out_dir / f"{name}.png"
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        paths.append(path)
    return paths

"""The stacked sweep dataset and its summary plots.

``sweep.nc`` holds, over the sweep dimensions (the swept keys for a product grid, ``case`` for a
zipped one, with the swept values as coordinates):

- the headline numbers of each case's run (:func:`spinevo.run.summary.run_summary`):
  ``t_relax`` (first time I_d ≥ 0.99 I_max) [s], final ``I_d_ratio``, ``spin_period`` [s],
  ``omega_norm`` [rad/s], ``nutation_deg``, ``H_N_rel_error``, ``ledger_rel_error``;
- ``case_status`` ("finished", "failed" or "pending"), ``run_status`` (the run's own status,
  e.g. "ok") and ``digest`` (where the case's folder is);
- when every finished case saved on the same time grid: ``I_d_ratio_t`` and ``omega_norm_t``
  over (dims..., ``time``).

Values of a case that did not finish are NaN. Nothing in it depends on wall time or on the order
in which cases finished, so an interrupted and resumed sweep stacks to the same dataset as an
uninterrupted one.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from spinevo.sweep.grid import SweepGrid

__all__ = ["stack_sweep", "sweep_plots", "SUMMARY_VARIABLES"]

SUMMARY_VARIABLES = {
    "t_relax": ("s", "first time I_d >= 0.99 I_max (NaN if never)"),
    "I_d_ratio": ("1", "final I_d / I_max"),
    "spin_period": ("s", "final spin period 2 pi / |omega|"),
    "omega_norm": ("rad/s", "final |omega|"),
    "nutation_deg": ("deg", "final nutation angle"),
    "H_N_rel_error": ("1", "max |H_N(t) - H_N(0)| / |H_N(0)|"),
    "ledger_rel_error": ("1", "max |T(0) - T(t) - E_diss(t)| / T(0)"),
}


def _coords(grid: SweepGrid) -> dict:
    if grid.combine == "zip":
        coords = {"case": np.arange(len(grid.cases))}
        coords.update({k: ("case", np.asarray(grid.values[k])) for k in grid.keys})
        return coords
    return {k: np.asarray(grid.values[k]) for k in grid.keys}


#: the variables of a case's result.nc the time series are made of
_SERIES_VARIABLES = ("time", "I_d", "I_B", "omega_BN_B")


def _case_series(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(time, I_d / I_max, |omega|) of one case's ``result.nc``.

    Read from its HDF5 datasets (a netCDF-4 variable is one; these four are plain floats, stored
    unpacked): ~1 ms a case, where :meth:`spinevo.result.Result.load` decodes every variable of the
    file (~50-100 ms; the stacking of 8 bench-sized cases took 1.6 s after the last case had
    finished). A file that is not HDF5 (netCDF-3) goes through ``Result.load``."""
    import h5py

    from spinevo.result import Result

    try:
        with h5py.File(path, "r") as h:
            t, I_d, I_B, w = (h[name][...] for name in _SERIES_VARIABLES)
    except (OSError, KeyError):
        ds = Result.load(path).dataset
        t, I_d, I_B, w = (ds[name].values for name in _SERIES_VARIABLES)
    return t, I_d / float(np.max(I_B)), np.linalg.norm(w, axis=1)


def _series(grid: SweepGrid, out_dir: Path, finished: dict):
    """(time, {name: array over dims + time}) when all finished cases share a time grid, else None."""
    from spinevo.sweep.engine import case_folder

    if not finished:
        return None
    loaded = {n: _case_series(case_folder(out_dir, c) / "result.nc") for n, c in finished.items()}
    times = [v[0] for v in loaded.values()]
    t = times[0]
    if any(x.shape != t.shape or not np.array_equal(x, t) for x in times):
        return None
    out = {name: np.full(grid.shape + t.shape, np.nan) for name in ("I_d_ratio_t", "omega_norm_t")}
    for n, (_, idr, wn) in loaded.items():
        idx = grid.cases[n].index
        out["I_d_ratio_t"][idx] = idr
        out["omega_norm_t"][idx] = wn
    return t, out


def stack_sweep(grid: SweepGrid, out_dir) -> xr.Dataset:
    """Stack the cases' records into one dataset and write ``out_dir/sweep.nc``."""
    from spinevo.result import write_netcdf
    from spinevo.sweep.engine import read_case

    out_dir = Path(out_dir)
    shape = grid.shape
    data = {name: np.full(shape, np.nan) for name in SUMMARY_VARIABLES}
    case_status = np.full(shape, "pending", dtype=object)
    run_status = np.full(shape, "", dtype=object)
    digest = np.full(shape, "", dtype=object)
    finished = {}
    for c in grid.cases:
        digest[c.index] = c.digest
        rec = read_case(out_dir, c)
        if rec is None:
            continue
        case_status[c.index] = rec["status"]
        run_status[c.index] = rec.get("run_status", "")
        if rec["status"] == "finished":
            finished[c.number] = c
            for name in SUMMARY_VARIABLES:
                data[name][c.index] = float(rec["summary"].get(name, np.nan))
    dims = grid.dims
    ds = xr.Dataset(coords=_coords(grid))
    for name, (units, long_name) in SUMMARY_VARIABLES.items():
        ds[name] = xr.Variable(dims, data[name], {"units": units, "long_name": long_name})
    ds["case_status"] = xr.Variable(dims, case_status.astype(str))
    ds["run_status"] = xr.Variable(dims, run_status.astype(str))
    ds["digest"] = xr.Variable(dims, digest.astype(str), {"long_name": "case scenario digest (folder cases/<first 16>)"})
    series = _series(grid, out_dir, finished)
    if series is not None:
        t, arrays = series
        ds = ds.assign_coords(time=("time", t, {"units": "s"}))
        ds["I_d_ratio_t"] = xr.Variable(dims + ("time",), arrays["I_d_ratio_t"], {"units": "1"})
        ds["omega_norm_t"] = xr.Variable(dims + ("time",), arrays["omega_norm_t"], {"units": "rad/s"})
    ds.attrs.update(base_digest=grid.base.digest, combine=grid.combine, swept_keys=" ".join(grid.keys),
                    n_cases=len(grid.cases), n_finished=len(finished))
    write_netcdf(ds, out_dir / "sweep.nc")
    return ds


def _log_spaced(v: np.ndarray) -> bool:
    v = np.asarray(v, dtype=float)
    if v.size < 3 or np.any(v <= 0):
        return False
    r = v[1:] / v[:-1]
    return bool(np.allclose(r, r[0], rtol=1e-6) and abs(r[0] - 1.0) > 1e-6)


def _panel(ax, fig, ds, name, dims, held, scale, label, fmt):
    """One map (two swept keys) or line (one) of variable ``name``; NaN cells grey and labelled."""
    sub = ds[name].isel(held) if held else ds[name]
    if len(dims) >= 2:
        # one equal cell per swept value (the values label the ticks): right for any spacing
        xv, yv = ds[dims[0]].values, ds[dims[1]].values
        x, y = np.arange(xv.size), np.arange(yv.size)
        z = sub.transpose(dims[1], dims[0]).values / scale
        ax.set_facecolor("0.85")  # NaN cells (never reached / not finished) show the background
        finite = z[np.isfinite(z)]
        norm = None
        if finite.size and finite.min() > 0 and finite.max() / finite.min() > 30:
            from matplotlib.colors import LogNorm

            norm = LogNorm(finite.min(), finite.max())  # decades of relaxation time: a log colour scale
        m = ax.pcolormesh(x, y, np.ma.masked_invalid(z), shading="nearest", cmap="viridis", norm=norm)
        fig.colorbar(m, ax=ax, label=label)
        if z.size <= 64:
            for (iy, ix), v in np.ndenumerate(z):
                if np.isfinite(v):  # white on dark cells, black on light ones (the cell colour's luma)
                    r, g, b, _ = m.cmap(m.norm(v))
                    color = "w" if 0.299 * r + 0.587 * g + 0.114 * b < 0.5 else "k"
                else:
                    color = "0.3"
                ax.text(x[ix], y[iy], format(v, fmt) if np.isfinite(v) else "-", ha="center", va="center",
                        fontsize=9, color=color)
        ax.set_xticks(x, [f"{v:.4g}" for v in xv])
        ax.set_yticks(y, [f"{v:.4g}" for v in yv])
        ax.set_xlabel(dims[0])
        ax.set_ylabel(dims[1])
    else:
        x = ds[dims[0]].values
        ax.plot(x, sub.values / scale, "o-")
        ax.set_xlabel(dims[0] if dims[0] != "case" else "case (" + ds.attrs.get("swept_keys", "") + ")")
        ax.set_ylabel(label)
        if _log_spaced(x):
            ax.set_xscale("log")
        ax.grid(True, alpha=0.3)


def sweep_plots(ds: xr.Dataset, folder) -> list[Path]:
    """``t_relax.png``: the time to 0.99 I_max (left; "-": not reached within the horizon or the case
    did not finish) and the final I_d/I_max (right), as maps over the first two swept keys, lines
    over the one swept key, or over the case number (zip). Other swept keys are held at their first
    value (said in the title). Returns the files written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    dims = list(ds["t_relax"].dims)
    held = {d: 0 for d in dims[2:]}
    t = ds["t_relax"].values
    scale, unit = (86400.0 * 365.25, "yr") if np.nanmax(np.append(t, 0.0)) > 3 * 86400 * 365.25 else \
        (86400.0, "d") if np.nanmax(np.append(t, 0.0)) > 3 * 86400 else (3600.0, "h")
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12.0, 4.8))
    _panel(a1, fig, ds, "t_relax", dims, held, scale, f"t(0.99 I_max) [{unit}]", ".3g")
    _panel(a2, fig, ds, "I_d_ratio", dims, held, 1.0, "final I_d / I_max", ".4f")
    a1.set_title("time to 0.99 I_max (-: not reached)")
    a2.set_title("final I_d / I_max")
    n_ok = int((ds["case_status"].values == "finished").sum())
    title = f"sweep: {n_ok} of {ds['case_status'].size} cases finished"
    if held:
        title += "; held at " + ", ".join(f"{d} = {ds[d].values[0]:.4g}" for d in held)
    fig.suptitle(title)
    fig.tight_layout()
    path = folder / "t_relax.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]

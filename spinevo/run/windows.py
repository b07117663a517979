"""Flexible windows: zoom into a long-horizon run with the Exudyn flexible model.

A scenario's ``[[flexible_window]]`` entries (start, duration) ask the runner to take the
long-horizon state at ``start`` and integrate the free-floating flexible satellite
(:func:`spinevo.flexible.run_flexible`) from it for ``duration``. A window is a diagnostic
zoom: it reports the deformation, hinge angles and hysteretic dissipation at that epoch and
checks the flexible model's invariants there, but the long-horizon run continues from its own,
unchanged state (the dissipation the long run feels is its law, tabulated from the same model).

State mapping. Both models use the principal frame B of the undeformed satellite: the
long-horizon ``omega_BN_B`` and ``q_BN`` are handed over unchanged, which requires the
long-horizon inertias ``I_B`` to be the structure's own principal moments (checked: a scenario
with an ``inertia`` override that differs is refused). The flexible run starts on the
quasi-static steady response of the appendages at that body rate
(:func:`spinevo.appendage.quasistatic.quasi_static_initial`), so it begins without a release transient;
its H_N then differs from ``dcm_NB I_B omega`` by the small momentum of the deformation.

A window's result is a small xarray Dataset (see :func:`window_dataset`) on its own ``time``
coordinate (s since the scenario epoch). :func:`embed_windows` stores windows inside a run's
dataset under prefixed names (``window_<k>_...``), so ``result.nc`` carries them through
:class:`spinevo.result.Result` save/load unchanged, and :func:`extract_windows` reads them back.

References
----------
.. [1] J. Gerstmayr, "Exudyn — a C++-based Python package for flexible multibody systems",
   Multibody System Dynamics 60, 2024.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import xarray as xr

from spinevo.errors import SpinevoError, check

__all__ = ["WindowRun", "run_window", "window_dataset", "window_summary", "embed_windows", "load_window",
           "extract_windows", "check_window_inertia", "window_settings", "DISPLAY_FRACTION",
           "INERTIA_RTOL"]

#: Default exaggeration: the largest displayed deflection is this fraction of the appendage size.
DISPLAY_FRACTION = 0.1

#: Relative mismatch allowed between the scenario's I_B and the structure's principal moments
#: (the structure's moments are recomputed from the same beam model: round-off only).
INERTIA_RTOL = 1e-9

_PREFIX = "window_{k}_"


@dataclass(frozen=True, eq=False)
class WindowRun:
    """One window: its dataset and the flexible run behind it (not stored)."""

    dataset: xr.Dataset
    run: object

    @property
    def status(self) -> str:
        return str(self.dataset.attrs["status"])


def check_window_inertia(structure, I_B) -> np.ndarray:
    """The structure's principal moments (3,), ascending [kg m^2]; SpinevoError if I_B differs.

    A window hands ``omega_BN_B`` over unchanged, so both models must share the same principal
    frame and moments.
    """
    I_s = np.asarray(structure.principal_inertia()[0], dtype=float)
    I_B = np.asarray(I_B, dtype=float).reshape(3)
    if not np.allclose(np.sort(I_B), I_s, rtol=INERTIA_RTOL, atol=0.0):
        raise SpinevoError(
            f"flexible windows need the long-horizon inertias to be the structure's own principal "
            f"moments {np.round(I_s, 8).tolist()} kg m^2, but the scenario uses I_B = "
            f"{np.round(I_B, 8).tolist()} kg m^2 (a satellite.inertia override?); remove "
            "satellite.inertia or the [[flexible_window]] entries")
    return I_s


def window_settings(reduced, omega_B, base=None):
    """Flexible settings of a window of the reduced satellite ``reduced``: the base (default GA)
    with dt resolving body rate and panels.

    Notes
    -----
    dt = min(base dt, P_ω/2000, 2π/(40 ω_1)), with P_ω the body-rate period of the torque-free
    motion and ω_1 the lowest appendage frequency on its hinge: 2000 steps per body-rate cycle
    as in :func:`spinevo.flexible.dissipated_power`, and 40 per appendage period.
    """
    from dataclasses import replace

    from spinevo.appendage.quasistatic import body_rate_period
    from spinevo.flexible import FlexibleSettings

    base = FlexibleSettings() if base is None else base
    dt = min(base.dt, body_rate_period(reduced.structure, omega_B) / 2000.0)
    w1 = reduced.first_appendage_frequency
    if np.isfinite(w1) and w1 > 0:
        dt = min(dt, 2.0 * np.pi / (40.0 * w1))
    return replace(base, dt=float(dt))


def run_window(structure, omega_BN_B, q_BN, I_B, t_start: float, duration: float, *, index: int = 0,
               n_save: int = 200, settings=None, H_N_long=None,
               display_fraction: float = DISPLAY_FRACTION) -> WindowRun:
    """Run the flexible model from a long-horizon state for one window.

    Parameters
    ----------
    structure : SatelliteStructure
    omega_BN_B : (3,) array [rad/s]
        Long-horizon body rate at the window start, principal frame B.
    q_BN : (4,) array
        Long-horizon attitude at the window start (scalar-first, N → B).
    I_B : (3,) array [kg m^2]
        Inertias of the long-horizon run (must be the structure's, see
        :func:`check_window_inertia`).
    t_start, duration : float [s]
        Window start (since the epoch) and length.
    index : int
        Window number (names and attributes).
    n_save : int
        Saved samples of the window (about; the flexible run rounds to whole steps).
    settings : FlexibleSettings, optional
        Base settings (see :func:`window_settings`).
    H_N_long : (3,) array, optional
        Long-horizon H_N at the start [N m s] (recorded for the comparison; default I_B ω in N).
    display_fraction : float
        Exaggeration for display: the largest deflection is shown as this fraction of the
        largest appendage size (the factor is the ``display_deformation_scale`` attribute).

    Returns
    -------
    WindowRun

    Notes
    -----
    The structure is reduced here, once per window (:func:`spinevo.appendage.model.reduce_satellite`),
    and the reduced satellite is passed to the settings, the start state and the run.
    """
    from spinevo.appendage.model import reduce_satellite
    from spinevo.appendage.quasistatic import quasi_static_initial
    from spinevo.flexible import run_flexible
    from spinevo.rotations import quat_to_dcm

    check(np.isfinite(duration) and duration > 0, "flexible_window.duration", duration, "a time > 0 s")
    check(int(n_save) >= 2, "n_save", n_save, "an integer >= 2")
    check(np.isfinite(display_fraction) and display_fraction > 0, "display_fraction",
          display_fraction, "a fraction > 0")
    I_s = check_window_inertia(structure, I_B)
    omega = np.asarray(omega_BN_B, dtype=float).reshape(3)
    q = np.asarray(q_BN, dtype=float).reshape(4)
    reduced = reduce_satellite(structure)
    st = window_settings(reduced, omega, settings)
    initial = quasi_static_initial(reduced, omega)
    run = run_flexible(reduced, omega, q, float(duration), st, save_every=float(duration) / int(n_save),
                       initial=initial)
    if H_N_long is None:
        H_N_long = quat_to_dcm(q).T @ (I_s * omega)
    ds = window_dataset(run, reduced, t_start=float(t_start), index=int(index),
                        omega_long=omega, q_long=q, H_N_long=np.asarray(H_N_long, dtype=float),
                        I_B=I_s, display_fraction=display_fraction)
    return WindowRun(ds, run)


def _deformed_nodes(reduced, run) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Rest (n_nodes, 3) and deformed (n_t, n_nodes, 3) node positions in B [m], elements, owner.

    Notes
    -----
    Node displacements in S are the translational rows of Φ q (Craig–Bampton basis, linearised
    hinge rotation); p_B = dcm_BS (p_S − c) with c the undeformed system centre of mass, the
    transform of :func:`spinevo.result.display_geometry`.
    """
    structure = reduced.structure
    _, dcm_BS = structure.principal_inertia()
    c = np.asarray(structure.center_of_mass(), dtype=float)
    rest, moved, elems, owner = [], [], [], []
    offset = 0
    for k, (app, am, q_k) in enumerate(zip(structure.appendages, reduced.appendages, run.modal)):
        nodes = np.asarray(app.frame.nodes, dtype=float)
        n = nodes.shape[0]
        disp = (np.asarray(q_k, dtype=float) @ am.basis.Phi.T).reshape(-1, n, 6)[:, :, :3]
        rest.append((nodes - c) @ dcm_BS.T)
        moved.append((nodes[None] + disp - c) @ dcm_BS.T)
        elems.append(np.asarray(app.frame.elements, dtype=np.int32) + offset)
        owner.append(np.full(n, k, dtype=np.int32))
        offset += n
    return (np.concatenate(rest), np.concatenate(moved, axis=1), np.concatenate(elems),
            np.concatenate(owner))


def window_dataset(run, reduced, *, t_start: float, index: int, omega_long, q_long,
                   H_N_long, I_B, display_fraction: float = DISPLAY_FRACTION) -> xr.Dataset:
    """Dataset of a flexible run as a window (times shifted to ``t_start`` since the epoch).

    Variables: ``omega_BN_B`` (time, axis), ``q_BN`` (time, quat), ``H_N`` (time, axis),
    ``energy``, ``E_diss``, ``E_visc``, ``ledger``, ``I_d`` (time), ``hinge_angle``
    (time, hinge), ``node_B`` (time, node, axis) deformed and ``node_rest_B`` (node, axis)
    undeformed node positions, ``elements`` (element, end) node indices, ``node_appendage``
    (node). Attributes: window index, start, duration, status, message, invariant drifts and
    their tolerances, solver, dt, the long-horizon state handed over, and
    ``display_deformation_scale``.
    """
    rest, moved, elems, owner = _deformed_nodes(reduced, run)
    defl = float(np.max(np.linalg.norm(moved - rest[None], axis=2))) if moved.size else 0.0
    size = max((float(np.ptp(rest[owner == k], axis=0).max()) for k in np.unique(owner)), default=1.0)
    scale = display_fraction * size / defl if defl > 0 else 1.0
    st = run.settings

    def var(dims, data, units, long_name):
        return dims, np.asarray(data, dtype=float), {"units": units, "long_name": long_name}

    tv, vec = ("time",), ("time", "axis")
    data_vars = {
        "omega_BN_B": var(vec, run.omega_B, "rad s-1", "bus angular velocity, principal axes B"),
        "q_BN": (("time", "quat"), np.asarray(run.q_BN, dtype=float),
                 {"units": "1", "long_name": "bus attitude quaternion (scalar-first, N into B)"}),
        "H_N": var(vec, run.H_N, "N m s", "total angular momentum about the CoM, inertial axes"),
        "energy": var(tv, run.energy, "J", "total mechanical energy"),
        "E_diss": var(tv, run.E_diss, "J", "hysteretic energy dissipated since the window start"),
        "E_visc": var(tv, run.E_visc, "J", "viscous joint energy dissipated since the window start"),
        "ledger": var(tv, run.ledger, "J", "E(0) - E(t) - E_diss(t) - E_visc(t)"),
        "I_d": var(tv, run.dynamic_inertia, "kg m2", "dynamic inertia |H|^2 / (2 T)"),
        "hinge_angle": var(("time", "hinge"), np.asarray(run.hinge_angles).reshape(len(run.t), -1),
                           "rad", "hinge angles"),
        "node_B": var(("time", "node", "axis"), moved, "m", "deformed appendage node positions, body axes"),
        "node_rest_B": var(("node", "axis"), rest, "m", "undeformed appendage node positions, body axes"),
        "elements": (("element", "end"), elems, {"long_name": "beam elements (node indices)"}),
        "node_appendage": (("node",), owner, {"long_name": "appendage index of each node"}),
    }
    coords = {"time": ("time", t_start + np.asarray(run.t, dtype=float),
                       {"units": "s", "long_name": "time since the scenario epoch"}),
              "axis": ("axis", np.array(["x", "y", "z"])),
              "quat": ("quat", np.array(["w", "x", "y", "z"]))}
    ds = xr.Dataset(data_vars, coords)
    ds.attrs = {
        "title": "spinevo flexible window", "window": int(index), "start": float(t_start),
        "duration": float(run.t[-1]), "status": str(run.status), "message": str(run.message),
        "momentum_drift": run.momentum_drift(), "ledger_drift": run.ledger_drift(),
        "momentum_tolerance": float(st.momentum_tolerance), "ledger_tolerance": float(st.ledger_tolerance),
        "solver": str(st.solver), "dt": float(st.dt), "steps": int(run.steps),
        "omega_BN_B_long": np.asarray(omega_long, dtype=float), "q_BN_long": np.asarray(q_long, dtype=float),
        "H_N_long": np.asarray(H_N_long, dtype=float), "I_B": np.asarray(I_B, dtype=float),
        "max_deflection": defl, "display_deformation_scale": float(scale),
        "display_fraction": float(display_fraction),
    }
    return ds


def _plain(value):
    """A JSON value of an attribute (numpy arrays and scalars as lists and Python numbers)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def window_summary(ds: xr.Dataset) -> dict:
    """Headline numbers of a window dataset (JSON-able)."""
    a = ds.attrs
    E0 = float(ds["energy"].values[0])
    return {"window": int(a["window"]), "start": float(a["start"]), "duration": float(a["duration"]),
            "status": str(a["status"]), "momentum_drift": float(a["momentum_drift"]),
            "ledger_drift": float(a["ledger_drift"]), "E_diss": float(ds["E_diss"].values[-1]),
            "E_diss_over_E0": float(ds["E_diss"].values[-1]) / E0 if E0 else float("nan"),
            "max_hinge_angle": float(np.max(np.abs(ds["hinge_angle"].values))) if ds.sizes.get("hinge") else 0.0,
            "max_deflection": float(a["max_deflection"]),
            "display_deformation_scale": float(a["display_deformation_scale"])}


def embed_windows(ds: xr.Dataset, windows) -> xr.Dataset:
    """``ds`` with every window dataset added under ``window_<k>_`` names (dims too).

    The attribute ``flexible_windows`` holds a JSON list of :func:`window_summary` dicts; each
    window's own attributes are kept on its ``window_<k>_H_N`` variable as ``window_attrs`` (JSON).
    """
    out = ds.copy()
    summaries = []
    for w in windows:
        k = int(w.attrs["window"])
        p = _PREFIX.format(k=k)
        names = {name: p + name for name in [*w.data_vars, *w.coords, *w.dims]}
        renamed = w.rename(names)
        renamed[p + "H_N"].attrs["window_attrs"] = json.dumps({key: _plain(v) for key, v in w.attrs.items()})
        renamed.attrs = {}
        out = out.merge(renamed, compat="override", combine_attrs="override")
        out.attrs = dict(ds.attrs)
        summaries.append(window_summary(w))
    out.attrs["flexible_windows"] = json.dumps(summaries)
    return out


def extract_windows(ds: xr.Dataset) -> list[xr.Dataset]:
    """The window datasets embedded by :func:`embed_windows` (empty list when there are none)."""
    if "flexible_windows" not in ds.attrs:
        return []
    out = []
    for s in json.loads(ds.attrs["flexible_windows"]):
        p = _PREFIX.format(k=int(s["window"]))
        names = [n for n in [*ds.data_vars, *ds.coords] if str(n).startswith(p)]
        sub = ds[names]
        sub = sub.drop_vars([n for n in sub.coords if not str(n).startswith(p)])
        sub = sub.rename({n: str(n)[len(p):] for n in [*sub.data_vars, *sub.coords, *sub.dims]})
        attrs = json.loads(sub["H_N"].attrs.pop("window_attrs"))
        sub.attrs = {k: (np.asarray(v) if isinstance(v, list) else v) for k, v in attrs.items()}
        out.append(sub)
    return out


def load_window(path) -> xr.Dataset:
    """Read a ``windows/window_<k>.nc`` file written by the runner."""
    from pathlib import Path

    path = Path(path)
    if not path.is_file():
        raise SpinevoError(f"window file {path} does not exist")
    with xr.open_dataset(path, engine="h5netcdf") as handle:
        return handle.load()

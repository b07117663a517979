"""The outcome of a run: an xarray Dataset of time series, a status, a message and provenance.

A :class:`Result` is the only thing downstream layers (plots, streaming, observation, sweeps) read.
It is built from an integrator :class:`~spinevo.evolve.Trajectory` by :meth:`Result.from_trajectory`,
which derives every reported quantity (kinetic energy, dynamic inertia, nutation angle, regime,
torque-free periods) from the integrated state with the public functions of :mod:`spinevo.rigid.euler`
and :mod:`spinevo.rigid.torquefree`, so the file and the library can never disagree.

Reproducibility: everything that depends only on the scenario and the code (the digest, package
versions, solver settings, step counts) is written into the netCDF file; everything that changes
from one re-run to the next (``created_utc``, wall-clock time, host) is kept in
``Result.provenance`` and saved in a JSON side file ``<stem>.run.json``. Two runs of the same
scenario with the same code therefore write byte-identical ``.nc`` files.

Incremental writing: long runs are written as one small netCDF file per chunk (see
:mod:`spinevo.run.runner`), each written to a temporary name and atomically renamed, and stacked with
:func:`stack` at the end. Appending to one HDF5 file was rejected because a crash in the middle of
an append can corrupt the whole file, whereas a crash between per-chunk files leaves every
completed chunk readable (:func:`load_chunks`).
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass, field
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np
import xarray as xr

from spinevo.errors import SpinevoError
from spinevo.files import atomic_write, atomic_write_text

#: Integer codes of the rotation regime stored in the ``regime`` variable (CF flag convention).
REGIME_CODES = {"principal": 0, "LAM": 1, "SAM": 2, "separatrix": 3}

#: Provenance keys that differ between otherwise identical re-runs; never written into the ``.nc``.
VOLATILE_KEYS = ("created_utc", "wall_s", "integrator_wall_s", "host", "resumed_at_chunk")

_ENGINE = "h5netcdf"
#: the engine of the run's chunk files: netCDF-3 (64-bit offset) through scipy. A chunk of ~300 rows
#: is written ~10x faster than through HDF5 (h5netcdf: ~5 ms of dimension-scale bookkeeping per
#: variable), which was 80 % of a 10-s run's wall time and, run two at a time, its contention.
_CHUNK_ENGINE = "scipy"


def _engine_of(path: Path) -> str:
    """The xarray engine of a netCDF file from its magic number (netCDF-3 ``CDF``, else HDF5)."""
    with open(path, "rb") as fh:
        return _CHUNK_ENGINE if fh.read(3) == b"CDF" else _ENGINE


def package_versions() -> dict:
    """Versions of spinevo and the numerical packages a result depends on (no heavy imports)."""
    return dict(_package_versions())


@functools.cache
def _package_versions() -> dict:
    """Looked up once per process (each lookup scans the installed distributions)."""
    out = {}
    for name in ("spinevo", "numpy", "scipy", "exudyn", "numba", "xarray"):
        try:
            out[f"{name}_version"] = version(name)
        except PackageNotFoundError:
            out[f"{name}_version"] = "not installed"
    return out


def _jsonable(obj):
    """Plain JSON value of settings objects (dataclasses, numpy scalars/arrays, tuples)."""
    from dataclasses import asdict, is_dataclass

    if is_dataclass(obj) and not isinstance(obj, type):
        return _jsonable(asdict(obj))
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, (str, int, float, bool)) or obj is None:
        return obj
    return repr(obj)


def _periods(omega_BN_B: np.ndarray, I_B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Torque-free periods P_omega (body-frame ω period) and P_precession at each sample [s]."""
    from spinevo.rigid.torquefree import periods

    n = omega_BN_B.shape[0]
    p_omega = np.full(n, np.nan)
    p_prec = np.full(n, np.nan)
    # ω = 0 has no period: NaN marks "undefined", not an error
    moving = np.all(np.isfinite(omega_BN_B), axis=1) & np.any(omega_BN_B != 0.0, axis=1)
    if np.any(moving):
        p_omega[moving], p_prec[moving] = periods(omega_BN_B[moving], I_B)
    return p_omega, p_prec


def derived_dataset(t, omega_BN_B, q_BN, P_d, E_diss, H_N, I_B) -> xr.Dataset:
    """Dataset of the integrated state and every quantity derived from it.

    Parameters
    ----------
    t : (N,) array, s since the scenario epoch.
    omega_BN_B : (N, 3) array, rad s-1, body rate in body principal axes.
    q_BN : (N, 4) array, scalar-first quaternion mapping N components into B.
    P_d : (N,) array, W, dissipated power.
    E_diss : (N,) array, J, cumulated dissipated energy since t = 0.
    H_N : (N, 3) array, N m s, angular momentum in inertial axes.
    I_B : (3,) array, kg m2, principal inertias.

    Notes
    -----
    T = ½ ωᵀ I ω, I_d = |H|²/(2T), E/E0 = I_max/I_d (≥ 1, 1 at major-axis spin), nutation angle
    θ between H and the major axis; regime codes follow :data:`REGIME_CODES`.
    """
    from spinevo.rigid.euler import dynamic_inertia, energy_ratio, kinetic_energy, nutation_angle, regime

    t = np.asarray(t, dtype=float)
    omega_BN_B = np.asarray(omega_BN_B, dtype=float).reshape(-1, 3)
    q_BN = np.asarray(q_BN, dtype=float).reshape(-1, 4)
    I_B = np.asarray(I_B, dtype=float).reshape(3)
    T = np.asarray(kinetic_energy(omega_BN_B, I_B), dtype=float)
    I_d = np.asarray(dynamic_inertia(omega_BN_B, I_B), dtype=float)
    ratio = np.asarray(energy_ratio(omega_BN_B, I_B), dtype=float)
    theta = np.asarray(nutation_angle(omega_BN_B, I_B), dtype=float)
    reg = np.asarray(regime(omega_BN_B, I_B)).reshape(-1)
    codes = np.array([REGIME_CODES.get(str(r), -1) for r in reg], dtype=np.int8)
    p_omega, p_prec = _periods(omega_BN_B, I_B)

    def var(dims, data, units, long_name, **extra):
        return dims, data, {"units": units, "long_name": long_name, **extra}

    ts, vec = ("time",), ("time", "axis")
    data_vars = {
        "q_BN": (("time", "quat"), q_BN, {
            "units": "1", "long_name": "attitude quaternion mapping inertial (N) into body (B) components",
            "convention": "scalar-first (w, x, y, z), v_B = dcm_BN(q_BN) v_N"}),
        "omega_BN_B": var(vec, omega_BN_B, "rad s-1", "angular velocity of B relative to N, body axes"),
        "H_N": var(vec, np.asarray(H_N, dtype=float).reshape(-1, 3), "N m s",
                   "angular momentum, inertial axes"),
        "T": var(ts, T, "J", "rotational kinetic energy"),
        "I_d": var(ts, I_d, "kg m2", "dynamic inertia |H|^2 / (2 T)"),
        "E_over_E0": var(ts, ratio, "1", "energy ratio E/E0 = I_max / I_d (1 at major-axis spin)"),
        "nutation_angle": var(ts, theta, "rad", "angle between H and the major (maximum-inertia) axis"),
        "regime": (ts, codes, {
            "long_name": "rotation regime", "units": "1",
            "flag_values": np.array(list(REGIME_CODES.values()), dtype=np.int8),
            "flag_meanings": " ".join(REGIME_CODES)}),
        "P_d": var(ts, np.asarray(P_d, dtype=float).reshape(-1), "W", "dissipated power"),
        "E_diss": var(ts, np.asarray(E_diss, dtype=float).reshape(-1), "J",
                      "cumulated dissipated energy since the start of the run"),
        "period_omega": var(ts, p_omega, "s",
                            "torque-free period of the body-frame angular velocity (P_psi)"),
        "period_precession": var(ts, p_prec, "s",
                                 "torque-free mean precession period of the body about H (P_phi)"),
        "I_B": var(("axis",), I_B, "kg m2", "principal moments of inertia"),
    }
    coords = {
        "time": ("time", t, {"units": "s", "long_name": "time since the scenario epoch", "axis": "T"}),
        "axis": ("axis", np.array(["x", "y", "z"])),
        "quat": ("quat", np.array(["w", "x", "y", "z"])),
    }
    return xr.Dataset(data_vars=data_vars, coords=coords)


@dataclass(frozen=True)
class Result:
    """A run's time series, outcome and provenance.

    Attributes
    ----------
    dataset : xarray.Dataset
        Time series on the ``time`` coordinate (s since the epoch); see :func:`derived_dataset`.
    status : str
        ``"ok"``, ``"interrupted"``, ``"error"`` or an integrator status such as ``"max_steps"``.
    message : str
        Human-readable explanation of the status.
    provenance : dict
        Scenario digest, package versions, solver settings, step counts; plus volatile keys
        (:data:`VOLATILE_KEYS`) that are kept out of the netCDF file.
    """

    dataset: xr.Dataset
    status: str = "ok"
    message: str = ""
    provenance: dict = field(default_factory=dict)

    @classmethod
    def from_trajectory(cls, traj, I_B, *, scenario=None, settings=None, t=None, E_diss_offset: float = 0.0,
                        extra_provenance: dict | None = None) -> "Result":
        """Build a Result from an integrator trajectory.

        Parameters
        ----------
        traj : spinevo.evolve.Trajectory
            Integrated state at the save times.
        I_B : (3,) array, kg m2
            Principal inertias used for the integration.
        scenario : spinevo.scenario.Scenario, optional
            Supplies the digest, name and epoch recorded in the provenance (any object with
            ``digest``, ``name`` and ``epoch_utc``).
        settings : spinevo.evolve.SolverSettings, optional
            The integrator settings, recorded as ``solver_settings``.
        t : (N,) array, s, optional
            Times to record instead of ``traj.t`` (a chunked run integrates each chunk from zero
            and records the scenario's own save times, so chunk boundaries do not add rounding).
        E_diss_offset : float
            Added to ``traj.E_diss`` [J] (energy dissipated before this chunk).
        extra_provenance : dict, optional
            Further provenance entries (e.g. solver settings).
        """
        t = np.asarray(traj.t if t is None else t, dtype=float)
        ds = derived_dataset(t, traj.omega_BN_B, traj.q_BN,
                             traj.P_d, np.asarray(traj.E_diss, dtype=float) + E_diss_offset,
                             traj.H_N, I_B)
        prov = dict(package_versions())
        stats = dict(getattr(traj, "stats", {}) or {})
        if "wall_s" in stats:
            prov["wall_s"] = float(stats.pop("wall_s"))
        prov["solver_stats"] = _jsonable(stats)
        if scenario is not None:
            prov.update(scenario_provenance(scenario))
        if settings is not None:
            prov["solver_settings"] = _jsonable(settings)
        prov.update(extra_provenance or {})
        return cls(ds, str(traj.status), str(traj.message), prov)

    def to_dataset(self) -> xr.Dataset:
        """The dataset with status, message and the non-volatile provenance as global attributes."""
        ds = self.dataset.copy()
        stable = {k: v for k, v in self.provenance.items() if k not in VOLATILE_KEYS}
        attrs = {
            "title": "spinevo spin-evolution result",
            "Conventions": "CF-1.10",
            "status": self.status,
            "message": self.message,
            "provenance": json.dumps(_jsonable(stable), sort_keys=True),
        }
        for key in ("scenario_name", "scenario_digest", "epoch_utc"):
            if stable.get(key) is not None:
                attrs[key] = str(stable[key])
        ds.attrs = {**ds.attrs, **attrs}
        return ds

    def save(self, path, *, chunk: bool = False) -> Path:
        """Write the netCDF file (atomically) and the volatile provenance side file.

        ``chunk``: write netCDF-3 (the runner's chunk files, cheap to write); else netCDF-4/HDF5
        (h5netcdf). :meth:`load` reads either. Returns the path of the ``.nc`` file. ``<stem>.run.json`` next to it holds the keys of
        :data:`VOLATILE_KEYS`.
        """
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_netcdf(self.to_dataset(), path, engine=_CHUNK_ENGINE if chunk else _ENGINE)
        volatile = {k: self.provenance[k] for k in VOLATILE_KEYS if k in self.provenance}
        atomic_write_text(path.with_suffix(".run.json"), json.dumps(_jsonable(volatile), indent=2))
        return path

    @classmethod
    def load(cls, path) -> "Result":
        """Read a file written by :meth:`save` (the side file is optional)."""
        path = Path(path)
        if not path.is_file():
            raise SpinevoError(f"result file {path} does not exist")
        try:
            engine = _engine_of(path)
            with xr.open_dataset(path, engine=engine) as handle:
                ds = handle.load()
            if engine == _CHUNK_ENGINE:  # netCDF-3's on-disk types (char arrays for strings) must not
                for var in ds.variables.values():  # carry into the netCDF-4 file a resumed run writes
                    var.encoding = {}
        except (OSError, ValueError) as exc:
            raise SpinevoError(f"cannot read result file {path}: {exc}") from exc
        attrs = dict(ds.attrs)
        prov = json.loads(attrs.pop("provenance", "{}"))
        status = str(attrs.pop("status", "ok"))
        message = str(attrs.pop("message", ""))
        side = path.with_suffix(".run.json")
        if side.is_file():
            prov.update(json.loads(side.read_text()))
        for key in ("title", "Conventions", "scenario_name", "scenario_digest", "epoch_utc"):
            attrs.pop(key, None)
        ds.attrs = attrs
        return cls(ds, status, message, prov)


def scenario_provenance(scenario) -> dict:
    """Digest, name and epoch of a scenario, as plain JSON values."""
    return {"scenario_digest": str(scenario.digest), "scenario_name": str(scenario.name),
            "epoch_utc": scenario.epoch_utc}


def display_geometry(structure) -> dict:
    """Display geometry of a :class:`spinevo.structure.satellite.SatelliteStructure`, in body axes B.

    Returns a JSON-able dict (stored as the ``geometry`` attribute of a run's dataset and read by
    :mod:`spinevo.view.stream`): ``bus_half_extents_B`` [m], ``bus_center_B`` [m], ``bus_dcm_BS``
    (3x3, box axes S into B) and ``segments_B`` (list of [[x, y, z], [x, y, z]] beam elements [m]).

    Notes
    -----
    B is the principal frame about the system centre of mass c: p_B = dcm_BS (p_S − c).
    """
    _, dcm_BS = structure.principal_inertia()
    c = np.asarray(structure.center_of_mass(), dtype=float)
    to_B = lambda p: (np.asarray(p, dtype=float) - c) @ dcm_BS.T  # noqa: E731
    segments = []
    for app in structure.appendages:
        nodes_B = to_B(app.frame.nodes)
        segments += [[nodes_B[i].tolist(), nodes_B[j].tolist()] for i, j in np.asarray(app.frame.elements)]
    return {
        "bus_half_extents_B": np.asarray(structure.bus.half_extents, dtype=float).tolist(),
        "bus_center_B": to_B(structure.bus.center).tolist(),
        "bus_dcm_BS": np.asarray(dcm_BS, dtype=float).tolist(),
        "segments_B": segments,
    }


def write_netcdf(ds: xr.Dataset, path, engine: str = _ENGINE) -> None:
    """Write ``ds`` to ``path`` through a temporary file and an atomic rename.

    A crash during the write leaves either the previous file or none, never a truncated one. The
    coordinates are written in name order: a run resumed from its chunk files (netCDF-3 gives them
    back in another order) then writes the same bytes as one that ran through.
    """
    ds = ds.drop_vars(list(ds.coords)).assign_coords({k: ds.coords[k] for k in sorted(ds.coords)})
    atomic_write(path, lambda tmp: ds.to_netcdf(tmp, engine=engine))


def stack(results: list[Result], *, status: str | None = None, message: str | None = None) -> Result:
    """Concatenate chunk results along time into one Result.

    The status is the first non-``ok`` chunk status (or ``status`` if given); solver step counts
    are summed; the remaining provenance is taken from the first chunk.
    """
    if not results:
        raise SpinevoError("no chunk results to stack")
    ds = xr.concat([r.dataset for r in results], dim="time", data_vars="minimal", coords="minimal",
                   compat="override", join="override")
    bad = [r for r in results if r.status != "ok"]
    st = status if status is not None else (bad[0].status if bad else "ok")
    msg = message if message is not None else (bad[0].message if bad else results[-1].message)
    prov = dict(results[0].provenance)
    totals: dict = {}
    for r in results:
        for k, v in (r.provenance.get("solver_stats") or {}).items():
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                totals[k] = totals.get(k, 0) + v
    prov["solver_stats"] = totals
    walls = [r.provenance["wall_s"] for r in results if "wall_s" in r.provenance]
    if walls:
        prov["wall_s"] = float(sum(walls))
    prov["n_chunks"] = len(results)
    return Result(ds, st, msg, prov)


def load_chunks(folder) -> Result:
    """Stack every readable ``chunk_*.nc`` file of ``folder`` in order (partial result after a crash)."""
    files = sorted(Path(folder).glob("chunk_*.nc"))
    if not files:
        raise SpinevoError(f"no chunk files chunk_*.nc in {folder}")
    return stack([Result.load(f) for f in files])

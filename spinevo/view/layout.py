"""What the Rerun view shows and how it is laid out: series, units, colours, geometry, the blueprint.

numpy and ``rerun.blueprint`` only; :mod:`spinevo.view.stream` logs the data into this layout.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np
import rerun.blueprint as rrb
import xarray as xr

#: Time series logged under ``/plots/<name>``: dataset variable, scale to the base unit, symbol,
#: base unit, view title and line colour. T, I_d and P_d are further scaled by a power of 1000
#: chosen from the data (see :func:`display_units`), so tick labels stay short.
SERIES = {
    "energy": ("T", 1.0, "T", "J", "Kinetic energy T", (31, 119, 180)),
    "dynamic_inertia": ("I_d", 1.0, "I_d", "kg m²", "Dynamic inertia I_d", (255, 127, 14)),
    "nutation": ("nutation_angle", 180.0 / np.pi, "θ", "deg", "Nutation angle θ", (44, 160, 44)),
    "power": ("P_d", 1.0, "P_d", "W", "Dissipated power P_d", (214, 39, 40)),
    "periods/P_psi": ("period_omega", 1.0 / 60.0, "P_ψ (ω in body axes)", "min", "Periods", (148, 103, 189)),
    "periods/P_phi": ("period_precession", 1.0 / 60.0, "P_φ (precession about H)", "min", "Periods",
                      (23, 190, 207)),
}

#: Series whose unit gets an SI prefix (or a power of ten) chosen from the data.
SCALED = ("energy", "dynamic_inertia", "power")

#: Arrow colours: distinct from the body axes (x red, y green, z blue).
OMEGA_COLOR = (230, 60, 230)
H_COLOR = (250, 190, 20)

#: Wall-clock seconds the viewer takes to play the whole run on ``sim_time`` (the playback speed).
PLAYBACK_WALL_S = 60.0

#: Frames per wall-clock second on the sequence timelines (``frame``, ``spin_frame``, ``window_frame``).
SEQUENCE_RATE = 12.0

#: Animation windows: body rotations shown, and frames per rotation (true rotation needs >= 12).
ANIMATION_ROTATIONS = 3
FRAMES_PER_ROTATION = 24

#: Temporal entities of the flexible-window view, cleared after each window on ``sim_time``.
WINDOW_ENTITIES = ("/window/sat", "/window/sat/bus", "/window/sat/rest", "/window/sat/appendages",
                   "/window/omega", "/window/H", "/window/caption")

_PREFIXES = {-15: "f", -12: "p", -9: "n", -6: "µ", -3: "m", 0: "", 3: "k", 6: "M", 9: "G"}
_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


@dataclass(frozen=True)
class Panel:
    """A flat rectangular appendage in body axes: centre and the two half-edge vectors [m]."""

    center_B: tuple = (0.0, 0.0, 0.0)
    half_u_B: tuple = (1.0, 0.0, 0.0)
    half_v_B: tuple = (0.0, 0.5, 0.0)

    def mesh(self) -> tuple[np.ndarray, np.ndarray]:
        """(4, 3) vertices [m] and (2, 3) triangle indices of the rectangle."""
        c, u, v = (np.asarray(x, dtype=float) for x in (self.center_B, self.half_u_B, self.half_v_B))
        verts = np.array([c - u - v, c + u - v, c + u + v, c - u + v])
        return verts, np.array([[0, 1, 2], [0, 2, 3]], dtype=np.uint32)


@dataclass(frozen=True)
class Geometry:
    """Simple display geometry in body axes: a box bus, rectangular panels, beam segments [m].

    ``bus_dcm_BS`` rotates the box's own axes into B (identity: box aligned with B).
    """

    bus_half_extents_B: tuple = (0.5, 0.5, 0.5)
    panels: tuple = field(default_factory=tuple)
    bus_center_B: tuple = (0.0, 0.0, 0.0)
    bus_dcm_BS: tuple = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    segments_B: tuple = field(default_factory=tuple)

    @property
    def size(self) -> float:
        """Largest distance of any part from the body origin [m] (sets the arrow length)."""
        pts = [np.asarray(self.bus_center_B) + np.asarray(self.bus_half_extents_B)]
        pts += [np.asarray(p) for seg in self.segments_B for p in seg]
        for panel in self.panels:
            pts += list(panel.mesh()[0])
        return float(max(np.linalg.norm(p) for p in pts))

    def bounds(self) -> tuple[np.ndarray, float]:
        """Centre [m] and radius [m] of the sphere about the bounding box of every part."""
        half = np.asarray(self.bus_half_extents_B, dtype=float)
        signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], dtype=float)
        pts = [np.asarray(self.bus_center_B) + (signs * half) @ np.asarray(self.bus_dcm_BS, dtype=float).T]
        pts += [np.asarray(seg, dtype=float).reshape(-1, 3) for seg in self.segments_B]
        pts += [panel.mesh()[0] for panel in self.panels]
        pts = np.vstack(pts)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        return (lo + hi) / 2.0, float(np.linalg.norm(hi - lo) / 2.0)

    @classmethod
    def from_inertia(cls, I_B, size: float = 1.0) -> "Geometry":
        """Homogeneous box with the inertia ratios of ``I_B``, largest half extent ``size`` [m].

        Notes
        -----
        For a box of half extents (a, b, c), I_x ∝ b² + c² etc., so a² ∝ I_y + I_z − I_x.
        """
        I_B = np.asarray(I_B, dtype=float)
        sq = np.clip(I_B.sum() - 2.0 * I_B, 1e-6 * I_B.sum(), None)
        half = np.sqrt(sq / sq.max()) * size
        return cls(tuple(float(x) for x in half), ())

    def to_json(self) -> str:
        """The form stored in a dataset's ``geometry`` attribute (see spinevo.result.display_geometry)."""
        return json.dumps({"bus_half_extents_B": list(self.bus_half_extents_B),
                           "bus_center_B": list(self.bus_center_B),
                           "bus_dcm_BS": [list(r) for r in self.bus_dcm_BS],
                           "segments_B": [[list(a), list(b)] for a, b in self.segments_B],
                           "panels": [[list(p.center_B), list(p.half_u_B), list(p.half_v_B)]
                                      for p in self.panels]})

    @classmethod
    def from_json(cls, text: str) -> "Geometry":
        d = json.loads(text)
        panels = tuple(Panel(tuple(c), tuple(u), tuple(v)) for c, u, v in d.get("panels", []))
        return cls(tuple(d["bus_half_extents_B"]), panels,
                   tuple(d.get("bus_center_B", (0.0, 0.0, 0.0))),
                   tuple(tuple(r) for r in d.get("bus_dcm_BS", np.eye(3).tolist())),
                   tuple((tuple(a), tuple(b)) for a, b in d.get("segments_B", [])))


def has_light_curves(ds: xr.Dataset | None) -> bool:
    """True if ``ds`` holds (or announces, ``n_light_curves``) light-curve windows."""
    if ds is None:
        return False
    return "light_curves" in ds.attrs or int(ds.attrs.get("n_light_curves", 0) or 0) > 0


def has_windows(ds: xr.Dataset | None) -> bool:
    """True if ``ds`` holds (or announces) flexible windows."""
    if ds is None:
        return False
    return "flexible_windows" in ds.attrs or int(ds.attrs.get("n_flexible_windows", 0) or 0) > 0


def _provenance(ds: xr.Dataset) -> dict:
    try:
        return json.loads(ds.attrs.get("provenance", "{}") or "{}")
    except (TypeError, ValueError):
        return {}


def run_span(ds: xr.Dataset) -> float:
    """Length of the run [s]: the dataset's time span, or, for the first chunk of a chunked run,
    n_chunks × saves_per_chunk × save_every from its provenance (the save interval read from the
    data when the settings lack it), whichever is longer."""
    t = np.asarray(ds["time"].values, dtype=float)
    span = float(t[-1] - t[0]) if t.size else 0.0
    prov = _provenance(ds)
    settings = prov.get("solver_settings") if isinstance(prov.get("solver_settings"), dict) else {}
    step = settings.get("save_every") or (float(np.median(np.diff(t))) if t.size > 1 else 0.0)
    try:
        planned = float(prov["n_chunks"]) * float(prov["saves_per_chunk"]) * float(step)
    except (KeyError, TypeError, ValueError):
        planned = 0.0
    if np.isfinite(planned):
        span = max(span, planned)
    return span if span > 0 else 1.0


def display_units(values, unit: str) -> tuple[float, str]:
    """(factor, unit label) putting ``max |values|`` in [1, 1000): an SI prefix on J and W,
    a power of ten otherwise (``10⁻³ kg m²``)."""
    v = np.abs(np.asarray(values, dtype=float))
    v = v[np.isfinite(v)]
    top = float(v.max()) if v.size else 0.0
    if top <= 0.0:
        return 1.0, unit
    e = int(np.clip(3 * np.floor(np.log10(top) / 3.0), -15, 9))
    if e == 0:
        return 1.0, unit
    if unit in ("J", "W"):
        return 10.0 ** -e, _PREFIXES[e] + unit
    return 10.0 ** -e, f"10{str(e).translate(_SUPERSCRIPT)} {unit}"


def _duration_text(seconds: float) -> str:
    s = abs(float(seconds))
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.0f} min"
    if s < 86400 - 30:
        h, m = divmod(int(round(s / 60)), 60)
        return f"{h} h {m:02d} min"
    if s < 2 * 365.25 * 86400:
        return f"{s / 86400:.3g} d"
    return f"{s / (365.25 * 86400):.3g} yr"


@dataclass(frozen=True)
class Display:
    """Everything the blueprint and the logging agree on, fixed from the first dataset.

    Attributes
    ----------
    span : float
        Run length [s] (:func:`run_span`).
    playback_speed : float
        ``span / PLAYBACK_WALL_S``: the whole run plays in about a minute on ``sim_time``.
    fps : float
        Viewer fps setting; the viewer advances a sequence timeline by fps × speed frames per
        wall second, so ``SEQUENCE_RATE / playback_speed`` plays sequences at ``SEQUENCE_RATE``.
    units : dict
        ``/plots`` name → (factor applied to the base unit, unit label).
    rotations_per_frame : float
        Body rotations between two long-run frames (|ω| Δt / 2π at the start).
    eye_position, arrow_length : camera position [m] and arrow length [m] of the 3D views.
    """

    span: float
    playback_speed: float
    fps: float
    units: dict
    rotations_per_frame: float
    frame_step: float
    eye_position: tuple
    arrow_length: float
    name: str
    window_scales: tuple = ()
    window_eye: tuple = ()
    window_target: tuple = ()

    @classmethod
    def of(cls, ds: xr.Dataset, geometry: "Geometry | None" = None, max_frames: int | None = None) -> "Display":
        if geometry is None:
            geometry = _geometry_of(ds)
        span = run_span(ds)
        speed = span / PLAYBACK_WALL_S
        units = {}
        for name, (var, scale, _, unit, _, _) in SERIES.items():
            factor, label = (display_units(np.asarray(ds[var].values) * scale, unit)
                             if name in SCALED and var in ds else (1.0, unit))
            units[name] = (factor * scale, label)
        t = np.asarray(ds["time"].values, dtype=float)
        n = t.size if max_frames is None else min(t.size, int(max_frames))
        step = float(t[-1] - t[0]) / (n - 1) if n > 1 else 0.0
        w0 = float(np.linalg.norm(np.asarray(ds["omega_BN_B"].values[0], dtype=float)))
        arrow = 1.5 * geometry.size
        view_dir = np.array([1.0, -1.25, 0.8]) / np.linalg.norm([1.0, -1.25, 0.8])
        eye = tuple(float(x) for x in view_dir * 2.2 * arrow)
        # the flexible-window view frames the structure itself (its deflection is the point)
        centre, radius = geometry.bounds()
        w_eye = tuple(float(x) for x in centre + view_dir * 2.6 * radius)
        scales = ()
        if "flexible_windows" in ds.attrs:
            from spinevo.run.windows import extract_windows

            scales = tuple(float(w.attrs.get("display_deformation_scale", 1.0)) for w in extract_windows(ds))
        return cls(span, speed, SEQUENCE_RATE / speed, units, w0 * step / (2 * np.pi), step, eye, arrow,
                   str(ds.attrs.get("scenario_name", "") or "spinevo"), scales, w_eye,
                   tuple(float(x) for x in centre))

    def series_name(self, name: str) -> str:
        symbol, label = SERIES[name][2], self.units[name][1]
        return f"{symbol} [{label}]"

    def world_title(self) -> str:
        return (f"Spin state, time-lapse: 1 frame per {_duration_text(self.frame_step)} "
                f"≈ {self.rotations_per_frame:.2g} rotation(s) (not the spin itself; true rotation: "
                "timeline spin_frame)")

    def window_title(self) -> str:
        factor = ("×" + "/".join(f"{s:.0f}" for s in self.window_scales)) if self.window_scales else "exaggerated"
        return f"Flexible window: panel deflection {factor} (play it on timeline window_frame)"


def _geometry_of(ds: xr.Dataset) -> "Geometry":
    return (Geometry.from_json(ds.attrs["geometry"]) if "geometry" in ds.attrs
            else Geometry.from_inertia(ds["I_B"].values))


def _whole_run() -> rrb.TimeAxis:
    return rrb.TimeAxis(view_range=rrb.TimeRange(start=rrb.TimeRangeBoundary.infinite(),
                                                 end=rrb.TimeRangeBoundary.infinite()))


def _plot(origin: str, title: str, legend: bool = False) -> rrb.TimeSeriesView:
    return rrb.TimeSeriesView(origin=origin, name=title, axis_x=_whole_run(),
                              plot_legend=rrb.PlotLegend(corner="RightTop" if legend else None, visible=legend))


def blueprint(ds: xr.Dataset | None = None, *, display: Display | None = None,
              timeline: str = "sim_time") -> rrb.Blueprint:
    """3D satellite view beside the time-series plots (light curve included when present).

    Every plot's time axis covers the whole run (infinite view range), titles carry the units,
    the camera frames the satellite and its arrows, and the time panel starts on ``timeline``
    with a playback speed that plays the whole run in about :data:`PLAYBACK_WALL_S` seconds.
    With flexible windows a second 3D view (``/window``, exaggerated deformation) sits under the
    first, and a hinge-angle plot joins the series.
    """
    if display is None and ds is not None:
        display = Display.of(ds)
    units = display.units if display is not None else {k: (1.0, v[3]) for k, v in SERIES.items()}

    def title(name):
        return f"{SERIES[name][4]} [{units[name][1]}]"

    plots = [_plot("/plots/energy", title("energy")),
             _plot("/plots/dynamic_inertia", title("dynamic_inertia")),
             _plot("/plots/nutation", title("nutation")),
             _plot("/plots/power", title("power")),
             _plot("/plots/periods", "Periods [min]", legend=True)]
    if ds is not None and "light_curve" in ds:
        plots.append(_plot("/plots/light_curve", "Light curve [relative brightness]"))
    folded = None
    if has_light_curves(ds):
        plots.append(_plot("/plots/light_curve", "Light curves: flux / window median (points: visible samples)",
                           legend=True))
        folded = rrb.Spatial2DView(origin="/lightcurve", name="Phase-folded light curves: x = phase [% of the "
                                   "fold period], y = flux / window max [%], up")
    eye = None
    if display is not None:
        eye = rrb.EyeControls3D(kind=rrb.Eye3DKind.Orbital, position=display.eye_position,
                                look_target=(0.0, 0.0, 0.0), eye_up=(0.0, 0.0, 1.0))
    scene = rrb.Spatial3DView(origin="/world", name=display.world_title() if display else "Satellite",
                              eye_controls=eye)
    if has_windows(ds):
        plots.append(_plot("/plots/window", "Flexible window: hinge angles [mrad], true size "
                                              "(play on timeline window_frame)"))
        w_eye = None
        if display is not None:
            w_eye = rrb.EyeControls3D(kind=rrb.Eye3DKind.Orbital, position=display.window_eye,
                                      look_target=display.window_target, eye_up=(0.0, 0.0, 1.0))
        scene = rrb.Vertical(scene, rrb.Spatial3DView(
            origin="/window", name=display.window_title() if display else "Flexible window (deformation exaggerated)",
            eye_controls=w_eye), row_shares=[3, 2])
    if folded is not None:
        scene = rrb.Vertical(scene, folded, row_shares=[3, 2])
    panel = (rrb.TimePanel(state="collapsed", timeline=timeline, playback_speed=display.playback_speed,
                           fps=display.fps) if display is not None else rrb.TimePanel(state="expanded"))
    return rrb.Blueprint(
        rrb.Horizontal(scene, rrb.Vertical(*plots), column_shares=[3, 2]),
        rrb.BlueprintPanel(state="collapsed"), rrb.SelectionPanel(state="collapsed"), panel,
    )

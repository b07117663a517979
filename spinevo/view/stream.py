"""Rerun streaming of a run: live to a viewer, or to an ``.rrd`` file. The only module importing rerun.

Layout (see :func:`blueprint`): ``/world/sat`` carries the attitude (a transform from body to
inertial axes) and its children ``/world/sat/bus`` and ``/world/sat/panel_k`` are static body-frame
geometry; ``/world/omega`` and ``/world/H`` are inertial arrows labelled with their magnitudes,
``/world/caption`` a text label saying what the 3D view shows; ``/plots/...`` hold the time series
(T, I_d, nutation angle, P_d, periods, and the light curve when the dataset has one).

Timelines, and what a user sees on each (the blueprint starts on ``sim_time``, playing the whole run
in about :data:`PLAYBACK_WALL_S` seconds; sequence timelines then advance :data:`SEQUENCE_RATE`
frames per second):

* ``sim_time`` (duration) and ``frame`` (sequence): the long run, one frame per (decimated) saved
  state. The 3D view is a *time-lapse* of the spin state: frames lie many rotations apart (or
  about one, which aliases the spin), and its title and caption say so.
* ``spin_frame`` (sequence): *animation windows* of true rotation, a few turns reconstructed from
  a saved state with the closed-form torque-free motion at :data:`FRAMES_PER_ROTATION` frames per
  rotation (see :class:`Stream`); the plots show the reconstruction's own T, I_d, θ, P_d, periods.
* ``window_frame`` (sequence): flexible windows (:mod:`spinevo.run.windows`), in their own 3D view
  ``/window``: ``/window/sat`` carries the flexible run's bus attitude, ``/window/sat/bus`` the
  bus box, ``/window/sat/appendages`` the beam elements at their deformed node positions, the
  deflection exaggerated by the window's ``display_deformation_scale`` (logged as
  ``/window/deformation_scale`` and stated in ``/window/caption``), ``/plots/window/hinge_angles``
  the hinge angles at true size. The main view and the plots show the flexible model there too.
  Windows are also logged on ``sim_time`` at their own times and cleared after their last sample,
  so the view is empty, not stale, outside them. The long-horizon ``frame`` budget is not touched.

Everything is logged in columns (``send_columns``; per-row logging costs ~2 ms a frame, see the
project notes on Rerun 0.41 §1.5), and a long run is decimated to at most ``max_frames`` frames so
the viewer's memory stays bounded. A live viewer is probed before a gRPC sink is attached: a TCP
connect (attaching to a port where nothing listens stalls for ~5 s twice) and an HTTP/2 handshake
(rerun's gRPC flush waits forever on a listener that is not a gRPC server). A missing or foreign
listener costs one warning and returns immediately; :meth:`Stream.close` is bounded in time.
"""

from __future__ import annotations

import json
import socket
import threading
import uuid
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlparse

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
import xarray as xr
from scipy.spatial.transform import Rotation

#: The local viewer's default gRPC address (``rerun`` listens on port 9876).
DEFAULT_ADDRESS = "rerun+http://127.0.0.1:9876/proxy"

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


class StreamWarning(UserWarning):
    """A streaming target is unavailable; the run continues without it."""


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


#: URL schemes a Rerun gRPC sink accepts.
ADDRESS_SCHEMES = ("rerun", "rerun+http", "rerun+https")

#: Seconds :meth:`Stream.close` waits for a live viewer to take the data before giving up.
CLOSE_TIMEOUT_S = 5.0

# HTTP/2 client connection preface followed by an empty SETTINGS frame (RFC 9113 §3.4): a gRPC
# server (the Rerun viewer is one) answers with its own SETTINGS frame.
_H2_PREFACE = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n" + bytes([0, 0, 0, 4, 0, 0, 0, 0, 0])


def check_address(address: str) -> str:
    """Validate a viewer address before any work; return it in the form a gRPC sink accepts.

    Expected: ``rerun+http://HOST:PORT/proxy`` (schemes ``rerun``, ``rerun+http`` or
    ``rerun+https``; port an integer in 1..65535; the path ``/proxy`` is added when missing).

    Raises
    ------
    SpinevoError
        One line naming the address and what was expected.
    """
    from spinevo.errors import SpinevoError

    expected = "expected rerun+http://HOST:PORT/proxy (e.g. the default " + DEFAULT_ADDRESS + ")"
    if not isinstance(address, str) or not address.strip():
        raise SpinevoError(f"viewer address {address!r} is invalid: empty; {expected}")
    text = address.strip()
    url = urlparse(text)
    if url.scheme not in ADDRESS_SCHEMES:
        got = f"scheme {url.scheme!r}" if url.scheme else "no scheme"
        raise SpinevoError(f"viewer address {address!r} is invalid: {got}, "
                           f"expected one of {', '.join(ADDRESS_SCHEMES)}; {expected}")
    if not url.hostname:
        raise SpinevoError(f"viewer address {address!r} is invalid: no host; {expected}")
    try:
        port = url.port
    except ValueError:
        port_text = url.netloc.rpartition(":")[2]
        raise SpinevoError(f"viewer address {address!r} is invalid: port {port_text!r} is not an "
                           f"integer in 1..65535; {expected}") from None
    if port is None or not 1 <= port <= 65535:
        raise SpinevoError(f"viewer address {address!r} is invalid: "
                           + ("no port" if port is None else f"port {port} is outside 1..65535")
                           + f"; {expected}")
    if url.path not in ("", "/", "/proxy") or url.query or url.fragment:
        raise SpinevoError(f"viewer address {address!r} is invalid: path {url.path!r}, "
                           f"expected /proxy; {expected}")
    host = f"[{url.hostname}]" if ":" in url.hostname else url.hostname
    return f"{url.scheme}://{host}:{port}/proxy"


def _host_port(address: str) -> tuple[str, int]:
    url = urlparse(address.replace("rerun+http", "http", 1))
    return url.hostname or "127.0.0.1", url.port or 9876


def viewer_listening(address: str = DEFAULT_ADDRESS, timeout: float = 0.2) -> bool:
    """True if something accepts TCP connections at the host/port of a Rerun gRPC ``address``."""
    try:
        with socket.create_connection(_host_port(address), timeout=timeout):
            return True
    except OSError:
        return False


def speaks_grpc(address: str, timeout: float = 1.0) -> bool:
    """True if the listener at ``address`` answers an HTTP/2 handshake (as a Rerun viewer does).

    Sends the client preface and an empty SETTINGS frame and waits at most ``timeout`` s for the
    server's first frame, which must be a SETTINGS frame (type 4). A TCP listener that is not a
    gRPC server (silent, or speaking another protocol) fails this check; attaching rerun's gRPC
    sink to it would make the final flush wait forever.
    """
    try:
        with socket.create_connection(_host_port(address), timeout=timeout) as sock:
            sock.settimeout(timeout)
            sock.sendall(_H2_PREFACE)
            head = b""
            while len(head) < 9:
                part = sock.recv(9 - len(head))
                if not part:
                    return False
                head += part
    except OSError:
        return False
    return head[3] == 4 and head[4] & 1 == 0  # a SETTINGS frame, not an ACK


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
    panel = (rrb.TimePanel(state="collapsed", timeline=timeline, playback_speed=display.playback_speed,
                           fps=display.fps) if display is not None else rrb.TimePanel(state="expanded"))
    return rrb.Blueprint(
        rrb.Horizontal(scene, rrb.Vertical(*plots), column_shares=[3, 2]),
        rrb.BlueprintPanel(state="collapsed"), rrb.SelectionPanel(state="collapsed"), panel,
    )


def decimate(n: int, max_frames: int) -> np.ndarray:
    """Indices of at most ``max_frames`` samples out of ``n``, evenly spread, first and last kept."""
    if n <= max_frames:
        return np.arange(n)
    return np.unique(np.round(np.linspace(0, n - 1, max_frames)).astype(np.int64))


def animation_times(omega_B, I_B, rotations: float = ANIMATION_ROTATIONS,
                    per_rotation: int = FRAMES_PER_ROTATION) -> np.ndarray:
    """Sample times [s] from 0 of an animation window: ``rotations`` turns at ``|ω|``, spaced so
    the body turns at most 2π/``per_rotation`` between frames.

    The body's rotation rate is |ω| (the angle turned in dt is |ω| dt to first order), bounded
    along the torque-free motion by √(2T/I_min), which sets the step.
    """
    omega_B = np.asarray(omega_B, dtype=float)
    I_B = np.asarray(I_B, dtype=float)
    w = float(np.linalg.norm(omega_B))
    if w == 0.0:
        return np.zeros(1)
    w_max = np.sqrt(float(np.sum(I_B * omega_B**2)) / float(np.min(I_B)))
    step = 2.0 * np.pi / (per_rotation * w_max)
    n = int(np.ceil(rotations * 2.0 * np.pi / w / step))
    return np.arange(n + 1) * step


class Stream:
    """An open Rerun recording with the satellite scene set up; feed it datasets with :meth:`send`.

    Use :func:`open_stream` to make one (it returns None when no sink is available).

    Besides the long-run frames (timelines ``frame`` and ``sim_time``) the stream logs
    *animation windows* on the sequence timeline ``spin_frame``: a few rotations of the true
    attitude, reconstructed from a saved state with the closed-form torque-free solution
    (:class:`spinevo.rigid.torquefree.TorqueFreeMotion`) at :data:`FRAMES_PER_ROTATION` frames per
    rotation. They are anchored at the first saved state, at the first regime changes
    (e.g. LAM → SAM at the separatrix) and, on :meth:`close`, at the last saved state (ending there).
    """

    def __init__(self, rec: rr.RecordingStream, geometry: Geometry, arrow_length: float,
                 address: str | None = None, display: Display | None = None):
        self.rec = rec
        self.address = address  # the live viewer's address when a gRPC sink is attached
        self.geometry = geometry
        self.arrow_length = arrow_length
        self.display = display
        self.frames = 0
        self.window_frames = 0
        self.spin_frames = 0
        self.animations: list[dict] = []  # one entry per animation window logged
        self._closed = False
        self._window_static = False
        self._last = None  # (t, omega_B, q_BN, H_N, regime, I_B) of the last saved state sent
        self._scale = None  # (|ω|0, |H|0) fixed by the first dataset so arrows stay comparable
        self._styled: set = set()
        self.display_I_B = None  # the long run's moments (fallback for a window without I_B)

    # -- static part ---------------------------------------------------------------------------

    def log_static(self, ds: xr.Dataset) -> None:
        """Static geometry and series styles."""
        rec = self.rec
        if self.display is None:
            self.display = Display.of(ds, self.geometry)
        rec.log("/world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        g = self.geometry
        # The box's axes S map into B by dcm_BS: that matrix is the box's active rotation.
        q_xyzw = Rotation.from_matrix(np.asarray(g.bus_dcm_BS, dtype=float)).as_quat()
        rec.log("/world/sat/bus", rr.Boxes3D(half_sizes=[g.bus_half_extents_B], centers=[g.bus_center_B],
                                             quaternions=[rr.Quaternion(xyzw=q_xyzw)],
                                             colors=[[180, 180, 200]], fill_mode="solid"), static=True)
        if g.segments_B:
            rec.log("/world/sat/appendages", rr.LineStrips3D(np.asarray(g.segments_B, dtype=float),
                                                             radii=0.01 * g.size, colors=[[60, 60, 200]]),
                    static=True)
        rec.log("/world/sat/axes", rr.TransformAxes3D(1.25 * g.size), static=True)
        for k, panel in enumerate(self.geometry.panels):
            verts, tri = panel.mesh()
            rec.log(f"/world/sat/panel_{k}", rr.Mesh3D(vertex_positions=verts, triangle_indices=tri,
                                                      albedo_factor=[60, 60, 200]), static=True)
        self._log_arrow_styles("/world")
        rec.log("/world/caption", rr.Points3D.from_fields(radii=[0.002 * self.arrow_length],
                                                          colors=[[230, 230, 230]], show_labels=True),
                static=True)
        for name, (_, _, _, _, _, color) in SERIES.items():
            rec.log(f"/plots/{name}", rr.SeriesLines(names=self.display.series_name(name), colors=[color],
                                                     widths=[2.0]), static=True)
        if "light_curve" in ds:
            rec.log("/plots/light_curve", rr.SeriesLines(names="brightness", colors=[[127, 127, 127]]),
                    static=True)
        rec.send_recording_name(self.display.name)

    def _log_arrow_styles(self, root: str) -> None:
        radius = 0.02 * self.arrow_length
        self.rec.log(f"{root}/omega", rr.Arrows3D.from_fields(colors=[OMEGA_COLOR], radii=[radius],
                                                             show_labels=True), static=True)
        self.rec.log(f"{root}/H", rr.Arrows3D.from_fields(colors=[H_COLOR], radii=[radius], show_labels=True),
                     static=True)

    # -- long run ------------------------------------------------------------------------------

    def _arrows(self, root, index, omega_N, H_N, prefix="", length=None):
        w_scale, h_scale = self._scale
        length = self.arrow_length if length is None else length
        w = np.linalg.norm(omega_N, axis=1)
        h = np.linalg.norm(H_N, axis=1)
        rr.send_columns(f"{root}/omega", indexes=index, recording=self.rec,
                        columns=rr.Arrows3D.columns(vectors=omega_N / w_scale * length,
                                                    labels=[f"{prefix}ω {x:.3g} rad/s" for x in w]))
        rr.send_columns(f"{root}/H", indexes=index, recording=self.rec,
                        columns=rr.Arrows3D.columns(vectors=H_N / h_scale * length,
                                                    labels=[f"H {x:.3g} N m s" for x in h]))

    def _caption(self, root, index, labels, position=None):
        position = [0.0, 0.0, -1.15 * self.arrow_length] if position is None else position
        pos = np.tile(position, (len(labels), 1))
        rr.send_columns(f"{root}/caption", indexes=index, recording=self.rec,
                        columns=rr.Points3D.columns(positions=pos, labels=list(labels)))

    def _state_series(self, child: str, what: str, index, omega_B, I_B, P_d) -> None:
        """Plot values of body rates ``omega_B`` (n, 3) on a window/animation timeline, under
        ``/plots/<name>/<child>``, so the long-run plots are not empty there."""
        from spinevo.rigid.euler import dynamic_inertia, kinetic_energy, nutation_angle
        from spinevo.rigid.torquefree import periods

        omega_B = np.asarray(omega_B, dtype=float)
        P_psi, P_phi = periods(omega_B, I_B)
        values = {"T": kinetic_energy(omega_B, I_B), "I_d": dynamic_inertia(omega_B, I_B),
                  "nutation_angle": nutation_angle(omega_B, I_B), "P_d": np.broadcast_to(P_d, P_psi.shape),
                  "period_omega": P_psi, "period_precession": P_phi}
        for name, (var, _, symbol, _, _, color) in SERIES.items():
            path = f"/plots/{name}/{child}"
            if path not in self._styled:
                label = f"{symbol.split(' ')[0]}, {what} [{self.display.units[name][1]}]"
                self.rec.log(path, rr.SeriesLines(names=label, colors=[color], widths=[2.0]), static=True)
                self._styled.add(path)
            v = np.where(np.isfinite(values[var]), values[var], np.nan) * self.display.units[name][0]
            rr.send_columns(path, indexes=index, columns=rr.Scalars.columns(scalars=v), recording=self.rec)

    def send(self, ds: xr.Dataset, max_frames: int) -> int:
        """Log (a decimated copy of) ``ds`` in columns; return the number of frames logged.

        Also logs the animation windows this dataset calls for (see the class notes).
        """
        n = ds.sizes["time"]
        if n == 0 or max_frames <= 0:
            return 0
        idx = decimate(n, max_frames)
        t = ds["time"].values[idx]
        q_BN = ds["q_BN"].values[idx]
        omega_B = ds["omega_BN_B"].values[idx]
        H_N = ds["H_N"].values[idx]
        if self._scale is None:
            self._scale = (float(np.linalg.norm(omega_B[0])) or 1.0, float(np.linalg.norm(H_N[0])) or 1.0)
        # Rerun's transform maps child (body) to parent (world), i.e. dcm_NB = dcm_BNᵀ. The
        # passive dcm_BN of q_BN is the transpose of its active (Hamilton) matrix, so dcm_NB is the
        # active rotation of q_BN itself: no conjugation, only the scalar-last (x, y, z, w) order.
        q_NB_xyzw = _xyzw(q_BN)
        omega_N = _rotate_B_to_N(q_BN, omega_B)
        frames = np.arange(self.frames, self.frames + idx.size)
        index = [rr.TimeColumn("frame", sequence=frames),
                 rr.TimeColumn("sim_time", duration=t)]
        rec = self.rec
        rr.send_columns("/world/sat", indexes=index,
                        columns=rr.Transform3D.columns(quaternion=q_NB_xyzw), recording=rec)
        self._arrows("/world", index, omega_N, H_N)
        d = self.display
        self._caption("/world", index, [f"time-lapse, t = {_duration_text(x)}: 1 frame per "
                                        f"{_duration_text(d.frame_step)} ≈ {d.rotations_per_frame:.2g} "
                                        "rotation(s)" for x in t])
        for name, (var, _, _, _, _, _) in SERIES.items():
            if var in ds:
                rr.send_columns(f"/plots/{name}", indexes=index,
                                columns=rr.Scalars.columns(scalars=ds[var].values[idx] * d.units[name][0]),
                                recording=rec)
        if "light_curve" in ds:
            self._send_light_curve(ds["light_curve"], max_frames)
        self.frames += idx.size
        self._animate_new_states(ds)
        return int(idx.size)

    # -- animation windows ---------------------------------------------------------------------

    def _animate_new_states(self, ds: xr.Dataset) -> None:
        I_B = np.asarray(ds["I_B"].values, dtype=float)
        rows = lambda i: (float(ds["time"].values[i]), np.asarray(ds["omega_BN_B"].values[i], dtype=float),  # noqa: E731
                          np.asarray(ds["q_BN"].values[i], dtype=float), np.asarray(ds["H_N"].values[i], dtype=float),
                          int(ds["regime"].values[i]) if "regime" in ds else 0, I_B,
                          float(ds["P_d"].values[i]) if "P_d" in ds else np.nan)
        if not self.animations:
            t, w, q, H, _, _, P = rows(0)
            self.send_animation(t, w, q, H, I_B, reason="start of the run", P_d=P)
        if "regime" in ds:
            reg = np.asarray(ds["regime"].values, dtype=int)
            prev = np.concatenate([[self._last[4] if self._last is not None else reg[0]], reg[:-1]])
            for i in np.flatnonzero(reg != prev):
                if sum(a["reason"].startswith("regime") for a in self.animations) >= 2:
                    break
                t, w, q, H, _, _, P = rows(int(i))
                self.send_animation(t, w, q, H, I_B, reason=f"regime change at {_duration_text(t)}", P_d=P)
        self._last = rows(ds.sizes["time"] - 1)
        self.display_I_B = I_B

    def send_animation(self, t0: float, omega_B, q_BN, H_N, I_B, *, reason: str = "",
                       backward: bool = False, P_d: float = np.nan) -> int:
        """Log one animation window from the saved state (t0, ω, q, H) on timeline ``spin_frame``.

        The attitude over :data:`ANIMATION_ROTATIONS` rotations is the closed-form torque-free
        motion through that state (dissipation over a few rotations is neglected, and the caption
        says so); ``backward`` ends the window at t0 instead of starting there. Returns the
        number of frames.
        """
        from spinevo.rigid.torquefree import TorqueFreeMotion

        omega_B = np.asarray(omega_B, dtype=float)
        q_BN = np.asarray(q_BN, dtype=float)
        tau = animation_times(omega_B, I_B)
        if backward:
            tau = tau - tau[-1]
        if np.linalg.norm(omega_B) == 0.0:
            q = np.broadcast_to(q_BN, (tau.size, 4)).copy()
            w_B = np.zeros((tau.size, 3))
        else:
            motion = TorqueFreeMotion.from_state(omega_B, I_B)
            q = np.asarray(motion.attitude(tau, q_BN), dtype=float).reshape(-1, 4)
            w_B = np.asarray(motion.omega_B(tau), dtype=float).reshape(-1, 3)
        frames = np.arange(self.spin_frames, self.spin_frames + tau.size)
        index = [rr.TimeColumn("spin_frame", sequence=frames)]
        rr.send_columns("/world/sat", indexes=index, columns=rr.Transform3D.columns(quaternion=_xyzw(q)),
                        recording=self.rec)
        H = np.broadcast_to(np.asarray(H_N, dtype=float), (tau.size, 3))
        self._arrows("/world", index, _rotate_B_to_N(q, w_B), H)
        k = len(self.animations)
        self._caption("/world", index, [
            f"true rotation {k + 1} ({reason}): t = {_duration_text(t0)} {'+' if x >= 0 else '−'} "
            f"{_duration_text(x)}, torque-free from the saved state, {FRAMES_PER_ROTATION} frames/rotation"
            for x in tau])
        if np.linalg.norm(omega_B) > 0.0:  # the periods of a body at rest are undefined
            self._state_series("torque_free", "torque-free", index, w_B, I_B, P_d)
        self.animations.append({"t0": float(t0), "tau": tau, "frames": frames, "reason": reason})
        self.spin_frames += tau.size
        return int(tau.size)

    # -- flexible windows ----------------------------------------------------------------------

    def send_window(self, wds: xr.Dataset, max_frames: int = 200) -> int:
        """Log a flexible window (see :func:`spinevo.run.windows.window_dataset`) in columns.

        Node positions are drawn as p_rest + s (p − p_rest) with s the window's
        ``display_deformation_scale``; return the number of frames logged. On ``sim_time`` the
        ``/window`` view holds the window only between its first and last sample (it is cleared
        after); on ``window_frame`` the main view shows the flexible model's bus attitude too.
        """
        n = wds.sizes["time"]
        if n == 0 or max_frames <= 0:
            return 0
        rec = self.rec
        g = self.geometry
        if not self._window_static:
            rec.log("/window", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
            rec.log("/window/sat/appendages", rr.LineStrips3D.from_fields(radii=[0.01 * g.size],
                                                                         colors=[[230, 120, 40]]),
                    static=True)
            rec.log("/window/caption", rr.Points3D.from_fields(radii=[0.002 * self.arrow_length],
                                                               colors=[[230, 230, 230]], show_labels=True),
                    static=True)
            self._log_arrow_styles("/window")
            rec.log("/plots/window/hinge_angles", rr.SeriesLines(
                names=[f"hinge {j} [mrad]" for j in range(wds.sizes.get("hinge", 0))],
                colors=[[227, 119, 194], [140, 86, 75], [188, 189, 34], [127, 127, 127]][:wds.sizes.get("hinge", 0)]),
                static=True)
            self._window_static = True
        if self._scale is None:
            self._scale = (float(np.linalg.norm(wds["omega_BN_B"].values[0])) or 1.0,
                           float(np.linalg.norm(wds["H_N"].values[0])) or 1.0)
        idx = decimate(n, max_frames)
        t = wds["time"].values[idx]
        scale = float(wds.attrs.get("display_deformation_scale", 1.0))
        rest = np.asarray(wds["node_rest_B"].values, dtype=float)
        nodes = rest[None] + scale * (np.asarray(wds["node_B"].values, dtype=float)[idx] - rest[None])
        elems = np.asarray(wds["elements"].values, dtype=np.int64)
        strips = nodes[:, elems].reshape(-1, 2, 3)  # (frames * elements) two-point strips
        q_BN = np.asarray(wds["q_BN"].values, dtype=float)[idx]
        q_NB_xyzw = _xyzw(q_BN)
        window_frames = np.arange(self.window_frames, self.window_frames + idx.size)
        index = [rr.TimeColumn("window_frame", sequence=window_frames),
                 rr.TimeColumn("sim_time", duration=t)]
        first = [rr.TimeColumn("window_frame", sequence=window_frames[:1]),
                 rr.TimeColumn("sim_time", duration=t[:1])]
        # The bus and the rest shape are logged at the window's first sample, not static, so
        # that the Clear after the window empties the view on sim_time.
        q_box = Rotation.from_matrix(np.asarray(g.bus_dcm_BS, dtype=float)).as_quat()
        rr.send_columns("/window/sat/bus", indexes=first, recording=rec, columns=rr.Boxes3D.columns(
            half_sizes=[g.bus_half_extents_B], centers=[g.bus_center_B], quaternions=[q_box],
            colors=[[180, 180, 200]], fill_mode=[rr.components.FillMode.Solid]))
        rest_strips = rest[elems]
        rr.send_columns("/window/sat/rest", indexes=first, recording=rec, columns=rr.LineStrips3D.columns(
            strips=list(rest_strips), radii=[0.003 * g.size] * len(rest_strips),
            colors=[[150, 150, 150]] * len(rest_strips)).partition([len(rest_strips)]))
        rr.send_columns("/window/sat", indexes=index,
                        columns=rr.Transform3D.columns(quaternion=q_NB_xyzw), recording=rec)
        rr.send_columns("/window/sat/appendages", indexes=index,
                        columns=rr.LineStrips3D.columns(strips=list(strips)).partition([elems.shape[0]] * idx.size),
                        recording=rec)
        rr.send_columns("/window/deformation_scale", indexes=index,
                        columns=rr.Scalars.columns(scalars=np.full(idx.size, scale)), recording=rec)
        omega_N = _rotate_B_to_N(q_BN, np.asarray(wds["omega_BN_B"].values, dtype=float)[idx])
        H_N = np.asarray(wds["H_N"].values, dtype=float)[idx]
        centre, radius = g.bounds()
        self._arrows("/window", index, omega_N, H_N, length=1.1 * radius)
        j = int(wds.attrs.get("window", 0))
        t_a, t_b = float(t[0]), float(t[-1])
        self._caption("/window", index, [f"flexible window {j}: t = {_duration_text(x)} "
                                         f"(window {_duration_text(t_a)} – {_duration_text(t_b)}), panel "
                                         f"deflection ×{scale:.0f}, hinge angles plotted true size" for x in t],
                      position=centre - [0.0, 0.0, 1.05 * radius])
        # the main view follows the flexible model's bus on window_frame (it has no data there otherwise)
        wf = [rr.TimeColumn("window_frame", sequence=window_frames)]
        rr.send_columns("/world/sat", indexes=wf, columns=rr.Transform3D.columns(quaternion=q_NB_xyzw),
                        recording=rec)
        self._arrows("/world", wf, omega_N, H_N)
        self._caption("/world", wf, [f"flexible window {j}: bus attitude of the flexible model, "
                                     f"t = {_duration_text(x)}" for x in t])
        I_w = np.asarray(wds.attrs.get("I_B", self.display_I_B), dtype=float)
        e_loss = np.asarray(wds["E_diss"].values, dtype=float) + (
            np.asarray(wds["E_visc"].values, dtype=float) if "E_visc" in wds else 0.0)
        t_all = np.asarray(wds["time"].values, dtype=float)
        P_w = np.gradient(e_loss, t_all)[idx] if t_all.size > 1 else np.zeros(idx.size)
        self._state_series("flexible_window", "flexible window", wf,
                           np.asarray(wds["omega_BN_B"].values, dtype=float)[idx], I_w, P_w)
        if wds.sizes.get("hinge", 0):
            rr.send_columns("/plots/window/hinge_angles", indexes=index,
                            columns=rr.Scalars.columns(scalars=1e3 * np.asarray(wds["hinge_angle"].values)[idx]),
                            recording=rec)
        # empty the flexible view after the window on sim_time (a stale frame would look current)
        rec.set_time("sim_time", duration=np.timedelta64(int(round(t_b * 1e9)) + 1, "ns"))
        for entity in WINDOW_ENTITIES:
            rec.log(entity, rr.Clear(recursive=False))
        # ... and say so, before the first window and after each one
        where = centre - [0.0, 0.0, 1.05 * radius]
        span = f"{_duration_text(t_a)} – {_duration_text(t_b)}"
        if j == 0 and t_a > 0.0:
            rec.set_time("sim_time", duration=np.timedelta64(0, "ns"))
            rec.log("/window/caption", rr.Points3D([where], labels=[
                f"no flexible window yet: window 0 is at t = {span} (timeline window_frame plays it)"]))
        rec.set_time("sim_time", duration=np.timedelta64(int(round(t_b * 1e9)) + 2, "ns"))
        rec.log("/window/caption", rr.Points3D([where], labels=[
            f"outside the flexible windows: window {j} was at t = {span} (timeline window_frame plays it)"]))
        rec.reset_time()
        self.window_frames += idx.size
        return int(idx.size)

    def _send_light_curve(self, lc: xr.DataArray, max_frames: int) -> None:
        tdim = lc.dims[0]
        t_lc = np.asarray(lc[tdim].values, dtype=float)
        sel = decimate(t_lc.size, max_frames)
        rr.send_columns("/plots/light_curve", indexes=[rr.TimeColumn("sim_time", duration=t_lc[sel])],
                        columns=rr.Scalars.columns(scalars=np.asarray(lc.values, dtype=float)[sel]),
                        recording=self.rec)

    # -- close ---------------------------------------------------------------------------------

    def close(self, timeout: float = CLOSE_TIMEOUT_S) -> None:
        """Log the closing animation window, then flush and close every sink (writes the
        ``.rrd`` footer), in at most ~``timeout`` s.

        A file-only recording is closed directly. With a live viewer the close runs in a helper
        thread: rerun's gRPC flush has no timeout and waits forever for a viewer that stopped
        answering. If it does not finish within ``timeout`` s, one :class:`StreamWarning` says
        that data may not have been delivered, and rerun's exit hook (which would wait for the
        same flush) is unregistered so the process can still exit.
        """
        if self._closed:
            return
        self._closed = True
        if self._last is not None and len(self.animations) > 0:
            t, w, q, H, _, I_B, P = self._last
            if t > self.animations[0]["t0"]:
                try:
                    self.send_animation(t, w, q, H, I_B, reason="end of the run", backward=True, P_d=P)
                except Exception as exc:  # noqa: BLE001 - the display must not cost the recording
                    warnings.warn(f"closing animation window not logged: {type(exc).__name__}: {exc}",
                                  StreamWarning, stacklevel=2)
        if self.address is None:
            self.rec.disconnect()
            return
        done = threading.Event()

        def _disconnect():
            try:
                self.rec.disconnect()
            finally:
                done.set()

        threading.Thread(target=_disconnect, name="spinevo-rerun-close", daemon=True).start()
        if not done.wait(timeout):
            rr.unregister_shutdown()
            warnings.warn(f"the Rerun viewer at {self.address} did not take the recording within "
                          f"{timeout:g} s; data not yet delivered to it is lost (an --rrd file keeps "
                          "every frame, though possibly without its index footer: `rerun FILE` "
                          "still opens it)", StreamWarning, stacklevel=2)


def _xyzw(q_BN: np.ndarray) -> np.ndarray:
    """Scalar-last, normalised copy of scalar-first quaternions (n, 4)."""
    q = np.column_stack([q_BN[:, 1], q_BN[:, 2], q_BN[:, 3], q_BN[:, 0]])
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _rotate_B_to_N(q_BN: np.ndarray, v_B: np.ndarray) -> np.ndarray:
    from spinevo.rotations import quat_to_dcm

    dcm_BN = quat_to_dcm(q_BN)
    return np.einsum("nji,nj->ni", dcm_BN, v_B)  # v_N = dcm_BNᵀ v_B


def open_stream(ds: xr.Dataset, *, rrd=None, address=None, geometry: Geometry | None = None,
                recording_id=None, application_id: str = "spinevo") -> Stream | None:
    """Open a recording to an ``.rrd`` file and/or a live viewer at ``address``.

    Returns None (after one :class:`StreamWarning` when a live viewer was asked for) if no sink
    is available; the caller then skips all logging.
    """
    sinks = []
    if rrd is not None:
        Path(rrd).parent.mkdir(parents=True, exist_ok=True)
        sinks.append(rr.FileSink(str(rrd)))
    live = None
    if address is not None:
        address = check_address(address)
        if not viewer_listening(address):
            warnings.warn(f"no Rerun viewer listening at {address}; live streaming skipped "
                          "(start one with `rerun --bind 127.0.0.1`, or write a file with --rrd)",
                          StreamWarning, stacklevel=2)
        elif not speaks_grpc(address):
            warnings.warn(f"something listens at {address} but does not answer as a Rerun viewer "
                          "(no gRPC handshake within 1 s); live streaming skipped",
                          StreamWarning, stacklevel=2)
        else:
            sinks.append(rr.GrpcSink(address))
            live = address
    if not sinks:
        return None
    if recording_id is None:
        digest = ds.attrs.get("scenario_digest")
        recording_id = uuid.uuid5(uuid.NAMESPACE_URL, f"spinevo:{digest}") if digest else uuid.uuid4()
    if geometry is None:
        geometry = _geometry_of(ds)
    display = Display.of(ds, geometry)
    rec = rr.RecordingStream(application_id, recording_id=recording_id)
    rec.set_sinks(*sinks, default_blueprint=blueprint(ds, display=display))
    stream = Stream(rec, geometry, arrow_length=display.arrow_length, address=live, display=display)
    stream.log_static(ds)
    return stream


def stream_result(dataset: xr.Dataset, *, rrd=None, address=None, max_frames: int = 2000,
                  geometry: Geometry | None = None) -> int:
    """Stream a whole result dataset; return the number of frames logged (0 if no sink).

    Parameters
    ----------
    dataset : xarray.Dataset
        A :class:`spinevo.result.Result` dataset.
    rrd : path, optional
        Write an ``.rrd`` file (open later with ``rerun FILE``).
    address : str, optional
        A viewer's gRPC URL, e.g. :data:`DEFAULT_ADDRESS`. Nothing listening → one warning.
    max_frames : int
        Upper bound on the number of frames logged (the run is decimated evenly).
    geometry : Geometry, optional
        Display geometry; default from the dataset's ``geometry`` attribute or a box with the
        inertia ratios.
    """
    from spinevo.errors import check

    check(int(max_frames) >= 1, "max_frames", max_frames, "an integer >= 1")
    stream = open_stream(dataset, rrd=rrd, address=address, geometry=geometry)
    if stream is None:
        return 0
    try:
        n = stream.send(dataset, int(max_frames))
        from spinevo.run.windows import extract_windows

        for wds in extract_windows(dataset):
            stream.send_window(wds, int(max_frames))
        return n
    finally:
        stream.close()

"""Rerun streaming of a run: live to a viewer, or to an ``.rrd`` file. The only module importing rerun.

Layout (see :func:`blueprint`): ``/world/sat`` carries the attitude (a transform from body to
inertial axes) and its children ``/world/sat/bus`` and ``/world/sat/panel_k`` are static body-frame
geometry; ``/world/omega`` and ``/world/H`` are inertial arrows; ``/plots/...`` hold the time series
(T, I_d, nutation angle, P_d, periods, and the light curve when the dataset has one).

Flexible windows (:mod:`spinevo.windows`) get their own 3D view ``/window``: ``/window/sat``
carries the flexible run's bus attitude, ``/window/sat/bus`` the bus box and
``/window/sat/appendages`` the beam elements at their deformed node positions, the deflection
exaggerated by the window's ``display_deformation_scale`` (logged as ``/window/deformation_scale``),
and ``/plots/window/hinge_angles`` the hinge angles. They are logged on the ``sim_time``
timeline at the window's own times (so scrubbing through a window's epoch shows it) and on a
``window_frame`` sequence; the long-horizon ``frame`` budget is not touched.

Everything is logged in columns (``send_columns``; per-row logging costs ~2 ms a frame, see the
project notes on Rerun 0.41 §1.5) on two timelines, ``frame`` (sequence) and ``sim_time``
(duration), and a long run is decimated to at most ``max_frames`` frames so the viewer's memory
stays bounded. A live viewer is probed with a plain TCP connect before a gRPC sink is attached,
because attaching to a port where nothing listens stalls for ~5 s twice: a missing viewer costs one
warning and returns immediately.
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
import xarray as xr

import rerun as rr
import rerun.blueprint as rrb
from scipy.spatial.transform import Rotation

#: The local viewer's default gRPC address (``rerun`` listens on port 9876).
DEFAULT_ADDRESS = "rerun+http://127.0.0.1:9876/proxy"

#: Time series logged under ``/plots/<name>``: dataset variable, scale factor, label.
SERIES = {
    "energy": ("T", 1.0, "T [J]"),
    "dynamic_inertia": ("I_d", 1.0, "I_d [kg m²]"),
    "nutation": ("nutation_angle", 180.0 / np.pi, "θ [deg]"),
    "power": ("P_d", 1.0, "P_d [W]"),
    "periods/P_psi": ("period_omega", 1.0 / 60.0, "P_ψ [min]"),
    "periods/P_phi": ("period_precession", 1.0 / 60.0, "P_φ [min]"),
}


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


def blueprint(ds: xr.Dataset | None = None) -> rrb.Blueprint:
    """3D satellite view beside the time-series plots (light curve included when present).

    With flexible windows a second 3D view (``/window``, exaggerated deformation) sits under the
    first, and a hinge-angle plot joins the series.
    """
    plots = [rrb.TimeSeriesView(origin="/plots/energy", name="Kinetic energy T"),
             rrb.TimeSeriesView(origin="/plots/dynamic_inertia", name="Dynamic inertia I_d"),
             rrb.TimeSeriesView(origin="/plots/nutation", name="Nutation angle"),
             rrb.TimeSeriesView(origin="/plots/power", name="Dissipated power P_d"),
             rrb.TimeSeriesView(origin="/plots/periods", name="Periods")]
    if ds is not None and "light_curve" in ds:
        plots.append(rrb.TimeSeriesView(origin="/plots/light_curve", name="Light curve"))
    scene = rrb.Spatial3DView(origin="/world", name="Satellite")
    if has_windows(ds):
        plots.append(rrb.TimeSeriesView(origin="/plots/window", name="Flexible window: hinge angles"))
        scene = rrb.Vertical(scene, rrb.Spatial3DView(origin="/window",
                                                      name="Flexible window (deformation exaggerated)"))
    return rrb.Blueprint(
        rrb.Horizontal(scene, rrb.Vertical(*plots), column_shares=[3, 2]),
        collapse_panels=True,
    )


def decimate(n: int, max_frames: int) -> np.ndarray:
    """Indices of at most ``max_frames`` samples out of ``n``, evenly spread, first and last kept."""
    if n <= max_frames:
        return np.arange(n)
    return np.unique(np.round(np.linspace(0, n - 1, max_frames)).astype(np.int64))


class Stream:
    """An open Rerun recording with the satellite scene set up; feed it datasets with :meth:`send`.

    Use :func:`open_stream` to make one (it returns None when no sink is available).
    """

    def __init__(self, rec: rr.RecordingStream, geometry: Geometry, arrow_length: float,
                 address: str | None = None):
        self.rec = rec
        self.address = address  # the live viewer's address when a gRPC sink is attached
        self.geometry = geometry
        self.arrow_length = arrow_length
        self.frames = 0
        self.window_frames = 0
        self._closed = False
        self._window_static = False
        self._scale = None  # (|ω|0, |H|0) fixed by the first dataset so arrows stay comparable

    def log_static(self, ds: xr.Dataset) -> None:
        """Static geometry and series styles."""
        rec = self.rec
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
        rec.log("/world/sat/axes", rr.TransformAxes3D(self.arrow_length * 0.6), static=True)
        for k, panel in enumerate(self.geometry.panels):
            verts, tri = panel.mesh()
            rec.log(f"/world/sat/panel_{k}", rr.Mesh3D(vertex_positions=verts, triangle_indices=tri,
                                                      albedo_factor=[60, 60, 200]), static=True)
        for name, (_, _, label) in SERIES.items():
            rec.log(f"/plots/{name}", rr.SeriesLines(names=label), static=True)
        if "light_curve" in ds:
            rec.log("/plots/light_curve", rr.SeriesLines(names="brightness"), static=True)

    def send(self, ds: xr.Dataset, max_frames: int) -> int:
        """Log (a decimated copy of) ``ds`` in columns; return the number of frames logged."""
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
        w_scale, h_scale = self._scale
        # Rerun's transform maps child (body) to parent (world), i.e. dcm_NB = dcm_BNᵀ. The
        # passive dcm_BN of q_BN is the transpose of its active (Hamilton) matrix, so dcm_NB is the
        # active rotation of q_BN itself: no conjugation, only the scalar-last (x, y, z, w) order.
        q_NB_xyzw = np.column_stack([q_BN[:, 1], q_BN[:, 2], q_BN[:, 3], q_BN[:, 0]])
        q_NB_xyzw /= np.linalg.norm(q_NB_xyzw, axis=1, keepdims=True)
        omega_N = _rotate_B_to_N(q_BN, omega_B)
        frames = np.arange(self.frames, self.frames + idx.size)
        index = [rr.TimeColumn("frame", sequence=frames),
                 rr.TimeColumn("sim_time", duration=t)]
        rec = self.rec
        rr.send_columns("/world/sat", indexes=index,
                        columns=rr.Transform3D.columns(quaternion=q_NB_xyzw), recording=rec)
        rr.send_columns("/world/omega", indexes=index,
                        columns=rr.Arrows3D.columns(vectors=omega_N / w_scale * self.arrow_length),
                        recording=rec)
        rr.send_columns("/world/H", indexes=index,
                        columns=rr.Arrows3D.columns(vectors=H_N / h_scale * self.arrow_length),
                        recording=rec)
        for name, (var, scale, _) in SERIES.items():
            if var in ds:
                rr.send_columns(f"/plots/{name}", indexes=index,
                                columns=rr.Scalars.columns(scalars=ds[var].values[idx] * scale),
                                recording=rec)
        if "light_curve" in ds:
            self._send_light_curve(ds["light_curve"], max_frames)
        self.frames += idx.size
        return int(idx.size)

    def send_window(self, wds: xr.Dataset, max_frames: int = 200) -> int:
        """Log a flexible window (see :func:`spinevo.windows.window_dataset`) in columns.

        Node positions are drawn as p_rest + s (p − p_rest) with s the window's
        ``display_deformation_scale``; return the number of frames logged.
        """
        n = wds.sizes["time"]
        if n == 0 or max_frames <= 0:
            return 0
        rec = self.rec
        if not self._window_static:
            g = self.geometry
            q_xyzw = Rotation.from_matrix(np.asarray(g.bus_dcm_BS, dtype=float)).as_quat()
            rec.log("/window", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
            rec.log("/window/sat/bus", rr.Boxes3D(half_sizes=[g.bus_half_extents_B], centers=[g.bus_center_B],
                                                  quaternions=[rr.Quaternion(xyzw=q_xyzw)],
                                                  colors=[[180, 180, 200]], fill_mode="solid"), static=True)
            rec.log("/window/sat/rest", rr.LineStrips3D(
                np.asarray(wds["node_rest_B"].values)[np.asarray(wds["elements"].values)],
                radii=0.003 * g.size, colors=[[150, 150, 150]]), static=True)
            rec.log("/window/sat/appendages", rr.LineStrips3D.from_fields(radii=[0.01 * g.size],
                                                                         colors=[[230, 120, 40]]),
                    static=True)
            rec.log("/plots/window/hinge_angles", rr.SeriesLines(
                names=[f"hinge {j} [rad]" for j in range(wds.sizes.get("hinge", 0))]), static=True)
            self._window_static = True
        idx = decimate(n, max_frames)
        t = wds["time"].values[idx]
        scale = float(wds.attrs.get("display_deformation_scale", 1.0))
        rest = np.asarray(wds["node_rest_B"].values, dtype=float)
        nodes = rest[None] + scale * (np.asarray(wds["node_B"].values, dtype=float)[idx] - rest[None])
        elems = np.asarray(wds["elements"].values, dtype=np.int64)
        strips = nodes[:, elems].reshape(-1, 2, 3)  # (frames * elements) two-point strips
        q_BN = np.asarray(wds["q_BN"].values, dtype=float)[idx]
        q_NB_xyzw = np.column_stack([q_BN[:, 1], q_BN[:, 2], q_BN[:, 3], q_BN[:, 0]])
        q_NB_xyzw /= np.linalg.norm(q_NB_xyzw, axis=1, keepdims=True)
        index = [rr.TimeColumn("window_frame", sequence=np.arange(self.window_frames, self.window_frames + idx.size)),
                 rr.TimeColumn("sim_time", duration=t)]
        rr.send_columns("/window/sat", indexes=index,
                        columns=rr.Transform3D.columns(quaternion=q_NB_xyzw), recording=rec)
        rr.send_columns("/window/sat/appendages", indexes=index,
                        columns=rr.LineStrips3D.columns(strips=list(strips)).partition([elems.shape[0]] * idx.size),
                        recording=rec)
        rr.send_columns("/window/deformation_scale", indexes=index,
                        columns=rr.Scalars.columns(scalars=np.full(idx.size, scale)), recording=rec)
        if wds.sizes.get("hinge", 0):
            rr.send_columns("/plots/window/hinge_angles", indexes=index,
                            columns=rr.Scalars.columns(scalars=np.asarray(wds["hinge_angle"].values)[idx]),
                            recording=rec)
        self.window_frames += idx.size
        return int(idx.size)

    def _send_light_curve(self, lc: xr.DataArray, max_frames: int) -> None:
        tdim = lc.dims[0]
        t_lc = np.asarray(lc[tdim].values, dtype=float)
        sel = decimate(t_lc.size, max_frames)
        rr.send_columns("/plots/light_curve", indexes=[rr.TimeColumn("sim_time", duration=t_lc[sel])],
                        columns=rr.Scalars.columns(scalars=np.asarray(lc.values, dtype=float)[sel]),
                        recording=self.rec)

    def close(self, timeout: float = CLOSE_TIMEOUT_S) -> None:
        """Flush and close every sink (writes the ``.rrd`` footer), in at most ~``timeout`` s.

        A file-only recording is closed directly. With a live viewer the close runs in a helper
        thread: rerun's gRPC flush has no timeout and waits forever for a viewer that stopped
        answering. If it does not finish within ``timeout`` s, one :class:`StreamWarning` says
        that data may not have been delivered, and rerun's exit hook (which would wait for the
        same flush) is unregistered so the process can still exit.
        """
        if self._closed:
            return
        self._closed = True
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
                          f"{timeout:g} s; data not yet delivered to it is lost (files written by "
                          "the run are not affected)", StreamWarning, stacklevel=2)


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
    rec = rr.RecordingStream(application_id, recording_id=recording_id)
    rec.set_sinks(*sinks, default_blueprint=blueprint(ds))
    if geometry is None:
        geometry = (Geometry.from_json(ds.attrs["geometry"]) if "geometry" in ds.attrs
                    else Geometry.from_inertia(ds["I_B"].values))
    stream = Stream(rec, geometry, arrow_length=1.5 * geometry.size, address=live)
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
        from spinevo.windows import extract_windows

        for wds in extract_windows(dataset):
            stream.send_window(wds, int(max_frames))
        return n
    finally:
        stream.close()

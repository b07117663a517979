"""Rerun streaming of a run: live to a viewer, or to an ``.rrd`` file. The only module importing rerun.

Layout (see :func:`blueprint`): ``/world/sat`` carries the attitude (a transform from body to
inertial axes) and its children ``/world/sat/bus`` and ``/world/sat/panel_k`` are static body-frame
geometry; ``/world/omega`` and ``/world/H`` are inertial arrows labelled with their magnitudes,
``/world/caption`` a text label saying what the 3D view shows; ``/plots/...`` hold the time series
(T, I_d, nutation angle, P_d, periods, and the light curve when the dataset has one).
Light-curve windows (:mod:`spinevo.run.observe`) add ``/plots/light_curve/window_<j>``
(brightness on ``sim_time`` at the window's times) and a 2D view ``/lightcurve`` of each window
folded on its dynamical period (:meth:`Stream.send_light_curve_window`).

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

import threading
import uuid
import warnings
from pathlib import Path

import numpy as np
import rerun as rr
import xarray as xr
from scipy.spatial.transform import Rotation

from spinevo.view.address import (  # noqa: F401  (re-exported)
    ADDRESS_SCHEMES,
    DEFAULT_ADDRESS,
    check_address,
    speaks_grpc,
    viewer_listening,
)
from spinevo.view.layout import (  # noqa: F401  (re-exported: the stream's public names)
    ANIMATION_ROTATIONS,
    FRAMES_PER_ROTATION,
    H_COLOR,
    OMEGA_COLOR,
    PLAYBACK_WALL_S,
    SCALED,
    SEQUENCE_RATE,
    SERIES,
    WINDOW_ENTITIES,
    Display,
    Geometry,
    Panel,
    _duration_text,
    _geometry_of,
    _provenance,
    blueprint,
    display_units,
    has_windows,
    run_span,
)


class StreamWarning(UserWarning):
    """A streaming target is unavailable; the run continues without it."""


#: Seconds :meth:`Stream.close` waits for a live viewer to take the data before giving up.
CLOSE_TIMEOUT_S = 5.0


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
            self._log_window_static(wds)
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
        self._close_window_view(j, t_a, t_b, centre - [0.0, 0.0, 1.05 * radius])
        rec.reset_time()
        self.window_frames += idx.size
        return int(idx.size)

    def _log_window_static(self, wds: xr.Dataset) -> None:
        """The window view's static styles (once per stream)."""
        rec, g = self.rec, self.geometry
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

    def _close_window_view(self, j: int, t_a: float, t_b: float, where) -> None:
        """Empty the flexible view after window ``j`` on sim_time and say where the windows are."""
        rec = self.rec
        # empty the flexible view after the window on sim_time (a stale frame would look current)
        rec.set_time("sim_time", duration=np.timedelta64(int(round(t_b * 1e9)) + 1, "ns"))
        for entity in WINDOW_ENTITIES:
            rec.log(entity, rr.Clear(recursive=False))
        # ... and say so, before the first window and after each one
        span = f"{_duration_text(t_a)} – {_duration_text(t_b)}"
        if j == 0 and t_a > 0.0:
            rec.set_time("sim_time", duration=np.timedelta64(0, "ns"))
            rec.log("/window/caption", rr.Points3D([where], labels=[
                f"no flexible window yet: window 0 is at t = {span} (timeline window_frame plays it)"]))
        rec.set_time("sim_time", duration=np.timedelta64(int(round(t_b * 1e9)) + 2, "ns"))
        rec.log("/window/caption", rr.Points3D([where], labels=[
            f"outside the flexible windows: window {j} was at t = {span} (timeline window_frame plays it)"]))

    def send_light_curve_window(self, lc: xr.Dataset) -> int:
        """Log one light-curve window (a dataset of :func:`spinevo.observation.lightcurve.light_curve`).

        Brightness against time: ``/plots/light_curve/window_<j>`` on ``sim_time`` at the window's
        own times, flux over the window's median visible flux, visible samples only (gaps are not
        logged). Phase-folded: static 2D points ``/lightcurve/window_<j>`` at x = phase on the
        window's ``fold_period`` [% of it], y = -flux / max flux [%] (2D views point y down, so
        brighter is up). Returns the number of samples logged.
        """
        j = int(lc.attrs.get("window", 0))
        t = np.asarray(lc["time"].values, dtype=float)
        F = np.asarray(lc["flux"].values, dtype=float)
        keep = np.asarray(lc["visible"].values, dtype=bool) & np.isfinite(F) & (F > 0)
        color = [[31, 119, 180], [255, 127, 14], [44, 160, 44], [214, 39, 40], [148, 103, 189]][j % 5]
        rec = self.rec
        rec.log(f"/plots/light_curve/window_{j}",
                rr.SeriesPoints(names=f"window {j} ({lc.attrs.get('site_name', '')})", colors=[color],
                                marker_sizes=[2.0]), static=True)
        if not keep.any():
            return 0
        med = float(np.median(F[keep]))
        rr.send_columns(f"/plots/light_curve/window_{j}",
                        indexes=[rr.TimeColumn("sim_time", duration=t[keep])],
                        columns=rr.Scalars.columns(scalars=F[keep] / med), recording=rec)
        P = float(lc.attrs.get("fold_period", np.nan))
        if np.isfinite(P) and P > 0:
            phase = np.mod((t[keep] - t[0]) / P, 1.0)
            pts = np.column_stack([100.0 * phase, -100.0 * F[keep] / F[keep].max()])
            rec.log(f"/lightcurve/window_{j}", rr.Points2D(pts, radii=[0.4], colors=[color]), static=True)
        return int(keep.sum())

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
        from spinevo.observation.lightcurve import extract_light_curves

        for lc in extract_light_curves(dataset):
            stream.send_light_curve_window(lc)
        return n
    finally:
        stream.close()

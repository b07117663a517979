"""Rerun streaming, checked by reading the .rrd back (rerun.chunk.RrdReader); never a GUI."""

from __future__ import annotations

import socket
import time
import warnings
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
import rerun as rr
import xarray as xr
from conftest import FakeScenario, synthetic_evolve, synthetic_result
from numpy.testing import assert_allclose
from rerun.chunk import RrdReader
from scipy.spatial.transform import Rotation

import spinevo.run.runner as runner
from spinevo.view.stream import SERIES, StreamWarning, decimate, stream_result

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def strict_rerun():
    """Bad archetype input raises instead of being dropped with a warning."""
    rr.set_strict_mode(True)
    yield
    rr.set_strict_mode(False)


@pytest.fixture(scope="module")
def ds():
    return synthetic_result(n=401).to_dataset()


def _column(path, entity, component, index="frame"):
    """Rows of ``entity``'s ``component`` on timeline ``index`` (chunks of other timelines, e.g. the
    animation windows' ``spin_frame``, are left out)."""
    stream = RrdReader(path).stream().filter(content=entity, is_static=False, components=component)
    batches = [b.select([index, component]) for b in (c.to_record_batch() for c in stream)
               if index in b.schema.names]
    return pa.Table.from_batches(batches).sort_by(index)


def _rows(tbl, component):
    return np.array([row[0] for row in tbl.column(component).to_pylist()], dtype=float)


@pytest.fixture(scope="module")
def rrd(ds, tmp_path_factory):
    path = tmp_path_factory.mktemp("rrd") / "run.rrd"
    n = stream_result(ds, rrd=path, max_frames=150)
    return path, n


def test_frame_count_is_bounded_by_max_frames(rrd):
    """401 samples decimated to 150 frames, first and last kept."""
    path, n = rrd
    assert n == 150
    tbl = _column(path, "/world/sat", "Transform3D:quaternion")
    assert tbl.num_rows == 150
    assert tbl.column("frame").to_pylist() == list(range(150))


def test_expected_entities_and_timelines(rrd):
    path, _ = rrd
    summary = RrdReader(path).store().summary()
    for entity in ["/world/sat", "/world/omega", "/world/H", "/world/sat/bus"] + [f"/plots/{k}" for k in SERIES]:
        assert entity in summary, entity
    tbl = _column(path, "/plots/energy", "Scalars:scalars", index="sim_time")
    assert tbl.num_rows == 150
    assert pa.types.is_duration(tbl.schema.field("sim_time").type)


def test_blueprint_has_3d_view_and_time_series(rrd):
    path, _ = rrd
    reader = RrdReader(path)
    assert [r.application_id for r in reader.recordings()] == ["spinevo"]
    bps = reader.blueprints()
    assert len(bps) == 1
    chunks = reader.stream(store=bps[0]).filter(components=["ViewBlueprint:class_identifier"])
    kinds = [v for c in chunks for row in c.to_record_batch().column("ViewBlueprint:class_identifier").to_pylist()
             for v in (row if isinstance(row, list) else [row])]
    assert sorted(kinds).count("TimeSeries") == 5 and kinds.count("3D") == 1


def test_energy_series_matches_dataset(rrd, ds):
    """The logged T values are the dataset's T at the decimated indices."""
    path, _ = rrd
    idx = decimate(ds.sizes["time"], 150)
    logged = _rows(_column(path, "/plots/energy", "Scalars:scalars"), "Scalars:scalars")
    assert_allclose(logged, ds["T"].values[idx], rtol=1e-15)  # float64 scalars are stored exactly


def test_logged_attitude_maps_body_momentum_onto_inertial_momentum(rrd, ds):
    """Applying the logged body→world rotation to H_B gives H_N: the q_BN conjugation is right.

    Independent path: scipy's scalar-last Rotation applied to H_B = I ω, against the dataset's H_N.
    """
    path, _ = rrd
    idx = decimate(ds.sizes["time"], 150)
    tbl = _column(path, "/world/sat", "Transform3D:quaternion")
    q_xyzw = np.array([row[0] for row in tbl.column("Transform3D:quaternion").to_pylist()])
    H_B = ds["omega_BN_B"].values[idx] * ds["I_B"].values
    H_N = Rotation.from_quat(q_xyzw).apply(H_B)
    # quaternions are stored as float32: ~1e-7 relative, 1e-6 leaves margin for the rotation
    assert_allclose(H_N, ds["H_N"].values[idx], atol=1e-6 * np.linalg.norm(H_B[0]))


def test_momentum_arrow_is_fixed_in_inertial_space(rrd):
    """With only internal dissipation the logged H arrow never moves (float32 storage)."""
    path, _ = rrd
    tbl = _column(path, "/world/H", "Arrows3D:vectors")
    vecs = np.array([row[0] for row in tbl.column("Arrows3D:vectors").to_pylist()])
    assert_allclose(vecs, np.broadcast_to(vecs[0], vecs.shape), atol=1e-6 * np.linalg.norm(vecs[0]))  # float32


def test_light_curve_panel_when_present(ds, tmp_path):
    lc = xr.DataArray(np.cos(ds["time"].values / 7.0) + 2.0, dims=("time",), coords={"time": ds["time"]})
    path = tmp_path / "lc.rrd"
    stream_result(ds.assign(light_curve=lc), rrd=path, max_frames=50)
    assert _column(path, "/plots/light_curve", "Scalars:scalars", index="sim_time").num_rows == 50


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_missing_viewer_is_one_warning_and_a_quick_return(ds):
    """Nothing listens at the address: one StreamWarning, no frames, well under a second."""
    address = f"rerun+http://127.0.0.1:{_free_port()}/proxy"
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        n = stream_result(ds, address=address)
    elapsed = time.perf_counter() - t0
    assert n == 0
    assert [w.category for w in caught] == [StreamWarning]
    assert address in str(caught[0].message)
    assert elapsed < 1.0


class _FakeListener:
    """A plain TCP server on 127.0.0.1 that accepts connections and never speaks gRPC.

    ``settings=True`` answers the HTTP/2 handshake with one SETTINGS frame and then stays silent
    (a viewer that stopped answering); otherwise it never sends a byte. Bounded in time: every
    socket it holds is closed by :meth:`close`.
    """

    def __init__(self, settings: bool = False):
        import threading

        self.settings = settings
        self.srv = socket.socket()
        self.srv.bind(("127.0.0.1", 0))
        self.srv.listen(8)
        self.srv.settimeout(0.2)
        self.port = self.srv.getsockname()[1]
        self.conns, self.accepted = [], 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    @property
    def address(self) -> str:
        return f"rerun+http://127.0.0.1:{self.port}/proxy"

    def _run(self):
        while not self._stop.is_set():
            try:
                conn, _ = self.srv.accept()
            except OSError:
                continue
            self.accepted += 1
            self.conns.append(conn)
            if self.settings:
                conn.sendall(bytes([0, 0, 0, 4, 0, 0, 0, 0, 0]))  # empty SETTINGS frame

    def close(self):
        self._stop.set()
        self._thread.join(timeout=2.0)
        for c in self.conns:
            c.close()
        self.srv.close()


def test_silent_tcp_listener_is_refused_quickly_and_the_file_is_complete(ds, tmp_path):
    """A TCP listener that is not a Rerun viewer: one StreamWarning, a bounded return, a full .rrd.

    Before the fix the gRPC sink was attached to it and the final flush waited forever.
    """
    fake = _FakeListener()
    path = tmp_path / "both.rrd"
    try:
        t0 = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            n = stream_result(ds, address=fake.address, rrd=path, max_frames=40)
        elapsed = time.perf_counter() - t0
    finally:
        fake.close()
    assert fake.accepted >= 1  # it was reached, so the refusal is not "nothing listens"
    assert [w.category for w in caught] == [StreamWarning]
    assert fake.address in str(caught[0].message) and "does not answer" in str(caught[0].message)
    assert elapsed < 3.0  # the handshake probe waits 1 s
    assert n == 40
    assert _column(path, "/world/sat", "Transform3D:quaternion").num_rows == 40  # footer written


def test_close_is_bounded_when_a_viewer_stops_answering(tmp_path):
    """A listener that completes the HTTP/2 handshake and then goes silent: close gives up in ~5 s.

    Run in a subprocess: the abandoned flush thread and the unregistered exit hook stay there.
    The process must finish (not hang at close or at exit), warn once, and still write the .rrd.
    """
    import subprocess
    import sys

    fake = _FakeListener(settings=True)
    path = tmp_path / "both.rrd"
    code = (
        "import sys, time, warnings\n"
        "sys.path.insert(0, sys.argv[3])\n"
        "from conftest import synthetic_result\n"
        "from spinevo.view.stream import stream_result, StreamWarning\n"
        "ds = synthetic_result(n=41).to_dataset()\n"
        "with warnings.catch_warnings(record=True) as w:\n"
        "    warnings.simplefilter('always')\n"
        "    t0 = time.perf_counter()\n"
        "    n = stream_result(ds, address=sys.argv[1], rrd=sys.argv[2], max_frames=20)\n"
        "    dt = time.perf_counter() - t0\n"
        "print(n, round(dt, 2), sum(x.category is StreamWarning for x in w))\n"
        "print(*[x.message for x in w], sep='\\n')\n"
    )
    t0 = time.perf_counter()
    try:
        out = subprocess.run([sys.executable, "-c", code, fake.address, str(path), str(REPO / "tests")],
                             capture_output=True, text=True, timeout=60)
    finally:
        fake.close()
    wall = time.perf_counter() - t0
    assert out.returncode == 0, out.stderr
    counts, message = out.stdout.split("\n", 1)
    n, close_s, n_warn = counts.split()
    assert int(n) == 20 and int(n_warn) == 1
    assert 4.5 < float(close_s) < 8.0  # CLOSE_TIMEOUT_S = 5 s, plus the run itself
    assert wall < 30.0  # includes interpreter start and imports; no hang at exit
    assert fake.address in message and "did not take the recording" in message
    assert _column(path, "/world/sat", "Transform3D:quaternion").num_rows == 20


@pytest.mark.parametrize("address, expected", [
    ("rerun+http://127.0.0.1:9876/proxy", "rerun+http://127.0.0.1:9876/proxy"),
    ("rerun+https://viewer.example.org:443/proxy", "rerun+https://viewer.example.org:443/proxy"),
    ("rerun://localhost:9000", "rerun://localhost:9000/proxy"),
    ("rerun+http://[::1]:9876/proxy", "rerun+http://[::1]:9876/proxy"),
])
def test_check_address_accepts_viewer_urls(address, expected):
    from spinevo.view.stream import check_address

    assert check_address(address) == expected


@pytest.mark.parametrize("address, why", [
    ("127.0.0.1:9876", "scheme"),
    ("http://127.0.0.1:9876/proxy", "scheme 'http'"),
    ("rerun+http://:9876/proxy", "no host"),
    ("rerun+http://127.0.0.1/proxy", "no port"),
    ("rerun+http://127.0.0.1:0/proxy", "outside 1..65535"),
    ("rerun+http://127.0.0.1:70000/proxy", "not an integer in 1..65535"),
    ("rerun+http://127.0.0.1:98x6/proxy", "not an integer in 1..65535"),
    ("rerun+http://127.0.0.1:9876/other", "path '/other'"),
    ("", "empty"),
])
def test_check_address_rejects_with_one_line_naming_the_address(address, why):
    from spinevo.errors import SpinevoError
    from spinevo.view.stream import check_address

    with pytest.raises(SpinevoError) as info:
        check_address(address)
    msg = str(info.value)
    assert "\n" not in msg and repr(address) in msg and why in msg and "rerun+http://HOST:PORT/proxy" in msg


def test_run_streams_every_chunk_within_the_frame_budget(tmp_path):
    """run_scenario(rrd=...) logs each chunk as it completes; frames stay within max_frames."""
    path = tmp_path / "run.rrd"
    address = f"rerun+http://127.0.0.1:{_free_port()}/proxy"  # nothing listens there
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        runner.run_scenario(FakeScenario(), tmp_path / "out", integrate=synthetic_evolve, rrd=path,
                            stream=address, progress=False, summary=False, plots=False, saves_per_chunk=8,
                            max_frames=24)
    assert sum(w.category is StreamWarning for w in caught) == 1  # one warning for the whole run
    tbl = _column(path, "/world/sat", "Transform3D:quaternion", index="sim_time")
    t = np.array(tbl.column("sim_time").cast(pa.int64()).to_pylist()) * 1e-9
    assert tbl.num_rows <= 24
    assert t[0] == 0.0 and t[-1] == pytest.approx(400.0)  # first and last save time present
    assert np.all(np.diff(t) > 0)
    # the stream was opened on the first chunk (80 s of 400 s): the speed still plays all 400 s in a minute
    from spinevo.view.stream import PLAYBACK_WALL_S

    panel = _blueprint_components(path)["/time_panel"]
    assert_allclose(panel["TimePanelBlueprint:playback_speed"], 400.0 / PLAYBACK_WALL_S, rtol=1e-12)


def test_structure_display_geometry_is_a_rigid_transform():
    """Beam elements keep their lengths in body axes (p_B = dcm_BS (p_S − c) is a rigid motion)."""
    from spinevo.result import display_geometry
    from spinevo.scenario import load_scenario

    structure = load_scenario(REPO / "scenarios" / "seed_symmetric_600s.toml").structure()
    g = display_geometry(structure)
    seg = np.asarray(g["segments_B"])
    lengths = np.concatenate([a.frame.element_lengths() for a in structure.appendages])
    assert_allclose(np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1), lengths, rtol=1e-13)  # rounding only
    dcm = np.asarray(g["bus_dcm_BS"])
    assert_allclose(dcm @ dcm.T, np.eye(3), atol=1e-14)  # orthonormal, rounding only


def test_geometry_segments_are_logged_as_static_lines(ds, tmp_path):
    """A dataset carrying a geometry attribute shows its appendages (static LineStrips3D)."""
    from spinevo.view.stream import Geometry

    g = Geometry((0.3, 0.3, 0.5), segments_B=(((0.3, 0, 0), (1.5, 0, 0)), ((1.5, 0, 0), (1.5, 0.4, 0))))
    path = tmp_path / "g.rrd"
    stream_result(ds.assign_attrs(geometry=g.to_json()), rrd=path, max_frames=10)
    chunks = RrdReader(path).stream().filter(content="/world/sat/appendages", is_static=True,
                                              components="LineStrips3D:strips")
    strips = [row for c in chunks for row in c.to_record_batch().column("LineStrips3D:strips").to_pylist()]
    assert len(strips) == 1 and len(strips[0]) == 2


def _end_process_group(proc, timeout: float = 10.0) -> None:
    """SIGTERM the process group ``proc`` leads, then SIGKILL whatever is left after ``timeout`` s.

    The ``rerun`` console script is a Python wrapper that starts the real viewer binary as a
    child: signalling only the wrapper left the binary running, orphaned and listening.
    """
    import os
    import signal

    try:
        os.killpg(proc.pid, signal.SIGTERM)
    except ProcessLookupError:
        return
    deadline = time.time() + timeout
    while time.time() < deadline:
        proc.poll()
        try:
            os.killpg(proc.pid, 0)  # any member left?
        except ProcessLookupError:
            return
        time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=5)


@pytest.mark.slow
def test_live_stream_reaches_a_headless_receiver(ds, tmp_path):
    """A listening gRPC receiver (`rerun --serve-grpc --save`, no GUI) gets every frame streamed live.

    The receiver binds 127.0.0.1 only and runs in its own process group, which is ended as a whole:
    no process of it is left afterwards.
    """
    import os
    import shutil
    import subprocess
    import sys

    exe = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))
    port = _free_port()
    recv = tmp_path / "recv.rrd"
    env = {**os.environ, "XDG_CONFIG_HOME": str(tmp_path), "XDG_DATA_HOME": str(tmp_path)}  # no analytics in ~
    proc = subprocess.Popen([exe, "--serve-grpc", "--bind", "127.0.0.1", "--port", str(port), "--save", str(recv)],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        address = f"rerun+http://127.0.0.1:{port}/proxy"
        deadline = time.time() + 20.0
        from spinevo.view.stream import speaks_grpc, viewer_listening

        while not viewer_listening(address) and time.time() < deadline:
            time.sleep(0.1)
        assert viewer_listening(address), "receiver did not start"
        assert speaks_grpc(address)  # the handshake probe accepts a real receiver
        with warnings.catch_warnings():
            warnings.simplefilter("error", StreamWarning)
            assert stream_result(ds, address=address, max_frames=60) == 60
        time.sleep(1.0)  # let the receiver write what it got
    finally:
        _end_process_group(proc)
    with pytest.raises(ProcessLookupError):
        os.killpg(proc.pid, 0)  # nothing of the receiver is left running
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a receiver-written file has no footer: expected, read as a stream
        stream = RrdReader(recv).stream().filter(content="/world/sat", is_static=False,
                                                  components="Transform3D:quaternion")
        batches = [c.to_record_batch() for c in stream]
        assert sum(b.num_rows for b in batches if "frame" in b.schema.names) == 60  # long-run frames


# -- what a user sees: blueprint choices, labels, animation windows (issue 16) -------------------

def _blueprint_components(path):
    """{entity path: {component: first value}} of the recording's (first) default blueprint."""
    reader = RrdReader(path)
    out = {}
    for chunk in reader.stream(store=reader.blueprints()[0]):
        batch = chunk.to_record_batch()
        entity = chunk.entity_path
        for name in batch.schema.names:
            if ":" in name:
                value = batch.column(name).to_pylist()[-1]
                single = isinstance(value, list) and len(value) == 1
                out.setdefault(str(entity), {})[name] = value[0] if single else value
    return out


def _views(components, kind):
    return {e: c for e, c in components.items() if c.get("ViewBlueprint:class_identifier") == kind}


def test_every_time_series_view_shows_the_whole_run(rrd):
    """Each plot's time axis spans the whole run (both ends unbounded), not ±30 s about the cursor."""
    path, _ = rrd
    comps = _blueprint_components(path)
    plots = _views(comps, "TimeSeries")
    assert len(plots) == 5
    reader = RrdReader(path)
    kinds = {}
    for chunk in reader.stream(store=reader.blueprints()[0]).filter(components="TimeAxis:view_range"):
        ranges = chunk.to_record_batch().column("TimeAxis:view_range").flatten()
        for end in ("start", "end"):
            union = ranges.field(end)  # dense union; the variant is named by its type code
            names = {union.type.type_codes[i]: union.type[i].name for i in range(union.type.num_fields)}
            kinds.setdefault(str(chunk.entity_path).removesuffix("/TimeAxis"), set()).update(
                names[code] for code in union.type_codes.to_pylist())
    assert set(kinds) == set(plots)
    assert all(k == {"Infinite"} for k in kinds.values()), kinds


def test_plot_titles_and_series_carry_units(rrd):
    """View titles name the quantity with its unit; series names carry the unit too."""
    path, _ = rrd
    comps = _blueprint_components(path)
    titles = sorted(c["ViewBlueprint:display_name"] for c in _views(comps, "TimeSeries").values())
    assert titles == ["Dissipated power P_d [mW]", "Dynamic inertia I_d [kg m²]", "Kinetic energy T [J]",
                      "Nutation angle θ [deg]", "Periods [min]"], titles
    reader = RrdReader(path)
    names = {str(c.entity_path): c.to_record_batch().column("SeriesLines:names").to_pylist()[0][0]
             for c in reader.stream().filter(content="/plots/**", is_static=True, components="SeriesLines:names")}
    assert names["/plots/energy"] == "T [J]" and names["/plots/power"] == "P_d [mW]"
    assert names["/plots/periods/P_psi"].endswith("[min]") and names["/plots/periods/P_phi"].endswith("[min]")


def test_power_is_scaled_so_ticks_stay_short(rrd, ds):
    """P_d (≤ ~0.1 W here) is logged in mW: the logged maximum lies in [1, 1000)."""
    path, _ = rrd
    logged = _rows(_column(path, "/plots/power", "Scalars:scalars"), "Scalars:scalars")
    idx = decimate(ds.sizes["time"], 150)
    assert_allclose(logged, 1e3 * ds["P_d"].values[idx], rtol=1e-15)
    assert 1.0 <= np.max(np.abs(logged)) < 1000.0


def test_series_colours_are_distinct(rrd):
    """No two plotted series share a colour (the two periods were near-identical greens)."""
    path, _ = rrd
    reader = RrdReader(path)
    colours = {str(c.entity_path): c.to_record_batch().column("SeriesLines:colors").to_pylist()[0][0]
               for c in reader.stream().filter(content="/plots/**", is_static=True, components="SeriesLines:colors")}
    base = {e: v for e, v in colours.items() if e.count("/") == 2 or e.startswith("/plots/periods/P_")
            and e.count("/") == 3}
    assert len(base) == 6 and len(set(base.values())) == 6


def test_camera_frames_the_satellite_from_outside(rrd, ds):
    """The 3D view's eye looks at the body origin from outside the satellite and its arrows
    (distance ≥ the arrow length, which exceeds every part), with z up, close enough to fill the view."""
    from spinevo.view.stream import Geometry

    path, _ = rrd
    comps = _blueprint_components(path)
    (entity,) = _views(comps, "3D")
    eye = comps[f"{entity}/EyeControls3D"]
    size = Geometry.from_inertia(ds["I_B"].values).size
    arrow = 1.5 * size
    d = np.linalg.norm(eye["EyeControls3D:position"])
    assert arrow < d < 3.0 * arrow
    assert_allclose(eye["EyeControls3D:look_target"], [0.0, 0.0, 0.0])
    assert_allclose(eye["EyeControls3D:eye_up"], [0.0, 0.0, 1.0])


def test_playback_plays_the_whole_run_in_about_a_minute(rrd, ds):
    """Time panel on sim_time; speed = run length / 60 s; sequences advance at SEQUENCE_RATE frames/s."""
    from spinevo.view.stream import PLAYBACK_WALL_S, SEQUENCE_RATE

    path, _ = rrd
    panel = _blueprint_components(path)["/time_panel"]
    span = float(ds["time"].values[-1] - ds["time"].values[0])
    assert panel["TimePanelBlueprint:timeline"] == "sim_time"
    assert_allclose(panel["TimePanelBlueprint:playback_speed"], span / PLAYBACK_WALL_S, rtol=1e-12)
    assert_allclose(panel["TimePanelBlueprint:fps"] * panel["TimePanelBlueprint:playback_speed"],
                    SEQUENCE_RATE, rtol=1e-12)  # the viewer advances fps × speed frames per second


def test_first_chunk_of_a_chunked_run_sets_the_speed_from_the_planned_length():
    """A live run opens its stream on its first chunk: the speed comes from the planned length."""
    import json

    from spinevo.view.stream import PLAYBACK_WALL_S, Display

    first = synthetic_result(n=41).to_dataset()
    first = first.isel(time=slice(0, 5)).assign_attrs(provenance=json.dumps(
        {"n_chunks": 10, "saves_per_chunk": 4, "solver_settings": {"save_every": 10.0}}))
    assert_allclose(Display.of(first).playback_speed, 400.0 / PLAYBACK_WALL_S, rtol=1e-12)


def test_recording_is_named_after_the_scenario(rrd):
    path, _ = rrd
    props = [c.to_record_batch().column("RecordingInfo:name").to_pylist()[0]
             for c in RrdReader(path).stream().filter(content="/__properties", components="RecordingInfo:name")]
    assert props == [["synthetic"]]


def test_arrows_are_labelled_with_units_and_coloured_apart_from_the_body_axes(rrd):
    """ω and H carry labels with magnitude and unit; their colours differ from each other and from
    the body axes' pure red, green and blue."""
    from spinevo.view.stream import H_COLOR, OMEGA_COLOR

    path, _ = rrd
    labels = {e: [r[0] for r in _column(path, e, "Arrows3D:labels").column("Arrows3D:labels").to_pylist()]
              for e in ("/world/omega", "/world/H")}
    assert all(lab.startswith("ω ") and lab.endswith(" rad/s") for lab in labels["/world/omega"])
    assert all(lab.startswith("H ") and lab.endswith(" N m s") for lab in labels["/world/H"])
    axes = [(255, 0, 0), (0, 255, 0), (0, 0, 255)]
    for colour in (OMEGA_COLOR, H_COLOR):
        assert min(np.abs(np.subtract(colour, a)).sum() for a in axes) > 150
    assert np.abs(np.subtract(OMEGA_COLOR, H_COLOR)).sum() > 150


def test_time_lapse_view_says_it_is_a_time_lapse(rrd):
    path, _ = rrd
    comps = _blueprint_components(path)
    (view,) = _views(comps, "3D").values()
    assert "time-lapse" in view["ViewBlueprint:display_name"] and "spin_frame" in view["ViewBlueprint:display_name"]


def _spin_frames(path):
    tbl = _column(path, "/world/sat", "Transform3D:quaternion", index="spin_frame")
    q = np.array([row[0] for row in tbl.column("Transform3D:quaternion").to_pylist()], dtype=float)
    cap = _column(path, "/world/caption", "Points3D:labels", index="spin_frame")
    captions = [row[0] for row in cap.column("Points3D:labels").to_pylist()]
    return np.array(tbl.column("spin_frame").to_pylist()), q, captions


def test_animation_windows_sample_each_rotation_at_least_12_times(rrd):
    """On spin_frame, consecutive attitudes differ by at most 2π/12 (so no rotation is aliased),
    and each window shows at least ANIMATION_ROTATIONS turns of the body."""
    from spinevo.view.stream import ANIMATION_ROTATIONS

    path, _ = rrd
    frames, q, captions = _spin_frames(path)
    assert np.array_equal(frames, np.arange(frames.size))
    window = np.array([c.split(" (")[0] for c in captions])
    names = list(dict.fromkeys(window))
    assert names[0] == "true rotation 1" and len(names) >= 3  # start, regime change, end
    assert any("regime change" in c for c in captions) and "end of the run" in captions[-1]
    for name in names:
        qs = Rotation.from_quat(q[window == name])
        steps = (qs[1:] * qs[:-1].inv()).magnitude()
        assert steps.max() <= 2 * np.pi / 12, name  # ≥ 12 samples per rotation
        assert steps.sum() >= ANIMATION_ROTATIONS * 2 * np.pi * 0.99, name  # ~|ω| dt to first order


def test_animation_frames_are_the_torque_free_motion(tmp_path):
    """Without dissipation the reconstructed frames between saved states equal an independent
    numerical integration (DOP853, rtol 1e-10) at the same times, to float32 storage."""
    from conftest import I_TEST

    from spinevo.dissipation.laws import ViscousNutationLaw
    from spinevo.view.stream import animation_times

    sc = FakeScenario(kappa=0.0, n_save=11, t_end=100.0)
    omega0, q0 = sc.initial_state()
    ds = synthetic_result(scenario=sc).to_dataset()
    path = tmp_path / "free.rrd"
    stream_result(ds, rrd=path, max_frames=11)
    frames, q_logged, captions = _spin_frames(path)
    first = np.array([c.startswith("true rotation 1 ") for c in captions])
    tau = animation_times(omega0, I_TEST)
    assert first.sum() == tau.size
    ref = synthetic_evolve(omega0, q0, I_TEST, ViscousNutationLaw(0.0), float(tau[-1]), None, t_save=tau)
    q_ref = np.column_stack([ref.q_BN[:, 1:], ref.q_BN[:, :1]])  # scalar-last, body → inertial
    angle = (Rotation.from_quat(q_logged[first]) * Rotation.from_quat(q_ref).inv()).magnitude()
    assert angle.max() < 2e-6  # float32 quaternions (~1e-7) and rtol 1e-10 over ~3 rotations


def test_animation_keeps_H_fixed_and_omega_consistent_with_the_attitude(rrd, ds):
    """Along every animation frame, the logged ω arrow mapped into body axes by the logged attitude
    gives a body momentum I ω that, mapped back, is parallel to the fixed H arrow."""
    path, _ = rrd
    _, q, _ = _spin_frames(path)
    w = np.array([r[0] for r in _column(path, "/world/omega", "Arrows3D:vectors", index="spin_frame")
                  .column("Arrows3D:vectors").to_pylist()], dtype=float)
    H = np.array([r[0] for r in _column(path, "/world/H", "Arrows3D:vectors", index="spin_frame")
                  .column("Arrows3D:vectors").to_pylist()], dtype=float)
    R = Rotation.from_quat(q)
    H_from_w = R.apply(R.inv().apply(w) * ds["I_B"].values)
    cos = np.einsum("ni,ni->n", H_from_w, H) / np.linalg.norm(H_from_w, axis=1) / np.linalg.norm(H, axis=1)
    assert np.arccos(np.clip(cos, -1, 1)).max() < 1e-5  # float32 vectors and quaternions


def test_window_view_is_cleared_after_the_window_on_sim_time(tmp_path, ds):
    """The flexible-window entities get a Clear just after the window's last sample on sim_time,
    so the view does not keep showing a stale frame; the exaggeration factor is in the caption."""
    from spinevo.view.stream import WINDOW_ENTITIES, Stream, open_stream

    n = 20
    t = np.linspace(100.0, 160.0, n)
    rest = np.array([[0.5, 0, 0], [1.0, 0, 0]])
    wds = xr.Dataset(
        {"q_BN": (("time", "quat"), np.tile([1.0, 0, 0, 0], (n, 1))),
         "omega_BN_B": (("time", "axis"), np.tile([0.1, 0, 0.02], (n, 1))),
         "H_N": (("time", "axis"), np.tile([60.0, 0, 20.0], (n, 1))),
         "E_diss": (("time",), np.linspace(0, 1e-6, n)),
         "node_rest_B": (("node", "axis"), rest),
         "node_B": (("time", "node", "axis"), np.broadcast_to(rest, (n, 2, 3)) + 1e-4),
         "elements": (("element", "end"), np.array([[0, 1]], dtype=np.int32)),
         "hinge_angle": (("time", "hinge"), np.zeros((n, 1)))},
        coords={"time": t}, attrs={"display_deformation_scale": 500.0, "window": 0,
                                   "I_B": ds["I_B"].values})
    path = tmp_path / "w.rrd"
    stream = open_stream(ds.assign_attrs(n_flexible_windows=1), rrd=path)
    assert isinstance(stream, Stream)
    stream.send(ds, 50)
    stream.send_window(wds)
    stream.close()
    for entity in WINDOW_ENTITIES:
        chunks = RrdReader(path).stream().filter(content=entity, is_static=False, components="Clear:is_recursive")
        times = [v for c in chunks for v in c.to_record_batch().column("sim_time").cast(pa.int64()).to_pylist()]
        assert times == [int(round(160.0 * 1e9)) + 1], entity
    cap = _column(path, "/window/caption", "Points3D:labels", index="sim_time")
    labels = cap.column("Points3D:labels").to_pylist()
    t_cap = np.array(cap.column("sim_time").cast(pa.int64()).to_pylist())
    assert t_cap[0] == 0 and labels[0][0].startswith("no flexible window yet")  # marked before it
    assert "deflection ×500" in labels[1][0]
    assert t_cap[-1] > int(round(160.0 * 1e9)) and labels[-1][0].startswith("outside the flexible windows")
    # on window_frame the long-run plots are not empty: they show the flexible model's T = ½ Σ I ω²
    T = _rows(_column(path, "/plots/energy/flexible_window", "Scalars:scalars", index="window_frame"),
              "Scalars:scalars")
    expected = 0.5 * np.sum(ds["I_B"].values * wds["omega_BN_B"].values**2, axis=1)
    assert_allclose(T, expected * stream.display.units["energy"][0], rtol=1e-12)
    # and the main view follows the flexible model's bus there
    assert _column(path, "/world/sat", "Transform3D:quaternion", index="window_frame").num_rows == n

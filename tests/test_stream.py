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
from numpy.testing import assert_allclose
from rerun.chunk import RrdReader
from scipy.spatial.transform import Rotation

import spinevo.runner as runner
from spinevo.stream import SERIES, StreamWarning, decimate, stream_result
from test_result import FakeScenario, synthetic_evolve, synthetic_result

REPO = Path(__file__).resolve().parent.parent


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
    stream = RrdReader(path).stream().filter(content=entity, is_static=False, components=component)
    batches = [c.to_record_batch().select([index, component]) for c in stream]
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
        "from test_result import synthetic_result\n"
        "from spinevo.stream import stream_result, StreamWarning\n"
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
    from spinevo.stream import check_address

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
    from spinevo.stream import check_address

    with pytest.raises(SpinevoError) as info:
        check_address(address)
    msg = str(info.value)
    assert "\n" not in msg and repr(address) in msg and why in msg and "rerun+http://HOST:PORT/proxy" in msg


def test_run_streams_every_chunk_within_the_frame_budget(monkeypatch, tmp_path):
    """run_scenario(rrd=...) logs each chunk as it completes; frames stay within max_frames."""
    monkeypatch.setattr(runner, "_evolve", lambda: synthetic_evolve)
    path = tmp_path / "run.rrd"
    address = f"rerun+http://127.0.0.1:{_free_port()}/proxy"  # nothing listens there
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        runner.run_scenario(FakeScenario(), tmp_path / "out", rrd=path, stream=address, progress=False,
                            summary=False, plots=False, saves_per_chunk=8, max_frames=24)
    assert sum(w.category is StreamWarning for w in caught) == 1  # one warning for the whole run
    tbl = _column(path, "/world/sat", "Transform3D:quaternion", index="sim_time")
    t = np.array(tbl.column("sim_time").cast(pa.int64()).to_pylist()) * 1e-9
    assert tbl.num_rows <= 24
    assert t[0] == 0.0 and t[-1] == pytest.approx(400.0)  # first and last save time present
    assert np.all(np.diff(t) > 0)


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
    from spinevo.stream import Geometry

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
        from spinevo.stream import speaks_grpc, viewer_listening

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
        assert sum(c.to_record_batch().num_rows for c in stream) == 60

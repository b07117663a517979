"""Screenshots of the real Rerun viewer showing spinevo recordings (a documentation tool, not a test).

Runs ``scenarios/demo.toml`` and ``scenarios/demo_window.toml`` with ``spinevo run --rrd`` (or
takes existing ``.rrd`` files), opens each in the Rerun viewer installed with rerun-sdk on a
virtual X display, waits, and captures the screen:

    python docs/gallery/rerun_screenshots.py            # writes docs/gallery/rerun_*.png

Needs (Debian): ``apt-get install xvfb imagemagick mesa-vulkan-drivers libvulkan1 xdotool``.
What was needed to get a picture at all: ``Xvfb ... -extension Composite`` (without it the
capture is black: the viewer's window is 32-bit transparent), the default wgpu backend
(software Vulkan; ``WGPU_BACKEND=gl`` does not work), and ~15 s for the viewer to start,
load the file and play into it.

Shots, each a fresh viewer with the recording's own default blueprint:

* ``rerun_demo.png``: demo.toml as it opens (timeline ``sim_time``, playing at the run's
  length / 60 s; the plots show the whole run).
* ``rerun_demo_spin.png``: the same recording on timeline ``spin_frame``, the animation windows
  of true rotation (torque-free reconstruction between saved states).
* ``rerun_demo_window_sim.png``: demo_window.toml as it opens: the flexible-window view is
  empty (and says so) outside its window; the hinge plot shows where the window lies in the run.
* ``rerun_demo_window.png``: demo_window.toml on timeline ``window_frame``: the flexible window
  with its exaggeration factor; the main view and the plots show the flexible model.

A timeline other than the default is what a user picks in the time panel's timeline menu; here
it is set by a blueprint file (``.rbl``) opened with the recording: the blueprint ``spinevo run``
gave the recording, rebuilt from the run folder, with only the time panel's timeline changed.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
GALLERY = Path(__file__).resolve().parent
DISPLAY = ":99"


def _bin(name: str) -> str:
    here = Path(sys.executable).with_name(name)
    return str(here) if here.exists() else (shutil.which(name) or name)


def _start(cmd, env=None, log=None) -> subprocess.Popen:
    """Start ``cmd`` in its own process group (ended as a whole by :func:`_stop`)."""
    out = open(log, "wb") if log else subprocess.DEVNULL
    return subprocess.Popen(cmd, env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)


def _stop(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGTERM)
    except ProcessLookupError:
        return
    deadline = time.time() + 10.0
    while time.time() < deadline:
        proc.poll()
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)


def record(scenario: str, work: Path) -> Path:
    """``spinevo run SCENARIO --rrd`` into ``work``; return the .rrd path."""
    name = Path(scenario).stem
    rrd = work / f"{name}.rrd"
    subprocess.run([_bin("spinevo"), "run", str(REPO / scenario), "-o", str(work / name), "--rrd", str(rrd)],
                   check=True, stdout=subprocess.DEVNULL)
    return rrd


def blueprint_file(rrd: Path, timeline: str, out: Path) -> Path:
    """The blueprint ``spinevo run`` gave the recording, with the time panel on ``timeline``.

    ``spinevo run`` builds it from the first chunk (plus the display geometry and the number of
    flexible windows), so that is rebuilt here from the run folder beside the .rrd.
    """
    import xarray as xr

    from spinevo.view.stream import Display, blueprint

    run = rrd.parent / rrd.stem
    first = xr.open_dataset(run / "chunks" / "chunk_00000.nc").load()
    result = xr.open_dataset(run / "result.nc")
    if "geometry" in result.attrs:
        first.attrs["geometry"] = result.attrs["geometry"]
    first.attrs["n_flexible_windows"] = len(list((run / "windows").glob("window_*.nc")))
    bp = blueprint(first, display=Display.of(first), timeline=timeline)
    bp.save("spinevo", str(out))
    return out


def shoot(files, png: Path, env: dict, wait_s: float) -> None:
    """Open ``files`` in a fresh viewer on the virtual display, wait, capture the screen."""
    viewer = _start([_bin("rerun"), "--bind", "127.0.0.1", "--port", "9877", *map(str, files)],
                    env=env, log=png.with_suffix(".log"))
    try:
        time.sleep(wait_s)
        subprocess.run(["xdotool", "search", "--name", "Rerun", "windowsize", "--sync", "%@", "1600", "1000"],
                       env=env, check=False, capture_output=True)
        # park the pointer on the empty top bar, so no hover tooltip covers the views
        subprocess.run(["xdotool", "mousemove", "1100", "16"], env=env, check=False, capture_output=True)
        time.sleep(2.0)
        subprocess.run(["import", "-window", "root", str(png)], env=env, check=True)
    finally:
        _stop(viewer)
    png.with_suffix(".log").unlink(missing_ok=True)
    print(f"wrote {png}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rrd-dir", type=Path, help="use demo.rrd / demo_window.rrd (with their result "
                    "folders) from here instead of running the scenarios")
    ap.add_argument("--out", type=Path, default=GALLERY)
    ap.add_argument("--wait", type=float, default=15.0, help="seconds between viewer start and capture")
    args = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="spinevo-shots-"))
    # the viewer's analytics/config go to the temp folder, not to ~
    env = {**os.environ, "DISPLAY": DISPLAY, "XDG_CONFIG_HOME": str(tmp), "XDG_DATA_HOME": str(tmp)}
    env.pop("WAYLAND_DISPLAY", None)
    env.pop("WGPU_BACKEND", None)
    work = args.rrd_dir or tmp
    demo = work / "demo.rrd" if args.rrd_dir else record("scenarios/demo.toml", work)
    window = work / "demo_window.rrd" if args.rrd_dir else record("scenarios/demo_window.toml", work)
    xvfb = _start(["Xvfb", DISPLAY, "-screen", "0", "1600x1000x24", "-extension", "Composite", "-nolisten", "tcp"])
    try:
        time.sleep(2.0)
        args.out.mkdir(parents=True, exist_ok=True)
        shoot([demo], args.out / "rerun_demo.png", env, args.wait)
        shoot([demo, blueprint_file(demo, "spin_frame", tmp / "spin.rbl")], args.out / "rerun_demo_spin.png",
              env, args.wait)
        shoot([window], args.out / "rerun_demo_window_sim.png", env, args.wait)
        shoot([window, blueprint_file(window, "window_frame", tmp / "window.rbl")],
              args.out / "rerun_demo_window.png", env, args.wait)
    finally:
        _stop(xvfb)
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""[[observation]] windows in scenarios: parsing, refusals, and a run that writes, plots and resumes them."""

import shutil
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from numpy.testing import assert_allclose

from spinevo.observation.geometry import SITES
from spinevo.observation.lightcurve import extract_light_curves, light_curve_at
from spinevo.result import Result
from spinevo.run.progress import ChunkProgress
from spinevo.run.runner import run_scenario
from spinevo.scenario import ScenarioError, load_scenario
from spinevo.scenario.schema import SITE_NAMES

ROOT = Path(__file__).resolve().parents[2]
BASE = (ROOT / "scenarios" / "goes8_detumble_viscous.toml").as_posix()

SCENARIO = f'''extends = "{BASE}"
name = "lc_round_trip"
[solver]
method = "full"
horizon_h = 2.0
save_every_min = 10.0
[output]
plots = true
light_curve = true
[[observation]]
start_min = 30.0
duration_min = 20.0
cadence = 5.0
exposure = 2.0
site = "geocenter"
noise = 0.01
[[observation]]
epoch_utc = "2014-01-01T01:00:00Z"
duration_min = 10.0
cadence = 10.0
site = "amos_haleakala"
'''


def _write(tmp_path, text, name="lc.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_scenario_site_names_are_the_registry():
    """The scenario layer's list of sites (it may not import the observation layer) is the registry's."""
    assert SITE_NAMES == SITES


def test_observation_windows_are_read_in_si(tmp_path):
    scn = load_scenario(_write(tmp_path, SCENARIO))
    a, b = scn.observations
    assert (a.start, a.duration, a.cadence, a.exposure, a.site, a.noise) == (1800.0, 1200.0, 5.0, 2.0, "geocenter", 0.01)
    assert b.epoch_utc == "2014-01-01T01:00:00Z" and b.start is None and b.noise == 0.0


@pytest.mark.parametrize("change, words", [
    (("exposure = 2.0", "exposure = 9.0"), ["observation[0].exposure = 9.0", "<= the cadence (5 s) and the duration"]),
    (("start_min = 30.0\n", ""), ["observation[0].start", "one of 'observation[0].epoch_utc'"]),
    (('site = "geocenter"', 'site = "mauna_kea"'), ["observation[0].site", "'lowell_anderson_mesa'"]),
    (("start_min = 30.0", "start_h = 3.0"), ["observation[0].start_h = 3.0", "within the run"]),
    (("start_min = 30.0", "start_min = 30.0\nepoch_utc = 2014-01-01T00:10:00Z"), ["only one of the alternative"]),
])
def test_bad_windows_name_the_key(tmp_path, change, words):
    with pytest.raises(ScenarioError) as info:
        load_scenario(_write(tmp_path, SCENARIO.replace(*change)))
    for w in words:
        assert w in str(info.value)


def test_light_curve_on_a_rigid_model_is_refused(tmp_path):
    text = ('name = "r"\nepoch_utc = "2014-01-01T00:00:00Z"\n[satellite]\nmodel = "rigid"\ninertia = [1.0, 2.0, 2.5]\n'
            '[initial]\nspin_period_min = 1.0\nnutation_deg = 10.0\n[dissipation]\nlaw = "none"\n'
            '[solver]\nhorizon_h = 1.0\n[output]\nlight_curve = true\n'
            '[[observation]]\nstart = 0.0\nduration = 60.0\nsite = "geocenter"\n')
    with pytest.raises(ScenarioError, match="output.light_curve = true.*'rigid'"):
        load_scenario(_write(tmp_path, text))


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("lc")
    path = _write(tmp, SCENARIO)
    out = tmp / "full"
    res = run_scenario(path, out, progress=False, summary=False, saves_per_chunk=4)  # 3 chunks
    return path, out, res


def test_run_writes_light_curves_into_result_nc(run):
    """result.nc holds both windows on an observation coordinate; the geocenter window has no gaps and
    its noise is the stated 1 % (240 exposures of 2 s every 5 s fit in 20 min); the Haleakala window at 01:00 UTC (15:00 local) is all daylight gaps."""
    _, out, res = run
    assert res.status == "ok"
    back = Result.load(out / "result.nc")
    a, b = extract_light_curves(back.dataset)
    assert back.dataset.sizes["observation"] == 2
    assert a.sizes["time"] == 240 and np.all(a["visible"].values)
    rel = ((a["flux"] - a["flux_model"]) / a["flux_model"]).values
    assert 0.005 < np.std(rel) < 0.02                 # 1 % at the median flux, photon noise varying as sqrt(F)
    assert b.sizes["time"] == 61                      # the shorter window comes back without its padding
    assert not b["visible"].values.any() and np.all(np.isnan(b["flux"].values))
    assert (out / "plots" / "light_curves.png").is_file()
    assert (out / "observations" / "light_curve_1.nc").is_file()


def test_light_curve_at_reproduces_the_run_window_from_result_nc(run):
    """light_curve_at on the saved result (its stored scenario gives facets and orbit) reproduces
    window 0's noise-free curve: the same saved state at 30 min and the same integration with the
    run's law (roundoff of the netCDF round trip only: 1e-12)."""
    from spinevo.run.assembly import dissipation_law

    path, out, _ = run
    back = Result.load(out / "result.nc")
    a = extract_light_curves(back.dataset)[0]
    lc = light_curve_at(back, "2014-01-01T00:30:00Z", site="geocenter", duration_s=1200.0, cadence_s=5.0,
                        exposure_s=2.0, law=dissipation_law(load_scenario(path), progress=None))
    assert_allclose(lc["flux_model"].values, a["flux_model"].values, rtol=1e-12)


def test_resume_keeps_finished_windows(run, tmp_path):
    """Interrupt after window 0's chunk (the first of 3) is checkpointed, resume: window 0's file is
    kept (not recomputed) and the resumed result equals the uninterrupted one bit for bit."""
    path, full_out, _ = run
    out = tmp_path / "cut"

    def hook(p: ChunkProgress):
        if p.chunk == 0:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_scenario(path, out, progress=hook, summary=False, saves_per_chunk=4, plots=False)
    f0 = out / "observations" / "light_curve_0.nc"
    assert f0.is_file() and not (out / "observations" / "light_curve_1.nc").exists()
    part = Result.load(out / "result.nc")
    assert len(extract_light_curves(part.dataset)) == 1   # the partial result holds the finished window
    stamp = f0.stat().st_mtime_ns
    resumed = run_scenario(path, out, resume=True, progress=False, summary=False, saves_per_chunk=4, plots=False,
                           rrd=out / "resumed.rrd")
    assert f0.stat().st_mtime_ns == stamp
    xr.testing.assert_identical(resumed.to_dataset(), Result.load(full_out / "result.nc").to_dataset())
    from rerun.chunk import RrdReader

    def logged(entity):
        return any(True for _ in RrdReader(out / "resumed.rrd").stream().filter(content=entity))

    assert logged("/lightcurve/window_0")             # replayed from the window finished before the interrupt
    assert logged("/plots/light_curve/window_1")      # computed in the resumed session (all gaps: style only)
    shutil.rmtree(out)


def test_stream_replays_brightness_and_the_folded_curve(run, tmp_path):
    """`spinevo stream RESULT.nc`: window 0's visible samples on sim_time (flux / median, so their
    median is 1) and its phase-folded points (x in [0, 100) % of the fold period) are in the .rrd."""
    import pyarrow as pa
    import rerun as rr
    from rerun.chunk import RrdReader

    from spinevo.view.stream import stream_result

    rr.set_strict_mode(True)
    _, out, _ = run
    path = tmp_path / "lc.rrd"
    stream_result(Result.load(out / "result.nc").to_dataset(), rrd=path, max_frames=50)
    chunks = RrdReader(path).stream().filter(content="/plots/light_curve/window_0", is_static=False,
                                             components="Scalars:scalars")
    tbl = pa.Table.from_batches([c.to_record_batch().select(["Scalars:scalars"]) for c in chunks])
    vals = np.array([r[0] for r in tbl.column("Scalars:scalars").to_pylist()])
    assert vals.size == 240 and abs(np.median(vals) - 1.0) < 1e-12
    pts = [c.to_record_batch() for c in RrdReader(path).stream().filter(content="/lightcurve/window_0",
                                                                          components="Points2D:positions")]
    xy = np.array([p for b in pts for row in b.column("Points2D:positions").to_pylist() for p in row])
    assert xy.shape == (240, 2) and 0.0 <= xy[:, 0].min() and xy[:, 0].max() < 100.0

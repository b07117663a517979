"""The layer boundaries hold: what a package imports, checked in a fresh interpreter via sys.modules."""

import json
import subprocess
import sys

import pytest


def _modules_after(code: str) -> set[str]:
    out = subprocess.run([sys.executable, "-c", f"{code}\nimport sys, json; print(json.dumps(sorted(sys.modules)))"],
                         capture_output=True, text=True, check=True)
    return set(json.loads(out.stdout.strip().splitlines()[-1]))


@pytest.mark.parametrize("heavy", ["exudyn", "rerun", "matplotlib"])
def test_physics_below_the_runner_imports_no_exudyn_rerun_or_matplotlib(heavy):
    mods = _modules_after("import spinevo.dissipation, spinevo.dissipation.laws, spinevo.dissipation.table, "
                          "spinevo.dissipation.equivalent, spinevo.appendage.quasistatic, spinevo.appendage.steady, "
                          "spinevo.evolve, spinevo.rigid.euler, spinevo.rigid.torquefree, spinevo.hysteresis, "
                          "spinevo.environment, spinevo.environment.facets, spinevo.environment.optics, "
                          "spinevo.environment.srp, spinevo.environment.sun, spinevo.environment.orbit, "
                          "spinevo.environment.solar, spinevo.environment.bodies, spinevo.environment.averaging, "
                          "spinevo.environment.averaged_table, spinevo.environment.shadowing, spinevo.dissipation.slosh, "
                          "spinevo.observation, spinevo.observation.photometry, spinevo.observation.geometry, "
                          "spinevo.observation.lightcurve, spinevo.observation.periods, spinevo.observation.compare")
    assert heavy not in mods


def test_the_runner_does_not_import_matplotlib():
    """Importing the runner must not force the Agg back end on its caller (plots load when written)."""
    assert "matplotlib" not in _modules_after("import spinevo.run.runner")


def test_the_appendage_model_runs_without_exudyn():
    """The quasi-static power of the seed structure is computed with Exudyn never imported."""
    mods = _modules_after(
        "import numpy as np\n"
        "from spinevo.appendage.model import reduce_satellite\n"
        "from spinevo.appendage.quasistatic import quasi_static_power\n"
        "from spinevo.hysteresis import BoucWen\n"
        "from spinevo.structure.satellite import JointLaw, seed_satellite\n"
        "s = seed_satellite('asymmetric', JointLaw(k=0.0, bouc_wen=BoucWen.seed(5.0, k=2.0, u_y=2e-4)), n_modes=4)\n"
        "P = quasi_static_power(reduce_satellite(s), np.array([0.1, 0.2, 0.3]), steps_per_cycle=200)\n"
        "assert P.P_d > 0")
    assert "exudyn" not in mods


def test_a_bouc_wen_scenario_with_the_quasi_static_table_runs_without_exudyn(tmp_path):
    """The main job's path (GOES-like structure, quasi-static Bouc–Wen table, averaged integrator),
    at a coarse table and a short horizon, never imports Exudyn."""
    root = __import__("pathlib").Path(__file__).resolve().parent.parent
    sc = tmp_path / "small.toml"
    sc.write_text(f'extends = "{(root / "scenarios" / "goes8_detumble.toml").as_posix()}"\n'
                  "[dissipation]\ntable_points = 2\n[solver]\nhorizon_yr = 0.05\n[output]\nplots = false\n")
    mods = _modules_after(
        "import os\n"
        f"os.environ['SPINEVO_CACHE'] = {str(tmp_path / 'cache')!r}\n"
        "from spinevo.run.runner import run_scenario\n"
        f"r = run_scenario({str(sc)!r}, {str(tmp_path / 'out')!r}, progress=False, summary=False)\n"
        "assert r.status == 'ok', r.message")
    assert "exudyn" not in mods

"""[dissipation.slosh]: the fuel-slosh sink from a scenario file, its errors and its validity warning."""

import warnings
from pathlib import Path

import numpy as np
import pytest

from spinevo.dissipation.slosh import WithSlosh, slosh_cycle_average
from spinevo.run.assembly import dissipation_law
from spinevo.scenario import ScenarioError, load_scenario

DEMO = Path(__file__).resolve().parents[2] / "scenarios" / "demo.toml"


def _scenario(tmp_path, body: str):
    f = tmp_path / "slosh.toml"
    f.write_text(f'extends = "{DEMO.as_posix()}"\n' + body)
    return f


def test_slosh_table_adds_the_sink_to_the_scenario_law(tmp_path):
    f = _scenario(tmp_path, "[dissipation.slosh]\ncoupling = 1e-3\nslug_inertia = 5.0\n")
    scn = load_scenario(f)
    assert scn.dissipation.slosh == (1e-3, 5.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # r is small here: no warning
        law = dissipation_law(scn)
    assert isinstance(law, WithSlosh) and law.slosh.coupling == 1e-3
    base = dissipation_law(load_scenario(DEMO))
    w, _ = scn.initial_state()
    extra = float(law.power(w, scn.I_B) - base.power(w, scn.I_B))
    H = float(np.linalg.norm(scn.I_B * w))
    # the instantaneous slosh part is positive in a tumble; its cycle average is the closed form's
    assert extra > 0 and slosh_cycle_average(1e-3, H, H * H / float(w @ (scn.I_B * w)), scn.I_B) > 0
    assert scn.digest != load_scenario(DEMO).digest


def test_a_strongly_coupled_slug_is_warned_about_with_the_remedy(tmp_path):
    f = _scenario(tmp_path, "[dissipation.slosh]\ncoupling = 0.5\nslug_inertia = 2.0\n")
    with pytest.warns(UserWarning, match=r"slosh.toml: \[dissipation.slosh\] coupling ratio .* lower "
                                         r"dissipation.slosh.coupling or raise slug_inertia"):
        dissipation_law(load_scenario(f))


@pytest.mark.parametrize("body, key, expect", [
    ("[dissipation.slosh]\ncoupling = -1.0\nslug_inertia = 2.0\n", "dissipation.slosh.coupling", "> 0"),
    ("[dissipation.slosh]\ncoupling = 1.0\n", "dissipation.slosh.slug_inertia", "slug_inertia"),
    ("[dissipation.slosh]\ncoupling = 1.0\nslug_inertia = 2.0\nviscosity = 3\n", "dissipation.slosh.viscosity",
     "unknown key"),
])
def test_bad_slosh_values_name_the_file_and_key(tmp_path, body, key, expect):
    f = _scenario(tmp_path, body)
    with pytest.raises(ScenarioError) as err:
        load_scenario(f)
    msg = str(err.value)
    assert "slosh.toml" in msg and key in msg and expect in msg, msg

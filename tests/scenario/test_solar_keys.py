"""Scenario keys of the solar torque: [environment.solar], [environment.orbit], [satellite.optics].

Defaults equal the library objects they stand for (GOES-8's graveyard orbit, the optics table's
materials), unit suffixes convert, an absent [environment] leaves a scenario's content and digest
as they were, and every bad value names its file and key (``solar_cases/``).
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from numpy.testing import assert_allclose

from spinevo.environment.optics import DEFAULT_MATERIALS
from spinevo.environment.orbit import KeplerOrbit
from spinevo.errors import SpinevoError
from spinevo.scenario import load_scenario
from spinevo.scenario.schema import KEY_BY_PATH, MATERIALS, ScenarioError

CASES = Path(__file__).resolve().parent / "solar_cases"
BASE = CASES / "base_solar.toml"


def test_materials_of_the_schema_are_the_optics_table():
    """The schema's material names are exactly spinevo.environment.optics' (no drift)."""
    assert set(MATERIALS) == set(DEFAULT_MATERIALS)


def test_defaults_are_goes8_graveyard_and_torque_off():
    """Without [environment] the torque is off and the orbit is KeplerOrbit.goes8_graveyard()."""
    scn = load_scenario(CASES.parents[2] / "scenarios" / "demo.toml")
    assert scn.environment.solar.enabled is False
    assert scn.environment.solar.eclipses is True and scn.environment.solar.shadowing is False
    assert scn.environment.solar.sun_step == 86400.0
    ref = KeplerOrbit.goes8_graveyard()
    got = scn.environment.orbit.build()
    # the same formula a = (GM (P/2pi)^2)^(1/3) on the same inputs: rounding only
    assert_allclose([got.a, got.e, got.i, got.raan, got.argp, got.M0], [ref.a, ref.e, ref.i, ref.raan, ref.argp, ref.M0],
                    rtol=1e-15, atol=0.0)
    assert "environment" not in scn.to_dict()  # absent table: content (and digest) unchanged


def test_enabled_false_table_changes_only_the_content():
    """An explicit [environment.solar] enabled = false is the same physics (spec) as no table."""
    scn = load_scenario(BASE)
    off = scn.with_overrides({"environment.solar.enabled": False})
    assert off.environment.solar == type(off.environment.solar)()
    assert off.digest != scn.digest


def test_suffixes_convert_to_si():
    """_h/_d on sun_step, _min/_km and _deg on the orbit convert to s, m and rad."""
    scn = load_scenario(BASE).with_overrides({
        "environment.solar.sun_step_h": 6.0, "environment.orbit.semi_major_axis_km": 42464.0,
        "environment.orbit.inclination_deg": 10.9, "environment.orbit.raan_deg": 90.0,
        "environment.orbit.mean_anomaly_deg": 180.0, "environment.orbit.eccentricity": 0.001})
    sol, orb = scn.environment.solar, scn.environment.orbit
    assert sol.sun_step == 6.0 * 3600.0
    assert orb.semi_major_axis == 42464.0e3 and orb.period is None
    assert orb.inclination == math.radians(10.9) and orb.raan == math.radians(90.0)
    k = orb.build()
    assert k.a == 42464.0e3 and k.M0 == math.pi and k.e == 0.001
    p = load_scenario(BASE).with_overrides({"environment.orbit.period_d": 1.0}).environment.orbit
    # period -> a by Kepler's third law; back to the period through the orbit's own formula
    assert_allclose(p.build().period, 86400.0, rtol=1e-13)
    assert load_scenario(BASE).with_overrides({"environment.solar.sun_step_d": 0.5}).environment.solar.sun_step == 43200.0


def test_optics_parts_and_overrides():
    """Part materials and per-material overrides reach the materials table; unset keys keep defaults."""
    scn = load_scenario(BASE).with_overrides({"satellite.optics.bus": "absorber",
                                              "satellite.optics.mli.rho_d": 0.2,
                                              "satellite.optics.solar_cell.emissivity": 0.8})
    assert scn.optics.bus == "absorber"
    mats = scn.optics.materials()
    assert mats["mli"].rho_d == 0.2 and mats["mli"].rho_s == DEFAULT_MATERIALS["mli"].rho_s
    assert mats["solar_cell"].emissivity == 0.8 and mats["solar_cell"].rho_s == DEFAULT_MATERIALS["solar_cell"].rho_s
    assert mats["cfrp"] == DEFAULT_MATERIALS["cfrp"]


def test_documented_defaults_match_the_specs():
    """The schema's defaults are the spec dataclasses' defaults (one set of numbers)."""
    from spinevo.scenario.model import OpticsSpec, OrbitSpec, SolarSpec

    for spec, section in ((SolarSpec(), "environment.solar"), (OrbitSpec(), "environment.orbit"),
                          (OpticsSpec(), "satellite.optics")):
        for name, value in vars(spec).items():
            key = KEY_BY_PATH.get(f"{section}.{name}")
            if key is None:  # OpticsSpec.overrides: the per-material tables
                continue
            assert key.default == value or (key.default is None and value is None), (section, name)


ERRORS = {
    "optics_negative.toml": ["satellite.optics.solar_cell.rho_s = -0.05", ">= 0 and <= 1"],
    "optics_sum.toml": ["satellite.optics.mli.rho_d = 0.8", "rho_s + rho_d <= 1", "0.3 + 0.8 = 1.1"],
    "optics_unknown_material.toml": ["satellite.optics.bus = 'gold_foil'", "'mli'", "'absorber'"],
    "optics_unknown_table.toml": ["unknown key 'satellite.optics.kapton'", "solar_cell", "mli"],
    "optics_bad_key.toml": ["unknown key 'satellite.optics.mli.emisivity'",
                            "Did you mean 'satellite.optics.mli.emissivity'?"],
    "solar_rigid.toml": ["environment.solar.enabled = true", "model = 'rigid'", "structural model"],
    "solar_no_epoch.toml": ["environment.solar.enabled = true", "an epoch_utc"],
    "sail_on_seed.toml": ["environment.solar.sail_area = 8.0", "model = 'symmetric'", "'goes-like' only"],
    "sun_step_long.toml": ["environment.solar.sun_step_d = 30.0", "> 0 and <= 10 [d]"],
    "orbit_two_sizes.toml": ["environment.orbit.semi_major_axis_km = 42164.0",
                             "'environment.orbit.period_min' is also set"],
    "orbit_inside_earth.toml": ["environment.orbit.semi_major_axis_km = 6000.0", "> 6378.14 [km]"],
    "shadow_step_zero.toml": ["environment.solar.shadow_step_deg = 0.0", "> 0 and <= 15 [deg]"],
    "solar_out_of_ephemeris.toml": ["epoch_utc = '2099-06-01T00:00:00Z'", "1900-2100", "2101.0"],
}


def test_every_case_file_is_in_the_table():
    """No bad case is left unchecked (the base excluded)."""
    assert {p.name for p in CASES.glob("*.toml")} - {"base_solar.toml"} == set(ERRORS)


def test_base_is_valid():
    """The base loads, so each case's error is its own change."""
    scn = load_scenario(BASE)
    assert scn.environment.solar.enabled is True and scn.satellite.model == "symmetric"


@pytest.mark.parametrize("case", sorted(ERRORS))
def test_bad_value_names_file_and_key(case):
    """One-paragraph ScenarioError starting with the file, naming the key as spelled and the expectation."""
    with pytest.raises(ScenarioError) as info:
        load_scenario(CASES / case)
    msg = str(info.value)
    assert isinstance(info.value, SpinevoError) and "\n" not in msg
    assert msg.startswith(str(CASES / case) + ":"), msg
    for fragment in ERRORS[case]:
        assert fragment in msg, f"{fragment!r} not in {msg!r}"

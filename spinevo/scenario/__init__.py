"""Scenarios: validated, frozen descriptions of a spin-evolution run, loaded from TOML.

A scenario file names the satellite, its initial spin state, the dissipation law, the solver
settings, the outputs and optional flexible windows.  Non-SI values carry a unit suffix
(``spin_period_min``, ``nutation_deg``, ``horizon_yr``, ``epoch_utc``) and are converted on load;
variants use ``extends = "base.toml"`` plus a few overrides.  Every problem — unknown or
misspelled key, wrong type, NaN, out-of-range or non-physical value, bad ``extends`` — raises a
one-paragraph :class:`ScenarioError` naming the file, the dotted key, the value and what was
expected.  The full key reference is ``docs/scenario_format.md`` (generated from
:mod:`spinevo.scenario.schema`).

Examples
--------
>>> from spinevo.scenario import load_scenario            # doctest: +SKIP
>>> scn = load_scenario("scenarios/demo.toml")             # doctest: +SKIP
>>> omega0_BN_B, q0_BN = scn.initial_state()               # doctest: +SKIP
>>> scn.with_overrides({"initial.spin_period_min": 5}).digest  # doctest: +SKIP
"""

from spinevo.scenario.model import (
    BoucWenSpec,
    DissipationSpec,
    FlexibleWindow,
    InitialSpec,
    JointSpec,
    ObservationWindow,
    OutputSpec,
    SatelliteSpec,
    Scenario,
    SolverSpec,
    load_scenario,
    scenario_from_dict,
)
from spinevo.scenario.schema import KEYS, ScenarioError, reference_markdown

__all__ = ["BoucWenSpec", "DissipationSpec", "FlexibleWindow", "InitialSpec", "JointSpec",
           "KEYS", "ObservationWindow", "OutputSpec", "SatelliteSpec", "Scenario", "ScenarioError", "SolverSpec",
           "load_scenario", "reference_markdown", "scenario_from_dict"]

"""Loud failure of a run whose energy ledger does not close relative to its own dissipation.

Case: the GOES-like satellite (3 fixed-interface modes per appendage) on its stiff, sharply
yielding Bouc–Wen hinges (k_bw = 2000 N m/rad, beta = 5, u_y = 1e-5 rad), in a 600-s tumble,
from the quasi-static state: it dissipates only ~7e-8 of its energy per period, so a GA step of
0.2 s leaves a ledger residual of tens of % of E_diss (measured 21 % over 600 s; GA's bounded
energy oscillation) while staying far below the 1e-5 E(0) energy-conservation bound.
"""

import numpy as np
import pytest

from spinevo.appendage.model import reduce_satellite
from spinevo.appendage.quasistatic import quasi_static_initial
from spinevo.flexible import FlexibleSettings, run_flexible
from spinevo.flexible.power import dissipated_power
from spinevo.flexible.run import ledger_status
from spinevo.hysteresis.boucwen import BoucWen
from spinevo.structure.goes import goes_like_satellite
from spinevo.structure.satellite import JointLaw, seed_satellite

AXIS = np.array([0.3, 0.8, 0.5]) / np.linalg.norm([0.3, 0.8, 0.5])
W = 2 * np.pi / 600.0 * AXIS
T_END = 300.0


@pytest.fixture(scope="module")
def goes():
    s = goes_like_satellite(n_modes=3, joint=JointLaw(k=0.0, bouc_wen=BoucWen.seed(5.0, k=2000.0, u_y=1e-5)))
    red = reduce_satellite(s)
    return s, red, quasi_static_initial(red, W, transient=1)


def test_too_coarse_step_fails_loudly_naming_the_bound(goes):
    s, red, init = goes
    run = run_flexible(red, W, t_end=T_END, settings=FlexibleSettings(solver="GA", dt=0.2), initial=init)
    assert run.ledger_drift() < run.settings.ledger_tolerance  # precondition: the old E(0) bound alone passes it
    assert run.status == "ledger"
    assert "dissipation_tolerance" in run.message and "of the dissipated energy" in run.message
    assert run.ledger_over_dissipation() > run.settings.dissipation_tolerance


def test_fine_step_passes(goes):
    """RK44, dt = 0.05 s: ledger ~3e-7 of E_diss (measured), status ok."""
    s, red, init = goes
    run = run_flexible(red, W, t_end=T_END, settings=FlexibleSettings(solver="RK44", dt=0.05), initial=init)
    assert run.ok, run.message
    assert run.ledger_over_dissipation() < 1e-4  # RK44 truncation at 0.05 s; measured ~3e-7


def test_dissipated_power_propagates_the_status():
    """Seed asymmetric model on its soft hysteretic hinge (as in test_flexible_power), GA at
    dt = 0.05 s: its ledger is ~1 % of E_diss (measured), so with a 1e-4 bound the power
    estimate must carry status "ledger"; with the default 5 % it is "ok"."""
    s = seed_satellite("asymmetric", JointLaw(k=0.0, bouc_wen=BoucWen.seed(5.0, k=2.0, u_y=2e-4)), n_modes=2)
    red = reduce_satellite(s)
    w = 2 * np.pi / 20.0 * AXIS
    strict = dissipated_power(red, w, settings=FlexibleSettings(dt=0.05, dissipation_tolerance=1e-4),
                              n_cycles=1, steps_per_cycle_qs=400)
    assert strict.status == "ledger" and not strict.ok
    assert strict.details["status"] == "ledger" and "dissipation_tolerance" in strict.message
    default = dissipated_power(red, w, settings=FlexibleSettings(dt=0.05), n_cycles=1, steps_per_cycle_qs=400)
    assert default.ok, default.message
    assert default.details["ledger_over_dissipation"] < 0.05  # the default bound (see FlexibleSettings)


def test_dissipation_free_model_is_bounded_by_energy_conservation_only():
    """No dissipative joint: E_loss = 0 identically, the E(0) bound alone applies."""
    E = np.array([1.0, 1.0 - 1e-9, 1.0 + 1e-9])
    st, _ = ledger_status(1.0 - E, E, 0.0, np.ones((3, 3)), FlexibleSettings(), 0.1, dissipative=False)
    assert st == "ok"


def test_non_dissipating_dissipative_model_passes_below_the_floor():
    """Dissipative joints that dissipate nothing pass while |ledger| <= ledger_floor E(0) (1e-10)."""
    E = np.array([1.0, 1.0 - 5e-11])
    st, _ = ledger_status(1.0 - E, E, 0.0, np.ones((2, 3)), FlexibleSettings(), 0.1, dissipative=True)
    assert st == "ok"
    E = np.array([1.0, 1.0 - 2e-10])
    st, msg = ledger_status(1.0 - E, E, 0.0, np.ones((2, 3)), FlexibleSettings(), 0.1, dissipative=True)
    assert st == "ledger" and "ledger_floor" in msg

"""The averaged solar run stops where its steps fall below a rotation (averaged._StallEvent).

A toy flow checks the event against scipy's stepping: y4' = -sign(y4) holds y4 at 0 (a sliding
surface, where every step that reaches across meets the kink) while a flow that only kinks at 0
crosses it cleanly. The GOES-8 case is the one that made the calibration hang: weak slosh, the
averaged flow of both regimes driving I_d onto the separatrix."""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from spinevo.evolve import ExternalTorque, evolve
from spinevo.evolve.averaged import STALL_STEPS, _StallEvent

ROOT = Path(__file__).resolve().parents[2]
T, H = 1.0, 1.0  # the toy's T and |H|: a rotation pi |H| / T = pi s


def _toy(flow, y4_0=10.0, span=40.0, max_step=np.inf):
    def rhs(t, y):
        return np.array([0.0, 0.0, 0.0, 0.0, flow(y[4])])

    ev = _StallEvent(max_step)
    sol = solve_ivp(rhs, (0.0, span), [T, H, 0.0, 0.0, y4_0], method="DOP853", rtol=1e-9, atol=1e-12,
                    max_step=max_step, events=[ev])
    return sol, ev


def test_a_sliding_surface_stops_the_run_soon_after_it_is_reached():
    sol, ev = _toy(lambda x: -math.copysign(1.0, x))
    assert sol.status == 1 and len(sol.t_events[0]) == 1
    # reached at t = 10; then STALL_STEPS steps shorter than pi s: the stop comes within that many rotations
    assert 10.0 <= sol.t_events[0][0] < 10.0 + STALL_STEPS * math.pi
    assert ev.period == pytest.approx(math.pi) and ev.longest == STALL_STEPS
    assert sol.t[-1] == sol.t_events[0][0]  # the run ends at the event


def test_a_clean_kink_crossing_does_not_stop_the_run():
    sol, ev = _toy(lambda x: 1.0 + 0.5 * abs(x), y4_0=-10.0)
    assert sol.status == 0 and len(sol.t_events[0]) == 0
    assert ev.longest < STALL_STEPS  # the steps near the kink shrink only for a few


def test_steps_held_short_by_max_step_are_not_a_stall():
    """Steps cut by the user's max_step (below a rotation) are not counted: only the error control's are."""
    sol, ev = _toy(lambda x: -0.01, y4_0=1.0, span=2000.0, max_step=1.0)
    # ~2000 steps below a rotation, all but the first few (scipy's initial step, grown x10 a step) at max_step
    assert sol.status == 0 and sol.t.size > 1000 and ev.longest < 5


@pytest.fixture(scope="module")
def held_case():
    """GOES-8's 2016 state in the calibration case with the array at 0 deg, slosh coupling 1e-5 and no
    hinge law (initial spin 1.6 s, negative sense), taken from its averaged run one save (2 d) before
    the averaged flow held it on the separatrix. Before the stall event the averaged run advanced ~1 s
    of model time per step there and did not finish."""
    from spinevo.run import assembly
    from spinevo.scenario import load_scenario

    scn = load_scenario(ROOT / "scenarios" / "goes8_history.toml").with_overrides(
        {"dissipation.law": "none", "dissipation.slosh.coupling": 1e-5, "dissipation.slosh.slug_inertia": 4.0,
         "satellite.goes.array_angle_deg": 0.0, "initial.spin_period": 1.6, "initial.spin_sense": "negative"})
    t0 = 392601600.0  # s from the scenario's epoch
    omega = np.array([0.009970181411815295, 0.0, -0.0356486655820033])
    q = np.array([0.9992253640167391, 0.020523863994649942, 0.03355212212115665, 0.0013030784747514834])
    ext = ExternalTorque.solar(assembly.solar_torque_model(scn).shifted(t0))
    return scn, omega, q, ext, assembly.dissipation_law(scn), assembly.solver_settings(scn)


@pytest.mark.parametrize("method", ["averaged", "hybrid"])
def test_goes8_held_on_the_separatrix(held_case, method):
    """Averaged: stops inside the 10-day span, status 'outside_validity', the message naming the
    separatrix and the remedy. Hybrid: hands over to the full method there and reaches the end."""
    import dataclasses

    scn, omega, q, ext, law, settings = held_case
    ts = np.arange(6) * 2 * 86400.0
    tr = evolve(omega, q, np.asarray(scn.I_B, float), law, ts[-1], dataclasses.replace(settings, method=method),
                t_save=ts, external_torque=ext)
    if method == "averaged":
        assert tr.status == "outside_validity" and "separatrix" in tr.message and "method = 'hybrid'" in tr.message
        # held from ~4.7 d on (the stop measured at 402962 s; the saves after it are not computed)
        assert 86400.0 < tr.stats["limit_t"] < 6 * 86400.0 and tr.t[-1] <= tr.stats["limit_t"]
    else:
        assert tr.status == "ok", tr.message
        kinds = [s[2] for s in tr.stats["segments"]]
        assert "full" in kinds and kinds[-1] == "averaged", tr.stats["segments"]

"""The finite layout's settled start (FlexibleSettings(hinge="finite", settle=n)): a start taken from the
quasi-static model leaves a free vibration of the finite model's hinges (its equilibrium lacks the finite
hinge's centrifugal stiffening); the settling pre-run removes it (issue 11)."""

import numpy as np
import pytest

from spinevo.appendage.model import reduce_satellite
from spinevo.appendage.quasistatic import body_rate_period, quasi_static_initial
from spinevo.benchmarks.flexible import free_vibration
from spinevo.errors import ParameterError
from spinevo.flexible import FlexibleSettings, run_flexible
from spinevo.flexible.run import FINITE_MIN_YIELD, settle_finite_start, validity_status
from spinevo.hysteresis.boucwen import BoucWen
from spinevo.structure.goes import goes_like_satellite
from spinevo.structure.satellite import JointLaw
from test_flexible_finite_hinge import B_rates, hub_and_plate

AXIS = np.array([0.3, 0.8, 0.5]) / np.linalg.norm([0.3, 0.8, 0.5])
W_GOES = 2 * np.pi / 600.0 * AXIS
VIBRATION_BOUND = 2e-11  # rad: 10x below the quasi-static start's 2.0e-10, 5x above the settled start's 3.7e-12


@pytest.fixture(scope="module")
def goes1():
    """GOES-like satellite, 1 clamped mode per appendage, its sharply yielding Bouc–Wen hinge (u_y = 1e-5 rad)."""
    red = reduce_satellite(goes_like_satellite(n_modes=1, joint=JointLaw(k=0.0, bouc_wen=BoucWen.seed(5.0, k=2000.0,
                                                                                                      u_y=1e-5))))
    return red, quasi_static_initial(red, W_GOES, transient=1)


def test_settled_start_removes_the_startup_vibration(goes1):
    """From the quasi-static start the wing's first hinge axis vibrates by 2.0e-10 rad rms (its equilibrium in
    the finite model sits ~4e-10 rad away); after one settling body-rate period 3.7e-12 rad, the same tumble."""
    red, init = goes1
    st = FlexibleSettings(hinge="finite", dt=0.05, newton_tolerance=1e-8)
    start = settle_finite_start(red, W_GOES, initial=init, settings=st, periods=1)
    assert start.t_settle == pytest.approx(body_rate_period(red.structure, W_GOES), rel=1e-12)
    runs = {name: run_flexible(red, w, q, t_end=20.0, initial=ini, settings=st, save_every=0.05)
            for name, w, q, ini in (("quasi-static", W_GOES, (1.0, 0.0, 0.0, 0.0), init),
                                    ("settled", start.omega_B, start.q_BN, start.initial))}
    a = {name: free_vibration(r.t, r.hinge_angles[:, 0]) for name, r in runs.items()}
    assert a["quasi-static"] > VIBRATION_BOUND, a  # the defect the settled start removes
    assert a["settled"] < VIBRATION_BOUND, a
    q, s = runs["quasi-static"], runs["settled"]
    # the same tumble: over the pre-run |H_N| and T move within the bound a run itself must keep |H_N| to
    # (momentum_tolerance 1e-4; the damped Lie-group step does not conserve H_N exactly: measured 2.1e-5)
    dH = abs(np.linalg.norm(s.H_N[0]) / np.linalg.norm(q.H_N[0]) - 1.0)
    dT = abs(s.kinetic[0] / q.kinetic[0] - 1.0)
    print(f"pre-run: |H_N| changed by {dH:.2e}, T by {dT:.2e}; vibration {a}")
    assert dH <= st.momentum_tolerance and dT <= 2 * st.momentum_tolerance  # T ~ H^2


def test_settle_setting_and_guard():
    """settle: whole periods, finite layout only; a settled start lifts the small-yield guard."""
    with pytest.raises(ParameterError, match="settle"):
        FlexibleSettings(settle=1)
    with pytest.raises(ParameterError, match="settle"):
        FlexibleSettings(hinge="finite", settle=1.5)
    with pytest.raises(ParameterError, match="settle"):
        FlexibleSettings(hinge="finite", settle=-1)
    args = ("finite", np.zeros((5, 3)), np.zeros((5, 1)), 0.01)
    kw = dict(first_elastic=np.inf, n_hinge=[1], min_yield=0.5 * FINITE_MIN_YIELD)
    st = validity_status(*args, **kw)
    assert st is not None and "settle=1" in st[1]
    assert validity_status(*args, **kw, settled=True) is None


def test_run_flexible_starts_from_the_settled_state():
    """settle=1 in run_flexible = settle_finite_start then a run from its end state (same numbers: the same
    computation), and the run says so; the unsettled run from the same start is flagged by the small-yield guard."""
    bw = BoucWen.seed(5.0, k=2.0, u_y=0.2 * FINITE_MIN_YIELD)
    s = hub_and_plate(k=0.5, c=0.0, axes=("y",), bw=bw)
    red = reduce_satellite(s)
    w = B_rates(s, [0.0, 0.01, 0.3])
    init = {"q": [np.array([0.01])], "qd": [np.zeros(1)]}
    st = FlexibleSettings(hinge="finite", dt=0.05, settle=1)
    start = settle_finite_start(red, w, initial=init, settings=st)
    run = run_flexible(red, w, t_end=10.0, initial=init, settings=st)
    assert "settling pre-run" in run.message and "yield" not in run.message, run.message
    np.testing.assert_allclose(run.omega_B[0], start.omega_B, rtol=1e-9)  # built from the same state
    np.testing.assert_allclose(run.hinge_angles[0], start.initial["q"][0][:1], rtol=1e-9, atol=1e-15)
    plain = run_flexible(red, w, t_end=10.0, initial=init, settings=FlexibleSettings(hinge="finite", dt=0.05))
    assert plain.status == "validity" and "yield" in plain.message

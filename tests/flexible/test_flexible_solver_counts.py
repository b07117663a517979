"""FlexibleRun.newton_iterations / jacobians: Exudyn's Newton counts of one run's solve (what ``spinevo bench
flexible`` prints to show where the finite hinge's time goes, issue 11)."""

import numpy as np

from spinevo.appendage.model import reduce_satellite
from spinevo.flexible import FlexibleSettings, run_flexible
from test_flexible_finite_hinge import B_rates, hub_and_plate


def test_newton_counts_are_those_of_the_run():
    """The implicit solver takes at least one Newton iteration per step and at least one Jacobian (the first);
    the counts belong to the run (a second, identical run reports the same, not a running total); the explicit
    RK44 has no Newton iteration."""
    s = hub_and_plate(k=0.5, c=1.0)
    red = reduce_satellite(s)
    w = B_rates(s, [0.05, 0.1, 0.3])
    init = {"q": [np.array([0.3])], "qd": [np.zeros(1)]}
    st = FlexibleSettings(hinge="finite", dt=0.05)
    runs = [run_flexible(red, w, t_end=10.0, initial=init, settings=st) for _ in range(2)]
    for r in runs:
        assert r.ok, r.message
        assert r.steps == 200  # 10 s / 0.05 s: Exudyn's post-step call at t = 0 is not a step
        assert r.newton_iterations >= 200  # 10 s / 0.05 s steps, each at least one iteration
        assert 1 <= r.jacobians <= r.newton_iterations
    assert (runs[1].newton_iterations, runs[1].jacobians) == (runs[0].newton_iterations, runs[0].jacobians)
    rk = run_flexible(red, w, t_end=10.0, initial=init, settings=FlexibleSettings(solver="RK44", dt=0.01))
    assert (rk.newton_iterations, rk.jacobians) == (0, 0)
    assert rk.steps == 1000

"""The deep long-axis-tumble case of the loop-closure validation (issue 12, item 2).

The case's direct Exudyn runs (the relaxation and every direct table node) use the modal hinge,
valid only while the largest body rate stays <= MODAL_SPIN_RATIO_LIMIT of the first appendage
mode; a deep tumble has the largest body rates of the whole relaxation at its start. These tests
check the case's preconditions from the rigid torque-free orbit (its largest rate over the orbit,
``orbit_max_rate``), and that the claims' verdict fails on a summary that misses them. The
physics claims themselves run in the validation (fast-mode prefix under
``tests/test_validation_fast.py``, full run ``spinevo validate loop-closure``).
"""

import math

import numpy as np
import pytest

from spinevo.appendage.model import reduce_satellite
from spinevo.cli import load_validation
from spinevo.dissipation.table import state_from_invariants
from spinevo.flexible.run import MODAL_SPIN_RATIO_LIMIT
from spinevo.run.assembly import orbit_max_rate

LC = load_validation("loop-closure")


@pytest.fixture(scope="module")
def deep():
    case = LC.DEEP
    s = LC.satellite(case)
    red = reduce_satellite(s)
    I_B = np.asarray(s.principal_inertia()[0], dtype=float)
    H0 = I_B[2] * 2 * math.pi / case.spin_period
    return case, red, I_B, H0


def test_deep_start_is_a_deep_long_axis_tumble(deep):
    """I_min/I_max < I_d0/I_max <= 0.4 (issue 12: the main job starts at 0.24; this structure's
    LAM ends at its minor axis, I_min/I_max = 0.323)."""
    case, _, I_B, _ = deep
    assert I_B[0] / I_B[2] < case.id0 <= 0.4
    assert LC.initial_Id(case, I_B) == pytest.approx(case.id0 * I_B[2], rel=1e-15)


@pytest.mark.parametrize("fast", [False, True])
def test_every_deep_node_and_the_start_inside_the_modal_hinge_range(deep, fast):
    """Each direct table node runs from its rigid state's body rates: the largest rate over that
    torque-free orbit over the first appendage mode must not exceed the modal hinge's limit
    (else the node run's status is "validity"). Exact orbit maximum: no tolerance needed."""
    case, red, I_B, H0 = deep
    grid = LC.deep_grid(I_B, fast)
    for Id in np.r_[grid, LC.initial_Id(case, I_B)]:
        ratio = orbit_max_rate(state_from_invariants(I_B, H0, Id), I_B) / red.first_appendage_frequency
        assert ratio <= MODAL_SPIN_RATIO_LIMIT, f"node I_d/I_max = {Id / I_B[2]:.4f}: rate / mode {ratio:.4f}"


@pytest.mark.parametrize("fast", [False, True])
def test_deep_grid_brackets_the_start(deep, fast):
    """The start (and the rigid-equivalent start, within 0.5 % of I_max of it: the deformed
    panel's extra |H| and energy) lies between the two deepest LAM nodes, so the long-horizon model
    never extrapolates below the deepest node; the fast grid reaches beyond where the prefix ends
    (I_d grows by ~0.04 I_max in 1000 s at P_d ~ 8e-6 W)."""
    case, _, I_B, _ = deep
    grid = LC.deep_grid(I_B, fast) / I_B[2]
    lo, hi = case.id0 - 0.005, case.id0 + 0.005
    assert grid[0] < lo and grid[1] > hi
    assert np.all(grid > I_B[0] / I_B[2])
    if fast:
        assert grid[-1] > case.id0 + 0.1
    else:
        assert grid[-1] > 0.999 and np.sum(grid < I_B[1] / I_B[2]) >= 10


def _summary(fast, shape, sep_dir, t99_dir):
    ref, ship = "long-horizon (full), direct-run table", LC.DEEP_SHIPPED
    return dict(fast=fast, span=0.6, shape_rel_to_span={ref: shape, ship: shape},
                shape_max_abs_dId_over_Imax={ref: 0.6 * shape, ship: 0.6 * shape},
                separatrix_s={ref: 1000.0, ship: 1000.0, "direct, rigid-equivalent": sep_dir},
                t99_s={ref: 5000.0, ship: 5000.0, "direct, rigid-equivalent": t99_dir})


@pytest.mark.parametrize("shape, sep, t99, passed", [
    (0.05, 1050.0, 5200.0, True),
    (0.11, 1050.0, 5200.0, False),            # history off by 11 % of the span
    (0.05, 1110.0, 5200.0, False),            # crossing 11 % late
    (0.05, 1050.0, 4450.0, False),            # t99 11 % early
    (0.05, 1050.0, float("nan"), False),      # never reaches 0.99 I_max
])
def test_deep_verdict_fails_when_a_claim_is_missed(shape, sep, t99, passed):
    S = _summary(False, shape, sep, t99)
    assert all(ok for _, ok, _ in LC.deep_verdict(S)) is passed
    if not passed:
        with pytest.raises(AssertionError, match="deep-LAM loop closure"):
            LC.deep_checks(S)


def test_deep_verdict_fast_mode_checks_the_history_only():
    """No crossing within the prefix: only the history claim (per pairing) is checked."""
    assert [ok for _, ok, _ in LC.deep_verdict(_summary(True, 0.05, float("nan"), float("nan")))] == [True, True]
    assert [ok for _, ok, _ in LC.deep_verdict(_summary(True, 0.12, float("nan"), float("nan")))] == [False, False]

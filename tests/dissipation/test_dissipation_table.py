"""The Bouc–Wen-derived dissipation table: physics of the tabulated law, interpolation, cache.

Structure: the seed's asymmetric model (rigid bus + one flexible panel, 4 clamped modes) on a
pure Bouc–Wen hinge (k_bw = 2 N m/rad, beta = 20, gamma = -19, a = 0.5) spun at a 10-s period:
the loop-closure regime (tumbling frequency <= 0.16 of the first appendage mode).
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import spinevo.dissipation.table as dt_mod
from spinevo.dissipation.laws import TabulatedLaw
from spinevo.dissipation.table import (
    TableOptions,
    bouc_wen_law,
    build_table,
    id_nodes,
    node_power,
    state_from_invariants,
    table_key,
)
from spinevo.errors import ParameterError
from spinevo.evolve import SolverSettings, evolve
from spinevo.hysteresis.boucwen import BoucWen
from spinevo.structure.satellite import JointLaw, seed_satellite

OPT = TableOptions(steps_per_cycle=200)  # loop-area sampling error ~1/N^2, < 1e-4 here


def _structure(u_y=2e-3, k=2.0):
    return seed_satellite("asymmetric", JointLaw(k=0.0, bouc_wen=BoucWen.seed(20.0, k=k, u_y=u_y)), n_modes=4)


@pytest.fixture(scope="module")
def sat():
    from spinevo.appendage.model import reduce_satellite
    s = _structure()
    I_B = s.principal_inertia()[0]
    return s, reduce_satellite(s), I_B, float(I_B[2] * 2 * math.pi / 10.0)


@pytest.fixture(scope="module")
def table(sat):
    s, red, I_B, H = sat
    return build_table(s, [H], id_nodes(I_B, n_lam=2, n_sam=4, inner=0.01, outer=0.8), OPT, progress=None)


def test_table_power_is_non_negative(table):
    """P_d >= 0 at every node and everywhere in between (hysteresis only absorbs energy)."""
    law = table.law
    Id = np.linspace(law.I_B[0], law.I_B[2], 301)
    assert np.all(law.P_table >= 0.0)
    assert np.all(law.power_at(law.H_grid[0], Id) >= 0.0)


def test_table_power_is_zero_at_principal_axis_spin(table, sat):
    """Spin about the major or the minor axis: constant load, no loop, P_d = 0 exactly."""
    _, _, I_B, H = sat
    law = table.law
    w = np.array([[H / I_B[0], 0, 0], [0, 0, H / I_B[2]]])
    assert_allclose(law.power(w), 0.0, atol=0.0)  # exact: the boundary nodes carry 0


def test_quasi_static_power_vanishes_toward_the_major_axis(table):
    """P_d decreases monotonically along the SAM nodes toward I_max (smaller wobble, smaller loops)."""
    law = table.law
    sam = law.Id_grid > law.I_B[1]
    assert np.all(np.diff(law.P_table[0, sam]) < 0)


def test_table_reproduces_node_values(table, sat):
    """At the grid nodes the table returns the computed node powers (to round-off)."""
    _, _, _, H = sat
    law = table.law
    nodes = np.array([n.P_d for n in table.nodes])
    inner = law.Id_grid[1:-1]
    assert_allclose(law.power_at(H, inner), nodes, rtol=1e-12)  # exp(log(P)) round trip


def test_table_interpolation_error_between_dense_nodes(sat):
    """Geometric node spacing of ratio 1.5 in the distance to I_max: < 5 % error at midpoints.

    The table interpolates geometrically in I_d; for a local power law P ~ d^p (p ~ 1.3 here)
    between nodes of ratio r = 1.5 the error at the geometric midpoint is
    r^(-p (f - 1/2)) - 1 with f = (r - sqrt(r))/(r - 1) = 0.55, i.e. about -2.6 %.
    """
    s, red, I_B, H = sat
    d = (I_B[2] - I_B[1]) * np.array([0.3, 0.2, 0.3 / 1.5**2])
    nodes = np.sort(I_B[2] - d)
    law = build_table(s, [H], nodes, OPT, progress=None).law
    mids = I_B[2] - np.sqrt(d[:-1] * d[1:])
    exact = np.array([node_power(red, H, m, OPT).P_d for m in mids])
    assert_allclose(law.power_at(H, mids), exact, rtol=0.05)  # bound stated in the docstring


def test_steady_loop_power_does_not_depend_on_the_transient(sat):
    """Once the Bouc–Wen shakedown has converged, P_d is a property of the spin state.

    Near the major axis a one-cycle transient from the virgin state overestimates P_d (the
    ratcheting z still dissipates); 4 and 64 discarded cycles must agree to the shakedown
    tolerance.
    """
    s, red, I_B, H = sat
    Id = I_B[2] - 0.02 * (I_B[2] - I_B[1])
    a = node_power(red, H, Id, TableOptions(steps_per_cycle=200, transient=4))
    b = node_power(red, H, Id, TableOptions(steps_per_cycle=200, transient=64))
    assert a.converged and b.converged
    assert_allclose(a.P_d, b.P_d, rtol=3e-3)  # shakedown_rtol = 1e-3 per cycle, a few cycles' worth


# -- direct (Exudyn) nodes ------------------------------------------------------------------------

DIRECT = TableOptions(method="direct", dt=0.00625, transient=16, n_cycles=2, direct_discard=1,
                      steps_per_cycle=2000)  # the loop-closure table's node options


@pytest.fixture(scope="module")
def direct_node(sat):
    s, red, I_B, H = sat
    Id = I_B[2] - 0.4 * (I_B[2] - I_B[1])
    return Id, node_power(red, H, Id, DIRECT)


def test_direct_node_matches_quasi_static_node_in_the_quasi_static_regime(sat, direct_node):
    """Independent methods at one SAM state (wobble at ~0.08 of the first mode): Exudyn run vs
    quasi-static solve."""
    s, red, I_B, H = sat
    Id, d = direct_node
    q = node_power(red, H, Id, TableOptions(steps_per_cycle=600))
    assert d.converged and d.frequency_ratio < 0.1
    # quasi-static error O(f/f_mode)^2 < 1 % plus the 1 + 2-cycle node run's start-up and
    # relaxation drift (a 3 + 4-cycle run differs by ~10 %, measured in the loop-closure REPORT)
    assert_allclose(d.P_d, q.P_d, rtol=0.1)


def test_direct_node_energy_label_moves_toward_the_major_axis(sat, direct_node):
    """Dissipation at fixed |H| only lowers T, so the energy-equivalent label lies above the node
    and below the node shifted by the energy the run can have lost (P_d over the whole run, x2
    for the start-up)."""
    _, _, I_B, H = sat
    Id, d = direct_node
    n_run = DIRECT.direct_discard + DIRECT.n_cycles
    T = H**2 / (2 * Id)
    upper = H**2 / (2 * (T - 2.0 * d.P_d * n_run * d.period))
    assert Id < d.I_d_label < upper


def test_direct_node_reports_the_flexible_state_it_measured(sat, direct_node):
    """Direct nodes carry their run's window-mean |H_N| and E (the input of the rigid-equivalent
    label); |H_N| is the node's |H| plus what the deformed, flapping panel adds (the
    (spin / first mode)^2 ~ 4 % effect on the panel's share: a few 1e-3, bound 2 %)."""
    s, red, I_B, H = sat
    Id, d = direct_node
    assert d.H_flex is not None and abs(d.H_flex / H - 1) < 0.02
    assert d.E_flex is not None and abs(d.E_flex / (H**2 / (2 * Id)) - 1) < 0.02
    q = node_power(red, H, Id, TableOptions(steps_per_cycle=100))
    assert q.H_flex is None and q.E_flex is None


def test_direct_options_keys(sat):
    """direct_discard enters the cache key of direct tables only (quasi-static keys unchanged)."""
    assert TableOptions(direct_discard=3).key() == TableOptions().key()
    assert TableOptions(method="direct", direct_discard=3).key() != TableOptions(method="direct").key()
    with pytest.raises(ParameterError, match="direct_discard"):
        TableOptions(method="direct", direct_discard=-1)


def test_state_from_invariants_round_trip(sat):
    """The built state has the requested |H| and I_d."""
    _, _, I_B, H = sat
    Id = 0.5 * (I_B[1] + I_B[2])
    w = state_from_invariants(I_B, H, Id)
    h = I_B * w
    assert_allclose([np.linalg.norm(h), h @ h / (w @ h)], [H, Id], rtol=1e-12)


def test_bad_node_rejected(sat):
    s, red, I_B, H = sat
    with pytest.raises(ParameterError, match="I_d"):
        node_power(red, H, I_B[2] * 1.01, OPT)


# -- cache ---------------------------------------------------------------------------------------

def _counting(monkeypatch):
    calls = []

    def fake(reduced, H, I_d, options=None):
        calls.append((H, I_d))
        return dt_mod.NodePower(1e-6 * (I_d - reduced.structure.principal_inertia()[0][0]), 0.0, 0.1, 4, True, 10.0)

    monkeypatch.setattr(dt_mod, "node_power", fake)
    return calls


def test_cache_hit_returns_same_table_without_recomputation(sat, tmp_path, monkeypatch):
    s, _, I_B, H = sat
    calls = _counting(monkeypatch)
    grid = id_nodes(I_B, n_lam=1, n_sam=2)
    first = bouc_wen_law(s, [H], grid, OPT, cache_dir=tmp_path, progress=None)
    n_built = len(calls)
    second = bouc_wen_law(s, [H], grid, OPT, cache_dir=tmp_path, progress=None)
    assert n_built == grid.size and len(calls) == n_built
    assert_allclose(second.P_table, first.P_table, rtol=0, atol=0)
    assert second.digest == first.digest == table_key(s, [H], grid, OPT)


@pytest.mark.parametrize("change", ["bouc_wen_k", "yield_scale", "grid", "options"])
def test_cache_misses_on_changed_structure_joint_grid_or_options(sat, tmp_path, monkeypatch, change):
    s, _, I_B, H = sat
    calls = _counting(monkeypatch)
    grid = id_nodes(I_B, n_lam=1, n_sam=2)
    bouc_wen_law(s, [H], grid, OPT, cache_dir=tmp_path, progress=None)
    n0 = len(calls)
    s2, grid2, opt2 = s, grid, OPT
    if change == "bouc_wen_k":
        s2 = _structure(k=2.5)
    elif change == "yield_scale":
        s2 = _structure(u_y=3e-3)
    elif change == "grid":
        grid2 = id_nodes(I_B, n_lam=1, n_sam=3)
    else:
        opt2 = TableOptions(steps_per_cycle=300)
    bouc_wen_law(s2, [H], grid2, opt2, cache_dir=tmp_path, progress=None)
    assert len(calls) > n0, f"changed {change} hit the cache"


# -- relaxation-time exponent ---------------------------------------------------------------------
#
# Derivation: quasi-static inertial loads scale as omega^2, so the wobble amplitude of
# the hinge angle X ~ omega^2 at fixed I_d. For X << u_y (n = 1) the steady loop area is ~ X^3,
# P_d ~ omega * X^3 ~ omega^7; for X >> u_y the loops saturate, area ~ 4 (1-a) k u_y X, P_d ~ omega^3.
# The energy to lose between two I_d levels is ~ H^2 ~ omega^2, so tau ~ omega^(2 - p):
# omega^-5 (small amplitude, steeper than constant-Q's omega^-3) ... omega^-1 (fully yielded).


def _relaxation_exponent(u_y):
    """d ln tau / d ln omega from the averaged integrator on a two-H table (periods 20 s, 10 s).

    tau: time from I_d = I_max - 0.5 w to I_max - 0.1 w (w = I_max - I_int).
    """
    s = _structure(u_y=u_y)
    I_B = s.principal_inertia()[0]
    w = I_B[2] - I_B[1]
    nodes = I_B[2] - w * np.geomspace(0.6, 0.05, 6)
    Hs = I_B[2] * 2 * math.pi / np.array([20.0, 10.0])
    law = build_table(s, Hs, nodes, OPT, progress=None).law
    taus = []
    for H in Hs:
        w0 = state_from_invariants(I_B, H, I_B[2] - 0.5 * w)
        tr = evolve(w0, [1.0, 0, 0, 0], I_B, law, 1e9, SolverSettings(method="averaged"),
                    t_save=np.geomspace(1e-3, 1e9, 4000))
        taus.append(np.interp(I_B[2] - 0.1 * w, tr.dynamic_inertia, tr.t))
    return float(np.log(taus[1] / taus[0]) / np.log(2.0))


def test_bouc_wen_relaxation_exponent_between_the_limits():
    """Loop-closure structure (u_y = 2 mrad, partly yielded loops): -5 < m < -1, reported."""
    m = _relaxation_exponent(2e-3)
    print(f"Bouc-Wen relaxation exponent (u_y = 2e-3 rad): tau ~ omega^{m:.3f}")
    assert -5.0 < m < -1.0


def _power_exponent(beta, u_y, frac):
    """2 - d ln P_d / d ln omega at I_d = I_max - frac (I_max - I_int), periods 20 s and 10 s."""
    from spinevo.appendage.model import reduce_satellite
    s = seed_satellite("asymmetric", JointLaw(k=0.0, bouc_wen=BoucWen.seed(beta, k=2.0, u_y=u_y)), n_modes=4)
    red = reduce_satellite(s)
    I_B = s.principal_inertia()[0]
    Id = I_B[2] - frac * (I_B[2] - I_B[1])
    P = [node_power(red, I_B[2] * 2 * math.pi / per, Id, OPT) for per in (20.0, 10.0)]
    assert all(n.converged for n in P), "shakedown not converged"
    return 2.0 - float(np.log(P[1].P_d / P[0].P_d) / np.log(2.0))


@pytest.mark.slow
def test_bouc_wen_relaxation_exponent_fully_yielded_limit():
    """X >> u_y (u_y = 1e-5 rad, X ~ 1e-3 rad): tau ~ omega^-1."""
    m = _power_exponent(20.0, 1e-5, 0.5)
    print(f"Bouc-Wen relaxation exponent (X >> u_y): tau ~ omega^{m:.3f}")
    assert_allclose(m, -1.0, atol=0.05)  # corrections O(u_y/X) ~ 1e-2 (measured -1.025)


@pytest.mark.slow
def test_bouc_wen_relaxation_exponent_approaches_small_amplitude_limit():
    """u_y = 0.1 rad, X ~ 3e-3 rad (beta X/u_y ~ 0.5): within 0.25 of the X^3 limit -5.

    The first-order correction of the loop area is O(beta X/u_y); the strict limit needs
    u_y ~ 1 rad, whose shakedown takes > 256 cycles per node (measured, too slow for a test).
    """
    m = _power_exponent(20.0, 0.1, 0.1)
    print(f"Bouc-Wen relaxation exponent (X < u_y): tau ~ omega^{m:.3f}")
    assert -5.0 - 0.05 < m < -4.75  # measured -4.88; the lower bound is the X^3 limit

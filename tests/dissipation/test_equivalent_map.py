"""The rigid-equivalent map of a flexible state, the deformed steady spins it rests on, and the
direct table placed at the mapped node states (``TableOptions(label="equivalent")``).

Structures: the seed's asymmetric model (rigid bus + one flexible panel, 4 clamped modes) on a
linear hinge (2 N m/rad), on a stiff hinge (1e4 N m/rad) and on the loop-closure Bouc–Wen hinge.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import spinevo.dissipation.table as dt_mod
from spinevo.appendage.model import reduce_satellite
from spinevo.appendage.steady import steady_spin_state
from spinevo.dissipation.equivalent import EquivalentRigidMap, equivalent_rigid_map
from spinevo.dissipation.table import TableOptions, build_table, state_from_invariants
from spinevo.errors import ParameterError
from spinevo.appendage.invariants import initial_invariants
from spinevo.flexible import FlexibleSettings, run_flexible
from spinevo.hysteresis.boucwen import BoucWen
from spinevo.structure.satellite import JointLaw, seed_satellite


def _H(structure, period):
    return float(structure.principal_inertia()[0][2] * 2 * math.pi / period)


@pytest.fixture(scope="module")
def linear():
    return seed_satellite("asymmetric", JointLaw(k=2.0), n_modes=4)


@pytest.fixture(scope="module")
def bouc_wen():
    s = seed_satellite("asymmetric", JointLaw(k=0.0, bouc_wen=BoucWen.seed(20.0, k=2.0, u_y=2e-3)), n_modes=4)
    return s, reduce_satellite(s)


def test_relaxed_state_maps_to_the_major_axis(bouc_wen):
    """A steady deformed major-axis spin solved at an |H| between the map's solved states maps to
    I_d = I_max: the power-law interpolation of E_min(H) holds between them (E ~ H^1.996 here;
    the curvature over 1 % in H leaves ~1e-8, bound 1e-6), and H_r^2 / 2 I_max = E_min."""
    s, red = bouc_wen
    I = s.principal_inertia()[0]
    H = _H(s, 10.0)
    emap = equivalent_rigid_map(red, [H])
    w, init, _ = steady_spin_state(red, 1.005 * H / I[2])
    H_s, E_s = initial_invariants(red, w, init)
    assert emap.H_major[0] < H_s < emap.H_major[-1]
    H_r, I_r = emap.rigid(H_s, E_s)
    assert_allclose(I_r, I[2], rtol=1e-6)
    assert_allclose(H_r**2 / (2 * I[2]), E_s, rtol=1e-6)


def test_energy_below_the_relaxed_level_is_impossible_so_mapped_states_stay_inside(bouc_wen):
    """Lowering E at fixed |H| moves the mapped state toward I_max, monotonically; it reaches
    I_max exactly at E = E_min."""
    s, red = bouc_wen
    I = s.principal_inertia()[0]
    H = _H(s, 10.0)
    emap = equivalent_rigid_map(red, [H])
    E = float(emap.E_min(H)) * np.linspace(1.2, 1.0, 21)
    _, I_r = emap.rigid(H, E)
    assert np.all(np.diff(I_r) > 0)
    assert_allclose(I_r[-1], I[2], rtol=1e-14)


def test_deformed_major_inertia_exceeds_the_undeformed_one_as_spin_squared(linear):
    """Centrifugal deflection moves panel mass away from the spin axis, so the relaxed state's
    H^2 / 2 E_min exceeds I_max, by c (omega / omega_1)^2 to leading order (linear hinge: the
    deflection is linear in the load ~ omega^2). Halving the period must multiply the excess by
    4; next order (omega / omega_1)^2 <= 1e-2 at a 20-s period (measured 4.005, 4.019)."""
    I = linear.principal_inertia()[0]
    excess = []
    for period in (80.0, 40.0, 20.0):
        emap = equivalent_rigid_map(reduce_satellite(linear), [_H(linear, period)])
        excess.append(emap.H_major[0] ** 2 / (2 * emap.E_major[0]) / I[2] - 1)
    assert excess[0] > 0
    assert_allclose(np.array(excess[1:]) / np.array(excess[:-1]), 4.0, rtol=0.02)


def test_map_is_the_identity_for_a_stiff_structure():
    """Stiff hinge, slow spin: the flexible state started from a rigid state is that rigid state
    to (omega / omega_1)^2 times the panel's share (<= 4e-6; measured ~2e-9), and the deformed
    separatrix is I_int."""
    stiff = seed_satellite("asymmetric", JointLaw(k=1e4), n_modes=4)
    I = stiff.principal_inertia()[0]
    H, Id = _H(stiff, 100.0), 0.5 * (I[1] + I[2])
    red = reduce_satellite(stiff)
    emap = equivalent_rigid_map(red, [H])
    run = run_flexible(red, state_from_invariants(I, H, Id), t_end=0.02, settings=FlexibleSettings(dt=0.01),
                       save_every=0.01)
    H_r, I_r = emap.rigid(float(np.linalg.norm(run.H_N[0])), float(run.energy[0]))
    assert_allclose([H_r, I_r, emap.separatrix(H)], [H, Id, I[1]], rtol=1e-7)


def test_intermediate_axis_steady_spin_is_a_fixed_point(bouc_wen):
    """The deformed intermediate-axis spin (the separatrix energy) is steady: bus rates, hinge
    angles and E_diss do not move over 10 s. It is unstable (growth ~0.26 /s here), so round-off
    grows ~14x: bounds 1e-10 of the rate / deflection (measured 3e-15 / 1e-12), E_diss at noise."""
    s, red = bouc_wen
    I = s.principal_inertia()[0]
    w, init, info = steady_spin_state(red, 2 * math.pi / 10, axis="intermediate")
    assert info["residual"] <= 1e-14
    run = run_flexible(red, w, t_end=10.0, settings=FlexibleSettings(solver="RK44", dt=0.0025), save_every=0.5,
                       initial=init)
    assert np.max(np.abs(run.omega_B - run.omega_B[0])) < 1e-10 * np.linalg.norm(w)
    u = run.hinge_angles
    assert np.max(np.ptp(u, axis=0)) < 1e-10 * np.max(np.abs(u))
    # noise: the hinge moment (≤ k max|u|) working through a wobble of the size just bounded (1e-10 max|u|);
    # (measured ≤ 0.01 of it: E_diss ≈ 0.15 k max|u| ptp(u)); a tumbling state at this |H| dissipates ~1e-6 W
    k_hinge = s.appendages[0].joint.bouc_wen.k
    assert run.E_diss[-1] < k_hinge * np.max(np.abs(u)) * 1e-10 * np.max(np.abs(u))
    h = I * w
    assert abs(h @ h / (w @ h) - I[1]) < 1e-2 * (I[2] - I[1])  # about the (slightly tilted) intermediate axis


def test_bad_axis_rejected(bouc_wen):
    s, red = bouc_wen
    with pytest.raises(ParameterError, match="axis"):
        steady_spin_state(red, 0.5, axis="long")


def test_equivalent_label_options():
    """label = 'equivalent' joins the cache key; 'node' keys are those of older caches."""
    with pytest.raises(ParameterError, match="label"):
        TableOptions(method="direct", label="bus")
    for method in ("quasi-static", "direct"):
        assert TableOptions(method=method, label="equivalent").key() != TableOptions(method=method).key()
        assert "node" not in TableOptions(method=method).key()


def test_quasi_static_node_reports_its_flexible_state(bouc_wen):
    """With label = 'equivalent' a quasi-static node carries the flexible state of its body rates
    and quasi-static panel: the power is unchanged, and that state is the one a direct node run
    starts from (``quasi_static_initial``, whose history is driven by Euler's equations integrated
    at rtol 1e-12 instead of the analytic motion), so the two agree to that tolerance."""
    s, red = bouc_wen
    I = s.principal_inertia()[0]
    H, Id = _H(s, 10.0), I[2] - 0.3 * (I[2] - I[1])
    opt = TableOptions(steps_per_cycle=200)
    a = dt_mod.node_power(red, H, Id, opt)
    b = dt_mod.node_power(red, H, Id, TableOptions(steps_per_cycle=200, label="equivalent"))
    assert a.H_flex is None and b.P_d == a.P_d
    from spinevo.appendage.quasistatic import quasi_static_initial
    w = state_from_invariants(I, H, Id)
    run = run_flexible(red, w, t_end=0.02, settings=FlexibleSettings(dt=0.01), save_every=0.01,
                       initial=quasi_static_initial(red, w, b.transient + opt.n_cycles, 200))
    assert_allclose([b.H_flex, b.E_flex], [np.linalg.norm(run.H_N[0]), run.energy[0]], rtol=1e-12)
    # the deformed, flapping panel adds |H| and E at the same bus rates (order (spin / mode)^2 ~ 4 %
    # of the panel's share; measured ~0.6 % at this structure's LAM / SAM nodes)
    assert b.H_flex > H and b.E_flex > H**2 / (2 * Id)


# -- the table at the mapped states (node runs replaced by fakes: plumbing only) -----------------

class _Map(EquivalentRigidMap):
    """E_min = H^2 / 2 I_max: maps (H, E) to (H, H^2 / 2E), the rigid reading itself."""


def _fake_nodes(monkeypatch, shift):
    """Node runs that 'relaxed' by ``shift(H, I_d)`` in I_d, with P_d = 1e-6 (I_d - I_min)."""
    def fake(reduced, H, I_d, options=None):
        I0 = reduced.structure.principal_inertia()[0][0]
        Id_run = I_d + shift(H, I_d)
        return dt_mod.NodePower(1e-6 * (I_d - I0), 0.0, 0.1, 4, True, 10.0, None, None, H, H**2 / (2 * Id_run))

    def fake_map(reduced, H_values):
        I = np.asarray(reduced.structure.principal_inertia()[0], float)
        H = np.array([1.0, 2.0]) * I[2]
        return _Map(I, H, H**2 / (2 * I[2]), H, H**2 / (2 * I[1]))

    monkeypatch.setattr(dt_mod, "node_power", fake)
    monkeypatch.setattr(dt_mod, "equivalent_rigid_map", fake_map)


@pytest.fixture(scope="module")
def plain():
    return seed_satellite("asymmetric", JointLaw(k=2.0), n_modes=1)


def test_equivalent_table_places_each_power_at_its_mapped_state(plain, monkeypatch):
    I = plain.principal_inertia()[0]
    _fake_nodes(monkeypatch, lambda H, Id: 0.1 * (I[2] - Id))
    grid = I[2] - (I[2] - I[1]) * np.array([0.8, 0.4, 0.1])
    b = build_table(plain, [0.2], grid, TableOptions(method="direct", label="equivalent"), progress=None)
    assert_allclose(b.law.Id_grid[1:-1], grid + 0.1 * (I[2] - grid), rtol=1e-12)
    assert_allclose(b.law.P_table[0, 1:-1], 1e-6 * (grid - I[0]), rtol=1e-12)
    assert b.rigid_map is not None


def test_equivalent_table_rows_share_one_grid(plain, monkeypatch):
    """Two |H| rows with different label shifts: common grid = the mean labels, each row
    interpolated geometrically onto it (exact for a row whose labels are the grid)."""
    I = plain.principal_inertia()[0]
    _fake_nodes(monkeypatch, lambda H, Id: (0.05 if H < 0.25 else 0.15) * (I[2] - Id))
    grid = I[2] - (I[2] - I[1]) * np.array([0.8, 0.4, 0.1])
    b = build_table(plain, [0.2, 0.3], grid, TableOptions(method="direct", label="equivalent"), progress=None)
    assert_allclose(b.law.Id_grid[1:-1], grid + 0.1 * (I[2] - grid), rtol=1e-12)
    lab0 = grid + 0.05 * (I[2] - grid)
    expect = np.exp(np.interp(b.law.Id_grid[1:-1], lab0, np.log(1e-6 * (grid - I[0]))))
    assert_allclose(b.law.P_table[0, 1:-1], expect, rtol=1e-12)


def test_equivalent_table_rejects_node_runs_that_cross(plain, monkeypatch):
    """A node run that relaxes past its neighbour has no place in an ordered table: clear error."""
    I = plain.principal_inertia()[0]
    grid = I[2] - (I[2] - I[1]) * np.array([0.8, 0.4, 0.1])
    _fake_nodes(monkeypatch, lambda H, Id: 0.9 * (I[2] - Id) if Id < grid[1] else 0.0)
    with pytest.raises(ParameterError, match="label"):
        build_table(plain, [0.2], grid, TableOptions(method="direct", label="equivalent"), progress=None)


def test_unloaded_spin_converges():
    """GOES-like structure spun about its intermediate axis: the panels' centrifugal load
    vanishes (deflection ~1e-18), and the fixed point must not compare round-off with round-off
    (the residual is floored at 1e-9 rad or modal unit)."""
    from spinevo.structure.goes import goes_like_satellite
    s = goes_like_satellite()
    I = s.principal_inertia()[0]
    _, init, info = steady_spin_state(reduce_satellite(s), 2 * math.pi / 600 * I[2] / I[1], axis="intermediate")
    assert info["residual"] <= 1e-10
    assert max(float(np.max(np.abs(q))) for q in init["q"]) < 1e-12

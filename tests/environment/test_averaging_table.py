"""The tabulated phase-space average of the solar torque (spinevo.environment.averaged_table).

Body: the GOES-like facets (array turned 35 deg) with the structure's own inertias; the tables are
built once per module into a temporary cache (~4 s for the default grid)."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.environment.averaged_table import (BRANCHES, Id_of_xi, averaged_solar_table, branch_index,
                                                build_averaged_solar_table, interpolation_error, xi_of_Id)
from spinevo.environment.averaging import averaged_solar_rates
from spinevo.environment.facets import facets_from_structure, goes_layout
from spinevo.environment.orbit import KeplerOrbit
from spinevo.environment.solar import SolarTorqueModel
from spinevo.environment.sun import sun_table
from spinevo.errors import ParameterError
from spinevo.evolve.averaged import lit_fraction_table
from spinevo.rigid.torquefree import TorqueFreeMotion
from spinevo.structure.goes import goes_like_satellite


def _rot(axis, angle):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


@pytest.fixture(scope="module")
def body(tmp_path_factory):
    s = goes_like_satellite()
    I_B, _ = s.principal_inertia()
    f = facets_from_structure(s, goes_layout(array_angle_deg=35.0))
    tab = averaged_solar_table(f, I_B, cache_dir=tmp_path_factory.mktemp("cache"))
    return I_B, f, tab


@pytest.mark.parametrize("direction", [(0.25, 0.3, 0.92), (0.95, 0.25, 0.2), (0.0, 0.0, -1.0)])
def test_average_does_not_depend_on_H(body, direction):
    """Scaling omega by 3 (|H| x 3, same polhode) leaves <tau_N> unchanged and scales <omega . tau> by 3:
    the u-nodes are the same, so to rounding (1e-12)."""
    I_B, f, _ = body
    w = 2 * math.pi / 300.0 * np.asarray(direction) / np.linalg.norm(direction)
    h = np.array([0.3, -0.5, 0.8])
    s = np.array([0.5, -0.3, 0.81]) / np.linalg.norm([0.5, -0.3, 0.81])
    t1, p1 = averaged_solar_rates(f, I_B, w, h, s)
    t3, p3 = averaged_solar_rates(f, I_B, 3.0 * w, h, s)
    assert_allclose(t3, t1, rtol=0, atol=1e-12 * np.linalg.norm(t1))
    assert_allclose(p3, 3.0 * p1, rtol=1e-12)


@pytest.mark.parametrize("direction", [(0.25, 0.3, 0.92), (0.95, 0.25, 0.2)])
def test_average_depends_only_on_the_angle_between_h_and_the_sun(body, direction):
    """Turning h and s together by any rotation R turns <tau_N> by R and leaves <omega . tau> unchanged
    (so the average is a function of the angle between them): equal up to the phi quadrature, whose nodes
    move with the frame (kinks: ~n_phi^-2, measured 1e-5 at n_phi = 512): bound 1e-4 of |<tau>|."""
    I_B, f, _ = body
    w = 2 * math.pi / 300.0 * np.asarray(direction) / np.linalg.norm(direction)
    h = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    s = np.array([0.5, -0.3, 0.81]) / np.linalg.norm([0.5, -0.3, 0.81])
    t0, p0 = averaged_solar_rates(f, I_B, w, h, s, n_phi=512)
    for axis, ang in (((1, 2, 3), 0.7), ((-2, 0.5, 1), 2.1)):
        R = _rot(axis, ang)
        t1, p1 = averaged_solar_rates(f, I_B, w, R @ h, R @ s, n_phi=512)
        assert_allclose(t1, R @ t0, atol=1e-4 * np.linalg.norm(t0))
        assert_allclose(p1, p0, atol=1e-4 * abs(p0))


def test_xi_coordinate_round_trip_and_ends(body):
    """xi = 1/(1 + ln(1/delta)): 1 at the principal axes, 0 at the separatrix, and Id_of_xi inverts it (to the
    conditioning of delta = |I_d - I2|/span at small xi: xi = 0.05 is delta = 6e-9, I_d - I2 = 3e-7 kg m^2 beside
    I_d = 3346, so a rounding of I_d moves xi by ~1e-8 relative: bound 1e-6)."""
    I_B = body[0]
    I1, I2, I3 = np.sort(I_B)
    assert xi_of_Id(I3, I_B) == (True, 1.0) and xi_of_Id(I1, I_B) == (False, 1.0)
    assert xi_of_Id(I2, I_B)[1] == 0.0
    for sam in (True, False):
        for x in (0.05, 0.3, 0.77):
            assert_allclose(xi_of_Id(Id_of_xi(x, sam, I_B), I_B), (sam, x), rtol=1e-6)


def test_table_interpolation_error_against_direct_averages(body):
    """40 random states (branch, I_d, h, Sun): the table (33 x 73 nodes, Catmull-Rom) against direct
    averages with a finer quadrature (48 Gauss nodes per quarter, 256 angles; 16 nodes against 64 already
    differ by ~5e-4 of the torque, the kinks of the facet torque make every rule converge algebraically).
    Measured ~1e-3 of the largest torque, power within ~1e-3 of |omega| |<tau>| (cell size ~0.03 in xi and
    2.5 deg in theta): bound 2e-3 for both."""
    _, f, tab = body
    e_tau, e_pow = interpolation_error(tab, f, n_samples=40, seed=3)
    assert e_tau < 2e-3 and e_pow < 2e-3, (e_tau, e_pow)


@pytest.mark.parametrize("sign", [1, -1])
def test_uniform_rotation_is_the_limit_of_the_table(body, sign):
    """At I_d = I_max the table is uniform rotation about +/-B3 (the phi average only), and the direct
    average at a slightly nutating state (I3 - I_d = 1e-6 (I3 - I2)) tends to it: both within the table's own
    phi quadrature error (64 angles against 1024, ~n^-2 for kinks; measured up to 1.8e-3 for the power):
    3e-3 of |<tau>| and of |<omega . tau>|."""
    I_B, f, tab = body
    w = sign * np.array([0.0, 0.0, 2 * math.pi / 300.0])
    h = np.array([0.2, 0.6, -0.77]) / np.linalg.norm([0.2, 0.6, -0.77])
    s = np.array([0.5, -0.3, 0.81]) / np.linalg.norm([0.5, -0.3, 0.81])
    direct, p_direct = averaged_solar_rates(f, I_B, w, h, s, 1.0, n_phi=1024)
    H = float(np.linalg.norm(I_B * w))
    t_tab, p_tab = tab.rates(h * H, I_B[2], sign, s, 1.0)
    assert_allclose(t_tab, direct, atol=3e-3 * np.linalg.norm(direct))
    assert_allclose(p_tab, p_direct, atol=3e-3 * abs(p_direct))
    I1, I2, I3 = np.sort(I_B)
    near = TorqueFreeMotion.from_invariants(H, I3 - 1e-6 * (I3 - I2), I_B, sign=sign)
    t_near, _ = averaged_solar_rates(f, I_B, near.omega_B(0.0), h, s, 1.0, n_phi=1024)
    assert_allclose(t_near, direct, atol=1e-4 * np.linalg.norm(direct))
    # the other branch is another body for the Sun
    other, _ = tab.rates(h * H, I_B[2], -sign, s, 1.0)
    assert np.linalg.norm(other - t_tab) > 0.05 * np.linalg.norm(t_tab)


def test_all_branches_tend_to_the_saddle_mean_at_the_separatrix(body):
    """Close to the separatrix the orbit dwells near the two saddles (spin about +/-B2), so all four branches
    tend to the saddle mean, the table's xi = 0 row (one value for all branches). From delta = 0.5 to 1e-12
    (K(m) from ~1.6 to ~14, 8 Gauss nodes per unit of K) the distance shrinks by 9x to 40x (measured; the
    approach is roughly 1/K for LAM and SAM+ and slower for SAM- at this Sun angle): bound 5x. And the table
    at I_d = I2 is the saddle mean up to its phi quadrature (64 against 64 angles about another frame: 1e-3)."""
    I_B, f, tab = body
    h = np.array([0.2, 0.6, -0.77]) / np.linalg.norm([0.2, 0.6, -0.77])
    s = np.array([0.5, -0.3, 0.81]) / np.linalg.norm([0.5, -0.3, 0.81])
    I2 = np.sort(I_B)[1]
    e2 = np.zeros(3)
    e2[int(np.argsort(I_B)[1])] = 1.0 / I2
    saddle = 0.5 * (averaged_solar_rates(f, I_B, e2, h, s, 1.0)[0] + averaged_solar_rates(f, I_B, -e2, h, s, 1.0)[0])
    for name in BRANCHES:
        sam, sign = name.startswith("SAM"), (1 if name.endswith("+") else -1)
        dist = []
        for delta in (0.5, 1e-12):
            xi = 1.0 / (1.0 + math.log(1.0 / delta))
            m = TorqueFreeMotion.from_invariants(1.0, Id_of_xi(xi, sam, I_B), I_B, sign=sign)
            K = m.period_omega * m.omega_p / 4.0
            tau, _ = averaged_solar_rates(f, I_B, m.omega_B(0.0), h, s, 1.0, n_nodes=int(max(16, 8 * K)))
            dist.append(np.linalg.norm(tau - saddle))
        assert dist[1] < dist[0] / 5.0, (name, dist)
    assert_allclose(tab.values[:, 0], np.broadcast_to(tab.values[0, 0], tab.values[:, 0].shape), rtol=0, atol=0)
    t_sep, _ = tab.rates(h, I2, 1, s, 1.0)
    assert_allclose(t_sep, saddle, atol=1e-3 * np.linalg.norm(saddle))


def test_table_cache_reads_what_it_wrote(tmp_path, body):
    """The second call reads the file (no build) and gives the same values; other facets, another digest."""
    I_B, f, _ = body
    grid = dict(n_xi=5, n_theta=9, n_phi=16)
    a = averaged_solar_table(f, I_B, cache_dir=tmp_path, **grid)
    b = averaged_solar_table(f, I_B, cache_dir=tmp_path, **grid)
    assert a.build_s > 0 and b.build_s == 0.0 and a.digest == b.digest
    assert_allclose(b.values, a.values, rtol=0, atol=0, equal_nan=True)
    g = facets_from_structure(goes_like_satellite(), goes_layout(array_angle_deg=10.0))
    assert averaged_solar_table(g, I_B, cache_dir=tmp_path, **grid).digest != a.digest
    with pytest.raises(ParameterError, match="grid"):
        averaged_solar_table(f, I_B, cache_dir=tmp_path, n_thta=9)


def test_sphere_and_bad_inertia_are_refused(body):
    f = body[1]
    with pytest.raises(ParameterError, match="sphere"):
        build_averaged_solar_table(f, [5.0, 5.0, 5.0])
    with pytest.raises(ParameterError, match="I_B"):
        build_averaged_solar_table(f, [5.0, -1.0, 5.0])


def test_axisymmetric_body_has_one_regime(body):
    """An oblate body (I1 = I2) has only SAM orbits: the LAM rows are NaN and never read."""
    f = body[1]
    tab = build_averaged_solar_table(f, [2.0, 2.0, 3.0], n_xi=5, n_theta=9, n_phi=16)
    assert np.all(np.isnan(tab.values[:2])) and np.all(np.isfinite(tab.values[2:]))
    assert branch_index(True, -1) == 3 and branch_index(False, 1) == 0


def test_orbit_mean_lit_fraction_table():
    """The tabulated orbit-mean lit fraction (anti-Sun arc only, 120 samples) equals the mean over one whole
    orbit sampled every 15 s (SolarTorqueModel.orbit_lit_fraction, n = 5760) centred on the eclipse that the
    node's period holds (its centre within half a period of the node), within 5e-5 (the coarser rule's resolution of the ~70-min shadow), through a spring
    eclipse season at GEO; 1 outside the seasons. (Centred on the node itself, a period can hold the end of
    one eclipse and the start of the next, which misses the ~1 deg the anti-Sun point advances per orbit.)"""
    from spinevo.environment.orbit import shadow_fraction

    s = goes_like_satellite()
    f = facets_from_structure(s, goes_layout())
    tab = sun_table("2005-01-20T00:00:00", 150 * 86400.0)
    orb = KeplerOrbit.goes8_graveyard()
    model = SolarTorqueModel(f, sun=tab, orbit=orb)
    lit = lit_fraction_table(model, 86400.0, 148 * 86400.0)
    t0, step, n = lit[0], lit[1], int(lit[2])
    nodes = t0 + step * np.arange(n)
    ok = np.nonzero((nodes > tab.t0 + step) & (nodes < tab.t_end - step))[0][::4]
    ref = []
    for i in ok:
        tt = nodes[i] + step * np.linspace(-0.75, 0.75, 4321)
        dark = np.nonzero(shadow_fraction(orb.position(tt), tab.position(tt)) < 1.0)[0]
        runs = np.split(dark, np.nonzero(np.diff(dark) > 1)[0] + 1) if dark.size else []
        mids = [0.5 * (tt[r[0]] + tt[r[-1]]) for r in runs]
        mine = [m for m in mids if abs(m - nodes[i]) <= 0.5 * step]
        ref.append(float(model.orbit_lit_fraction(mine[0], n=5760)[0]) if mine else 1.0)
    ref = np.array(ref)
    assert_allclose(lit[3:][ok], ref, atol=5e-5)
    assert ref.min() < 0.96 and ref.max() == 1.0          # the season is inside the span
    assert np.all(lit[3:] <= 1.0)

"""Self-shadowing: the lit fraction of facets hidden behind others, its table, and the shadowed torque.

Geometry with exact answers: plates stacked along z with sizes and offsets aligned to the 8 x 8
sample cells, so the sampled fraction equals the area fraction exactly.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.environment.facets import FacetModel, PanelShape, box_facets
from spinevo.environment.optics import DEFAULT_MATERIALS
from spinevo.environment.shadowing import SAMPLES, illumination_fraction, sample_points, shadow_table
from spinevo.environment.solar import SolarTorqueModel, solar_torque_nb
from spinevo.environment.srp import srp_force_torque

MATS = DEFAULT_MATERIALS


def _plate(center, size, label, normal=(0.0, 0.0, 1.0)):
    return PanelShape(tuple(center), normal, (1.0, 0.0, 0.0), size, size).facets(MATS, label)


def _stack(offset_x=0.0, top=2.0, low=1.0):
    """A top plate (top x top m) at z = 1 over a low plate (low x low m) at z = 0, shifted by offset_x."""
    return FacetModel.concatenate([_plate((0.0, 0.0, 1.0), top, "top"), _plate((offset_x, 0.0, 0.0), low, "low")])


def _by_label(facets, frac):
    return dict(zip(facets.labels, np.asarray(frac).tolist()))


def test_facet_fully_behind_another_is_dark_and_the_rest_unchanged():
    """Sun from +z: the low plate (under the larger top plate) is dark; the top plate's lit side is whole.
    Sun from -z: the low plate's back is lit, and it hides 1/4 of the top plate's back (1 m^2 of 4)."""
    f = _stack()
    up = _by_label(f, illumination_fraction(f, [0.0, 0.0, 1.0]))
    assert up["low.front"] == 0.0 and up["top.front"] == 1.0
    down = _by_label(f, illumination_fraction(f, [0.0, 0.0, -1.0]))
    assert down["low.back"] == 1.0 and down["top.back"] == 0.75  # 16 of 64 cells, exactly


def test_partial_shadow_is_the_area_fraction():
    """An occluder covering half of the facet below (edges on sample-cell boundaries) leaves exactly half lit;
    a tilted Sun moves the shadow by tan(angle) x height, as geometry says."""
    f = FacetModel.concatenate([_plate((0.5, 0.0, 1.0), 1.0, "top"), _plate((0.0, 0.0, 0.0), 1.0, "low")])
    assert _by_label(f, illumination_fraction(f, [0.0, 0.0, 1.0]))["low.front"] == 0.5
    # Sun tilted toward -x by atan(0.25): the shadow moves +x by 0.25 m, the low plate is 3/4 lit
    s = np.array([-0.25, 0.0, 1.0])
    assert _by_label(f, illumination_fraction(f, s))["low.front"] == 0.75


def test_convex_body_is_never_shadowed_and_its_torque_unchanged():
    """A box alone: every facet fully lit from every direction; the shadowed torque (table, numpy and
    compiled) equals the unshadowed one to rounding (the fraction is exactly 1)."""
    box = box_facets((0.1, -0.2, 0.3), (1.0, 0.6, 0.4), MATS["mli"])
    rng = np.random.default_rng(3)
    s = rng.normal(size=(50, 3))
    assert np.all(illumination_fraction(box, s) == 1.0)  # lit faces whole; faces turned away get 1 by definition
    tab = shadow_table(box, math.radians(10.0))
    assert np.all(tab.frac == 1.0)
    model = SolarTorqueModel(box, fixed_sun_N=(0.3, -0.5, 0.8), shadow=tab)
    plain = SolarTorqueModel(box, fixed_sun_N=(0.3, -0.5, 0.8))
    q = rng.normal(size=(20, 4))
    assert_allclose(model.torque_B(np.zeros(20), q), plain.torque_B(np.zeros(20), q), rtol=1e-15, atol=1e-22)


def test_table_interpolation_is_continuous():
    """The interpolated fraction reproduces the nodes, is continuous across phi = 0 and at the poles, and
    along a fine path changes by at most the neighbouring nodes' difference times the step ratio."""
    f = _stack(offset_x=0.6)
    step = math.radians(6.0)
    tab = shadow_table(f, step)
    # nodes reproduced (theta_i, phi_j) = (10 step, 7 step)
    th, ph = 10 * step, 7 * step
    node = np.array([math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)])
    assert_allclose(tab.fraction(node), tab.frac[10, 7], atol=1e-12)  # rounding of acos/atan2 at a node
    assert_allclose(tab.fraction(node), illumination_fraction(f, node), atol=1e-12)
    # across phi = 0 (the periodic seam) and at the pole
    e = 1e-9
    for t in (0.3, 1.2, 2.5):
        a = [math.sin(t) * math.cos(e), math.sin(t) * math.sin(e), math.cos(t)]
        b = [math.sin(t) * math.cos(-e), math.sin(t) * math.sin(-e), math.cos(t)]
        assert np.abs(tab.fraction(a) - tab.fraction(b)).max() < 1e-6
    pole = [tab.fraction([e * math.cos(p), e * math.sin(p), 1.0]) for p in np.linspace(0, 2 * math.pi, 7)]
    assert np.ptp(pole, axis=0).max() < 1e-6
    # a fine path in phi at fixed theta: piecewise linear between nodes, no jumps
    t = math.radians(50.0)
    n_sub = 40
    phis = np.arange(0, tab.n_phi * n_sub + 1) * (2 * math.pi / tab.n_phi / n_sub)
    path = np.column_stack([math.sin(t) * np.cos(phis), math.sin(t) * np.sin(phis), np.full(phis.size, math.cos(t))])
    vals = tab.fraction(path)
    i = int(t / step)
    jump = np.abs(np.diff(tab.frac[i:i + 2], axis=1, append=tab.frac[i:i + 2, :1])).max()
    assert np.abs(np.diff(vals, axis=0)).max() <= jump / n_sub * (1 + 1e-9) + 1e-12
    assert jump > 0  # the path does cross shadow edges (else the bound is trivial)


def test_compiled_shadowed_torque_matches_numpy():
    """solar_torque_nb with a shadow table equals SolarTorqueModel.torque_B (same interpolation), and
    differs from the unshadowed torque where the plates shade each other."""
    f = _stack(offset_x=0.6)
    tab = shadow_table(f, math.radians(5.0))
    s_N = (0.2, 0.1, 1.0)
    model = SolarTorqueModel(f, fixed_sun_N=s_N, shadow=tab)
    p = model.kernel_params()
    rng = np.random.default_rng(7)
    worst, moved = 0.0, 0.0
    for q in rng.normal(size=(40, 4)):
        q = q / np.linalg.norm(q)
        ref = model.torque_B(0.0, q)
        got = np.array(solar_torque_nb(0.0, *q, p))
        worst = max(worst, np.abs(got - ref).max() / max(np.abs(ref).max(), 1e-30))
        plain = SolarTorqueModel(f, fixed_sun_N=s_N).torque_B(0.0, q)
        moved = max(moved, np.abs(plain - ref).max() / max(np.abs(plain).max(), 1e-30))
    assert worst < 1e-12  # the same arithmetic in another order
    assert moved > 1e-2   # shadowing matters for this geometry


def test_srp_fraction_scales_each_facet():
    """srp_force_torque with fraction x on one facet equals the sum over facets with that facet's flux times x."""
    f = _stack()
    s = np.array([0.3, 0.2, 0.9])
    frac = np.array([1.0, 1.0, 0.25, 1.0])
    F, tau = srp_force_torque(f, s, fraction=frac)
    parts = [srp_force_torque(FacetModel(f.area[[k]] * frac[k], f.normal_B[[k]], f.centroid_B[[k]], f.rho_s[k],
                                         f.rho_d[k], f.emis_front[k], f.emis_back[k], f.two_sided[k]), s)
             for k in range(f.n)]
    assert_allclose(F, sum(p[0] for p in parts), rtol=1e-14)
    assert_allclose(tau, sum(p[1] for p in parts), rtol=1e-14, atol=1e-20)


def test_sample_points_lie_on_their_facets():
    """Every sample point is in its facet's plane and inside its rectangle; their mean is the centroid."""
    f = _stack()
    pts = sample_points(f)
    assert pts.shape == (f.n, SAMPLES ** 2, 3)
    d = np.einsum("nmd,nd->nm", pts - f.centroid_B[:, None, :], f.normal_B)
    assert np.abs(d).max() < 1e-15
    assert_allclose(pts.mean(axis=1), f.centroid_B, atol=1e-15)


def test_facets_without_corners_are_refused():
    """A FacetModel given by area, normal and centroid only cannot be shadowed: a clear error."""
    from spinevo.errors import ParameterError

    bare = FacetModel(np.array([1.0]), np.array([[0.0, 0.0, 1.0]]), np.zeros((1, 3)), 0.1, 0.1, 0.8, 0.0, False)
    with pytest.raises(ParameterError, match="vertices_B"):
        illumination_fraction(bare, [0.0, 0.0, 1.0])


def test_scenario_with_shadowing_builds_the_table_and_the_compiled_torque_uses_it():
    """[environment.solar] shadowing = true: the run's model carries the GOES-like facets' table; the
    compiled torque equals the numpy one along the orbit (Sun table, parallax, shadow), and the bus,
    array, sail and boom do shade each other for some directions."""
    from pathlib import Path

    from spinevo.run import assembly
    from spinevo.scenario import load_scenario

    root = Path(__file__).resolve().parents[2]
    scn = load_scenario(root / "scenarios" / "goes8_history.toml").with_overrides(
        {"environment.solar.shadowing": True, "environment.solar.shadow_step_deg": 6.0, "solver.horizon": 86400.0,
         "solver.save_every": 3600.0, "solver.method": "full"})
    model = assembly.solar_torque_model(scn)
    assert model.shadow is not None and model.shadow.frac.shape == (31, 60, model.facets.n)
    assert model.shadow.frac.min() == 0.0  # e.g. the sail behind the bus seen along the boom
    p = model.kernel_params()
    rng = np.random.default_rng(11)
    for t, q in zip(rng.uniform(0, 86400.0, 10), rng.normal(size=(10, 4))):
        q = q / np.linalg.norm(q)
        ref = model.torque_B(t, q)
        got = np.array(solar_torque_nb(t, *q, p))
        assert np.abs(got - ref).max() <= 1e-12 * np.abs(ref).max() + 1e-25  # same arithmetic, other order

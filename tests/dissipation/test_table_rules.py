"""TabulatedLaw's rules in |H| and near the axes (issue 12 item 5), against analytic laws sampled
on the grid: a power law in |H| times a power law in the distance d to the nearest axis.

Rules (spinevo.dissipation.laws.TabulatedLaw, Notes): log-log in |H| between rows and beyond the
outermost two; geometric in I_d between interior nodes; in the end cells (axis to nearest node)
the power law P ∝ d^p through the two nodes nearest the axis; a one-row table has no |H|
dependence and is refused where |H| can change.
"""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.dissipation.laws import TabulatedLaw
from spinevo.errors import ParameterError

I_B = np.array([1.0, 2.0, 3.0])
Q_H, P_LAM, P_SAM = 1.7, 1.2, 1.4
RATIO = 1.5  # geometric node ratio in d on each side


def _d(Id):
    """Distance to the axis of the regime: I_d - I_min (LAM), I_max - I_d (SAM)."""
    Id = np.asarray(Id, float)
    return np.where(Id < I_B[1], Id - I_B[0], I_B[2] - Id)


def _law_fn(H, Id):
    Id = np.asarray(Id, float)
    return 2.0 * np.asarray(H, float) ** Q_H * _d(Id) ** np.where(Id < I_B[1], P_LAM, P_SAM)


def _grid():
    d = 0.6 / RATIO ** np.arange(9)  # 0.6 ... 0.0234 of the unit regime widths
    return np.sort(np.concatenate([I_B[0] + d, I_B[2] - d]))


@pytest.fixture(scope="module")
def law():
    return TabulatedLaw.from_callable(_law_fn, [1.0, 2.0, 4.0], _grid(), I_B)


def test_nodes_come_back_exactly(law):
    """At every (|H|, I_d) node the table returns the sampled law (exp(log) round trip only)."""
    H, Id = np.meshgrid([1.0, 2.0, 4.0], _grid(), indexing="ij")
    assert_allclose(law.power_at(H, Id), _law_fn(H, Id), rtol=1e-13)


def test_power_law_in_H_is_exact_between_and_beyond_the_rows(law):
    """At a node's I_d, a power law in |H| is reproduced exactly by log-log interpolation between
    rows and by the extrapolation beyond them (below 1 and above 4 kg m^2/s)."""
    Id = _grid()[[3, 12]]
    for H in (0.3, 1.4, 3.1, 9.0):
        assert_allclose(law.power_at(H, Id), _law_fn(H, Id), rtol=1e-12)


def test_extrapolation_in_H_is_the_power_law_of_the_two_outermost_rows():
    """A law that is not a power law in |H|: beyond the grid the table continues the power law
    through the two outermost rows — computed here independently from the row values."""
    fn = lambda H, Id: (H**2 + 3.0 * H) * _d(Id) ** 1.3
    Hs = np.array([1.0, 2.0, 4.0])
    tab = TabulatedLaw.from_callable(fn, Hs, _grid(), I_B)
    Id = _grid()[13]
    for (h0, h1), H in (((2.0, 4.0), 11.0), ((1.0, 2.0), 0.2)):
        q = math.log(fn(h1, Id) / fn(h0, Id)) / math.log(h1 / h0)
        assert_allclose(tab.power_at(H, Id), fn(h1, Id) * (H / h1) ** q, rtol=1e-12)


def _geometric_error_bound(r, p):
    """Largest relative error of geometric interpolation in I_d (ln P linear in d) of P = d^p on a
    cell [d1, r d1]: ln is concave, its chord lies below by at most
    E(r) = ln((r - 1)/ln r) - 1 + ln r/(r - 1), so the interpolant is low by at most exp(-p E) - 1."""
    E = math.log((r - 1) / math.log(r)) - 1 + math.log(r) / (r - 1)
    return 1.0 - math.exp(-p * E)


def test_interior_cells_meet_the_stated_interpolation_error(law):
    """Between interior nodes of one regime, d^p comes back within the derived bound (0.91 % for
    p = 1.4 at node ratio 1.5) and the bound is attained to within a tenth (it is the real error)."""
    grid = _grid()
    for side, p in (("SAM", P_SAM), ("LAM", P_LAM)):
        sam = side == "SAM"
        cells = [(a, b) for a, b in zip(grid[:-1], grid[1:]) if (a > I_B[1]) == sam and (b > I_B[1]) == sam]
        x = np.concatenate([np.linspace(a, b, 41)[1:-1] for a, b in cells])
        rel = law.power_at(2.0, x) / _law_fn(2.0, x) - 1.0
        bound = _geometric_error_bound(RATIO, p)
        assert np.all(rel <= 1e-12) and np.all(rel >= -bound * (1 + 1e-9))  # concave ln: always low
        assert rel.min() <= -0.9 * bound


@pytest.mark.parametrize("H", [1.0, 2.9, 6.0])
def test_end_cells_follow_the_power_law_of_the_last_nodes(law, H):
    """Between an axis and the nearest node the table is P ∝ d^p fitted to the two nodes nearest
    that axis: exact for a sampled d^p law (not linear to zero), at any |H| including extrapolated."""
    d_in = 0.6 / RATIO**8
    d = d_in * np.array([0.9, 0.5, 0.1, 1e-3, 1e-6])
    for Id in (I_B[2] - d, I_B[0] + d):
        assert_allclose(law.power_at(H, Id), _law_fn(H, Id), rtol=1e-11)
    assert_allclose(law.power_at(H, [I_B[0], I_B[2]]), 0.0, atol=0.0)  # the axes themselves


def test_end_exponents_are_fitted_from_synthetic_data(law):
    """end_exponents: (nH, 2) exponents [I_min side, I_max side] from the two nodes nearest each
    axis, equal to the sampled p; NaN (linear end cell) where the power does not fall toward the axis."""
    assert_allclose(law.end_exponents, [[P_LAM, P_SAM]] * 3, rtol=1e-12)
    grid = np.array([1.2, 1.5, 2.5, 2.8])
    P = np.array([[1.0, 3.0, 2.0, 5.0]])  # I_max side: 5 at d = 0.2, 2 at d = 0.5 -> rises toward the axis
    flat = TabulatedLaw([1.0], grid, P, I_B)
    ex = flat.end_exponents
    assert_allclose(ex[0, 0], math.log(3.0) / math.log(0.5 / 0.2), rtol=1e-12)
    assert math.isnan(ex[0, 1])
    assert_allclose(flat.power_at(1.0, 3.0 - 0.1), 2.5, rtol=1e-12)  # linear to zero: half of 5 at d/2


def test_one_row_table_has_no_H_dependence_and_is_refused_where_H_can_change():
    """One row: P_d(I_d) at its own |H| (exact where |H| is conserved); refused for a run whose |H|
    can change, with a message naming H_grid and the remedy."""
    one = TabulatedLaw.from_callable(_law_fn, [2.0], _grid(), I_B)
    assert not one.depends_on_H
    assert_allclose(one.power_at(2.0, _grid()), _law_fn(2.0, _grid()), rtol=1e-13)
    with pytest.raises(ParameterError, match=r"^law\.H_grid = \[2\.0\] .*at least 2 \|H\| rows"):
        one.require_H_dependence()
    TabulatedLaw.from_callable(_law_fn, [1.0, 2.0], _grid(), I_B).require_H_dependence()  # two rows: fine


def test_table_builder_refuses_one_row_when_H_varies():
    """build_table(..., varying_H=True) refuses a one-row grid before any node runs."""
    from spinevo.dissipation.table import build_table
    from spinevo.hysteresis.boucwen import BoucWen
    from spinevo.structure.satellite import JointLaw, seed_satellite
    s = seed_satellite("asymmetric", JointLaw(k=0.0, bouc_wen=BoucWen.seed(20.0, k=2.0, u_y=2e-3)), n_modes=2)
    with pytest.raises(ParameterError, match=r"^H_grid = \[0\.6\] .*varying_H=True"):
        build_table(s, [0.6], None, progress=None, varying_H=True)


def test_scenario_table_rows():
    """run.assembly.table_H_grid: one row at H0 where |H| is conserved; with an |H| range, >= 2
    geometric rows that include H0; a range that misses H0 is refused."""
    from spinevo.run.assembly import table_H_grid
    assert_allclose(table_H_grid(0.5), [0.5], rtol=0)
    rows = table_H_grid(0.5, (0.25, 1.0), 3)
    assert_allclose(rows, [0.25, 0.5, 1.0], rtol=1e-15)
    assert 0.7 in table_H_grid(0.7, (0.25, 1.0), 2)
    with pytest.raises(ParameterError, match="^H_range = "):
        table_H_grid(0.5, (0.6, 1.0))

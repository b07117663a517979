"""Dissipation laws: non-negative, zero at principal-axis spin, the stated formulas and scalings,
and a tabulated law that interpolates exactly what it should and survives a disk round trip."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from spinevo.dissipation.laws import ConstantQLaw, TabulatedLaw, ViscousNutationLaw
from spinevo.errors import ParameterError
from spinevo.rigid.euler import angular_momentum_B, dynamic_inertia, nutation_angle

I_TRIAX = np.array([2.0, 1.0, 3.0])  # deliberately unsorted: laws must not assume an order
LAWS = [ViscousNutationLaw(0.3),
        ConstantQLaw(Q=100.0, rigidity=1e9, density=2700.0, radius=1.0)]

rates = st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3).filter(lambda w: np.linalg.norm(w) > 1e-3)


def _table_law(I_B=I_TRIAX):
    H = np.geomspace(0.5, 20.0, 7)
    Id = np.linspace(I_B.min(), I_B.max(), 11)
    fn = lambda H, Id: 1e-3 * H**3 * (I_B.max() - Id) * (Id - I_B.min())
    return TabulatedLaw.from_callable(fn, H, Id, I_B, digest="abc")


@pytest.mark.parametrize("law", LAWS + [_table_law()], ids=["viscous", "constantQ", "table"])
@pytest.mark.parametrize("axis", [1, 2], ids=["minor", "major"])
def test_zero_at_principal_axis_spin(law, axis):
    """Every law gives P_d = 0 for a pure spin about the minor or major axis (the sink can do no work there).

    (Intermediate-axis spin lies on the separatrix, where a law need not vanish.)
    """
    w = np.zeros(3)
    w[axis] = 0.7
    assert_allclose(law.power(w, I_TRIAX), 0.0, atol=0.0)  # exact: theta = 0 / I_d on the boundary


@pytest.mark.parametrize("law", LAWS, ids=["viscous", "constantQ"])
@given(w=rates)
def test_power_non_negative(law, w):
    """P_d >= 0 at any spin state."""
    assert law.power(np.array(w), I_TRIAX) >= 0.0


@given(w=rates)
def test_viscous_law_matches_rigid_nutation_angle_in_sam(w):
    """For SAM states theta is the rigid module's nutation angle (H from the major axis): P = kappa theta^2."""
    w = np.array(w)
    Is = np.sort(I_TRIAX)
    if dynamic_inertia(w, I_TRIAX) < Is[1]:
        return  # LAM: theta is measured from the minor axis instead (next test)
    theta = nutation_angle(w, I_TRIAX)
    assert_allclose(ViscousNutationLaw(0.3).power(w, I_TRIAX), 0.3 * theta**2, rtol=1e-12, atol=1e-15)  # same atan2 form, rounding only


@given(w=rates)
def test_viscous_law_lam_angle_from_minor_axis(w):
    """For LAM states of a triaxial body theta is the angle of H from the minor axis, so P -> 0 at minor-axis spin."""
    w = np.array(w)
    if dynamic_inertia(w, I_TRIAX) >= 1.0 * np.sort(I_TRIAX)[1]:
        return
    H = angular_momentum_B(w, I_TRIAX)
    imin = int(np.argmin(I_TRIAX))
    theta = np.arctan2(np.linalg.norm(np.delete(H, imin)), abs(H[imin]))
    assert_allclose(ViscousNutationLaw(0.3).power(w, I_TRIAX), 0.3 * theta**2, rtol=1e-12, atol=1e-15)  # same atan2 form, rounding only


def test_prolate_law_vanishes_at_transverse_spin():
    """Prolate axisymmetric body: LAM orbits end at transverse (major-axis) spin, where P_d must vanish."""
    I = np.array([0.5, 1.0, 1.0])
    w = np.array([1e-9, 0.6, 0.8])  # essentially a transverse spin
    assert ViscousNutationLaw(1.0).power(w, I) < 1e-16  # theta ~ 1e-9 rad from the transverse plane


def test_constant_q_scales_as_omega_to_the_fifth():
    """At a fixed orbit shape (omega scaled by s), P_d of the constant-Q law scales as s^5."""
    law = LAWS[1]
    w = np.array([0.1, 0.2, 0.9])
    s = np.array([0.5, 1.0, 3.0])
    P = law.power(s[:, None] * w, I_TRIAX)
    assert_allclose(P / P[1], s**5, rtol=1e-12)  # only rounding: the law is homogeneous by construction


def test_constant_q_formula():
    """P_d = K rho^2 r^7 |omega|^5 sin^2(theta)/(mu Q) with the documented coefficient."""
    law = ConstantQLaw(Q=50.0, rigidity=2e9, density=3000.0, radius=2.0, shape_factor=0.02)
    w = np.array([0.05, 0.1, 0.5])
    theta = nutation_angle(w, I_TRIAX)  # SAM state: rigid angle applies
    expected = 0.02 * 3000.0**2 * 2.0**7 / (2e9 * 50.0) * np.linalg.norm(w) ** 5 * np.sin(theta) ** 2
    assert_allclose(law.power(w, I_TRIAX), expected, rtol=1e-12)  # same formula, rounding only


def test_table_interpolation_exact_for_power_law_times_exponential():
    """Interior cells: log-log in H and geometric in I_d reproduce c H^p exp(a I_d) exactly."""
    I_B = np.array([1.0, 2.0, 3.0])
    H = np.geomspace(1.0, 10.0, 5)
    Id = np.linspace(1.2, 2.8, 9)  # strictly inside: boundary cells are linear to zero by design
    fn = lambda H, Id: 2.0 * H**2.5 * np.exp(1.3 * Id)
    law = TabulatedLaw.from_callable(fn, H, Id, I_B)
    Hq = np.array([1.3, 4.4, 9.7])
    Idq = np.array([1.25, 2.0, 2.75])
    assert_allclose(law.power_at(Hq, Idq), fn(Hq, Idq), rtol=1e-12)  # exact up to rounding


def test_table_extrapolates_in_H_as_power_law():
    """Beyond the H grid the last cell's power law continues (documented extrapolation)."""
    I_B = np.array([1.0, 2.0, 3.0])
    fn = lambda H, Id: H**3 * np.exp(Id)
    law = TabulatedLaw.from_callable(fn, [1.0, 2.0], np.linspace(1.5, 2.5, 3), I_B)
    assert_allclose(law.power_at(8.0, 2.0), fn(8.0, 2.0), rtol=1e-12)  # power law is exact in log-log


def test_table_zero_on_principal_boundaries():
    """The table adds P = 0 at I_d = I_min and I_max and is zero beyond."""
    law = _table_law()
    Is = np.sort(I_TRIAX)
    assert_allclose(law.power_at([3.0, 3.0, 3.0], [Is[0], Is[2], Is[2] + 1e-3]), 0.0, atol=0.0)  # exact zeros


def test_table_power_of_state_equals_power_at_invariants():
    """power(omega) evaluates the table at the state's (|H|, I_d)."""
    law = _table_law()
    w = np.array([[0.3, 1.0, 0.2], [1.5, 0.1, 0.4]])
    H = np.linalg.norm(angular_momentum_B(w, I_TRIAX), axis=-1)
    assert_allclose(law.power(w, I_TRIAX), law.power_at(H, dynamic_inertia(w, I_TRIAX)), rtol=1e-14)  # same kernel


def test_table_save_load_round_trip(tmp_path):
    """save/load keeps grids, values, inertias and digest bit for bit."""
    law = _table_law()
    back = TabulatedLaw.load(law.save(tmp_path / "t.npz"))
    for name in ("H_grid", "Id_grid", "P_table", "I_B"):
        np.testing.assert_array_equal(getattr(back, name), getattr(law, name))
    assert back.digest == "abc"


def test_table_cache_builds_once_per_digest(tmp_path, monkeypatch):
    """cached() builds a table once per key (default dir from $SPINEVO_CACHE) and rebuilds for a new key."""
    monkeypatch.setenv("SPINEVO_CACHE", str(tmp_path))
    calls = []

    def build():
        calls.append(1)
        return _table_law()

    a = TabulatedLaw.cached(build, "digest-1")
    b = TabulatedLaw.cached(build, "digest-1")
    TabulatedLaw.cached(build, "digest-2")
    assert len(calls) == 2
    np.testing.assert_array_equal(a.P_table, b.P_table)
    assert b.digest == "digest-1"
    assert len(list((tmp_path / "dissipation").glob("*.npz"))) == 2


@pytest.mark.parametrize("make", [
    lambda: ViscousNutationLaw(-1.0),
    lambda: ConstantQLaw(Q=0.0, rigidity=1e9, density=1.0, radius=1.0),
    lambda: TabulatedLaw([1.0, 2.0], [1.5, 2.5], np.ones((3, 2)), [1.0, 2.0, 3.0]),
    lambda: TabulatedLaw([1.0, 2.0], [0.5, 2.5], np.ones((2, 2)), [1.0, 2.0, 3.0]),
    lambda: TabulatedLaw([1.0, 2.0], [1.5, 2.5], -np.ones((2, 2)), [1.0, 2.0, 3.0]),
])
def test_bad_parameters_raise_parameter_error(make):
    """Invalid coefficients, shapes, grids outside [I_min, I_max] or negative powers are named errors."""
    with pytest.raises(ParameterError):
        make()

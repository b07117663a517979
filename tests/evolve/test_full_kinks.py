"""The full integrator across the facet torque's terminator kinks (spinevo.evolve.full, KINK_SPLIT).

A facet's torque has a kink where it crosses its terminator (mu = n . s = 0); the integrator steps the
facets that may cross within a step on their smooth branch and carries their lit part as a polynomial
with its first moments through the step's variational equations. Claims: the two branches add up to
the facet torque exactly; the momentum budget H_N(t) - H_N(0) - int tau_N dt closes at the default
settings (it did not before: ~1e-8 over half a day, the kinks setting it); the secular change of H_N
matches a fine-step reference run far better than the plain stages did; slicing the compiled loop
does not change the result.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import spinevo.evolve.full as full
from spinevo.benchmarks.solar import setup
from spinevo.environment.bodies import plate
from spinevo.environment.facets import FacetModel
from spinevo.environment.optics import Optical
from spinevo.environment.srp import (N_POLY, NO_SHADOW, srp_branch_poly_nb, srp_kernel_array, srp_kink_delta_nb, srp_torque_nb,
                                    srp_torque_poly_nb, srp_torque_split_nb)
from spinevo.evolve import ExternalTorque, SolverSettings, evolve

DAYS = 0.5


def test_split_branches_add_up_to_the_facet_torque():
    """Phi^- (every facet masked) + sum over front-lit facets of Delta_k = the facet torque, one- and two-sided
    facets, to roundoff (1e-13 of the torque scale); an empty mask is the plain torque bit for bit."""
    _, _, _, _, model = setup(1.0)
    sail = plate([0.3, -0.5, 0.8], 4.0, Optical(0.6, 0.2, 0.8), center=(1.0, 2.0, -0.5), emis_back=0.3,
                 two_sided=True, n_split=2)
    facets = FacetModel.concatenate([model.facets, sail])
    fac = srp_kernel_array(facets)
    assert fac[:, 3].any() and not fac[:, 3].all()
    rng = np.random.default_rng(3)
    ones, zeros = np.ones(facets.n), np.zeros(facets.n)
    for _ in range(200):
        s = rng.normal(size=3)
        s /= np.linalg.norm(s)
        ref = np.array(srp_torque_nb(fac, *s, 4.5e-6, NO_SHADOW))
        split = np.array(srp_torque_split_nb(fac, *s, 4.5e-6, ones))
        for k in range(facets.n):
            if fac[k, :3] @ s > 0.0:
                split += 4.5e-6 * np.array(srp_kink_delta_nb(fac, k, *s))
        scale = 4.5e-6 * facets.total_area() * 5.0
        assert_allclose(split, ref, rtol=0, atol=1e-13 * scale)
        assert np.array_equal(np.array(srp_torque_split_nb(fac, *s, 4.5e-6, zeros)), ref)


def test_branch_polynomial_is_the_split_facet_sum_while_no_unmasked_facet_changes_side():
    """The step's branch polynomial (srp_branch_poly_nb, built at s) equals srp_torque_split_nb at every s' on
    whose every unmasked facet is on the same side of its terminator as at s (to roundoff, 1e-13 of the torque
    scale: the same sums in another order), for one- and two-sided facets and random masks; where an unmasked
    facet has changed side it is that facet's branch continued, i.e. differs from the facet sum by its kink part."""
    _, _, _, _, model = setup(1.0)
    sail = plate([0.3, -0.5, 0.8], 4.0, Optical(0.6, 0.2, 0.8), center=(1.0, 2.0, -0.5), emis_back=0.3,
                 two_sided=True, n_split=2)
    facets = FacetModel.concatenate([model.facets, sail])
    fac = srp_kernel_array(facets)
    scale = 4.5e-6 * facets.total_area() * 5.0
    rng = np.random.default_rng(5)
    cf = np.zeros(N_POLY)
    n_same = n_crossed = 0
    for _ in range(300):
        s = rng.normal(size=3)
        s /= np.linalg.norm(s)
        mask = (rng.random(facets.n) < 0.3).astype(float)
        srp_branch_poly_nb(fac, *s, mask, cf)
        s2 = s + 0.3 * rng.normal(size=3)
        s2 /= np.linalg.norm(s2)
        side, side2 = np.sign(fac[:, :3] @ s), np.sign(fac[:, :3] @ s2)
        poly = np.array(srp_torque_poly_nb(cf, *s2, 4.5e-6))
        split = np.array(srp_torque_split_nb(fac, *s2, 4.5e-6, mask))
        assert_allclose(np.array(srp_torque_poly_nb(cf, *s, 4.5e-6)),
                        np.array(srp_torque_split_nb(fac, *s, 4.5e-6, mask)), rtol=0, atol=1e-13 * scale)
        crossed = (mask == 0.0) & (side != side2)
        if not crossed.any():
            n_same += 1
            assert_allclose(poly, split, rtol=0, atol=1e-13 * scale)
            continue
        n_crossed += 1
        # each crossed facet: its branch at s continued, minus the one at s2 (one-sided: Phi^- = 0)
        cont = split.copy()
        for k in np.flatnonzero(crossed):
            d = 4.5e-6 * np.array(srp_kink_delta_nb(fac, k, *s2))
            cont += d if side[k] > 0 else -d
        assert_allclose(poly, cont, rtol=0, atol=1e-13 * scale)
    assert n_same > 20 and n_crossed > 20


@pytest.fixture(scope="module")
def bench_case():
    """The bench's 32-facet tumbler (5-min period), tabulated Sun, graveyard orbit with an eclipse, half a day."""
    I_B, w0, q0, law, model = setup(DAYS)
    return I_B, w0, q0, law, ExternalTorque.solar(model)


def _budget(tr):
    return float(np.linalg.norm(tr.H_N - tr.H_N[0] - tr.impulse_N, axis=1).max() / np.linalg.norm(tr.H_N[0]))


def test_momentum_budget_closes_at_the_default_settings(bench_case):
    """Default rtol 1e-10 and step control: |H_N - H_N(0) - int tau_N dt| <= 1e-9 |H| (measured 3e-10 over
    half a day; over 2 days 1.7e-9, the torque-free run's own unprojected H_N drift at this rtol; the plain
    stages gave 1.9e-8 here, 4.5e-8 over 2 days), with the
    torque-free run's step count (the kinks no longer set the steps)."""
    I_B, w0, q0, law, ext = bench_case
    settings = SolverSettings(rtol=1e-10, save_every=1800.0)
    tr = evolve(w0, q0, I_B, law, DAYS * 86400.0, settings, external_torque=ext)
    free = evolve(w0, q0, I_B, law, DAYS * 86400.0, settings)
    assert tr.status == "ok"
    assert _budget(tr) <= 1e-9
    # the steps are the torque-free ones within 10 % (rejected ones included; before: 1.5x and 13x as many)
    assert tr.stats["n_steps"] + tr.stats["n_rejected"] <= 1.1 * (free.stats["n_steps"] + free.stats["n_rejected"])


def test_secular_change_matches_a_fine_step_reference(bench_case, monkeypatch):
    """H_N(t_end) - H_N(0) within 2e-5 of a reference stepped at 1 s across the kinks (plain stages, kink error
    ~(1 s / 25 s)^2 of the default steps'; measured: 3e-7 here, the plain stages at the default steps 5.6e-5),
    and |H|, T within 1e-7 of the reference's (measured 1e-9, 2e-9; the plain stages 2.1e-7, 4.1e-7)."""
    I_B, w0, q0, law, ext = bench_case
    span = DAYS * 86400.0
    tr = evolve(w0, q0, I_B, law, span, SolverSettings(rtol=1e-10, save_every=span), external_torque=ext)
    monkeypatch.setattr(full, "KINK_SPLIT", False)
    ref = evolve(w0, q0, I_B, law, span, SolverSettings(rtol=1e-12, save_every=span, max_step=1.0),
                 external_torque=ext)
    dH = ref.H_N[-1] - ref.H_N[0]
    assert np.linalg.norm(dH) > 1e-3 * np.linalg.norm(ref.H_N[0])
    assert np.linalg.norm(tr.H_N[-1] - ref.H_N[-1]) <= 2e-5 * np.linalg.norm(dH)
    assert abs(np.linalg.norm(tr.H_N[-1]) / np.linalg.norm(ref.H_N[-1]) - 1.0) <= 1e-7
    T = lambda w: 0.5 * w @ (I_B * w)  # noqa: E731
    assert abs(T(tr.omega_BN_B[-1]) / T(ref.omega_BN_B[-1]) - 1.0) <= 1e-7


def test_slicing_does_not_change_the_kink_steps(bench_case, monkeypatch):
    """The compiled loop resumed every 37 steps gives the same states bit for bit (the mask and the step's
    first stage are recomputed on entry from the state, as after every accepted step)."""
    I_B, w0, q0, law, ext = bench_case
    settings = SolverSettings(rtol=1e-10, save_every=600.0)
    a = evolve(w0, q0, I_B, law, 7200.0, settings, external_torque=ext)
    monkeypatch.setattr(full, "SLICE_STEPS", 37)
    b = evolve(w0, q0, I_B, law, 7200.0, settings, external_torque=ext)
    assert np.array_equal(a.omega_BN_B, b.omega_BN_B) and np.array_equal(a.impulse_N, b.impulse_N)
    assert math.isfinite(_budget(a))

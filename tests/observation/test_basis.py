"""A tumbler's (P_φ, P_ψ) from its two fundamentals (spinevo.observation.periods.basis_match).

The reference case is the GOES-like LAM tumbler of validation/light_curves: its light curve, seen
with the Sun-object-observer geometry held fixed, gave f1 = 4/P_φ + 4/P_ψ (P1 = 223.63 s, four glints
per turn) and f2 = 2/P_φ (P2 = 1907.2 s), with the errors below. 1/P_ψ = f1/4 − f2/2 needs the
inverse of that basis (det −8): no combination |n1 f1 + n2 f2| / d with |n| <= 2, d <= 2 (compare's
former mapping) reaches it.
"""

import math

import numpy as np
import pytest

from spinevo.errors import SpinevoError
from spinevo.observation.periods import BASIS_CHANCE_MAX, basis_chance, basis_match

P_PHI, P_PSI = 3808.458, 1169.095                  # the claim's run, s
F_PHI, F_PSI = 1 / P_PHI, 1 / P_PSI
M = np.array([[4, 4], [2, 0]])
SIGMA = np.array([1.431e-7, 3.086e-7])             # the held-geometry 12-h errors of f1, f2, Hz
F = M @ np.array([F_PHI, F_PSI])


def test_the_old_mapping_cannot_reach_P_psi():
    """Precondition of the tests below: the nearest |n1 f1 + n2 f2| / d (|n| <= 2, d <= 2) to 1/P_ψ lies
    far beyond its error (so a test passing here exercises the basis, not the old lattice)."""
    combos = [abs(n1 * F[0] + n2 * F[1]) / d for d in (1, 2) for n1 in range(-2, 3) for n2 in range(-2, 3)]
    sigma_psi = math.hypot(SIGMA[0] / 4, SIGMA[1] / 2)
    assert min(abs(c - F_PSI) for c in combos) > 100 * sigma_psi


def test_the_glint_basis_maps_back_within_its_error():
    """Draws f = M f_true + N(0, σ): the basis (4, 4), (2, 0) is identified (a 3σ window misses a right
    member with chance 0.27 % per frequency: at least 98.5 % of 2000 draws, 3.5 binomial σ below the
    expected 99.46 %), the solved periods' pulls (solved − true) / propagated σ have mean 0 and unit
    scatter (0.1 and 10 %: ~4 and ~6 standard errors of 2000 draws; the 3σ acceptance trims the tails by
    ~1 % of the scatter)."""
    rng = np.random.default_rng(14)
    pulls, hits = [], 0
    for _ in range(2000):
        d = basis_match(F + SIGMA * rng.normal(size=2), SIGMA, P_PHI, P_PSI)
        if d.status == "ok" and d.matrix == ((4, 4), (2, 0)):
            hits += 1
            pulls.append([(d.P_phi - P_PHI) / d.P_phi_err, (d.P_psi - P_PSI) / d.P_psi_err])
    assert hits >= 1970, hits
    pulls = np.array(pulls)
    np.testing.assert_allclose(pulls.mean(axis=0), 0.0, atol=0.1)
    np.testing.assert_allclose(pulls.std(axis=0), 1.0, rtol=0.1)


def test_the_propagated_errors_are_those_of_the_inverse_basis():
    """σ(1/P_φ) = σ2/2 and σ(1/P_ψ) = sqrt((σ1/4)² + (σ2/2)²) for this basis (M⁻¹ by hand); σ_P = σ_f P²."""
    d = basis_match(F, SIGMA, P_PHI, P_PSI)
    assert d.status == "ok" and d.matrix == ((4, 4), (2, 0)), d
    np.testing.assert_allclose([d.P_phi, d.P_psi], [P_PHI, P_PSI], rtol=1e-12)
    np.testing.assert_allclose(d.P_phi_err, SIGMA[1] / 2 * P_PHI ** 2, rtol=1e-12)
    np.testing.assert_allclose(d.P_psi_err, math.hypot(SIGMA[0] / 4, SIGMA[1] / 2) * P_PSI ** 2, rtol=1e-12)
    assert d.label() == "f1 = 4/P_phi + 4/P_psi, f2 = 2/P_phi (chance 0.00012)"


def test_unrelated_frequencies_are_refused():
    """The claim's fundamentals moved by 0.1 % and 0.2 % (31 and 58 σ) match no basis of order 4."""
    d = basis_match(F * np.array([1.001, 0.998]), SIGMA, P_PHI, P_PSI)
    assert d.status == "no_match" and math.isnan(d.P_phi), d
    assert "not those of this tumbler" in d.message


@pytest.mark.parametrize("scale", [1.0, 10.0])
def test_the_false_match_rate_is_the_look_elsewhere_chance(scale):
    """Random pairs drawn uniformly over (0, 4 (1/P_φ + 1/P_ψ)] (the lattice's range) with the claim's
    errors (scale 1) and ten times them: the fraction that matches a basis (status ok or ambiguous) is
    at most basis_chance and at least half of it (it drops the det ≠ 0 condition only) — within 4 binomial
    standard errors; at the claim's errors it is below 1e-3 (chance 1.2e-4) and the match is accepted,
    at ten times them the chance (1.2 %) exceeds BASIS_CHANCE_MAX and a match is 'ambiguous'."""
    rng = np.random.default_rng(7)
    top = 4 * (F_PHI + F_PSI)
    n = 20000
    sig = scale * SIGMA
    chance = basis_chance(sig, P_PHI, P_PSI)
    matched = sum(basis_match(rng.uniform(0, top, 2), sig, P_PHI, P_PSI).status != "no_match" for _ in range(n))
    rate, se = matched / n, math.sqrt(max(chance, 1 / n) * (1 - chance) / n)
    assert 0.5 * chance - 4 * se <= rate <= chance + 4 * se, (rate, chance)
    if scale == 1.0:
        assert rate < 1e-3 and chance < BASIS_CHANCE_MAX
    else:
        assert chance > BASIS_CHANCE_MAX
        assert basis_match(F, sig, P_PHI, P_PSI).status == "ambiguous"


def test_the_chance_grows_with_the_order_bound():
    """p grows about linearly in n_max per frequency (members ~2 n_max², range ~n_max): the pair's chance
    at order 8 is 2-4 times that at order 4 (4 without overlaps; overlapping windows and duplicate members
    make it less)."""
    c4, c8 = basis_chance(SIGMA, P_PHI, P_PSI, n_max=4), basis_chance(SIGMA, P_PHI, P_PSI, n_max=8)
    assert 2.0 < c8 / c4 < 4.0, (c4, c8)


def test_bad_inputs_name_the_key():
    with pytest.raises(SpinevoError, match="P_psi"):
        basis_match(F, SIGMA, P_PHI, -1.0)
    with pytest.raises(SpinevoError, match="f_err"):
        basis_match(F, [1e-7], P_PHI, P_PSI)

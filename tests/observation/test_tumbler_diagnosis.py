"""The sideband test of the tumbler round trip's diagnosis (validation/light_curves/run.py,
``_sidebands``), on light curves whose answer is known: it must detect the precession's sidebands of
a glint comb whose glint heights follow the precession, and must not find them in a comb of equal
glints. The comb's fundamental is known here (the grid's centre of 3 points). Loaded from the source
checkout as the CLI loads validation scripts."""

import importlib.util
import math
from pathlib import Path

import numpy as np

RUN = Path(__file__).resolve().parents[2] / "validation" / "light_curves" / "run.py"
P_PHI, P_PSI = 3808.5, 1169.1  # the claim's tumbler, s
T = np.arange(0.0, 12 * 3600.0, 10.0)


def _run():
    spec = importlib.util.spec_from_file_location("spinevo_validation_light_curves_run", RUN)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _glints(height):
    """Four Gaussian glints (sigma 12 s) per turn of the body rate 1/P_phi + 1/P_psi, on a floor of 1,
    each of the given height (a function of the glint epoch), and 1 % noise."""
    P_s = 1.0 / (1.0 / P_PHI + 1.0 / P_PSI)
    epochs = np.arange(0.0, T[-1] + P_s, P_s / 4)
    y = 1.0 + sum(height(e) * np.exp(-0.5 * ((T - e) / 12.0) ** 2) for e in epochs)
    return y * (1.0 + 0.01 * np.random.default_rng(3).normal(size=T.size))


def test_sidebands_are_found_when_the_glint_heights_follow_the_precession():
    """Glint heights 10 (1 + 0.8 cos 2 pi t / P_phi): every comb line has sidebands at +-1/P_phi; the
    lattice fit (|m| <= 1) must win the BIC by more than 10 (the claim's criterion) and halve the residual."""
    side = _run()._sidebands(T, _glints(lambda e: 10.0 * (1.0 + 0.8 * math.cos(2 * math.pi * e / P_PHI))),
                             1 / P_PHI + 1 / P_PSI, 1 / P_PHI, m_max=1, n_grid=3)
    assert side["delta_bic_comb_minus_lattice"] > 10.0, side
    assert side["residual_fraction_lattice"] < 0.5 * side["residual_fraction_comb"], side


def test_no_sidebands_in_a_comb_of_equal_glints():
    """Equal glints: the comb explains the light curve to its noise, and the 89 extra lattice lines
    lose the BIC (their chi2 gain is the noise's, ~2 per line, against ln N = 8.4 per parameter)."""
    side = _run()._sidebands(T, _glints(lambda e: 10.0), 1 / P_PHI + 1 / P_PSI, 1 / P_PHI, m_max=1, n_grid=3)
    assert side["delta_bic_comb_minus_lattice"] < -10.0, side

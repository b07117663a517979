"""Readings of the seed's FEM stage (restraint, load units) tested against its K_system and mHz peaks."""

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.errors import ParameterError
from spinevo.seed.fem_dynamics import inertia_relief_projector
from spinevo.seed.hypotheses import VARIANTS, printed_interval, rigid_drift, run_variant
from spinevo.seed.pipeline import fem_setup, run_fem


def test_printed_interval_of_one_significant_figure():
    for v, (lo, hi) in ((0.01, (0.005, 0.015)), (0.03, (0.025, 0.035)), (0.1, (0.05, 0.15))):
        assert_allclose(printed_interval(v), (lo, hi), rtol=1e-12)


@pytest.mark.parametrize("restraint", ["node1", "bus"])
def test_restrained_structure_has_no_zero_energy_mode(restraint):
    """Clamping node 1 (6 DOFs) or the bus removes all six rigid-body modes; the free structure keeps
    them (round-off eigenvalues)."""
    s = fem_setup("asymmetric", restraint=restraint)
    assert s.n_rigid == 0 and s.omega[0] > 2 * np.pi * 0.5  # lowest mode ~1 Hz, none near 0
    free = fem_setup("asymmetric", restraint="free")
    assert free.n_rigid == 6 and free.omega[6] > 1.0


def test_drift_decomposition_equals_direct_integration():
    """No inertia relief: integrating the unrelieved structure directly equals the relieved (elastic)
    run plus the rigid-body drift of rigid_drift. Tolerance 1e-4 of the largest displacement: the
    direct run's Newton stops at a residual 1e-10 of the force balance, and the rigid coordinates
    have no stiffness to hold that error small (measured 8e-6)."""
    s = fem_setup("asymmetric", restraint="free")
    direct = run_fem(s, 600.0, a=1.0, n_periods=0.5, steps_per_period=100)
    P = inertia_relief_projector(s.M, s.Phi[:, :6])
    elastic = run_fem(dataclasses.replace(s, load_basis=s.load_basis @ P.T), 600.0, a=1.0,
                      n_periods=0.5, steps_per_period=100)
    disp = elastic.trajectory.obs_disp + rigid_drift(s, elastic.t, 600.0) @ (s.observe @ s.Phi[:, :6]).T
    ref = direct.trajectory.obs_disp
    drift = np.max(np.abs(disp - elastic.trajectory.obs_disp))
    assert drift > 1e3 * np.max(np.abs(elastic.total_disp))  # precondition: the drift dominates
    assert_allclose(disp, ref, rtol=0, atol=1e-4 * np.max(np.abs(ref)))
    # K Phi_r = 0: the drift carries no restoring force
    scale = np.max(np.abs(direct.total_force))
    assert_allclose(elastic.total_force, direct.total_force, rtol=0, atol=1e-4 * scale)


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_no_variant_gives_the_papers_k_system_or_its_60_s_peak(variant):
    """Asymmetric 2pi/600 (paper: K_system = 0.01, FFT peaks 1/600 and 1/60 Hz). Each reading is linear
    and quasi-static (modes >= 1 Hz): the force spectrum holds the spin frequency, K_system is N/m
    (restrained, relieved) or ~1e-4 N/m and below (drift) -- never in [0.005, 0.015)."""
    r = run_variant(variant, "asymmetric", 600.0, n_periods=2.0, steps_per_period=100)
    assert not r.k_matches(0.01), (r.k_panel, r.k_all)
    assert r.peaks_found((1 / 600, 1 / 60)) == [True, False], r.peaks_hz


def test_bad_inputs_raise_parameter_errors():
    with pytest.raises(ParameterError, match="restraint"):
        fem_setup("asymmetric", restraint="glued")
    with pytest.raises(ParameterError, match="variant"):
        run_variant("wishful", "asymmetric", 600.0)

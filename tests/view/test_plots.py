"""Standard figures: analytic reference polhodes, labelled axes with units, PNG files (Agg, headless)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest
from conftest import I_TEST, synthetic_evolve, synthetic_result
from numpy.testing import assert_allclose

from spinevo.dissipation.laws import ViscousNutationLaw
from spinevo.units import time_unit
from spinevo.view.plots import STANDARD_PLOTS, reference_polhode, write_standard_plots


@pytest.fixture(scope="module")
def ds():
    return synthetic_result(n=41).to_dataset()


@pytest.mark.parametrize("I_d", [620.0, 700.0, 790.0, 810.0, 900.0, 990.0])
def test_reference_polhode_lies_on_sphere_and_energy_ellipsoid(I_d):
    """|h| = 1 and Σ h_i²/I_i = 1/I_d on both branches, for LAM and SAM levels."""
    for curve in reference_polhode(I_TEST, I_d):
        assert_allclose(np.linalg.norm(curve, axis=1), 1.0, rtol=1e-14)  # normalised explicitly
        assert_allclose(np.sum(curve**2 / I_TEST, axis=1), 1.0 / I_d, rtol=1e-13)  # algebraic identity, round-off


def test_reference_polhode_circulates_about_the_right_axis():
    """SAM polhodes encircle the major axis, LAM ones the minor axis (Landau & Lifshitz §37)."""
    sam = reference_polhode(I_TEST, 950.0)[0]
    lam = reference_polhode(I_TEST, 650.0)[0]
    assert np.all(np.abs(sam[:, 2]) > 0.5)  # near the z (1000 kg m²) axis
    assert np.all(np.abs(lam[:, 0]) > 0.5)  # near the x (600 kg m²) axis


def test_torque_free_run_stays_on_its_reference_polhode():
    """Without dissipation H_B/|H| of an integrated run lies on the analytic curve of its I_d."""
    omega0 = np.array([0.5, 0.05, 0.3])
    traj = synthetic_evolve(omega0, np.array([1.0, 0, 0, 0]), I_TEST, ViscousNutationLaw(0.0), 200.0, None,
                            t_save=np.linspace(0.0, 200.0, 101))
    H = traj.omega_BN_B * I_TEST
    h = H / np.linalg.norm(H, axis=1, keepdims=True)
    I_d0 = np.sum(H[0] ** 2) / np.sum(I_TEST * omega0**2)
    # integrator rtol 1e-10; 1e-9 is a generous bound on the drift of the energy invariant
    assert_allclose(np.sum(h**2 / I_TEST, axis=1), 1.0 / I_d0, rtol=1e-9)


@pytest.mark.parametrize("name", list(STANDARD_PLOTS))
def test_every_axis_is_labelled_with_units(ds, name):
    """Each figure has a title naming the scenario and x/y labels with a [unit]."""
    fig = STANDARD_PLOTS[name](ds)
    try:
        axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
        assert any("synthetic" in ax.get_title() for ax in axes)
        for ax in axes:
            assert "[" in ax.get_ylabel() and "]" in ax.get_ylabel(), (name, ax.get_ylabel())
        assert any("[" in ax.get_xlabel() for ax in axes)
    finally:
        plt.close(fig)


def test_write_standard_plots_writes_png_files(ds, tmp_path):
    paths = write_standard_plots(ds, tmp_path)
    assert [p.name for p in paths] == [f"{n}.png" for n in STANDARD_PLOTS]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000


@pytest.mark.parametrize("span, unit", [(30.0, "s"), (600.0, "min"), (8 * 3600.0, "h"),
                                        (10 * 86400.0, "d"), (3 * 3.15576e7, "yr")])
def test_time_unit(span, unit):
    assert time_unit(span)[0] == unit

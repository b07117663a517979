"""Dissipated power at a spin state: direct flexible runs vs the quasi-static fast path."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.appendage.model import reduce_satellite
from spinevo.appendage.quasistatic import quasi_static_power
from spinevo.flexible import FlexibleSettings
from spinevo.flexible.power import dissipated_power
from spinevo.hysteresis.boucwen import BoucWen
from spinevo.structure.satellite import JointLaw, seed_satellite

AXIS = np.array([0.3, 0.8, 0.5]) / np.linalg.norm([0.3, 0.8, 0.5])
W = 2 * np.pi / 20.0 * AXIS


@pytest.fixture(scope="module")
def sat():
    s = seed_satellite("asymmetric", JointLaw(k=0.0, bouc_wen=BoucWen.seed(5.0, k=2.0, u_y=2e-4)), n_modes=4)
    return s, reduce_satellite(s)


def test_direct_and_quasi_static_power_agree(sat):
    """Tumbling at 1/40 of the lowest hinge frequency: both methods agree within 2 %.

    Differences expected: the dynamic amplification (~ratio^2 = 6e-4), the residue of the
    start-up ringing and GA's (omega dt)^2 error; measured 0.6 % (dt = 0.02) to 1.2 % (dt = 0.05).
    """
    s, red = sat
    qs = quasi_static_power(red, W)
    assert qs.details["frequency_ratio"] < 0.05  # precondition: quasi-static regime (measured 0.025)
    direct = dissipated_power(red, W, settings=FlexibleSettings(dt=0.05))
    assert direct.details["status"] == "ok", direct.details["message"]
    assert_allclose(direct.P_d, qs.P_d, rtol=2e-2)


def test_quasi_static_power_vanishes_for_major_axis_spin(sat):
    """Constant load, no loops: P_d = 0 exactly on the quasi-static path."""
    s, red = sat
    qs = quasi_static_power(red, np.array([0.0, 0.0, 0.3]), steps_per_cycle=200)
    assert qs.P_d == 0.0


def test_quasi_static_power_converges_with_sampling(sat):
    """Loop-area error ~ 1/N^2: the N vs N/2 estimate (sigma) is tiny against P_d."""
    s, red = sat
    qs = quasi_static_power(red, W)
    assert qs.sigma < 1e-4 * qs.P_d  # measured ~1e-8

"""Closed-form invariants of a flexible state agree with what the Exudyn model records at t = 0."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.appendage.invariants import initial_invariants
from spinevo.appendage.model import reduce_satellite
from spinevo.appendage.quasistatic import quasi_static_initial
from spinevo.flexible import FlexibleSettings, run_flexible
from spinevo.hysteresis import BoucWen
from spinevo.structure.satellite import JointLaw, seed_satellite


@pytest.fixture(scope="module")
def sat():
    s = seed_satellite("asymmetric", JointLaw(k=0.5, bouc_wen=BoucWen.seed(5.0, k=2.0, u_y=2e-4)), n_modes=4)
    return s, reduce_satellite(s)


@pytest.mark.parametrize("deformed", [False, True])
def test_closed_form_matches_the_exudyn_first_record(sat, deformed):
    """|H_N| and E of the state run_flexible starts from, computed without Exudyn, equal the run's own
    first record (same formulas applied to the coordinates Exudyn was given: agreement to round-off,
    ~10 eps of E; bound 1e-13). The deformed case puts the panels on their quasi-static loop, so the
    elastic, hinge and Bouc–Wen terms all contribute."""
    s, red = sat
    w = np.array([0.02, 0.05, 0.2])
    init = quasi_static_initial(red, w) if deformed else None
    run = run_flexible(red, w, t_end=4e-4, settings=FlexibleSettings(dt=1e-4), save_every=1e-4, initial=init)
    H, E = initial_invariants(red, w, init)
    assert_allclose(H, np.linalg.norm(run.H_N[0]), rtol=1e-13)
    assert_allclose(E, run.energy[0], rtol=1e-13)
    if deformed:  # precondition: the deformation carries energy beyond the rigid rotation
        H0, E0 = initial_invariants(red, w, None)
        assert abs(E - E0) > 1e-6 * E0

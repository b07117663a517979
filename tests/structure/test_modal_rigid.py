"""Counting rigid-body modes does not depend on how fine the mesh is."""

import numpy as np
import pytest

from spinevo.structure import SEED_MATERIAL, SEED_SECTION, Frame, modal_analysis
from spinevo.structure.modal import RIGID_MODE_RTOL, count_rigid_body_modes


def _strip(n):
    s = np.linspace(0.0, 1.05, n + 1)
    return Frame(s[:, None] * np.array([1.0, 0.0, 0.0]), np.c_[np.arange(n), np.arange(1, n + 1)],
                 SEED_MATERIAL, SEED_SECTION)


@pytest.mark.parametrize("n", [8, 50, 200])
def test_free_strip_has_six_rigid_modes_at_any_mesh(n):
    """A free strip has six zero-energy modes. At 200 elements its first elastic omega^2 falls below
    RIGID_MODE_RTOL x the largest (a precondition checked here), which the old count (everything
    under that threshold) took for a seventh rigid mode."""
    f = _strip(n)
    r = modal_analysis(*f.assemble())
    lam = np.sort(np.abs(r.eigenvalues))
    if n == 200:
        assert lam[6] <= RIGID_MODE_RTOL * lam.max()
    assert count_rigid_body_modes(r) == 6


@pytest.mark.parametrize("n", [8, 200])
def test_clamped_strip_has_no_rigid_mode(n):
    f = _strip(n)
    r = modal_analysis(*f.assemble(), f.node_dofs(0))
    assert count_rigid_body_modes(r) == 0

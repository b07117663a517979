"""Modes of the FFRF appendage inside Exudyn vs a direct FE eigen-analysis."""

import numpy as np
from numpy.testing import assert_allclose

from spinevo.appendage.model import reduce_satellite
from spinevo.flexible import build_system
from spinevo.structure import SEED_MATERIAL, SEED_SECTION, Frame, modal_analysis
from spinevo.structure.satellite import Appendage, Bus, JointLaw, SatelliteStructure

K_HINGE = 5.0  # N m/rad, soft enough that the hinge modes are the lowest


def test_exudyn_system_modes_match_direct_fe_with_hinge_springs():
    """A strip on a two-axis hinge (k = 5 N m/rad) of a practically immovable bus (1e9 kg):
    the first 5 elastic eigenvalues of the assembled Exudyn system (ComputeODE2Eigenvalues)
    match the full FE model (root translations and twist clamped, hinge springs on the root
    rotations) within 1 % in frequency."""
    n_el, L = 6, 1.05
    nodes = np.column_stack([0.3 + np.linspace(0.0, L, n_el + 1), np.zeros(n_el + 1), np.zeros(n_el + 1)])
    el = np.column_stack([np.arange(n_el), np.arange(1, n_el + 1)])
    frame = Frame(nodes, el, SEED_MATERIAL, SEED_SECTION)
    sat = SatelliteStructure(Bus(1e9, 1e9 * np.eye(3), half_extents=(0.3, 0.3, 0.3)),
                             (Appendage(frame, 0, JointLaw(k=K_HINGE), ("y", "z"), n_modes=8),))
    system = build_system(reduce_satellite(sat), np.zeros(3), np.eye(3))
    w2_exu = np.sort(np.asarray(system.mbs.ComputeODE2Eigenvalues()[0]))
    w2_exu = w2_exu[w2_exu > 1e-6 * w2_exu.max()][:5]  # drop the 6 rigid-body modes of the free system
    K, M = frame.assemble()
    K = K.copy()
    K[4, 4] += K_HINGE
    K[5, 5] += K_HINGE
    w2_fe = modal_analysis(K, M, fixed_dofs=[0, 1, 2, 3], n_modes=5).omega ** 2
    assert_allclose(np.sqrt(w2_exu), np.sqrt(w2_fe), rtol=1e-2)  # issue-3 bound; measured <= 1e-4 (section rotary inertia)

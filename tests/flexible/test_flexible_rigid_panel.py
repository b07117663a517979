"""Hub with a rigid panel on a damped elastic hinge: the classic spacecraft-dynamics case as
one configuration of the flexible model (Appendage(rigid=True): static hinge modes only)."""

import numpy as np
from numpy.testing import assert_allclose

from spinevo.appendage.model import reduce_satellite
from spinevo.flexible import FlexibleSettings, run_flexible
from spinevo.structure import SEED_MATERIAL, SEED_SECTION, Frame
from spinevo.structure.satellite import Appendage, Bus, JointLaw, SatelliteStructure


def hub_with_panel(c):
    nodes = np.column_stack([0.5 + np.linspace(0.0, 1.0, 5), np.zeros(5), np.zeros(5)])
    el = np.column_stack([np.arange(4), np.arange(1, 5)])
    panel = Frame(nodes, el, SEED_MATERIAL, SEED_SECTION, node_masses=[0, 0, 0, 0, 0.5])
    app = Appendage(panel, 0, JointLaw(k=0.05, c=c), ("y", "z"), rigid=True)
    return SatelliteStructure(Bus(5.0, np.diag([0.4, 0.5, 0.6]), half_extents=(0.5, 0.5, 0.5)), (app,))


def test_rigid_panel_has_hinge_coordinates_only():
    red = reduce_satellite(hub_with_panel(0.0))
    assert red.appendages[0].n_red == 2


def test_damped_hinge_dissipates_exactly_what_the_energy_loses():
    """Tumbling hub: the viscous hinge removes energy, H_N stays, and E(0) - E(t) = E_visc(t)."""
    s = hub_with_panel(0.02)
    w = 0.3 * np.array([0.3, 0.8, 0.5]) / np.linalg.norm([0.3, 0.8, 0.5])
    run = run_flexible(reduce_satellite(s), w, t_end=100.0, settings=FlexibleSettings(solver="RK44", dt=0.01))
    # spin / hinge frequency ~0.85 is outside the modal (linearised) hinge's range: the guard says
    # so, while the model's own accounting (what this test checks) still closes
    assert run.status == "validity" and "hinge" in run.message and "finite" in run.message, run.message
    assert run.E_visc[-1] > 1e-3 * run.energy[0]  # the damper is really at work
    assert run.momentum_drift() <= 1e-9  # internal damping; RK44 error ~1e-12
    # trapezoidal quadrature of c u'^2 over 10-ms steps: relative error ~ (omega_h dt)^2 / 12
    assert_allclose(run.energy[0] - run.energy[-1], run.E_visc[-1], rtol=1e-3)


def test_damped_hinge_on_the_finite_rotation_layout():
    """The same tumbling hub on the exact (finite-rotation) hinge, valid at this spin: status ok,
    E(0) - E(t) = E_visc(t) and H_N conserved to the trapezoidal rule's O(dt^2)."""
    s = hub_with_panel(0.02)
    w = 0.3 * np.array([0.3, 0.8, 0.5]) / np.linalg.norm([0.3, 0.8, 0.5])
    run = run_flexible(reduce_satellite(s), w, t_end=100.0,
                       settings=FlexibleSettings(solver="GA", dt=0.01, hinge="finite"))
    assert run.ok, run.message
    assert run.E_visc[-1] > 1e-3 * run.energy[0]
    assert run.momentum_drift() <= 2e-6  # measured 4.6e-7 at dt = 0.01 s, 1.1e-7 at 0.005 s (O(dt^2))
    # measured 1.4e-5 at dt = 0.01 s and 3.5e-6 at 0.005 s (second order); 1e-4 leaves a 7x margin
    assert_allclose(run.energy[0] - run.energy[-1], run.E_visc[-1], rtol=1e-4)

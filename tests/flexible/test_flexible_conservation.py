"""Invariants of the free-floating flexible satellite (spinevo.flexible.run).

Preconditions of every test: no external torque, no gravity, no ground; the system CoM is
at rest, so the angular momentum about it, H_N, is conserved, and with conservative joints
the total mechanical energy too.
"""

import exudyn as exu
import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.appendage.invariants import state_invariants
from spinevo.appendage.model import reduce_satellite
from spinevo.flexible import FlexibleSettings, run_flexible
from spinevo.flexible.model import build_system
from spinevo.structure.satellite import JointLaw, seed_satellite

AXIS = np.array([0.3, 0.8, 0.5]) / np.linalg.norm([0.3, 0.8, 0.5])  # near the intermediate axis: tumbling


@pytest.fixture(scope="module")
def linear_seed():
    return seed_satellite("asymmetric", JointLaw(k=100.0), n_modes=2)


def test_linear_joints_conserve_momentum_and_energy_rk44(linear_seed):
    """RK44 (Lie group), dt = 2.5 ms, 10 tumbling periods of 10 s: |dH|/|H| <= 1e-8, |dE|/E <= 1e-6."""
    period = 10.0
    run = run_flexible(reduce_satellite(linear_seed), 2 * np.pi / period * AXIS, t_end=10 * period,
                       settings=FlexibleSettings(solver="RK44", dt=0.0025))
    assert run.ok, run.message
    assert np.abs(run.hinge_angles).max() > 1e-7  # the joints are actually loaded
    assert run.momentum_drift() <= 1e-8  # issue-3 bound; RK44 measured ~1e-12
    assert np.max(np.abs(run.energy - run.energy[0])) / run.energy[0] <= 1e-6  # issue-3 bound


@pytest.mark.slow
def test_linear_joints_conserve_momentum_and_energy_ga_production():
    """GA, rho_inf = 1, dt = 0.025 s, 10 periods of a 600-s tumble (the production regime).

    At dt = 0.05 s the measured |dH|/|H| is 1.6e-8 (GA's rotation error ~ (omega dt)^2),
    so the 1e-8 bound needs dt = 0.025 s.
    """
    s = seed_satellite("asymmetric", JointLaw(k=100.0), n_modes=4)
    run = run_flexible(reduce_satellite(s), 2 * np.pi / 600.0 * AXIS, t_end=6000.0,
                       settings=FlexibleSettings(solver="GA", dt=0.025, momentum_tolerance=1e-8))
    assert run.momentum_drift() <= 1e-8  # issue-3 bound (GA error ~ (omega dt)^2 = 3e-7 per radian)
    assert np.max(np.abs(run.energy - run.energy[0])) / run.energy[0] <= 1e-6  # issue-3 bound


def test_point_cloud_kinetic_energy_equals_exudyn_output(linear_seed):
    """T from the point cloud (our invariants) = Exudyn's own KineticEnergy of bus + FFRF bodies.

    Independent methods: sum 1/2 m_i v_i^2 over points vs Exudyn's reduced mass-matrix form,
    checked at a state with modal velocities and a rotation.
    """
    red = reduce_satellite(linear_seed)
    n_r = red.appendages[0].n_red
    qd0 = [np.linspace(0.1, 0.3, n_r)]
    q0 = [np.linspace(1e-3, 2e-3, n_r)]
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    sys_ = build_system(red, np.array([0.1, -0.2, 0.3]), R, q0=q0, qd0=qd0)
    p, Rn, v, w, qs, qds = sys_.read_state()
    T, _, _, _ = state_invariants(red, p, Rn, v, w, qs, qds)
    OV = exu.OutputVariableType
    T_exu = sum(sys_.mbs.GetObjectOutputBody(o, OV.KineticEnergy, localPosition=[0, 0, 0])
                for o in (sys_.o_bus,) + sys_.o_ffrf)
    assert_allclose(T, T_exu, rtol=1e-12)  # same quadrature, round-off only


def test_initial_momentum_equals_rigid_body_value(linear_seed):
    """Undeformed start: H_N(0) = R_NB I_B omega_B with the structure's principal inertia."""
    w_B = 2 * np.pi / 60.0 * AXIS
    run = run_flexible(reduce_satellite(linear_seed), w_B, t_end=0.5, settings=FlexibleSettings(dt=0.05))
    I, _ = linear_seed.principal_inertia()
    assert_allclose(run.H_N[0], I * w_B, rtol=1e-12)  # q_BN = identity: N = B at t = 0
    assert_allclose(run.energy[0], 0.5 * w_B @ (I * w_B), rtol=1e-12)  # no deformation yet


@pytest.mark.parametrize("kwargs", [dict(omega_B=[0.1, 0.2]), dict(omega_B=[np.nan, 0, 0]), dict(t_end=-1.0)])
def test_bad_run_parameters_raise(linear_seed, kwargs):
    from spinevo.errors import ParameterError

    args = dict(omega_B=[0.0, 0.0, 0.1], t_end=1.0) | kwargs
    with pytest.raises(ParameterError):
        run_flexible(reduce_satellite(linear_seed), args["omega_B"], t_end=args["t_end"])


def test_default_spectral_radius_is_one():
    """Never Exudyn's damping default 0.9."""
    assert FlexibleSettings().spectral_radius == 1.0

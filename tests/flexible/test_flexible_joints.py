"""Bouc–Wen hinge inside the Exudyn solver, driven through a prescribed sinusoid.

Claim: over a steady cycle the energy the in-solver joint dissipates equals the closed-form
n = 1 loop area (BoucWen.cycle_energy) and does not depend on the rate; the work of the
driving constraint (an independent measure through the solver's reaction force) agrees.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.errors import ParameterError
from spinevo.flexible import FlexibleSettings
from spinevo.flexible.prescribed import prescribed_hinge_cycles
from spinevo.hysteresis.boucwen import BoucWen
from spinevo.structure.satellite import JointLaw

X = 0.2  # amplitude [rad], 4 yield scales: a fat loop


def joint(beta):
    return JointLaw(k=0.0, bouc_wen=BoucWen.seed(beta, k=10.0, u_y=0.05))


@pytest.mark.parametrize("beta", [1.0, 5.0, 20.0])
def test_dissipation_per_cycle_equals_closed_form_loop_area(beta):
    run = prescribed_hinge_cycles(joint(beta), X, 10.0, n_cycles=4, steps_per_cycle=400)
    ed, _ = run.last_cycle()
    assert_allclose(ed, joint(beta).bouc_wen.cycle_energy(X), rtol=1e-4)  # issue-3 bound; exact increments give ~1e-14


@pytest.mark.parametrize("beta", [1.0, 20.0])
def test_drive_work_equals_loop_area(beta):
    """Independent of the joint's accounts: int F_drive du of the solver's reaction moment."""
    run = prescribed_hinge_cycles(joint(beta), X, 10.0, n_cycles=4, steps_per_cycle=400)
    _, wd = run.last_cycle()
    assert_allclose(wd, joint(beta).bouc_wen.cycle_energy(X), rtol=1e-4)  # trapezoid of sampled F: (2 pi/400)^2/6 = 4e-5


def test_dissipation_is_rate_independent():
    """Same loop for periods 10 s and 1000 s (Bouc–Wen is rate independent)."""
    fast = prescribed_hinge_cycles(joint(5.0), X, 10.0, n_cycles=3).last_cycle()[0]
    slow = prescribed_hinge_cycles(joint(5.0), X, 1000.0, n_cycles=3).last_cycle()[0]
    assert_allclose(fast, slow, rtol=1e-10)  # same sampled path in u: round-off only


def test_symbolic_and_python_callbacks_agree():
    """The exudyn.symbolic force law and the Python one (compiled increment_n1) give the same run."""
    a = prescribed_hinge_cycles(joint(10.0), X, 10.0, n_cycles=2, settings=FlexibleSettings(joint_callback="symbolic"))
    b = prescribed_hinge_cycles(joint(10.0), X, 10.0, n_cycles=2, settings=FlexibleSettings(joint_callback="python"))
    assert_allclose(a.force, b.force, rtol=1e-10, atol=1e-12)  # same closed form, round-off only
    assert_allclose(a.E_diss, b.E_diss, rtol=1e-10, atol=1e-15)  # same closed form, round-off only


def test_dissipation_is_non_negative_and_non_decreasing():
    run = prescribed_hinge_cycles(joint(5.0), X, 10.0, n_cycles=2)
    assert np.all(np.diff(run.E_diss) >= -1e-15 * run.E_diss[-1])  # round-off of W_h - dV_z


def test_general_n_is_rejected_in_solver():
    j = JointLaw(k=0.0, bouc_wen=BoucWen(1.0, 0.5, 0.5, n=2.0))
    with pytest.raises(ParameterError):
        prescribed_hinge_cycles(j, X, 10.0)


def test_compiled_commit_equals_the_per_hinge_increments():
    """HingeBank.commit (one compiled call for all hinges) against the per-hinge exact n = 1 increment
    (hysteresis.n1.dissipated_increment) and the trapezoidal viscous account, along a random path with
    reversals, z crossing 0, Bouc-Wen, viscous and linear hinges mixed; equal to round-off (same
    closed forms summed in the same order)."""
    from spinevo.flexible.joints import HingeBank, HingeSpec
    from spinevo.hysteresis.n1 import dissipated_increment

    laws = [BoucWen.seed(5.0, k=2000.0, u_y=1e-5), None, BoucWen(k=3.0, beta=1.5, gamma=0.5, a=0.2, A=1.0, n=1.0, u_y=2e-3)]
    cs = [0.0, 0.7, 0.3]
    specs = [HingeSpec(appendage=i, axis=0, node=0, k_el=1.0, c=c, bw=b) for i, (b, c) in enumerate(zip(laws, cs))]
    bank = HingeBank(specs, z0=[2e-6, 0.0, -1e-3])
    rng = np.random.default_rng(11)
    scale = np.array([3e-5, 1e-2, 5e-3])
    z, u, ud = np.array([2e-6, 0.0, -1e-3]), np.zeros(3), np.zeros(3)
    W = D = V = 0.0
    for _ in range(400):
        u1, ud1, dt = u + rng.normal(size=3) * scale, rng.normal(size=3), rng.uniform(0.01, 0.1)
        for i, (b, c) in enumerate(zip(laws, cs)):
            if b is not None:
                z[i], w, d = dissipated_increment(b, z[i], u1[i] - u[i])
                W, D = W + w, D + d
            if c > 0:
                V += 0.5 * c * (ud[i] ** 2 + ud1[i] ** 2) * dt
        u, ud = u1, ud1
        bank.commit(u1, ud1, dt)
    assert_allclose(bank.z, z, rtol=1e-13, atol=1e-300)
    assert_allclose(bank.u, u, rtol=0, atol=0)
    assert_allclose([bank.W_h, bank.E_diss, bank.E_visc], [W, D, V], rtol=1e-12)
    assert D > 0 and V > 0

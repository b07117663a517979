"""The fixed-branch Bouc–Wen law (``FlexibleSettings.bouc_wen_branch``, :mod:`spinevo.flexible.joints`).

Claims: (1) in-step force and commit agree — the z the force uses at the converged angle is the z the commit
stores, and the committed work is the integral of that force over the step (else the energy ledger would not
close), for increments with and against the branch, across z = 0 and beyond the backward reach; the symbolic
expression is the compiled law; (2) on steps whose increment follows the branch the law *is* exact n = 1
Bouc–Wen; (3) against the exact law on a forced cycle with a known loop area, the fixed branch errs by the
first-order amount its reversal steps predict, and "checked" removes it.
"""

import numpy as np
import pytest
import scipy.integrate
from numpy.testing import assert_allclose

from spinevo.flexible import FlexibleSettings
from spinevo.flexible.joints import FIXED_BRANCH_REACH, HingeBank, HingeSpec, increment_fixed, work_fixed
from spinevo.flexible.prescribed import prescribed_hinge_cycles
from spinevo.hysteresis.boucwen import BoucWen
from spinevo.hysteresis.n1 import increment_n1, work_n1
from spinevo.structure.satellite import JointLaw

LAWS = [(1.0, 5.0, -4.0, 1e-5), (1.0, 1.5, 0.5, 2e-3), (1.0, 1.0, 1.0, 0.05), (1.3, 2.0, 0.0, 0.1)]


def _cases(u_y, rng, n=40):
    """(z0, du, s): z0 on both sides of 0 up to the bound, du with and against s, small to beyond the reach."""
    z0 = u_y * rng.uniform(-0.99, 0.99, n)
    du = u_y * np.sign(rng.uniform(-1, 1, n)) * 10.0 ** rng.uniform(-9, 0.5, n)
    s = np.sign(rng.uniform(-1, 1, n))
    return zip(z0, du, s)


@pytest.mark.parametrize("A,beta,gamma,u_y", LAWS)
def test_fixed_branch_is_exact_bouc_wen_along_its_branch(A, beta, gamma, u_y):
    rng = np.random.default_rng(3)
    for z0, du, _ in _cases(u_y, rng):
        s = 1.0 if du > 0 else -1.0
        # same closed forms evaluated in the same order: round-off only
        assert_allclose(increment_fixed(z0, du, s, A, beta, gamma, u_y), increment_n1(z0, du, A, beta, gamma, u_y),
                        rtol=1e-13, atol=1e-16 * u_y)
        assert_allclose(work_fixed(z0, du, s, A, beta, gamma, u_y), work_n1(z0, du, A, beta, gamma, u_y),
                        rtol=1e-13, atol=1e-16 * u_y * u_y)


@pytest.mark.parametrize("A,beta,gamma,u_y", LAWS)
def test_committed_work_is_the_integral_of_the_in_step_force(A, beta, gamma, u_y):
    """work_fixed = int_0^du increment_fixed(z0, x, s) dx for either sign of du against s: the commit books the work
    the in-step force did (a disagreement would open the ledger by the difference)."""
    rng = np.random.default_rng(5)
    vb = FIXED_BRANCH_REACH / max(beta + gamma, beta - gamma, 1.0)
    for z0, du, s in _cases(u_y, rng, 25):
        brk = sorted({0.0, du, -s * vb * u_y})
        pts = [p for p in brk if min(0.0, du) <= p <= max(0.0, du)]
        ref, _ = scipy.integrate.quad(lambda x: increment_fixed(z0, x, s, A, beta, gamma, u_y), 0.0, du,
                                      points=pts[1:-1] or None, epsabs=0.0, epsrel=1e-12, limit=200)
        # quadrature of a smooth (piecewise-smooth at the marked reach) integrand: 1e-10 relative
        assert_allclose(work_fixed(z0, du, s, A, beta, gamma, u_y), ref, rtol=1e-10, atol=1e-13 * u_y * abs(du))


def test_commit_stores_the_z_the_force_used_symbolic_and_python():
    """HingeBank("fixed"): after each commit, z equals the in-step z that the force evaluated at the committed angle
    (compiled, used by the Python callback, and the exudyn.symbolic expression), and the branch of the next step
    is the sign of the rate; along a random path with reversals against the branch and z crossing 0."""
    import exudyn as exu

    laws = [BoucWen.seed(5.0, k=2000.0, u_y=1e-5), BoucWen(k=3.0, beta=1.5, gamma=0.5, a=0.2, A=1.0, n=1.0, u_y=2e-3)]
    specs = [HingeSpec(appendage=i, axis=0, node=0, k_el=1.0, c=0.0, bw=b) for i, b in enumerate(laws)]
    bank = HingeBank(specs, z0=[2e-6, -1e-3], branch="fixed")
    bank.set_initial(np.zeros(2), np.array([1.0, -1.0]))
    esym = exu.symbolic
    tag = "spinevo_test_branch_u"
    if not esym.variables.Exists(tag):
        esym.variables.Add(tag, 0.0)
    sym = [bank.z_symbolic(i, esym.variables[tag]) for i in range(2)]
    rng = np.random.default_rng(7)
    scale = np.array([3e-5, 5e-3])
    u, against = np.zeros(2), 0
    for _ in range(400):
        u = u + scale * rng.normal(size=2)
        ud = rng.normal(size=2)
        z_force = np.array([bank.z_now(i, u[i]) for i in range(2)])
        z_sym = []
        for i in range(2):
            esym.variables.Set(tag, float(u[i]))
            z_sym.append(sym[i].Evaluate())
        against += int(np.sum(bank.s * (u - bank.u) < 0))
        bank.commit(u, ud, 0.1)
        assert np.all(np.abs(bank.z - z_force) <= 1e-15 * scale)  # same compiled closed form: round-off
        assert np.all(np.abs(np.array(z_sym) - z_force) <= 1e-12 * scale)  # expression tree vs compiled: round-off
        assert np.array_equal(bank.s, np.where(ud >= 0, 1.0, -1.0))
    assert against > 100  # the path did go against its branches (a random walk against random rates: ~half)
    assert bank.E_branch > 0.0


def _reversal_bound(bw, X, steps, phase_frac):
    """Energy error bound of the fixed branch per cycle on the prescribed path: each of the 2 peaks has one step whose
    start rate points up the slope while its increment goes back down by du_r = X (cos(w h (1 - f)) - cos(w h f))
    (the peak a fraction f into the step); there the law follows the wrong branch, whose dissipation rate
    kh u_y^2 c y^2 / A per unit v differs from the right one by at most (c1 + c2) y^2 with |y| <= A / c1 — once in
    that step and once more, at most, through the offset in z it leaves on the loop."""
    wh = 2 * np.pi / steps
    du_r = X * abs(np.cos(wh * (1 - phase_frac)) - np.cos(wh * phase_frac))
    kh = (1.0 - bw.a) * bw.k
    c1, c2 = bw.beta + bw.gamma, bw.beta - bw.gamma
    y_max = bw.A / c1
    return 2 * 2 * kh * bw.u_y**2 * (c1 + c2) * y_max**2 * (du_r / bw.u_y) / bw.A


@pytest.mark.parametrize("beta", [1.0, 5.0])
def test_fixed_branch_energy_error_on_a_forced_cycle(beta):
    """Prescribed u = X sin(w t + phase), the peaks 0.3 of a step into a step (so that step's start rate points the
    wrong way): the exact law's steady-cycle E_diss is the loop area (to the sampling's 1e-4); the fixed branch is off
    by the reversal steps' first-order error, inside its bound and not zero; "checked" equals the exact law."""
    j = JointLaw(k=0.0, bouc_wen=BoucWen.seed(beta, k=10.0, u_y=0.05))
    X, steps, f = 0.2, 400, 0.3
    kw = dict(n_cycles=4, steps_per_cycle=steps, phase=(1 - f) * 2 * np.pi / steps)
    E = {br: prescribed_hinge_cycles(j, X, 10.0, settings=FlexibleSettings(bouc_wen_branch=br), **kw).last_cycle()[0]
         for br in ("exact", "fixed", "checked")}
    area = j.bouc_wen.cycle_energy(X)
    assert_allclose(E["exact"], area, rtol=1e-4)  # sampled loop vs the continuous one (peaks between samples)
    assert_allclose(E["checked"], E["exact"], rtol=1e-12)  # the same exact law after the re-solve: round-off
    err, bound = abs(E["fixed"] - E["exact"]), _reversal_bound(j.bouc_wen, X, steps, f)
    assert err <= bound  # first-order reversal error, bound derived in _reversal_bound
    # and really there: measured 0.10 (beta 5) and 0.50 (beta 1) of the bound, the z offset partly cancelling the
    # direct term; 0.02 leaves room for that cancellation while a law without the error (e.g. exact) fails
    assert err >= 0.02 * bound

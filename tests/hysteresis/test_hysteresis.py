"""Physics tests of the Bouc–Wen model (spinevo.hysteresis.boucwen).

Independent references used here: scipy DOP853 solutions of dz/dt in *time* (which never use the
closed-form increments or the path splitting), direct solve_ivp of dz/du with the model's own
z_rate, the asymptotic small-amplitude loop area 4 beta A**n X**(n+2)/(n+2) (derived in the
module docstring), and elementary geometry for loop_area.
"""

import math

import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from spinevo.errors import ParameterError
from spinevo.hysteresis.boucwen import BoucWen, loop_area
from spinevo.hysteresis.general import _run_general
from spinevo.hysteresis.n1 import increment_n1, work_n1

SEED_BETAS = (1.0, 5.0, 10.0, 20.0)


# ------------------------------------------------------------------------------ strategies
@st.composite
def admissible_models(draw, n=None):
    """Admissible parameter sets: A > 0, beta + gamma > 0, beta - gamma >= 0, n >= 1."""
    beta = draw(st.floats(0.05, 30.0))
    # gamma in (-beta, beta]: beta + gamma > 0 and beta - gamma >= 0 (equality admissible)
    frac = draw(st.floats(-0.999, 1.0))
    gamma = frac * beta
    A = draw(st.floats(0.2, 5.0))
    u_y = draw(st.sampled_from([1e-3, 1.0, 0.05, 7.0]))
    n_val = n if n is not None else draw(st.sampled_from([1.0, 1.5, 2.0, 3.0]))
    return BoucWen(draw(st.floats(0.1, 100.0)), beta, gamma, a=draw(st.floats(0.05, 0.95)),
                   A=A, n=n_val, u_y=u_y)


def random_path(draw_list, u_y):
    """Scale a list of numbers in [-1, 1] to a path of a few yield displacements."""
    return 4.0 * u_y * np.asarray(draw_list)


path_lists = st.lists(st.floats(-1.0, 1.0), min_size=2, max_size=10)


# ------------------------------------------------------------------------------ validation
@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(k=1.0, beta=-1.0, gamma=-2.0), "beta + gamma"),  # beta + gamma < 0
        (dict(k=1.0, beta=1.0, gamma=-1.0), "beta + gamma"),  # beta + gamma = 0
        (dict(k=1.0, beta=-0.1, gamma=0.5), "beta"),  # beta < 0: unloading from saturation runs away
        (dict(k=1.0, beta=1.0, gamma=0.0, a=1.0), "a"),
        (dict(k=1.0, beta=1.0, gamma=0.0, a=0.0), "a"),
        (dict(k=1.0, beta=1.0, gamma=0.0, A=0.0), "A"),
        (dict(k=1.0, beta=1.0, gamma=0.0, A=-1.0), "A"),
        (dict(k=1.0, beta=1.0, gamma=0.0, n=0.9), "n"),
        (dict(k=0.0, beta=1.0, gamma=0.0), "k"),
        (dict(k=-3.0, beta=1.0, gamma=0.0), "k"),
        (dict(k=math.nan, beta=1.0, gamma=0.0), "k"),
        (dict(k=1.0, beta=math.nan, gamma=0.0), "beta"),
        (dict(k=1.0, beta=1.0, gamma=math.inf), "gamma"),
        (dict(k=1.0, beta=1.0, gamma=0.0, u_y=0.0), "u_y"),
        (dict(k=1.0, beta=1.0, gamma=0.0, u_y=math.nan), "u_y"),
        (dict(k=1.0, beta=1.0, gamma=0.5, normalised=True), "A/(beta + gamma)"),
    ],
)
def test_bad_parameters_raise_parameter_error_naming_the_parameter(kwargs, name):
    """Inadmissible parameters raise ParameterError whose message starts with the name."""
    with pytest.raises(ParameterError) as info:
        BoucWen(**kwargs)
    assert str(info.value).startswith(f"{name} = "), str(info.value)


@pytest.mark.parametrize("beta", SEED_BETAS)
def test_seed_sets_are_admissible_and_normalised(beta):
    """Seed Table 3 (gamma = 1 - beta, A = 1) passes the admissibility checks; z_max = u_y."""
    bw = BoucWen.seed(beta, u_y=0.03)
    assert_allclose(bw.z_max, 0.03, rtol=1e-15)  # (A/(beta+gamma))**(1/n) = 1 exactly
    assert bw.normalised and bw.gamma == 1.0 - beta and bw.n == 1.0 and bw.a == 0.5


# ------------------------------------------------------------------------------ n = 1 exact
@pytest.mark.parametrize("beta, gamma", [(1.0, 0.0), (20.0, -19.0), (2.0, 2.0), (3.0, -1.0)])
def test_exact_increment_matches_ode_in_u(beta, gamma):
    """n = 1 closed-form increments equal a DOP853 solution of dz/dw = z_rate(s, z), w = |u - u0|, s = sign(du).

    Includes beta = gamma (the y < 0 branch degenerates to dy/dv = A) and paths that cross
    z = 0.  The reference integrates the model's rate equation directly, so it checks the
    branch algebra and the crossing point.
    """
    bw = BoucWen(2.0, beta, gamma, A=1.3, u_y=0.5)
    z0s = np.linspace(-0.99, 0.99, 9) * bw.z_max
    for du in (0.7, -0.7, 3.0, -0.05):
        s = np.sign(du)
        ref = [solve_ivp(lambda w, z: bw.z_rate(s, z), (0.0, abs(du)), [z0],
                         method="DOP853", rtol=1e-13, atol=1e-15).y[0, -1] for z0 in z0s]
        # DOP853 at rtol 1e-13 through the z = 0 kink leaves ~1e-11 error
        assert_allclose(bw.increment(z0s, du), ref, rtol=0, atol=1e-10 * bw.z_max)


@pytest.mark.parametrize("beta, gamma", [(1.0, 0.0), (20.0, -19.0), (2.0, 2.0)])
def test_general_n_integrator_reproduces_exact_n1(beta, gamma):
    """The general-n path integrator, run at n = 1, equals the closed form (two methods)."""
    A, u_y = 1.0, 1.0
    for z0 in (-0.9, -0.2, 0.0, 0.4):
        for v in (0.01, 0.5, 4.0):
            run = _run_general(z0, v, A, beta, gamma, 1.0)
            # both are accurate to ~1e-12 relative (ODE rtol); 1e-10 leaves margin
            assert_allclose(run.y[-1], increment_n1(z0, v, A, beta, gamma, u_y), atol=1e-10)
            assert_allclose(run.work, work_n1(z0, v, A, beta, gamma, u_y), atol=1e-10)


@settings(max_examples=60)
@given(bw=admissible_models(n=1.0), z_frac=st.floats(-1.0, 1.0), d1=st.floats(0.0, 3.0),
       d2=st.floats(0.0, 3.0), sign=st.sampled_from([-1.0, 1.0]))
def test_increment_is_a_flow_in_u(bw, z_frac, d1, d2, sign):
    """Two monotone increments in the same direction compose to one (autonomous flow in u)."""
    z0 = z_frac * bw.z_max
    d1, d2 = sign * d1 * bw.u_y, sign * d2 * bw.u_y
    two = bw.increment(bw.increment(z0, d1), d2)
    one = bw.increment(z0, d1 + d2)
    assert_allclose(two, one, rtol=0, atol=1e-12 * bw.z_max)  # closed form: rounding only
    w_two = bw.increment_work(z0, d1) + bw.increment_work(bw.increment(z0, d1), d2)
    w_one = bw.increment_work(z0, d1 + d2)
    # work is O(z_max * |du|); rounding of the exponentials ~1e-15 relative
    assert_allclose(w_two, w_one, rtol=0, atol=1e-12 * bw.z_max * (abs(d1) + abs(d2)) + 1e-300)


def test_response_is_invariant_under_path_refinement():
    """n = 1 is exact on piecewise-linear paths: inserting samples on the segments changes
    nothing at the original samples (to rounding)."""
    bw = BoucWen.seed(10.0, u_y=0.2)
    rng = np.random.default_rng(3)
    u = np.cumsum(rng.normal(0.0, 0.3, 40))
    fine = np.interp(np.linspace(0, u.size - 1, 10 * (u.size - 1) + 1), np.arange(u.size), u)
    z_coarse = bw.response(u, 0.05)
    z_fine = bw.response(fine, 0.05)[::10]
    assert_allclose(z_fine, z_coarse, rtol=0, atol=1e-13)  # 40 chained closed forms: rounding


def test_increment_n1_callable_from_compiled_code():
    """increment_n1/work_n1 are plain-float kernels usable inside other numba functions."""

    @numba.njit
    def chain(z, steps, A, beta, gamma, u_y):
        w = 0.0
        for du in steps:
            w += work_n1(z, du, A, beta, gamma, u_y)
            z = increment_n1(z, du, A, beta, gamma, u_y)
        return z, w

    steps = np.array([0.3, 0.2, -0.9, 0.1])
    bw = BoucWen.seed(5.0)
    u = np.concatenate([[0.0], np.cumsum(steps)])
    z_ref = bw.response(u, 0.0)
    z, w = chain(0.0, steps, 1.0, 5.0, -4.0, 1.0)
    # same kernel; response() steps by diff(cumsum(steps)), off by ≲ 2 ε |u| each, and |dz/du| ≤ A = 1 carries that to z
    assert_allclose(z, z_ref[-1], rtol=0, atol=2 * np.finfo(float).eps * np.abs(u).sum())
    assert_allclose(w, bw.absorbed_energy(u, z_ref)[-1] / ((1 - bw.a) * bw.k), rtol=1e-14)


# ------------------------------------------------------------------------------ bounds
@settings(max_examples=60)
@given(bw=admissible_models(n=1.0), path=path_lists, z_frac=st.floats(-1.0, 1.0))
def test_z_bounded_by_z_max_n1(bw, path, z_frac):
    """Admissible parameters and |z0| <= z_max keep |z| <= u_y (A/(beta+gamma))**(1/n)."""
    z = bw.response(random_path(path, bw.u_y), z_frac * bw.z_max)
    assert np.all(np.abs(z) <= bw.z_max * (1.0 + 1e-14))  # closed form: rounding only


@settings(max_examples=20)
@given(bw=admissible_models(), path=path_lists, z_frac=st.floats(-1.0, 1.0))
def test_z_bounded_by_z_max_general_n(bw, path, z_frac):
    """Same bound for n in {1, 1.5, 2, 3}, paths integrated by the ODE-in-u solver."""
    z = bw.response(random_path(path, bw.u_y), z_frac * bw.z_max)
    assert np.all(np.abs(z) <= bw.z_max * (1.0 + 1e-9))  # ODE rtol 1e-12 with margin


@settings(max_examples=60)
@given(bw=admissible_models(n=1.0), z_frac=st.floats(-1.0, 1.0), du=st.floats(-5.0, 5.0))
def test_z_monotone_along_monotone_path(bw, z_frac, du):
    """Within the bound dz/du = g(y) >= 0, so z moves with u on a monotone increment."""
    z0 = z_frac * bw.z_max
    z1 = bw.increment(z0, du * bw.u_y)
    assert np.sign(du) * (z1 - z0) >= -1e-15 * bw.z_max  # rounding only


@settings(max_examples=40)
@given(bw=admissible_models(n=1.0), path=path_lists, scale=st.floats(0.01, 100.0))
def test_yield_scale_is_a_similarity(bw, path, scale):
    """Scaling u_y and the path by c scales z by c and int z du by c**2 (z, u in units of u_y)."""
    big = BoucWen(bw.k, bw.beta, bw.gamma, a=bw.a, A=bw.A, n=bw.n, u_y=bw.u_y * scale)
    u = random_path(path, bw.u_y)
    z = bw.response(u, 0.0)
    zc = big.response(scale * u, 0.0)
    assert_allclose(zc, scale * z, rtol=1e-12, atol=1e-14 * big.z_max)  # rounding only
    assert_allclose(big.absorbed_energy(scale * u, zc), scale**2 * bw.absorbed_energy(u, z),
                    rtol=1e-11, atol=1e-14 * big.z_max**2 * big.k)  # rounding only


# ------------------------------------------------------------------------------ energy
def _time_domain(bw, X, omega, n_cycles, n_samples=0):
    """DOP853 in time of [z, eps] with u = X sin(omega t); independent of the u-domain code."""
    c = (1.0 - bw.a) * bw.k

    def rhs(t, y):
        u_dot = X * omega * math.cos(omega * t)
        return [float(bw.z_rate(u_dot, y[0])), c * y[0] * u_dot]

    T = 2.0 * math.pi / omega
    sol = solve_ivp(rhs, (0.0, n_cycles * T), [0.0, 0.0], method="DOP853", rtol=1e-12,
                    atol=1e-15, dense_output=True)
    assert sol.success
    return sol, T


@pytest.mark.parametrize("beta", SEED_BETAS)
def test_cycle_energy_matches_time_domain_ode(beta):
    """Exact steady-cycle energy (closed form + fixed point) equals the last-cycle increment of
    eps = (1-a) k int z u_dot dt from a time-domain DOP853 solution run to steady state."""
    bw = BoucWen.seed(beta, k=10.0, u_y=0.2)
    X = 0.2  # = u_y: the transient shrinks >= 7x per half cycle, gone (< 1e-16) after 10 cycles
    sol, T = _time_domain(bw, X, 2.0 * math.pi / 10.0, 10)
    e_ode = sol.sol(10 * T)[1] - sol.sol(9 * T)[1]
    # ODE rtol 1e-12 accumulated over 25 cycles and the reversal kinks: measured <= 1e-11
    assert_allclose(bw.cycle_energy(X), e_ode, rtol=1e-10)


@pytest.mark.parametrize("beta", (1.0, 20.0))
def test_loop_area_equals_absorbed_energy_over_a_cycle(beta):
    """oint F du of the sampled steady loop (time-domain solution) equals the absorbed energy
    increment over that cycle (quadrature state of the same solution): the elastic part
    a k u integrates to zero around a closed loop."""
    bw = BoucWen.seed(beta, k=10.0, u_y=0.2)
    X, omega = 0.2, 2.0 * math.pi / 10.0
    sol, T = _time_domain(bw, X, omega, 10)
    t = np.linspace(9 * T, 10 * T, 8001)
    z, eps = sol.sol(t)
    u = X * np.sin(omega * t)
    area = loop_area(u, bw.force(u, z))
    # chord polygon of 8000 samples: relative error ~ (2 pi/8000)**2/6 = 1.0e-7 (measured)
    assert_allclose(area, eps[-1] - eps[0], rtol=3e-7)


def test_rate_independence_two_frequencies():
    """The steady loop z(phase) is the same at forcing frequencies 7.3x apart (time domain),
    and equals the u-domain response of the same path."""
    bw = BoucWen(3.0, 5.0, -2.0, a=0.3, A=1.5, u_y=0.1)
    X = 0.15  # 1.5 u_y: the start-up transient is below rounding after 6 cycles
    phase = np.linspace(0.0, 2.0 * math.pi, 201)
    loops = []
    for omega in (0.37, 0.37 * 7.3):
        sol, T = _time_domain(bw, X, omega, 7)
        loops.append(sol.sol(6 * T + phase / omega)[0])
    assert_allclose(loops[1], loops[0], rtol=0, atol=1e-9 * bw.z_max)  # ODE tolerance
    u = X * np.sin(phase)
    z_u = bw.response(u, loops[0][0])
    assert_allclose(z_u, loops[0], rtol=0, atol=1e-9 * bw.z_max)  # ODE tolerance


@pytest.mark.parametrize("n", (1.5, 2.0, 3.0))
def test_general_n_response_matches_time_domain(n):
    """For n != 1 the ODE-in-u path integration (split at reversals and at z = 0) equals a
    time-domain DOP853 solution of z_rate on the same sinusoidal path, from rest (the time
    integration is split at the known reversal times so that its right-hand side is smooth)."""
    bw = BoucWen(3.0, 4.0, -1.0, A=1.2, n=n, u_y=0.1)
    X = 0.12
    T = 2.0 * math.pi
    t = np.linspace(0.0, 2 * T, 161)  # contains the tips t = T/4 + k T/2
    u = X * np.sin(t)
    edges = [0.0] + [T / 4 + k * T / 2 for k in range(4)] + [2 * T]
    z_ref = np.empty_like(t)
    z = 0.0
    for t0, t1 in zip(edges[:-1], edges[1:]):
        sol = solve_ivp(lambda tt, y: [float(bw.z_rate(X * math.cos(tt), y[0]))], (t0, t1), [z],
                        method="DOP853", rtol=1e-13, atol=1e-16, dense_output=True)
        sel = (t >= t0) & (t <= t1)
        z_ref[sel] = sol.sol(t[sel])[0]
        z = sol.y[0, -1]
    # both solvers read values off dense-output interpolants: ~1e-10 of z_max (measured)
    assert_allclose(bw.response(u, 0.0), z_ref, rtol=0, atol=1e-9 * bw.z_max)


@pytest.mark.parametrize("n", (1.5, 2.0))
def test_general_n_cycle_energy_matches_time_domain(n):
    """The steady-cycle energy for n != 1 (fixed point + quadrature in u) equals the
    last-cycle energy of a time-domain DOP853 run to steady state."""
    bw = BoucWen(3.0, 4.0, -1.0, A=1.2, n=n, u_y=0.1)
    X = 0.15  # 1.5 u_y: the start-up transient is below 1e-12 after 8 cycles
    sol, T = _time_domain(bw, X, 1.0, 8)
    e_ode = sol.sol(8 * T)[1] - sol.sol(7 * T)[1]
    # both at rtol 1e-12; accumulated time-domain error over 8 cycles ~1e-11
    assert_allclose(bw.cycle_energy(X), e_ode, rtol=1e-9)


def test_zero_amplitude_zero_dissipation():
    """X = 0 gives exactly zero cycle energy, and a path at rest absorbs nothing."""
    bw = BoucWen.seed(10.0, k=5.0)
    assert bw.cycle_energy(0.0) == 0.0
    u = np.full(7, 0.3)
    z = bw.response(u, 0.2)
    assert_allclose(z, 0.2, rtol=0, atol=0)  # du = 0 leaves z untouched exactly
    assert_allclose(bw.absorbed_energy(u, z), 0.0, rtol=0, atol=0)


@settings(max_examples=20)
@given(bw=admissible_models(), x=st.floats(1e-3, 10.0))
def test_cycle_energy_positive_and_below_rectangle(bw, x):
    """0 < oint z du <= 4 z_max X: the steady loop dissipates, and its branches stay within
    +-z_max."""
    X = x * bw.u_y
    e = bw.cycle_energy(X) / ((1.0 - bw.a) * bw.k)
    assert e > 0.0
    assert e <= 4.0 * bw.z_max * X * (1.0 + 1e-9)  # ODE tolerance margin for n != 1


# ------------------------------------------------------------------------------ small X law
@pytest.mark.parametrize("n", (1.0, 1.5, 2.0))
def test_small_amplitude_exponent(n):
    """Loop area ~ X**(n+2) at small X: the fitted log-log slope over X in [1e-4, 1e-3] u_y.

    The correction to the leading term is relative O((beta A**n X**n)**2) (observed prefactor
    ~0.2), at most 5e-6 in this range, so the slope lies within 1e-4 of n + 2.
    """
    bw = BoucWen(1.0, 5.0, -4.0, A=1.0, n=n, u_y=1.0)
    X = np.geomspace(1e-4, 1e-3, 7)
    slope = np.polyfit(np.log(X), np.log(bw.cycle_energy(X)), 1)[0]
    assert_allclose(slope, n + 2.0, atol=1e-4)


@pytest.mark.parametrize("n", (1.0, 2.0))
def test_small_amplitude_coefficient(n):
    """At X = 1e-5 u_y the loop area equals u_y**2 4 beta A**n X**(n+2)/(n+2) (leading order;
    the cross-branch gap grows as 2 beta A**n |u|**n, gamma enters only at higher order)."""
    beta, A, u_y = 5.0, 1.4, 0.01
    bw = BoucWen(1.0, beta, -2.0, A=A, n=n, u_y=u_y)
    xb = 1e-5
    e = bw.cycle_energy(xb * u_y) / ((1.0 - bw.a) * bw.k)
    # relative correction ~0.2 (beta A**n xb**n)**2 <= 1e-9, plus rounding
    assert_allclose(e, u_y**2 * 4.0 * beta * A**n * xb ** (n + 2) / (n + 2), rtol=1e-8)


# ------------------------------------------------------------------------------ convergence
def _order(N, err):
    return -np.polyfit(np.log(N), np.log(err), 1)[0]


def test_trapezoid_loop_area_converges_second_order():
    """Sampled-loop trapezoid energy (tips sampled exactly) -> exact energy as N**-2."""
    bw = BoucWen.seed(10.0, k=2.0, u_y=0.5)
    X = 0.4
    exact = bw.cycle_energy(X)
    N = np.array([64, 128, 256, 512, 1024])
    err = np.abs([bw.cycle_energy(X, n_per_cycle=int(m)) - exact for m in N])
    assert_allclose(_order(N, err), 2.0, atol=0.1)  # trapezoid on a C1 loop: order 2


def test_exact_segment_energy_is_independent_of_sampling():
    """For n = 1 the per-segment closed form makes the cycle energy exact at any sampling
    that hits the tips: 8 samples per cycle give the exact value."""
    bw = BoucWen.seed(10.0, k=2.0, u_y=0.5)
    X = 0.4
    u8 = -X * np.cos(2.0 * math.pi * np.arange(9) / 8)
    z8 = bw.response(u8, -bw.steady_amplitude(X))
    eps = bw.absorbed_energy(u8, z8)
    assert_allclose(eps[-1], bw.cycle_energy(X), rtol=1e-13)  # rounding only


def test_corrected_trapezoid_energy_converges_fourth_order_general_n():
    """n = 3: absorbed_energy (trapezoid + Euler–Maclaurin slope correction) along the sampled
    steady loop converges to the ODE-quadrature cycle energy with order 4.

    n = 3 keeps z(u) C3 across z = 0, so the rate is clean; for n = 2 the jump of the third
    derivative at the crossing makes the error constant depend on where the crossing falls
    (still ~N**-4 on average, see validation/bouc_wen).
    """
    bw = BoucWen(2.0, 3.0, -1.0, n=3.0, u_y=0.5)
    X = 0.4
    exact = bw.cycle_energy(X)
    Z = bw.steady_amplitude(X)
    N = np.array([16, 32, 64, 128])
    err = []
    for m in N:
        u = -X * np.cos(2.0 * math.pi * np.arange(m + 1) / m)
        err.append(abs(bw.absorbed_energy(u, bw.response(u, -Z))[-1] - exact))
    # pre-asymptotic curvature at N = 16 shifts the fitted order by < 0.1 (local rates 3.9-4.0)
    assert_allclose(_order(N, np.array(err)), 4.0, atol=0.1)


# ------------------------------------------------------------------------------ loop_area
@pytest.mark.parametrize("m", (3, 7, 64))
def test_loop_area_inscribed_polygon(m):
    """m points on the clockwise ellipse u = X cos t, F = -Y sin t enclose the inscribed
    polygon, of area (m/2) X Y sin(2 pi/m) (-> pi X Y); the loop is closed automatically."""
    t = np.linspace(0.0, 2.0 * math.pi, m + 1)[:-1]
    X, Y = 0.3, 2.5
    exact = 0.5 * m * X * Y * math.sin(2.0 * math.pi / m)
    assert_allclose(loop_area(X * np.cos(t), -Y * np.sin(t)), exact, rtol=1e-13)  # rounding


@settings(max_examples=40)
@given(bw=admissible_models(n=1.0), path=path_lists)
def test_compiled_energy_account_matches_the_increment_by_increment_one(bw, path):
    """``dissipated_n1_array`` (the quasi-static response's compiled account) gives each increment's
    dE_diss of ``dissipated_increment`` bit for bit (the same arithmetic in one compiled loop), and
    its sum over a path that ends where it started equals the work put in minus the stored
    hysteretic energy's change (the ledger, to round-off of the sum)."""
    from spinevo.hysteresis.n1 import dissipated_increment, dissipated_n1_array

    u = np.concatenate([[0.0], random_path(path, bw.u_y), [0.0]])  # a closed path from and back to 0
    z = bw.response(u, 0.0)
    du = np.diff(u)
    kh = (1.0 - bw.a) * bw.k
    d = dissipated_n1_array(z[:-1].copy(), du, bw.A, bw.beta, bw.gamma, bw.u_y, kh)
    ref = np.array([dissipated_increment(bw, z[i], du[i])[2] for i in range(du.size)])
    np.testing.assert_array_equal(d, ref)
    W = sum(dissipated_increment(bw, z[i], du[i])[1] for i in range(du.size))
    dV = kh * (z[-1] ** 2 - z[0] ** 2) / (2.0 * bw.A)
    scale = kh * bw.z_max ** 2 / bw.A * du.size
    assert abs(d.sum() - (W - dV)) <= 1e-13 * scale  # ~10 terms of magnitude <= scale/size: round-off

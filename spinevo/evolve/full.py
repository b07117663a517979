"""Full integrator: every rotation resolved by a compiled adaptive DOP853 (order 8).

The whole step loop (stages, error control, step-aligned output at the save times, quaternion
re-normalisation) runs in one numba function with one compiled signature, cached on disk. With the
solar torque (without self-shadowing) it also steps the facets' terminator kinks: see
:func:`_dop853_core` and :data:`KINK_SPLIT`; its stages evaluate the step's facet sum as one polynomial
in the Sun direction (:func:`spinevo.environment.srp.srp_branch_poly_nb`, built once per step). The
loop and the kernels it calls allocate nothing and are compiled with ``_nrt=False``: without numba's
reference counting, which costs atomic operations for every array argument of a non-inlined call
(numba passes such flags on to the callees it compiles for a caller). The cache
embeds the right-hand side (spinevo.evolve.kernels) and the solar torque it calls
(spinevo.environment) but is keyed on this file only: after editing those, clear
``spinevo/**/__pycache__/*.nbi`` (or touch this file).
"""

from __future__ import annotations

import time

import numba
import numpy as np

from spinevo.errors import check
from spinevo.evolve import tableau as _tab
from spinevo.dissipation.laws import law_power_nb
from spinevo.environment.solar import HEADER as _SOLAR_HEADER
from spinevo.environment.solar import solar_geometry_nb
from spinevo.environment.srp import N_POLY, srp_branch_poly_nb, srp_kink_delta_nb
from spinevo.evolve.kernels import (EXT_CONSTANT_INERTIAL, EXT_SOLAR, N_STATE, N_STATE_SOLAR, dcm_times_nb,
                                    NO_GEO, sink_torque_nb, spin_rhs_nb, spin_rhs_split_nb)
from spinevo.evolve.types import ExternalTorque, SolverSettings, Trajectory
from spinevo.rotations import quat_to_dcm

__all__ = ["integrate_full", "full_rhs"]

_A = np.ascontiguousarray(_tab.A)
_B = np.ascontiguousarray(_tab.B)
_C = np.ascontiguousarray(_tab.C)
_E3 = np.ascontiguousarray(_tab.E3)
_E5 = np.ascontiguousarray(_tab.E5)

STATUS = {0: "ok", 1: "max_steps", 2: "error"}

#: the leading states the right-hand side reads (omega_BN_B, q_BN): the stages are formed for these only
N_DYN = 7


@numba.njit(cache=True, _nrt=False)
def _project_invariants(y, H_N_exact, I_B):
    """Restore |H_B| = |H_N| at fixed T (omega) and the direction of H_N (tilting q).

    The magnitude correction is the minimum-norm delta_omega = x I H_B + y H_B with
    2 (I H_B).delta = |H_N|^2 - |H_B|^2 and H_B.delta = 0 (T unchanged to first order; the
    energy ledger is left to the integrator). Near principal-axis spin, where |H| and T are not
    independent, omega is scaled instead. Returns the relative size of the correction.
    """
    I0, I1, I2 = I_B[0], I_B[1], I_B[2]
    b0 = I0 * y[0]
    b1 = I1 * y[1]
    b2 = I2 * y[2]
    a0 = I0 * b0
    a1 = I1 * b1
    a2 = I2 * b2
    HB2 = b0 * b0 + b1 * b1 + b2 * b2
    HN2 = H_N_exact[0] ** 2 + H_N_exact[1] ** 2 + H_N_exact[2] ** 2
    if HB2 <= 0.0 or HN2 <= 0.0:
        return 0.0
    aa = a0 * a0 + a1 * a1 + a2 * a2
    ab = a0 * b0 + a1 * b1 + a2 * b2
    det = aa * HB2 - ab * ab
    rel = 0.5 * abs(HN2 / HB2 - 1.0)
    if det > 1e-8 * aa * HB2:
        r = 0.5 * (HN2 - HB2)
        x = r * HB2 / det
        yy = -r * ab / det
        y[0] += x * a0 + yy * b0
        y[1] += x * a1 + yy * b1
        y[2] += x * a2 + yy * b2
    else:
        s = np.sqrt(HN2 / HB2)
        y[0] *= s
        y[1] *= s
        y[2] *= s
    h0 = I0 * y[0]
    h1 = I1 * y[1]
    h2 = I2 * y[2]
    HB = np.sqrt(h0 * h0 + h1 * h1 + h2 * h2)
    HN = np.sqrt(HN2)
    u0, u1, u2 = h0 / HB, h1 / HB, h2 / HB
    c0, c1, c2 = dcm_times_nb(y[3], y[4], y[5], y[6], H_N_exact)
    c0 /= HN
    c1 /= HN
    c2 /= HN
    # body-frame tilt increment dtheta = H_B^ x (dcm_BN H_N^): q += 1/2 B(q) dtheta
    a0 = u1 * c2 - u2 * c1
    a1 = u2 * c0 - u0 * c2
    a2 = u0 * c1 - u1 * c0
    b0, b1, b2, b3 = y[3], y[4], y[5], y[6]
    y[3] = b0 + 0.5 * (-b1 * a0 - b2 * a1 - b3 * a2)
    y[4] = b1 + 0.5 * (b0 * a0 - b3 * a1 + b2 * a2)
    y[5] = b2 + 0.5 * (b3 * a0 + b0 * a1 - b1 * a2)
    y[6] = b3 + 0.5 * (-b2 * a0 + b1 * a1 + b0 * a2)
    qn = np.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5] + y[6] * y[6])
    for i in range(3, 7):
        y[i] /= qn
    return max(rel, np.sqrt(a0 * a0 + a1 * a1 + a2 * a2))


# --- the facet torque's terminator kinks (solar torque without self-shadowing) -----------------------
#
# A facet's torque is tau_k = Phi_k^-(s_B) + [mu_k > 0] Delta_k(s_B) (spinevo.environment.srp.srp_torque_split_nb):
# both branches are polynomials in the Sun direction s_B, the kink is the step function of mu_k = n_k . s_B.
# A step across which a facet may cross its terminator integrates that facet's smooth branch Phi^- in the
# DOP853 stages and adds the integral of [mu > 0] Delta along the step as an impulse, located at the
# crossing and integrated by Gauss-Legendre on the lit part (see _dop853_spin).

@numba.njit(cache=True, inline="always")
def _sun_B(q0, q1, q2, q3, s0, s1, s2):
    """dcm_BN(q) s for a unit quaternion q (Schaub & Junkins eq. 3.98)."""
    return dcm_times_nb(q0, q1, q2, q3, (s0, s1, s2))


@numba.njit(cache=True, inline="always")
def _kink_margin(wh):
    """Margin added to the second-order prediction of mu over a step of body-rate angle wh = |omega| h [rad]:
    a constant 1e-12 (round-off), whatever wh. The prediction's own third-order error, ~wh^3, is not
    covered: a facet whose crossing it misses is caught by the end-of-step check, which redoes the step
    with that facet masked (``wh`` stays an argument so that a wh-dependent margin can replace this)."""
    return 0.0 * wh + 1e-12


@numba.njit(cache=True, _nrt=False)
def _kink_predict(fac, y, I_B, s0, s1, s2, h, mask):
    """Mask the facets whose mu = n . s_B may reach 0 within the next step of length h; returns their count.

    mu(t) is predicted to second order from s_B' = s_B x omega and s_B'' = s_B' x omega + s_B x omega'
    (torque-free omega'), widened by :func:`_kink_margin`.
    """
    w0, w1, w2 = y[0], y[1], y[2]
    I0, I1, I2 = I_B[0], I_B[1], I_B[2]
    v0 = (I1 - I2) * w1 * w2 / I0
    v1 = (I2 - I0) * w2 * w0 / I1
    v2 = (I0 - I1) * w0 * w1 / I2
    u0, u1, u2 = _sun_B(y[3], y[4], y[5], y[6], s0, s1, s2)
    d0, d1, d2 = u1 * w2 - u2 * w1, u2 * w0 - u0 * w2, u0 * w1 - u1 * w0
    e0 = d1 * w2 - d2 * w1 + u1 * v2 - u2 * v1
    e1 = d2 * w0 - d0 * w2 + u2 * v0 - u0 * v2
    e2 = d0 * w1 - d1 * w0 + u0 * v1 - u1 * v0
    marg = _kink_margin(np.sqrt(w0 * w0 + w1 * w1 + w2 * w2) * h)
    count = 0
    for k in range(fac.shape[0]):
        n0, n1, n2 = fac[k, 0], fac[k, 1], fac[k, 2]
        m0 = n0 * u0 + n1 * u1 + n2 * u2
        m1 = n0 * d0 + n1 * d1 + n2 * d2
        m2 = n0 * e0 + n1 * e1 + n2 * e2
        pe = m0 + h * (m1 + 0.5 * h * m2)
        lo = min(m0, pe)
        hi = max(m0, pe)
        if m2 != 0.0:
            tv = -m1 / m2
            if 0.0 < tv < h:
                pv = m0 + tv * (m1 + 0.5 * tv * m2)
                lo = min(lo, pv)
                hi = max(hi, pv)
        if lo <= marg and hi >= -marg:
            mask[k] = 1.0
            count += 1
        else:
            mask[k] = 0.0
    return count


@numba.njit(cache=True, inline="always")
def _herm_q(x, h, qa, qb, Q):
    """Quintic Hermite interpolant of the attitude on the step at x in [0, 1], normalised.

    ``Q`` (4, 4): the rates and second derivatives of q at the start (rows 0, 1) and end (rows 2, 3);
    interpolation error ~(|omega| h)^6 / 46080 rad.
    """
    x2 = x * x
    x3 = x2 * x
    x4 = x3 * x
    x5 = x4 * x
    a = 1.0 - 10.0 * x3 + 15.0 * x4 - 6.0 * x5
    b = (x - 6.0 * x3 + 8.0 * x4 - 3.0 * x5) * h
    e = 0.5 * (x2 - 3.0 * x3 + 3.0 * x4 - x5) * h * h
    c = 10.0 * x3 - 15.0 * x4 + 6.0 * x5
    d = (-4.0 * x3 + 7.0 * x4 - 3.0 * x5) * h
    f = 0.5 * (x3 - 2.0 * x4 + x5) * h * h
    r0 = a * qa[0] + b * Q[0, 0] + e * Q[1, 0] + c * qb[0] + d * Q[2, 0] + f * Q[3, 0]
    r1 = a * qa[1] + b * Q[0, 1] + e * Q[1, 1] + c * qb[1] + d * Q[2, 1] + f * Q[3, 1]
    r2 = a * qa[2] + b * Q[0, 2] + e * Q[1, 2] + c * qb[2] + d * Q[2, 2] + f * Q[3, 2]
    r3 = a * qa[3] + b * Q[0, 3] + e * Q[1, 3] + c * qb[3] + d * Q[2, 3] + f * Q[3, 3]
    qn = np.sqrt(r0 * r0 + r1 * r1 + r2 * r2 + r3 * r3)
    return r0 / qn, r1 / qn, r2 / qn, r3 / qn


@numba.njit(cache=True, _nrt=False)
def _kink_sun(x, t, h, qa, qb, Q, g, p):
    """Attitude, body-frame Sun direction and pressure (with Earth's shadow) at t + x h on the step.

    ``g`` = (s_N, P, nu) at both ends (10,). Outside Earth's shadow at both ends the Sun direction
    and the pressure are interpolated linearly (their second derivatives over a step are ~1e-11 of
    them: the orbit's parallax); a step that touches the shadow evaluates the geometry at x.
    """
    b0, b1, b2, b3 = _herm_q(x, h, qa, qb, Q)
    if g[4] == 1.0 and g[9] == 1.0:
        s0 = (1.0 - x) * g[0] + x * g[5]
        s1 = (1.0 - x) * g[1] + x * g[6]
        s2 = (1.0 - x) * g[2] + x * g[7]
        sn = np.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
        s0, s1, s2 = s0 / sn, s1 / sn, s2 / sn
        P = (1.0 - x) * g[3] + x * g[8]
    else:
        s0, s1, s2, P, nu = solar_geometry_nb(t + x * h, p)
        P *= nu
    u0, u1, u2 = _sun_B(b0, b1, b2, b3, s0, s1, s2)
    return b0, b1, b2, b3, u0, u1, u2, P


@numba.njit(cache=True, inline="always")
def _qmul_w(b, w0, w1, w2, Q, row, f, add=False):
    """Q[row] (+)= f B(b) w = f b (x) (0, w) (Schaub & Junkins eq. 3.104)."""
    r0 = f * (-b[1] * w0 - b[2] * w1 - b[3] * w2)
    r1 = f * (b[0] * w0 - b[3] * w1 + b[2] * w2)
    r2 = f * (b[3] * w0 + b[0] * w1 - b[1] * w2)
    r3 = f * (-b[2] * w0 + b[1] * w1 + b[0] * w2)
    if add:
        Q[row, 0] += r0
        Q[row, 1] += r1
        Q[row, 2] += r2
        Q[row, 3] += r3
    else:
        Q[row, 0] = r0
        Q[row, 1] = r1
        Q[row, 2] = r2
        Q[row, 3] = r3


#: Legendre moments of the masked facets' lit-part torque carried into the step (:func:`_kink_response`)
N_LEG = 5

#: shared nodes of the masked facets' quadrature: N_NODES Gauss-Legendre nodes u_j on [-1, 1] (x = (u + 1)/2 on
#: the step) and the monomial coefficients of their Lagrange basis, L_j(u) = sum_m _LAG[m, j] u^m. A smooth
#: function of x sampled there is interpolated by a polynomial of degree N_NODES - 1: for the facet terms,
#: functions of the attitude varying on the scale |omega| h, the relative interpolation error is
#: ~2 (|omega| h / 4)^6 / 6! (1e-8 at |omega| h = 0.5 rad) of a lit-part impulse that is itself <~1e-6 |H|
#: per step (the bench's tumbler): ~1e-14 |H| per step.
N_NODES = 6
_NU, _NW = np.polynomial.legendre.leggauss(N_NODES)
#: work-array size of :func:`_kink_impulse`
_WK = 16 + 8 * N_NODES + 3 * N_NODES + 5 * N_NODES + 4
_LAG = np.ascontiguousarray(np.linalg.inv(np.vander(_NU, N_NODES, increasing=True)))


@numba.njit(cache=True, inline="always")
def _poly_u(a, u):
    r = 0.0
    for m in range(a.shape[0] - 1, -1, -1):
        r = r * u + a[m]
    return r


@numba.njit(cache=True, _nrt=False)
def _poly_root(a, ua, ub, pa, pb):
    """The u in [ua, ub] where the polynomial ``a`` (monomial coefficients) changes sign, given its signs
    pa, pb at the ends: Newton from the secant point, kept in the bracket (bisection when it leaves it), to
    |du| < 1e-10 (the impulse's error from a root error du is O(du^2) of it, the integrand vanishing there)."""
    ur = (ua * pb - ub * pa) / (pb - pa)
    nm = a.shape[0]
    for _ in range(40):
        f = 0.0
        df = 0.0
        for m in range(nm - 1, -1, -1):
            df = df * ur + f
            f = f * ur + a[m]
        if f == 0.0:
            break
        if (f > 0.0) == (pb > 0.0):
            ub = ur
        else:
            ua = ur
        un = ur - f / df if df != 0.0 else 0.5 * (ua + ub)
        if not (ua < un < ub):
            un = 0.5 * (ua + ub)
        if abs(un - ur) < 1e-10:
            ur = un
            break
        ur = un
    return ur


@numba.njit(cache=True, _nrt=False)
def _kink_impulse(fac, mask, ya, yb, qda, wda, I_B, t, h, g, p, out, wk):
    """The masked facets' lit-part torque g(t) = sum_k [mu_k > 0] Delta_k(s_B(t)) P(t) [N m, body frame] on
    the step, as the coefficients (``out``, (:data:`N_LEG`, 3)) of the Legendre series in u = 2 (t - t0)/h - 1
    with its first N_LEG moments: G(u) = sum_m out[m] P_m(u), out[m] = (2m + 1)/2 int g P_m du.

    The attitude on the step is the quintic Hermite interpolant of the end states and their first two
    derivatives (:func:`_herm_q`; q' from the stages at the start ``qda``, omega' from ``wda`` and, at the end,
    torque-free), evaluated on the N_NODES shared nodes :data:`_NU`. Per masked facet, mu_k and the smooth
    branch Delta_k are interpolated through the nodes; the lit parts are where mu_k is positive (sign
    changes bracketed on the nodes and the step's exact ends, located on mu_k's interpolant by
    :func:`_poly_root`), and Delta_k's interpolant is integrated over them exactly (times P_m, interpolated
    with it; a facet lit at every node and both ends by the Gauss-Legendre rule). ``wk``: a work array of
    :data:`_WK` entries.
    """
    nn = _NU.shape[0]
    qa = ya[3:7]
    qb = yb[3:7]
    w0, w1, w2 = yb[0], yb[1], yb[2]
    I0, I1, I2 = I_B[0], I_B[1], I_B[2]
    # torque-free omega' at the end
    wdb0 = (I1 - I2) * w1 * w2 / I0
    wdb1 = (I2 - I0) * w2 * w0 / I1
    wdb2 = (I0 - I1) * w0 * w1 / I2
    # q' = 1/2 q (x) (0, omega), q'' = 1/2 (q' (x) (0, omega) + q (x) (0, omega')); the start's q' from the stages
    Q = wk[0:16].reshape((4, 4))
    nd = wk[16:16 + 8 * nn].reshape((nn, 8))
    o = 16 + 8 * nn
    acc = wk[o:o + 3 * nn].reshape((nn, 3))
    o += 3 * nn
    mu = wk[o:o + nn]
    a = wk[o + nn:o + 2 * nn]
    pw = wk[o + 2 * nn:o + 3 * nn]
    ub_ = wk[o + 3 * nn:o + 4 * nn + 2]
    pb_ = wk[o + 4 * nn + 2:o + 5 * nn + 4]
    for i in range(4):
        Q[0, i] = qda[i]
    _qmul_w(qa, wda[0], wda[1], wda[2], Q, 1, 0.5)
    _qmul_w(Q[0], ya[0], ya[1], ya[2], Q, 1, 0.5, True)
    _qmul_w(qb, w0, w1, w2, Q, 2, 0.5)
    _qmul_w(qb, wdb0, wdb1, wdb2, Q, 3, 0.5)
    _qmul_w(Q[2], w0, w1, w2, Q, 3, 0.5, True)
    # the nodes: attitude, body-frame Sun, pressure, omega; and the Sun at the step's ends
    for j in range(nn):
        x = 0.5 * (_NU[j] + 1.0)
        b0, b1, b2, b3, u0, u1, u2, P = _kink_sun(x, t, h, qa, qb, Q, g, p)
        nd[j, 0], nd[j, 1], nd[j, 2], nd[j, 3] = b0, b1, b2, b3
        nd[j, 4], nd[j, 5], nd[j, 6], nd[j, 7] = u0, u1, u2, P
    sa0, sa1, sa2 = _sun_B(qa[0], qa[1], qa[2], qa[3], g[0], g[1], g[2])
    sb0, sb1, sb2 = _sun_B(qb[0], qb[1], qb[2], qb[3], g[5], g[6], g[7])
    # acc: sum over facets of w_kj Delta_k,B(x_j)
    for j in range(nn):
        acc[j, 0] = 0.0
        acc[j, 1] = 0.0
        acc[j, 2] = 0.0
    for k in range(fac.shape[0]):
        if mask[k] == 0.0:
            continue
        n0, n1, n2 = fac[k, 0], fac[k, 1], fac[k, 2]
        n_pos = 0
        for j in range(nn):
            mu[j] = n0 * nd[j, 4] + n1 * nd[j, 5] + n2 * nd[j, 6]
            if mu[j] > 0.0:
                n_pos += 1
        # the step's ends, exact
        ma = n0 * sa0 + n1 * sa1 + n2 * sa2
        mb = n0 * sb0 + n1 * sb1 + n2 * sb2
        n_pos += (ma > 0.0) + (mb > 0.0)
        if n_pos == 0:
            continue
        if n_pos == nn + 2:
            # lit on the whole step: the interpolant's integral is the Gauss-Legendre rule
            for j in range(nn):
                d0, d1, d2 = srp_kink_delta_nb(fac, k, nd[j, 4], nd[j, 5], nd[j, 6])
                wj = 0.5 * _NW[j] * nd[j, 7]
                acc[j, 0] += wj * d0
                acc[j, 1] += wj * d1
                acc[j, 2] += wj * d2
            continue
        for m in range(nn):
            r = 0.0
            for j in range(nn):
                r += _LAG[m, j] * mu[j]
            a[m] = r
        # brackets on u = -1, the nodes, u = 1
        ub_[0] = -1.0
        pb_[0] = ma
        for j in range(nn):
            ub_[j + 1] = _NU[j]
            pb_[j + 1] = mu[j]
        ub_[nn + 1] = 1.0
        pb_[nn + 1] = mb
        for m in range(nn):
            pw[m] = 0.0
        any_lit = False
        u_from = -1.0 if pb_[0] > 0.0 else 2.0
        for j in range(1, nn + 2):
            u_to = 2.0
            if (pb_[j - 1] > 0.0) != (pb_[j] > 0.0):
                ur = _poly_root(a, ub_[j - 1], ub_[j], pb_[j - 1], pb_[j])
                if pb_[j] > 0.0:
                    u_from = ur
                else:
                    u_to = ur
            if j == nn + 1 and u_from <= 1.0 and u_to > 1.0:
                u_to = 1.0
            if u_to <= 1.0 and u_from <= 1.0:
                # int_{u_from}^{u_to} u^m du / 2 (dx = du / 2)
                pf = u_from
                pt = u_to
                for m in range(nn):
                    pw[m] += 0.5 * (pt - pf) / (m + 1)
                    pf *= u_from
                    pt *= u_to
                any_lit = True
                u_from = 2.0
        if not any_lit:
            continue
        for j in range(nn):
            wj = 0.0
            for m in range(nn):
                wj += _LAG[m, j] * pw[m]
            s0, s1, s2 = nd[j, 4], nd[j, 5], nd[j, 6]
            d0, d1, d2 = srp_kink_delta_nb(fac, k, s0, s1, s2)
            wj *= nd[j, 7]
            acc[j, 0] += wj * d0
            acc[j, 1] += wj * d1
            acc[j, 2] += wj * d2
    for m in range(N_LEG):
        out[m, 0] = 0.0
        out[m, 1] = 0.0
        out[m, 2] = 0.0
    for j in range(nn):
        u = _NU[j]
        pm1 = 1.0
        pm = u
        for m in range(N_LEG):
            pl, pm1, pm = _legendre_next(m, u, pm1, pm)
            f = (2 * m + 1) * pl
            out[m, 0] += f * acc[j, 0]
            out[m, 1] += f * acc[j, 1]
            out[m, 2] += f * acc[j, 2]


@numba.njit(cache=True, inline="always")
def _legendre_next(m, u, pm1, pm):
    """(P_m(u), P_{m-1}(u), P_m(u)) for m = 0, 1, 2, ... in turn, from (P_{m-2}, P_{m-1}) = (pm1, pm)
    (start with pm1 = 1, pm = u); Bonnet: m P_m = (2m - 1) u P_{m-1} - (m - 1) P_{m-2}."""
    if m == 0:
        return 1.0, pm1, pm
    if m == 1:
        return u, pm1, pm
    pl = ((2 * m - 1) * u * pm - (m - 1) * pm1) / m
    return pl, pm, pl


@numba.njit(cache=True, inline="always")
def _jww(w0, w1, w2, I0, I1, I2, v0, v1, v2):
    """J_ww v = I^-1 ((I v) x omega + (I omega) x v): the torque-free Euler equations' Jacobian times v."""
    a0, a1, a2 = I0 * v0, I1 * v1, I2 * v2
    h0, h1, h2 = I0 * w0, I1 * w1, I2 * w2
    return (((a1 * w2 - a2 * w1) + (h1 * v2 - h2 * v1)) / I0, ((a2 * w0 - a0 * w2) + (h2 * v0 - h0 * v2)) / I1,
            ((a0 * w1 - a1 * w0) + (h0 * v1 - h1 * v0)) / I2)


@numba.njit(cache=True, inline="always")
def _sink_rate(w0, w1, w2, I0, I1, I2, t0, t1, t2):
    """delta = (tau_d x H)/|H|^2, the sink's rate in the kinematics (as spinevo.evolve.kernels.spin_rhs_nb)."""
    h0, h1, h2 = I0 * w0, I1 * w1, I2 * w2
    H2 = h0 * h0 + h1 * h1 + h2 * h2
    if H2 <= 0.0:
        return 0.0, 0.0, 0.0
    return (t1 * h2 - t2 * h1) / H2, (t2 * h0 - t0 * h2) / H2, (t0 * h1 - t1 * h0) / H2


@numba.njit(cache=True, _nrt=False)
def _kink_response(y, Ys, K, h, A, B, C, I_B, gam, dK, dY, d):
    """Add the step's response to the masked facets' torque, as its Legendre polynomial G (``gam``,
    :func:`_kink_impulse`), to the accepted state ``y``: the same DOP853 step applied to the difference
    between the state moved by G and the stages ``Ys`` (12, n) with their derivatives ``K``,

        d(delta omega)/dt = f(omega + delta omega) - f(omega) + I^-1 G(t)     (f the torque-free Euler equations)
        d(delta q)/dt = 1/2 B(q + delta q) a' - 1/2 B(q) a          (a, a' = omega + the sink's rate, each its own)
        d(impulse)/dt = dcm_NB(q + delta q)(tau_B + G) - dcm_NB(q) tau_B        (tau_B the stage's torque, from K)

    plus the sink's torque difference at the stage's P_d. The differences are exact (f and the kinematics
    are quadratic; the sink at fixed P_d keeps H_N for both states), with P_d and the smooth torque held at
    the stage's values (their change with delta y, O(torque^2), is left out, alike in omega and in the
    impulse: the H_N of the moved state and the impulse take the same increment). G has the
    first N_LEG moments of the lit-part torque g over the step, so the free flow's response to g - G is
    O((|omega| h)^N_LEG) of the impulse; a polynomial G is stepped at the method's order. ``d`` (7,): work.
    """
    I0, I1, I2 = I_B[0], I_B[1], I_B[2]
    n = y.shape[0]
    for i in range(n):
        dY[i] = 0.0
    for st in range(12):
        # delta Y at this stage (omega and q: the impulse feeds nothing back)
        for i in range(7):
            d[i] = 0.0
        for j in range(st):
            ha = h * A[st, j]
            if ha != 0.0:
                for i in range(7):
                    d[i] += ha * dK[j, i]
        u = 2.0 * C[st] - 1.0
        g0 = 0.0
        g1 = 0.0
        g2 = 0.0
        pm1 = 1.0
        pm = u
        for m in range(gam.shape[0]):
            pl, pm1, pm = _legendre_next(m, u, pm1, pm)
            g0 += gam[m, 0] * pl
            g1 += gam[m, 1] * pl
            g2 += gam[m, 2] * pl
        w0, w1, w2 = Ys[st, 0], Ys[st, 1], Ys[st, 2]
        b0, b1, b2, b3 = Ys[st, 3], Ys[st, 4], Ys[st, 5], Ys[st, 6]
        v0, v1, v2 = d[0], d[1], d[2]
        e0, e1, e2, e3 = d[3], d[4], d[5], d[6]
        j0, j1, j2 = _jww(w0 + 0.5 * v0, w1 + 0.5 * v1, w2 + 0.5 * v2, I0, I1, I2, v0, v1, v2)
        # the sink at the stage's power P_d (K[7]) for omega and for omega + delta omega: its torque and its
        # rate in the kinematics keep H_N fixed for either (spinevo.evolve.kernels)
        Pd = K[st, 7]
        sa0, sa1, sa2 = sink_torque_nb(w0, w1, w2, I0, I1, I2, Pd)
        sb0, sb1, sb2 = sink_torque_nb(w0 + v0, w1 + v1, w2 + v2, I0, I1, I2, Pd)
        da0, da1, da2 = _sink_rate(w0, w1, w2, I0, I1, I2, sa0, sa1, sa2)
        db0, db1, db2 = _sink_rate(w0 + v0, w1 + v1, w2 + v2, I0, I1, I2, sb0, sb1, sb2)
        dK[st, 0] = j0 + (g0 + sb0 - sa0) / I0
        dK[st, 1] = j1 + (g1 + sb1 - sa1) / I1
        dK[st, 2] = j2 + (g2 + sb2 - sa2) / I2
        # 1/2 B(q + dq) a' - 1/2 B(q) a = 1/2 B(dq) a' + 1/2 B(q)(a' - a), a = omega + the sink's rate
        x0, x1, x2 = v0 + db0 - da0, v1 + db1 - da1, v2 + db2 - da2
        a0, a1, a2 = w0 + da0 + x0, w1 + da1 + x1, w2 + da2 + x2
        dK[st, 3] = 0.5 * (-e1 * a0 - e2 * a1 - e3 * a2) + 0.5 * (-b1 * x0 - b2 * x1 - b3 * x2)
        dK[st, 4] = 0.5 * (e0 * a0 - e3 * a1 + e2 * a2) + 0.5 * (b0 * x0 - b3 * x1 + b2 * x2)
        dK[st, 5] = 0.5 * (e3 * a0 + e0 * a1 - e1 * a2) + 0.5 * (b3 * x0 + b0 * x1 - b1 * x2)
        dK[st, 6] = 0.5 * (-e2 * a0 + e1 * a1 + e0 * a2) + 0.5 * (-b2 * x0 + b1 * x1 + b0 * x2)
        hb = h * B[st]
        if hb != 0.0:
            for i in range(7):
                dY[i] += hb * dK[st, i]
            # impulse rate: dcm_NB(q + dq)(tau_B + G)/|q + dq|^2 - K[8:11], tau_B = dcm_BN(q) K[8:11] / |q|^2
            qq = b0 * b0 + b1 * b1 + b2 * b2 + b3 * b3
            t0, t1, t2 = dcm_times_nb(b0, b1, b2, b3, (K[st, 8], K[st, 9], K[st, 10]))
            c0, c1, c2, c3 = b0 + e0, b1 + e1, b2 + e2, b3 + e3
            cc = c0 * c0 + c1 * c1 + c2 * c2 + c3 * c3
            r0, r1, r2 = dcm_times_nb(c0, -c1, -c2, -c3, (t0 / qq + g0, t1 / qq + g1, t2 / qq + g2))
            dY[8] += hb * (r0 / cc - K[st, 8])
            dY[9] += hb * (r1 / cc - K[st, 9])
            dY[10] += hb * (r2 / cc - K[st, 10])
    for i in range(7):
        y[i] += dY[i]
    for i in range(8, 11):
        y[i] += dY[i]


@numba.njit(cache=True)
def _work_size(n, n_fac):
    """Entries of :func:`_dop853_core`'s work array for a state of n entries and n_fac kink facets."""
    return 30 * n + 3 + n_fac + N_POLY + 10 + 5 + _WK + 3 * N_LEG + 12 * N_DYN + N_DYN


@numba.njit(cache=True)
def _dop853_spin(y, t_save, I_B, kind, params, H_grid, Id_grid, P_table, ext_kind, ext_params,
                 rtol, atol_vec, max_step, max_steps, fixed, project, H_N0, A, B, C, E3, E5,
                 Y, P_out, istate, fstate, slice_steps, kink, h_geo):
    """:func:`_dop853_core` with its work array (allocated here, once per call: the core allocates nothing and
    is compiled without numba's reference counting, which would cost atomic operations on every array view
    of its stages)."""
    n_fac = int(ext_params[0]) if kink else 0
    work = np.zeros(_work_size(y.shape[0], n_fac))
    _dop853_core(y, t_save, I_B, kind, params, H_grid, Id_grid, P_table, ext_kind, ext_params, rtol, atol_vec,
                 max_step, max_steps, fixed, project, H_N0, A, B, C, E3, E5, Y, P_out, istate, fstate, slice_steps,
                 kink, h_geo, work)


@numba.njit(cache=True, _nrt=False)
def _dop853_core(y, t_save, I_B, kind, params, H_grid, Id_grid, P_table, ext_kind, ext_params,
                 rtol, atol_vec, max_step, max_steps, fixed, project, H_N0, A, B, C, E3, E5,
                 Y, P_out, istate, fstate, slice_steps, kink, h_geo, work):
    """Advance the integration by at most ``slice_steps`` accepted steps (resumable).

    The whole integrator state lives in the caller's arrays, so calling again continues exactly
    where the last call stopped (bit for bit the same as one uninterrupted call): ``y`` (n,)
    current state, ``Y`` (ns, n) and ``P_out`` (ns,) the saved rows, ``istate`` = [isave,
    n_steps, n_rej, status, rejected_last], ``fstate`` = [t, h, turns, max_corr]. The stage
    derivative K[0] at (t, y) is recomputed on entry (a pure function of the state). A fresh
    integration starts with isave = 0, t = t_save[0] and h the initial step.

    ``kink`` (the solar torque without self-shadowing): before each step the facets that may cross
    their terminator within it are masked (:func:`_kink_predict`); the stages see their smooth
    branch only, and every other facet on its side at the step's start, as one polynomial in the Sun
    direction built once per step (:func:`spinevo.environment.srp.srp_branch_poly_nb`,
    :func:`spinevo.evolve.kernels.spin_rhs_split_nb`), so the step's error estimate and order are those
    of a smooth right-hand side; a step after which an unmasked facet's mu has changed sign is redone with
    it masked (counted as rejected). An accepted step then adds the
    masked facets' lit part: located and integrated along the step (:func:`_kink_impulse`) into a
    polynomial in time with its first moments, whose effect the same step carries through the
    variational equations (:func:`_kink_response`) into omega, q and the impulse (8:11).
    """
    n = y.shape[0]
    ns = t_save.shape[0]
    # the work arrays, zeroed by the caller (:func:`_work_size`)
    K = work[0:12 * n].reshape((12, n))
    Ys = work[12 * n:24 * n].reshape((12, n))
    ytmp = work[24 * n:25 * n]
    for i in range(n):
        ytmp[i] = y[i]   # entries N_DYN: (E_diss, impulse) are never read by the right-hand side
    ynew = work[25 * n:26 * n]
    err5 = work[26 * n:27 * n]
    err3 = work[27 * n:28 * n]
    y0 = work[28 * n:29 * n]
    dYk = work[29 * n:30 * n]
    o = 30 * n
    H_N_exact = work[o:o + 3]
    for i in range(3):
        H_N_exact[i] = H_N0[i]
    o += 3
    isave = istate[0]
    n_steps = istate[1]
    n_rej = istate[2]
    status = istate[3]
    rejected_last = istate[4] != 0
    t = fstate[0]
    h = fstate[1]
    turns = fstate[2]
    max_corr = fstate[3]
    P = spin_rhs_nb(t, y, I_B, kind, params, H_grid, Id_grid, P_table, ext_kind, ext_params, K[0])
    n_fac = int(ext_params[0]) if kink else 0
    kfac = ext_params[_SOLAR_HEADER:_SOLAR_HEADER + n_fac * int(ext_params[10]) if kink else 0].reshape(
        (n_fac, int(ext_params[10]) if kink else 1))
    mask = work[o:o + n_fac]
    o += n_fac
    cf = work[o:o + (N_POLY if kink else 0)]
    o += N_POLY
    g = work[o:o + 10]
    geo = work[o + 10:o + 15]
    o += 15
    wk = work[o:o + _WK]
    o += _WK
    gam = work[o:o + 3 * N_LEG].reshape((N_LEG, 3))
    o += 3 * N_LEG
    dK = work[o:o + 12 * N_DYN].reshape((12, N_DYN))
    dst = work[o + 12 * N_DYN:o + 13 * N_DYN]
    fresh = True
    if kink:
        g[0], g[1], g[2], g[3], g[4] = solar_geometry_nb(t, ext_params)
    if isave == 0:
        for i in range(n):
            Y[0, i] = y[i]
        P_out[0] = P
        isave = 1
    stop_at = n_steps + slice_steps
    while isave < ns and status == 0:
        if n_steps >= max_steps:
            status = 1
            break
        if n_steps >= stop_at:
            break
        t_target = t_save[isave]
        remaining = t_target - t
        h_use = min(h, max_step)
        landing = False
        if h_use >= remaining * (1.0 - 1e-12):
            h_use = remaining
            landing = True
        if kink and fresh:
            # a new step: mask the facets that may cross their terminator in it (a shorter retry keeps the mask)
            _kink_predict(kfac, y, I_B, g[0], g[1], g[2], h_use, mask)
            # the step's facet sum as one polynomial in s_B: each unmasked facet on its side at the start
            u0, u1, u2 = _sun_B(y[3], y[4], y[5], y[6], g[0], g[1], g[2])
            srp_branch_poly_nb(kfac, u0, u1, u2, mask, cf)
            spin_rhs_split_nb(t, y, I_B, kind, params, H_grid, Id_grid, P_table, ext_kind, ext_params, K[0], cf,
                              NO_GEO)
            fresh = False
        interp = False
        if kink:
            t_end = t_target if landing else t + h_use
            g[5], g[6], g[7], g[8], g[9] = solar_geometry_nb(t_end, ext_params)
            # the Sun's direction and pressure linear over a short enough step lit at both ends (see integrate_full)
            interp = g[4] == 1.0 and g[9] == 1.0 and h_use <= h_geo
        if kink:
            for i in range(n):
                Ys[0, i] = y[i]
        for s in range(1, 12):
            # the stages need omega and q only (the right-hand side reads nothing else)
            for i in range(N_DYN):
                ytmp[i] = y[i]
            for j in range(s):
                ha = h_use * A[s, j]
                if ha != 0.0:
                    for i in range(N_DYN):
                        ytmp[i] += ha * K[j, i]
            if kink:
                for i in range(N_DYN):
                    Ys[s, i] = ytmp[i]
                if interp:
                    x = C[s]
                    s0 = (1.0 - x) * g[0] + x * g[5]
                    s1 = (1.0 - x) * g[1] + x * g[6]
                    s2 = (1.0 - x) * g[2] + x * g[7]
                    sn = np.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
                    geo[0], geo[1], geo[2] = s0 / sn, s1 / sn, s2 / sn
                    geo[3] = (1.0 - x) * g[3] + x * g[8]
                    geo[4] = 1.0
                else:
                    geo[4] = 0.0
            spin_rhs_split_nb(t + C[s] * h_use, ytmp, I_B, kind, params, H_grid, Id_grid, P_table,
                              ext_kind, ext_params, K[s], cf, geo)
        n_ctrl = min(n, N_STATE)
        for i in range(n):
            ynew[i] = y[i]
            err5[i] = 0.0
            err3[i] = 0.0
        for j in range(12):
            hb = h_use * B[j]
            e5j = E5[j]
            e3j = E3[j]
            for i in range(n_ctrl):
                kji = K[j, i]
                ynew[i] += hb * kji
                err5[i] += e5j * kji
                err3[i] += e3j * kji
            for i in range(n_ctrl, n):
                ynew[i] += hb * K[j, i]
        errn = 0.0
        if not fixed:
            e5 = 0.0
            e3 = 0.0
            # error control on the spin state and E_diss only: the solar run's impulse states (8:11) are a
            # quadrature that feeds nothing back (held to an absolute tolerance they would set the steps)
            for i in range(n_ctrl):
                sc = atol_vec[i] + rtol * max(abs(y[i]), abs(ynew[i]))
                e5 += (err5[i] / sc) ** 2
                e3 += (err3[i] / sc) ** 2
            if e5 > 0.0:
                errn = abs(h_use) * e5 / np.sqrt(n_ctrl * (e5 + 0.01 * e3))
            if not np.isfinite(errn) or errn > 1.0:
                n_rej += 1
                fac = 0.2
                if np.isfinite(errn):
                    fac = max(0.2, 0.9 * errn ** (-0.125))
                h = h_use * fac
                rejected_last = True
                if h <= 1e-14 * max(abs(t), 1.0):
                    status = 2
                    break
                continue
        if kink:
            qn = np.sqrt(ynew[3] * ynew[3] + ynew[4] * ynew[4] + ynew[5] * ynew[5] + ynew[6] * ynew[6])
            ua0, ua1, ua2 = _sun_B(y[3], y[4], y[5], y[6], g[0], g[1], g[2])
            ub0, ub1, ub2 = _sun_B(ynew[3] / qn, ynew[4] / qn, ynew[5] / qn, ynew[6] / qn, g[5], g[6], g[7])
            missed = False
            for k in range(n_fac):
                if mask[k] == 0.0:
                    ma = kfac[k, 0] * ua0 + kfac[k, 1] * ua1 + kfac[k, 2] * ua2
                    mb = kfac[k, 0] * ub0 + kfac[k, 1] * ub1 + kfac[k, 2] * ub2
                    if (ma > 0.0) != (mb > 0.0):
                        mask[k] = 1.0
                        missed = True
            if missed:
                # an unmasked facet crossed its terminator: redo the step with it masked
                n_rej += 1
                srp_branch_poly_nb(kfac, ua0, ua1, ua2, mask, cf)
                spin_rhs_split_nb(t, y, I_B, kind, params, H_grid, Id_grid, P_table, ext_kind, ext_params, K[0],
                                  cf, NO_GEO)
                continue
        # accept
        if kink:
            for i in range(n):
                y0[i] = y[i]
        for i in range(n):
            y[i] = ynew[i]
        qn = np.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5] + y[6] * y[6])
        for i in range(3, 7):
            y[i] /= qn
        if kink:
            _kink_impulse(kfac, mask, y0, y, K[0, 3:7], K[0, 0:3], I_B, t, h_use, g, ext_params, gam, wk)
            _kink_response(y, Ys, K, h_use, A, B, C, I_B, gam, dK, dYk, dst)
            qn = np.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5] + y[6] * y[6])
            for i in range(3, 7):
                y[i] /= qn
            for i in range(5):
                g[i] = g[5 + i]
            fresh = True
        wn = np.sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2])
        turns += wn * h_use / (2.0 * np.pi)
        if landing:
            t = t_target
        else:
            t = t + h_use
        n_steps += 1
        if project:
            for i in range(3):
                H_N_exact[i] = H_N0[i]
                if ext_kind == EXT_CONSTANT_INERTIAL:
                    H_N_exact[i] += ext_params[i] * (t - t_save[0])
            corr = _project_invariants(y, H_N_exact, I_B)
            if corr > max_corr:
                max_corr = corr
        if kink:
            # K[0] of the next step follows its mask; P_d depends on omega only
            P = law_power_nb(kind, params, H_grid, Id_grid, P_table, y[0], y[1], y[2], I_B[0], I_B[1], I_B[2])
        else:
            P = spin_rhs_nb(t, y, I_B, kind, params, H_grid, Id_grid, P_table, ext_kind, ext_params, K[0])
        if not np.isfinite(P) or not np.isfinite(y[0] + y[1] + y[2]):
            status = 2
            break
        if landing:
            for i in range(n):
                Y[isave, i] = y[i]
            P_out[isave] = P
            isave += 1
        if not fixed:
            fac = 10.0
            if errn > 0.0:
                fac = min(10.0, max(0.2, 0.9 * errn ** (-0.125)))
            if rejected_last:
                fac = min(fac, 1.0)
            rejected_last = False
            h_new = h_use * fac
            if landing and h > h_use:
                # a step shortened to hit a save time must not shrink the next one
                h_new = max(h_new, h)
            h = h_new
    istate[0] = isave
    istate[1] = n_steps
    istate[2] = n_rej
    istate[3] = status
    istate[4] = 1 if rejected_last else 0
    fstate[0] = t
    fstate[1] = h
    fstate[2] = turns
    fstate[3] = max_corr


def full_rhs(t, y, I_B, law, external_torque=None) -> np.ndarray:
    """Evaluate the compiled right-hand side dy/dt (8,) once (for tests and diagnostics; (11,) for a
    solar torque with an 11-entry y, the last three the inertial torque)."""
    spec = law.numba_spec()
    ext_kind, ext_params = (external_torque or ExternalTorque.none()).as_arrays()
    dy = np.empty(N_STATE_SOLAR if ext_kind == EXT_SOLAR and len(y) == N_STATE_SOLAR else N_STATE)
    spin_rhs_nb(float(t), np.asarray(y, float), np.asarray(I_B, float), spec.kind, spec.params,
                spec.H_grid, spec.Id_grid, spec.P_table, ext_kind, ext_params, dy)
    return dy


def _geometry_step(model) -> float:
    """Longest step [s] over which the full integrator's stages take the Sun direction and pressure linear in
    time between the step's ends (when both are outside Earth's shadow; else they are evaluated per stage).

    Two bounds: the interpolation error h^2/8 |s_N''| stays below 1e-9 rad (twice that, relative, in
    P ~ 1/|d|^2; measured at the GOES-8 graveyard orbit's bound, 65 s: 7.5e-10 rad, 1.5e-9), with
    |s_N''| <= (GM / r_p^2) / (0.98 au) the satellite's largest acceleration seen from the Sun (the Sun's
    own apparent motion, ~4e-14 rad/s^2, is below it for any Earth orbit); and the step is at most half
    the shortest crossing of Earth's penumbra, ~(2 R_sun / au) r_p / v_p (a step lit at both ends then
    cannot hide a penumbra passage; a grazing chord shorter than that dims the Sun by < 1e-2). A 1e-9
    error of the torque over one step is ~1e-9 of an impulse that is itself ~1e-6 of |H|. Without an
    orbit: 400 s (the Sun's motion); with a fixed Sun: unbounded.
    """
    from spinevo.environment.orbit import GM_EARTH, R_SUN
    from spinevo.environment.srp import AU

    if getattr(model, "sun", None) is None:
        return np.inf
    orbit = getattr(model, "orbit", None)
    if orbit is None:
        return 400.0
    gm = float(getattr(orbit, "gm", GM_EARTH))
    rp = float(orbit.a) * (1.0 - float(orbit.e))
    vp = np.sqrt(gm * (1.0 + float(orbit.e)) / rp)
    h_curv = np.sqrt(8e-9 * 0.98 * AU * rp * rp / gm)
    h_pen = 0.5 * (2.0 * R_SUN / AU) * rp / vp
    return float(min(h_curv, h_pen, 400.0))


#: Step the solar torque's terminator kinks exactly (see :func:`_dop853_core`); False: the plain DOP853
#: stages across them (for comparisons: the kinks then set the error, see ExternalTorque.solar).
KINK_SPLIT = True

#: Accepted steps per call of the compiled loop; between calls the poll callback runs (progress,
#: Ctrl-C). ~0.05-0.3 s of work on this machine's cores, negligible overhead per call.
SLICE_STEPS = 100_000


def integrate_full(omega0_B, q0_BN, I_B, law, t_save, settings: SolverSettings,
                   external_torque: ExternalTorque | None = None, poll=None) -> Trajectory:
    """Integrate the spin state through the save times ``t_save`` (s, increasing, t_save[0] = start).

    Parameters and returns as :func:`spinevo.evolve.evolve`; ``law`` must provide ``numba_spec()``.
    ``poll(t)``, if given, is called with the current time every :data:`SLICE_STEPS` steps; it may
    raise (e.g. :class:`KeyboardInterrupt`) to abandon the integration. The compiled loop is
    resumed exactly, so slicing does not change the result.
    """
    check(hasattr(law, "numba_spec"), "law", type(law).__name__,
          "a law with numba_spec() (ViscousNutationLaw, ConstantQLaw, TabulatedLaw) for the full method")
    spec = law.numba_spec()
    ext = external_torque or ExternalTorque.none()
    ext_kind, ext_params = ext.as_arrays()
    if ext_kind == EXT_SOLAR and getattr(ext.model, "sun", None) is not None:
        sun = ext.model.sun
        ts = np.asarray(t_save, float)
        check(sun.t0 <= ts[0] and ts[-1] <= sun.t_end, "t_save", (float(ts[0]), float(ts[-1])),
              f"times within the Sun table [{sun.t0:g}, {sun.t_end:g}] s from {sun.epoch_utc} UTC "
              "(tabulate the Sun over the whole run: sun_table(epoch, duration >= t_end))")
    I_B = np.asarray(I_B, float)
    omega0_B = np.asarray(omega0_B, float)
    q0 = np.asarray(q0_BN, float)
    q0 = q0 / np.linalg.norm(q0)
    solar = ext_kind == EXT_SOLAR
    # with the solar torque, three more states integrate the angular impulse int tau_N dt
    y = np.concatenate([omega0_B, q0, [0.0], np.zeros(3 if solar else 0)])
    n_state = y.size
    w0 = float(np.linalg.norm(omega0_B))
    T0 = 0.5 * float(omega0_B @ (I_B * omega0_B))
    H0 = float(np.linalg.norm(I_B * omega0_B))
    # (the impulse entries are not used by the error control, see _dop853_spin)
    atol_vec = settings.atol * np.array([w0, w0, w0, 1.0, 1.0, 1.0, 1.0, max(T0, 1e-300)] + [H0] * (3 if solar else 0))
    t_save = np.ascontiguousarray(t_save, dtype=float)
    fixed = settings.fixed_step is not None
    if fixed:
        h0 = float(settings.fixed_step)
    else:
        # a thousandth of a body-rate revolution, refined by the controller within a few steps
        h0 = min(float(settings.max_step), 2 * np.pi / max(w0, 1e-300) * 1e-3)
    # H_N(t) is known in closed form for none and constant inertial torques; the solar torque's H_N(t)
    # is not (projecting onto the integrated impulse would make the momentum budget hold by construction)
    project = bool(settings.project_invariants) and ext_kind in (0, EXT_CONSTANT_INERTIAL)
    # the terminator kinks stepped exactly (see _dop853_spin): adaptive steps, the solar torque without
    # self-shadowing (whose interpolated table has kinks of its own on every cell edge)
    kink = bool(KINK_SPLIT and solar and not fixed and ext_params[11] == 0.0)
    h_geo = _geometry_step(ext.model) if kink else 0.0
    H_N0 = quat_to_dcm(q0).T @ (I_B * omega0_B)
    Y = np.empty((t_save.size, n_state))
    P = np.empty(t_save.size)
    istate = np.zeros(5, dtype=np.int64)
    fstate = np.array([t_save[0], h0, 0.0, 0.0])
    wall = time.perf_counter()
    while True:
        _dop853_spin(y, t_save, I_B, spec.kind, spec.params, spec.H_grid, spec.Id_grid, spec.P_table,
                     ext_kind, ext_params, float(settings.rtol), atol_vec, float(settings.max_step),
                     int(settings.max_steps), fixed, project, H_N0, _A, _B, _C, _E3, _E5, Y, P, istate,
                     fstate, SLICE_STEPS, kink, h_geo)
        if istate[0] >= t_save.size or istate[3] != 0:
            break
        if poll is not None:
            poll(float(fstate[0]))
    n_steps, n_rej, status = int(istate[1]), int(istate[2]), int(istate[3])
    turns, max_corr = float(fstate[2]), float(fstate[3])
    Y, P = Y[:istate[0]], P[:istate[0]]
    wall = time.perf_counter() - wall
    n = Y.shape[0]
    omega = Y[:, 0:3].copy()
    q = Y[:, 3:7].copy()
    H_N = np.einsum("nji,nj->ni", quat_to_dcm(q), omega * I_B)
    status_s = STATUS[int(status)]
    msg = {"ok": "reached t_end",
           "max_steps": f"step budget max_steps={settings.max_steps} exhausted at t={t_save[n - 1]:.6g} s (last save)",
           "error": f"step size underflow or non-finite state after t={t_save[n - 1]:.6g} s (last save)"}[status_s]
    stats = {"n_steps": int(n_steps), "n_rejected": int(n_rej), "n_rotations": float(turns),
             "wall_s": wall, "method": "full", "projected": project, "max_projection": float(max_corr)}
    return Trajectory(t=t_save[:n].copy(), omega_BN_B=omega, q_BN=q, P_d=P.copy(), E_diss=Y[:, 7].copy(),
                      H_N=H_N, I_B=I_B, status=status_s, message=msg, stats=stats,
                      impulse_N=Y[:, 8:11].copy() if solar else None)

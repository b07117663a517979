"""Bouc–Wen for general n: the state along monotone runs of the path, integrated in the
dimensionless variable v = |u - u_0| / u_y (rate independence makes each run an autonomous ODE)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.integrate import solve_ivp

#: Relative tolerance of the ODE-in-u integration used for n != 1.
ODE_RTOL = 1e-12


#: Absolute tolerance of the ODE-in-u integration (n != 1), relative to the run's own scale.
ODE_ATOL = 1e-14


def _g(y, A, beta, gamma, n):
    """dy/dv along a monotone run (vectorised), dimensionless."""
    ay = np.abs(y)
    return A - beta * ay ** (n - 1.0) * y - gamma * ay**n


def _g_nonlinear(y, beta, gamma, n):
    """g(y) - A: the part of dy/dv that bends the path away from the line y0 + A v."""
    ay = np.abs(y)
    return -beta * ay ** (n - 1.0) * y - gamma * ay**n


#: A monotone run shorter than this (times (beta + |gamma|) n, dimensionless) is advanced to first
#: order in closed form: its second-order term is ~ TINY_SPAN x span relative, far below eps.
TINY_SPAN = 1e-10


class _Run(NamedTuple):
    """Result of one monotone run of the general-n integrator (dimensionless).

    ``y`` at the requested v, ``work`` = int_0^{v_end} y dv, ``dev`` = y_end - y0 - A v_end and
    ``dev_work`` = int_0^{v_end} (y - y0 - A v) dv.  The deviations are integrated directly,
    so they keep full relative accuracy at small amplitude where y ~ y0 + A v.
    """

    y: np.ndarray
    work: float
    dev: float
    dev_work: float


def _run_general(y0, v_eval, A, beta, gamma, n):
    """Integrate dy/dv = g(y) along one monotone run from y0, for any n >= 1.

    The state is the deviation w = y - y_start - A v from the initial tangent line and its
    integral; the run is split at the (at most one) crossing of y = 0, so each piece has a
    smooth right-hand side.  DOP853 with rtol ODE_RTOL and absolute tolerances scaled to the
    size of the deviation.

    Parameters
    ----------
    y0 : float
        Start value of y = s z/u_y.
    v_eval : array_like, shape (M,)
        Non-decreasing path lengths v = |u - u_start|/u_y at which y is wanted; the run ends at
        ``v_eval[-1]``.

    Returns
    -------
    _Run
    """
    v_eval = np.atleast_1d(np.asarray(v_eval, dtype=float))
    v_end = float(v_eval[-1]) if v_eval.size else 0.0
    y_out = np.full(v_eval.shape, float(y0))
    if v_end <= 0.0:
        return _Run(y_out, 0.0, 0.0, 0.0)
    y_bound = (A / (beta + gamma)) ** (1.0 / n)
    v_off, y_start = 0.0, float(y0)
    work = dev = dev_work = 0.0
    todo = np.ones(v_eval.shape, dtype=bool)  # samples not yet assigned to a piece
    for _ in range(2):  # y moves monotonically, so it crosses 0 at most once per run
        span = v_end - v_off
        if span * (beta + abs(gamma)) * n <= TINY_SPAN:
            # the deviation from the tangent line is ~ g' g span^2 / 2, below round-off: first order
            # is exact, and an ODE solve on it would scale its tolerances to zero and never finish
            gnl = float(_g_nonlinear(y_start, beta, gamma, n))
            vv = np.clip(v_eval[todo] - v_off, 0.0, span)
            y_out[todo] = y_start + (A + gnl) * vv
            work += y_start * span + 0.5 * (A + gnl) * span**2
            dev_work += dev * span + 0.5 * gnl * span**2
            dev += gnl * span
            break
        y_scale = max(abs(y_start), min(A * span, y_bound))
        w_scale = max(min((beta + abs(gamma)) * y_scale**n * span,
                          abs(y_start) + A * span + y_bound), 1e-300)
        atol = ODE_ATOL * np.array([w_scale, w_scale * span])

        def rhs(v, state, y_start=y_start):
            return np.array([_g_nonlinear(y_start + A * v + state[0], beta, gamma, n), state[0]])

        def hits_zero(v, state, y_start=y_start):
            return y_start + A * v + state[0]

        hits_zero.terminal = True
        hits_zero.direction = 1.0
        sol = solve_ivp(rhs, (0.0, span), np.zeros(2), method="DOP853", rtol=ODE_RTOL,
                        atol=atol, dense_output=True,
                        events=hits_zero if y_start < 0.0 else None)
        if not sol.success:
            raise RuntimeError(f"Bouc-Wen path integration failed: {sol.message}")
        v_stop = float(sol.t[-1])
        last = not (sol.status == 1 and v_stop < span)
        # the piece that runs to the end takes every sample still unassigned: v_off + (v_end - v_off)
        # can round one ulp below v_end, and a test against it would leave the last sample unset
        sel = todo & ((v_eval - v_off <= v_stop) | last)
        if np.any(sel):
            vv = np.clip(v_eval[sel] - v_off, 0.0, v_stop)
            y_out[sel] = y_start + A * vv + sol.sol(vv)[0]
            todo &= ~sel
        w_end, q_end = sol.y[:, -1]
        work += y_start * v_stop + 0.5 * A * v_stop**2 + q_end
        # global deviation from y0 + A v: earlier pieces contribute their end deviation
        dev_work += dev * v_stop + q_end
        dev += w_end
        if sol.status == 1 and v_stop < span:
            v_off += v_stop
            y_start = 0.0  # restart exactly on the other branch
            continue
        break
    return _Run(y_out, float(work), float(dev), float(dev_work))

"""Bouc–Wen with n = 1 in closed form: the exact state increment and absorbed work of a monotone
displacement step (numba), the response to a sampled path, and the dissipated part of a hinge step.

The solutions on one branch of the law (:func:`branch_state`, :func:`branch_work`,
:func:`branch_crossing`) are public: the in-step laws of :mod:`spinevo.flexible.joints` follow the
same branches."""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def _h(x):
    """(1 - exp(-x))/x, with its limit 1 at x = 0."""
    if x == 0.0:
        return 1.0
    return -math.expm1(-x) / x


@numba.njit(cache=True)
def _q(x):
    """(x - 1 + exp(-x))/x**2, with a series where the closed form cancels."""
    if abs(x) < 1e-3:
        # truncation error x**5/5040 relative to 1/2 stays below 1e-18 here
        return 0.5 + x * (-1.0 / 6.0 + x * (1.0 / 24.0 + x * (-1.0 / 120.0 + x / 720.0)))
    return (x + math.expm1(-x)) / (x * x)


@numba.njit(cache=True)
def branch_crossing(y0, A, c):
    """v at which y reaches 0 on the branch dy/dv = A - c y from y0 < 0.

    c = beta - gamma; c < 0 (beta < gamma) needs 1 + y0 c/A > 0, i.e. |y0| below the repelling
    point A/|c| (:attr:`BoucWen.z_bound`), where the crossing exists.
    """
    x = -y0 * c / A
    if x == 0.0:
        return -y0 / A
    return (-y0 / A) * (math.log1p(x) / x)


@numba.njit(cache=True)
def branch_state(y0, v, A, c):
    """y(v) on dy/dv = A - c y."""
    return y0 * math.exp(-c * v) + A * v * _h(c * v)


@numba.njit(cache=True)
def branch_work(y0, v, A, c):
    """Integral of y over [0, v] on dy/dv = A - c y."""
    return y0 * v * _h(c * v) + A * v * v * _q(c * v)


@numba.njit(cache=True)
def increment_n1(z0, du, A, beta, gamma, u_y):
    """z after a monotonic change ``du`` of u, exact for n = 1 (scalar, compiled).

    Parameters
    ----------
    z0 : float
        Hysteretic state at the start of the increment, units of u.
    du : float
        Monotonic change of u, units of u (sign gives the direction).
    A, beta, gamma : float
        Bouc–Wen shape parameters (bounded z: A > 0, beta + gamma > 0, beta >= 0, and
        |z0| <= :attr:`BoucWen.z_bound` when beta < gamma; not checked here — validate with
        :class:`BoucWen`).
    u_y : float
        Yield scale (> 0), units of u.

    Returns
    -------
    float
        z after the increment, units of u.

    Notes
    -----
    With s = sign(du), v = |du|/u_y, y = s z/u_y: dy/dv = A - (beta+gamma) y for y >= 0 and
    A - (beta-gamma) y for y < 0; both are solved in closed form (module docstring).
    """
    if du == 0.0:
        return z0
    s = 1.0 if du > 0.0 else -1.0
    v = abs(du) / u_y
    y0 = s * z0 / u_y
    c1 = beta + gamma
    c2 = beta - gamma
    if y0 >= 0.0:
        y = branch_state(y0, v, A, c1)
    else:
        vstar = branch_crossing(y0, A, c2)
        if v <= vstar:
            y = branch_state(y0, v, A, c2)
        else:
            y = branch_state(0.0, v - vstar, A, c1)
    return s * y * u_y


@numba.njit(cache=True)
def work_n1(z0, du, A, beta, gamma, u_y):
    """Exact integral of z du over a monotonic change ``du`` of u from state z0, n = 1 (scalar).

    Parameters are as for :func:`increment_n1`.  Returns the integral in units of u²;
    the absorbed energy of the increment is ``(1 - a) * k * work_n1(...)``.

    Notes
    -----
    int z du = u_y**2 int_0^v y dv', with the branch integrals y0 v h(cv) + A v**2 q(cv).
    """
    if du == 0.0:
        return 0.0
    s = 1.0 if du > 0.0 else -1.0
    v = abs(du) / u_y
    y0 = s * z0 / u_y
    c1 = beta + gamma
    c2 = beta - gamma
    if y0 >= 0.0:
        w = branch_work(y0, v, A, c1)
    else:
        vstar = branch_crossing(y0, A, c2)
        if v <= vstar:
            w = branch_work(y0, v, A, c2)
        else:
            w = branch_work(y0, vstar, A, c2) + branch_work(0.0, v - vstar, A, c1)
    return u_y * u_y * w


@numba.njit(cache=True)
def increment_n1_array(z0, du, A, beta, gamma, u_y):
    """:func:`increment_n1` over 1-D float arrays ``z0``, ``du`` of equal length (compiled loop)."""
    out = np.empty(z0.shape[0])
    for i in range(z0.shape[0]):
        out[i] = increment_n1(z0[i], du[i], A, beta, gamma, u_y)
    return out


@numba.njit(cache=True)
def _work_n1_flat(z0, du, A, beta, gamma, u_y):
    out = np.empty(z0.shape[0])
    for i in range(z0.shape[0]):
        out[i] = work_n1(z0[i], du[i], A, beta, gamma, u_y)
    return out


@numba.njit(cache=True)
def _response_n1(u, z0, A, beta, gamma, u_y):
    z = np.empty(u.shape[0])
    z[0] = z0
    for i in range(1, u.shape[0]):
        z[i] = increment_n1(z[i - 1], u[i] - u[i - 1], A, beta, gamma, u_y)
    return z


@numba.njit(cache=True)
def _dissipated_n1(z0, du, A, beta, gamma, u_y, kh):
    """(z1, W_h, dE_diss) of one monotonic increment (see :func:`dissipated_increment`); ``kh`` = (1 - a) k."""
    z1 = increment_n1(z0, du, A, beta, gamma, u_y)
    w = kh * work_n1(z0, du, A, beta, gamma, u_y)
    return z1, w, w - kh * (z1 * z1 - z0 * z0) / (2.0 * A)


@numba.njit(cache=True)
def dissipated_n1_array(z0, du, A, beta, gamma, u_y, kh):
    """dE_diss of :func:`dissipated_increment` over 1-D float arrays ``z0``, ``du`` of equal length
    (compiled loop; ``kh`` = (1 - a) k): the quasi-static response's energy account, which a
    per-sample Python call made ~60 % of a table node's wall time."""
    out = np.empty(z0.shape[0])
    for i in range(z0.shape[0]):
        out[i] = _dissipated_n1(z0[i], du[i], A, beta, gamma, u_y, kh)[2]
    return out


def dissipated_increment(bw, z0: float, du: float) -> tuple[float, float, float]:
    """Exact (z1, W_h, dE_diss) of a monotonic hinge increment for n = 1.

    Returns
    -------
    z1 : float
        Hysteretic state after the increment [rad].
    W_h : float
        Absorbed work (1 - a) k int z du [J].
    dE_diss : float
        Dissipated energy W_h - Delta V_z [J] (V_z = (1 - a) k z^2/(2 A)), >= 0 up to round-off
        when beta >= |gamma| (the hinges' condition; negative on unloading otherwise).
    """
    return _dissipated_n1(z0, du, bw.A, bw.beta, bw.gamma, bw.u_y, (1.0 - bw.a) * bw.k)

"""Compiled (numba) right-hand side of the spin state with the energy sink and external torques.

State vector y (8,): omega_BN_B (rad/s, 0:3), q_BN (scalar first, 3:7), E_diss (J, 7); with the
solar torque (``EXT_SOLAR``) y has 11 entries, the last three the angular impulse int tau_ext_N dt
(N m s, 8:11) for the momentum budget.

    I_B omega_dot = (I_B omega) x omega + tau_d + tau_ext_B          (Euler, principal axes)
    q_dot = 1/2 B(q) (omega + delta),  delta = (tau_d x H_B)/|H_B|^2   (sink keeps H_N fixed)
    E_diss_dot = P_d
    impulse_N_dot = dcm_NB tau_ext_B                                   (only when y has 11 entries)

These are the scalar, allocation-free twins of :func:`spinevo.rigid.euler.euler_rhs`,
:func:`spinevo.rotations.quat_rate` and :func:`spinevo.evolve.sink.sink_torque`; tests compare them.

References
----------
Schaub, H. & Junkins, J. L. (2018), Analytical Mechanics of Space Systems, 4th ed., AIAA,
eqs. (3.98) (Euler-parameter DCM) and (3.104) (Euler-parameter kinematics).
"""

from __future__ import annotations

import numba
import numpy as np

from spinevo.dissipation.laws import law_power_nb
from spinevo.environment.solar import solar_torque_nb, solar_torque_poly_at_nb, solar_torque_poly_nb
from spinevo.evolve.sink import PRINCIPAL_TOL

#: external-torque kind codes (see :class:`spinevo.evolve.types.ExternalTorque`)
EXT_NONE = 0
EXT_CONSTANT_INERTIAL = 1
EXT_SOLAR = 2

N_STATE = 8
#: state size with the solar torque: the spin state + the angular impulse (3)
N_STATE_SOLAR = 11


@numba.njit(cache=True, _nrt=False)
def dcm_times_nb(b0, b1, b2, b3, v_N):
    """dcm_BN(q) v_N as a tuple, for a unit scalar-first quaternion q_BN = (b0, b1, b2, b3)."""
    o0 = (b0 * b0 + b1 * b1 - b2 * b2 - b3 * b3) * v_N[0] + 2.0 * (b1 * b2 + b0 * b3) * v_N[1] \
        + 2.0 * (b1 * b3 - b0 * b2) * v_N[2]
    o1 = 2.0 * (b1 * b2 - b0 * b3) * v_N[0] + (b0 * b0 - b1 * b1 + b2 * b2 - b3 * b3) * v_N[1] \
        + 2.0 * (b2 * b3 + b0 * b1) * v_N[2]
    o2 = 2.0 * (b1 * b3 + b0 * b2) * v_N[0] + 2.0 * (b2 * b3 - b0 * b1) * v_N[1] \
        + (b0 * b0 - b1 * b1 - b2 * b2 + b3 * b3) * v_N[2]
    return o0, o1, o2


@numba.njit(cache=True)
def sink_torque_nb(w0, w1, w2, I0, I1, I2, P):
    """tau = -P H x (omega x H)/|omega x H|^2 as a tuple (zero at principal-axis spin); see spinevo.evolve.sink."""
    h0 = I0 * w0
    h1 = I1 * w1
    h2 = I2 * w2
    c0 = w1 * h2 - w2 * h1
    c1 = w2 * h0 - w0 * h2
    c2 = w0 * h1 - w1 * h0
    n2 = c0 * c0 + c1 * c1 + c2 * c2
    scale2 = (w0 * w0 + w1 * w1 + w2 * w2) * (h0 * h0 + h1 * h1 + h2 * h2)
    if P <= 0.0 or n2 <= PRINCIPAL_TOL * PRINCIPAL_TOL * scale2:
        return 0.0, 0.0, 0.0
    mu = P / n2
    return -mu * (h1 * c2 - h2 * c1), -mu * (h2 * c0 - h0 * c2), -mu * (h0 * c1 - h1 * c0)


#: no branch polynomial (every facet's torque with its kink), and the Sun's geometry evaluated at t
#: (:func:`spin_rhs_split_nb`)
NO_POLY = np.zeros(0)
NO_GEO = np.zeros(5)


@numba.njit(cache=True, _nrt=False)
def spin_rhs_nb(t, y, I_B, kind, params, H_grid, Id_grid, P_table, ext_kind, ext_params, dy):
    """Write dy/dt (8,) of the spin state y (8,) at time t (s) into ``dy``; returns P_d (W)."""
    return spin_rhs_split_nb(t, y, I_B, kind, params, H_grid, Id_grid, P_table, ext_kind, ext_params, dy, NO_POLY,
                             NO_GEO)


@numba.njit(cache=True, _nrt=False)
def spin_rhs_split_nb(t, y, I_B, kind, params, H_grid, Id_grid, P_table, ext_kind, ext_params, dy, cf, geo):
    """:func:`spin_rhs_nb` with the solar torque's facets held on the branches of the step's polynomial ``cf``
    (:func:`spinevo.environment.srp.srp_branch_poly_nb`: the facets masked for the step on their smooth
    branch, the others on their side of the terminator at the step's start); ``cf`` of length 0: every
    facet whole, with its kink. With ``cf`` and ``geo[4] != 0``, the Sun direction (N) and pressure are
    ``geo[0:4]`` instead of their values at t (the full integrator interpolates them over a step)."""
    w0, w1, w2 = y[0], y[1], y[2]
    I0, I1, I2 = I_B[0], I_B[1], I_B[2]
    P = law_power_nb(kind, params, H_grid, Id_grid, P_table, w0, w1, w2, I0, I1, I2)
    t0, t1, t2 = sink_torque_nb(w0, w1, w2, I0, I1, I2, P)
    h0 = I0 * w0
    h1 = I1 * w1
    h2 = I2 * w2
    H2 = h0 * h0 + h1 * h1 + h2 * h2
    # delta = (tau x H)/|H|^2
    if H2 > 0.0:
        d0 = (t1 * h2 - t2 * h1) / H2
        d1 = (t2 * h0 - t0 * h2) / H2
        d2 = (t0 * h1 - t1 * h0) / H2
    else:
        d0 = 0.0
        d1 = 0.0
        d2 = 0.0
    te0 = 0.0
    te1 = 0.0
    te2 = 0.0
    if ext_kind == EXT_CONSTANT_INERTIAL:
        te0, te1, te2 = dcm_times_nb(y[3], y[4], y[5], y[6], ext_params)
    elif ext_kind == EXT_SOLAR:
        # numba's on-disk cache of this file embeds solar_torque_nb and does not see edits to the
        # environment modules: after changing them, clear spinevo/**/__pycache__/*.nbi (or touch this file)
        if cf.shape[0] > 0 and geo[4] != 0.0:
            te0, te1, te2 = solar_torque_poly_at_nb(y[3], y[4], y[5], y[6], cf, geo[0], geo[1], geo[2], geo[3])
        elif cf.shape[0] > 0:
            te0, te1, te2 = solar_torque_poly_nb(t, y[3], y[4], y[5], y[6], ext_params, cf)
        else:
            te0, te1, te2 = solar_torque_nb(t, y[3], y[4], y[5], y[6], ext_params)
        if dy.shape[0] > N_STATE:
            # tau_N = dcm_BN(q)^T tau_B for the unit quaternion (stage values are not normalised)
            b0, b1, b2, b3 = y[3], y[4], y[5], y[6]
            qq = b0 * b0 + b1 * b1 + b2 * b2 + b3 * b3
            dy[8] = ((b0 * b0 + b1 * b1 - b2 * b2 - b3 * b3) * te0 + 2.0 * (b1 * b2 - b0 * b3) * te1
                     + 2.0 * (b1 * b3 + b0 * b2) * te2) / qq
            dy[9] = (2.0 * (b1 * b2 + b0 * b3) * te0 + (b0 * b0 - b1 * b1 + b2 * b2 - b3 * b3) * te1
                     + 2.0 * (b2 * b3 - b0 * b1) * te2) / qq
            dy[10] = (2.0 * (b1 * b3 - b0 * b2) * te0 + 2.0 * (b2 * b3 + b0 * b1) * te1
                      + (b0 * b0 - b1 * b1 - b2 * b2 + b3 * b3) * te2) / qq
    dy[0] = ((I1 - I2) * w1 * w2 + t0 + te0) / I0
    dy[1] = ((I2 - I0) * w2 * w0 + t1 + te1) / I1
    dy[2] = ((I0 - I1) * w0 * w1 + t2 + te2) / I2
    a0 = w0 + d0
    a1 = w1 + d1
    a2 = w2 + d2
    b0, b1, b2, b3 = y[3], y[4], y[5], y[6]
    dy[3] = 0.5 * (-b1 * a0 - b2 * a1 - b3 * a2)
    dy[4] = 0.5 * (b0 * a0 - b3 * a1 + b2 * a2)
    dy[5] = 0.5 * (b3 * a0 + b0 * a1 - b1 * a2)
    dy[6] = 0.5 * (-b2 * a0 + b1 * a1 + b0 * a2)
    dy[7] = P
    return P

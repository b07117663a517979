"""Compiled cycle average of a law's P_d over one torque-free cycle (for the averaged integrator).

The torque-free orbit in sorted-axis Jacobi form (as in :mod:`spinevo.rigid.torquefree`, Landau &
Lifshitz §37), averaged with Gauss-Legendre panels of fixed width in u = lambda t; the Jacobi
functions come from the arithmetic-geometric mean with the complementary parameter 1 - m
computed without cancellation, so the rule stays accurate up to the separatrix
(1 - m >= 1e-300; on the separatrix itself the saddle-point value is returned).

References
----------
Abramowitz, M. & Stegun, I. A. (1964), Handbook of Mathematical Functions, §16.4 (AGM method
for sn, cn, dn) and §17.6 (K = pi / (2 a_N)).
"""

from __future__ import annotations

import numba
import numpy as np

from spinevo.dissipation.laws import law_power_nb

__all__ = ["averaged_power_nb", "jacobi_agm_nb"]

_MAX_AGM = 40


@numba.njit(cache=True)
def _agm_tables(m, mc, a, c):
    """Fill the AGM sequences a_n, c_n for parameter m (mc = 1 - m); returns N."""
    a[0] = 1.0
    b = np.sqrt(mc)
    c[0] = np.sqrt(m)
    n = 0
    while n < _MAX_AGM - 1 and abs(c[n]) > 1e-17 * a[n]:
        an = 0.5 * (a[n] + b)
        c[n + 1] = 0.5 * (a[n] - b)
        b = np.sqrt(a[n] * b)
        a[n + 1] = an
        n += 1
    return n


@numba.njit(cache=True)
def jacobi_agm_nb(u, N, a, c):
    """(sn, cn, dn) at u from precomputed AGM tables (A&S 16.4.2-16.4.4)."""
    phi = (2.0 ** N) * a[N] * u
    phi_prev = phi
    for n in range(N, 0, -1):
        phi_prev = phi
        phi = 0.5 * (phi + np.arcsin(c[n] / a[n] * np.sin(phi)))
    sn = np.sin(phi)
    cn = np.cos(phi)
    if N == 0:
        return sn, cn, 1.0
    dn = cn / np.cos(phi_prev - phi)
    return sn, cn, dn


@numba.njit(cache=True)
def averaged_power_nb(kind, params, H_grid, Id_grid, P_table, H, I_d, I_B, gl_x, gl_w, panel_width):
    """<P_d> (W) over one torque-free body-rate cycle of the orbit (H, I_d) for a compiled law.

    Uses the quarter period: valid because every compiled law kind depends on |omega_i| only.
    """
    # sorted axes and the permutation back to the caller's order
    i1 = 0
    i3 = 0
    for i in range(3):
        if I_B[i] < I_B[i1]:
            i1 = i
        if I_B[i] > I_B[i3]:
            i3 = i
    if i1 == i3:
        return 0.0
    i2 = 3 - i1 - i3
    I1 = I_B[i1]
    I2 = I_B[i2]
    I3 = I_B[i3]
    if I_d >= I3 or I_d <= I1:
        return 0.0
    H2 = H * H
    w = np.zeros(3)
    sam = I_d >= I2
    if sam:
        if I3 - I2 <= 1e-15 * I3:
            return 0.0
        a1 = np.sqrt(H2 * (I3 - I_d) / (I_d * I1 * (I3 - I1)))
        a2 = np.sqrt(H2 * (I3 - I_d) / (I_d * I2 * (I3 - I2)))
        a3 = np.sqrt(H2 * (I_d - I1) / (I_d * I3 * (I3 - I1)))
        m = (I2 - I1) * (I3 - I_d) / ((I3 - I2) * (I_d - I1))
        mc = (I3 - I1) * (I_d - I2) / ((I3 - I2) * (I_d - I1))
    else:
        a1 = np.sqrt(H2 * (I3 - I_d) / (I_d * I1 * (I3 - I1)))
        a2 = np.sqrt(H2 * (I_d - I1) / (I_d * I2 * (I2 - I1)))
        a3 = np.sqrt(H2 * (I_d - I1) / (I_d * I3 * (I3 - I1)))
        m = (I3 - I2) * (I_d - I1) / ((I2 - I1) * (I3 - I_d))
        mc = (I3 - I1) * (I2 - I_d) / ((I2 - I1) * (I3 - I_d))
    if mc <= 0.0:
        # separatrix: the cycle lasts forever at the saddles omega = +-(H/I2) e_int
        w[i2] = H / I2
        return law_power_nb(kind, params, H_grid, Id_grid, P_table, w[0], w[1], w[2], I_B[0], I_B[1], I_B[2])
    a = np.empty(_MAX_AGM)
    c = np.empty(_MAX_AGM)
    N = _agm_tables(m, mc, a, c)
    # compiled laws depend on |omega_i| only, and |sn|, |cn|, dn over one quarter period [0, K]
    # take the values of the whole cycle: average over the quarter
    span = np.pi / (2.0 * a[N])
    n_pan = max(4, int(np.ceil(span / panel_width)))
    half = 0.5 * span / n_pan
    acc = 0.0
    for p in range(n_pan):
        mid = (2 * p + 1) * half
        for j in range(gl_x.shape[0]):
            sn, cn, dn = jacobi_agm_nb(mid + half * gl_x[j], N, a, c)
            if sam:
                w[i1] = a1 * cn
                w[i2] = a2 * sn
                w[i3] = a3 * dn
            else:
                w[i1] = a1 * dn
                w[i2] = a2 * sn
                w[i3] = a3 * cn
            acc += gl_w[j] * half * law_power_nb(kind, params, H_grid, Id_grid, P_table,
                                                 w[0], w[1], w[2], I_B[0], I_B[1], I_B[2])
    return acc / span

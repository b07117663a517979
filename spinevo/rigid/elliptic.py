"""Jacobi elliptic functions and integrals for the torque-free motion: sn, cn, dn with quarter-period
reduction, the incomplete integral of the third kind, Gauss–Legendre nodes."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.special import elliprf, elliprj


# --------------------------------------------------------------------------------------
# Elliptic helpers (argument reduced to a quarter period for accuracy near m = 1)
# --------------------------------------------------------------------------------------
def _ellipj_quarter(v, m1):
    """sn, cn, dn of ``v`` in [0, K] for the parameter m = 1 − m1, given m1 (not m).

    Arithmetic–geometric mean started from b0 = √m1 (A&S 16.4), so nothing depends on the
    rounded value of m: near the separatrix (m1 → 0) scipy's ``ellipj(u, m)`` sees only
    ``1 − m`` to absolute precision 1e-16, which shifts its quarter period by ~1e-16/(2 m1).
    On (K/2, K] the quarter-period shift ``sn(K−x) = cn x/dn x``, ``cn(K−x) = √m1 sn x/dn x``,
    ``dn(K−x) = √m1/dn x`` keeps cn and dn to full relative precision near u = K.
    """
    v = np.asarray(v, dtype=float)
    if m1 == 1.0:  # m = 0: circular functions
        return np.sin(v), np.cos(v), np.ones_like(v)
    a, b, c = 1.0, np.sqrt(m1), np.sqrt(1.0 - m1)
    a_list, c_list = [a], [c]
    for _ in range(40):
        if abs(c) <= 1e-17 * a:
            break
        a, b, c = 0.5 * (a + b), np.sqrt(a * b), 0.5 * (a - b)
        a_list.append(a)
        c_list.append(c)
    K = 0.5 * np.pi / a
    x = np.where(v > 0.5 * K, K - v, v)

    N = len(a_list) - 1
    phi = (2.0**N) * a_list[-1] * x
    phis = [phi]
    for j in range(N, 0, -1):
        phi = 0.5 * (phi + np.arcsin(c_list[j] / a_list[j] * np.sin(phi)))
        phis.append(phi)
    phi0 = phis[-1]
    phi1 = phis[-2] if N >= 1 else phi0
    sn_x, cn_x = np.sin(phi0), np.cos(phi0)
    dn_x = cn_x / np.cos(phi1 - phi0) if N >= 1 else np.ones_like(x)
    dn_x = np.where(x == 0.0, 1.0, dn_x)
    rm1 = np.sqrt(m1)
    far = v > 0.5 * K
    sn = np.where(far, cn_x / dn_x, sn_x)
    cn = np.where(far, rm1 * sn_x / dn_x, cn_x)
    dn = np.where(far, rm1 / dn_x, dn_x)
    return sn, cn, dn


def _jacobi(u, m1, K):
    """sn, cn, dn of ``u`` (any real) for m = 1 − m1, through the quarter-period symmetries."""
    u = np.asarray(u, dtype=float)
    if not np.isfinite(K):  # m == 1: sn = tanh, cn = dn = sech
        sech = 1.0 / np.cosh(u)
        return np.tanh(u), sech, sech
    r = np.mod(u, 4.0 * K)
    q = np.minimum(np.floor(r / K).astype(int), 3)
    v = r - q * K
    v = np.where((q == 1) | (q == 3), K - v, v)  # reflect quarters 2 and 4 onto [0, K]
    sn, cn, dn = _ellipj_quarter(np.clip(v, 0.0, K), m1)
    sgn_sn = np.where(q >= 2, -1.0, 1.0)
    sgn_cn = np.where((q == 1) | (q == 2), -1.0, 1.0)
    return sgn_sn * sn, sgn_cn * cn, dn


def _incomplete_Pi(sn, cn, dn, n):
    """∫_0^u du'/(1 − n sn² u') for am u in [-π/2, π/2], via Carlson's R_F and R_J."""
    s2 = sn * sn
    return sn * elliprf(cn * cn, dn * dn, 1.0) + (n / 3.0) * sn * s2 * elliprj(cn * cn, dn * dn, 1.0, 1.0 - n * s2)


@lru_cache(maxsize=16)
def _legendre_nodes(n_nodes: int):
    """Gauss–Legendre nodes/weights on [−1, 1], cached (read-only) since the averaged
    integrator calls cycle_average at every step."""
    x, w = np.polynomial.legendre.leggauss(n_nodes)
    x.setflags(write=False)
    w.setflags(write=False)
    return x, w


def _gauss_legendre(n_nodes: int, a: float, b: float):
    x, w = _legendre_nodes(n_nodes)
    return 0.5 * (b - a) * x + 0.5 * (b + a), 0.5 * (b - a) * w

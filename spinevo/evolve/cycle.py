"""Torque-free orbits in Jacobi elliptic form and averages over one body-rate cycle.

For principal inertias sorted I_1 < I_2 < I_3, angular momentum H and dynamic inertia
I_d = H^2/(2T), the torque-free body rates are (u = lambda t, modulus k):

SAM (I_d > I_2), circulating about the major axis:
    omega = (a_1 cn u, a_2 sn u, a_3 dn u),
    a_1^2 = H^2 (I_3 - I_d)/(I_d I_1 (I_3 - I_1)),  a_2^2 = H^2 (I_3 - I_d)/(I_d I_2 (I_3 - I_2)),
    a_3^2 = H^2 (I_d - I_1)/(I_d I_3 (I_3 - I_1)),
    lambda^2 = H^2 (I_d - I_1)(I_3 - I_2)/(I_d I_1 I_2 I_3),
    k^2 = (I_2 - I_1)(I_3 - I_d)/((I_3 - I_2)(I_d - I_1)).
LAM (I_d < I_2), circulating about the minor axis:
    omega = (a_1 dn u, a_2 sn u, a_3 cn u),
    a_1^2 = H^2 (I_3 - I_d)/(I_d I_1 (I_3 - I_1)),  a_2^2 = H^2 (I_d - I_1)/(I_d I_2 (I_2 - I_1)),
    a_3^2 = H^2 (I_d - I_1)/(I_d I_3 (I_3 - I_1)),
    lambda^2 = H^2 (I_3 - I_d)(I_2 - I_1)/(I_d I_1 I_2 I_3),
    k^2 = (I_3 - I_2)(I_d - I_1)/((I_2 - I_1)(I_3 - I_d)).
The body-rate period is 4 K(k)/lambda. A time average over one period is a uniform average over
u in [0, 4K]. Near the separatrix (k -> 1) K grows like ln(4/k') and the rates sit near the
intermediate axis for most of the cycle; the average is computed with Gauss-Legendre panels of
fixed width in u, so the cost grows only like K and no part of the cycle is skipped. Within
1 - k^2 < 1e-9 of the separatrix (where scipy's ``ellipj`` loses accuracy) the average is taken
by :meth:`spinevo.torquefree.TorqueFreeMotion.cycle_average`, which is exact up to k = 1 and
gives the saddle-point value on the separatrix itself.

References
----------
Landau, L. D. & Lifshitz, E. M. (1976), Mechanics, 3rd ed., §37.
Samarasinha, N. H. & A'Hearn, M. F. (1991), Icarus 93, 194-225 (LAM/SAM terminology).
"""

from __future__ import annotations

import numpy as np
from scipy.special import ellipj, ellipk

from spinevo.errors import check

__all__ = ["orbit_rates", "cycle_average", "orbit_period", "K_SEPARATRIX_MIN"]

#: smallest 1 - k^2 used by :func:`orbit_rates` (the exact separatrix has an infinite period)
K_SEPARATRIX_MIN = 1e-14
#: for 1 - k^2 below this, :func:`cycle_average` delegates to :class:`spinevo.torquefree.TorqueFreeMotion`
SEPARATRIX_DELEGATE = 1e-9


def _sorted(I_B):
    I_B = np.asarray(I_B, float)
    order = np.argsort(I_B, kind="stable")
    return I_B[order], order


def _orbit_parameters(H, I_d, I_B):
    """(amplitudes (3,) in sorted axes, lambda 1/s, m = k^2, sam flag) or None at a principal spin."""
    (I1, I2, I3), _ = _sorted(I_B)
    H2 = H * H
    if I_d >= I3 * (1 - 1e-15) or I_d <= I1 * (1 + 1e-15) or I3 - I1 <= 1e-15 * I3:
        return None
    sam = I_d >= I2
    if sam:
        if I3 - I2 <= 1e-15 * I3:  # prolate axisymmetric: I_d = I_2 = I_3 means principal spin
            return None
        a = np.array([H2 * (I3 - I_d) / (I_d * I1 * (I3 - I1)),
                      H2 * (I3 - I_d) / (I_d * I2 * (I3 - I2)),
                      H2 * (I_d - I1) / (I_d * I3 * (I3 - I1))])
        lam2 = H2 * (I_d - I1) * (I3 - I2) / (I_d * I1 * I2 * I3)
        m = (I2 - I1) * (I3 - I_d) / ((I3 - I2) * (I_d - I1))
    else:
        a = np.array([H2 * (I3 - I_d) / (I_d * I1 * (I3 - I1)),
                      H2 * (I_d - I1) / (I_d * I2 * (I2 - I1)),
                      H2 * (I_d - I1) / (I_d * I3 * (I3 - I1))])
        lam2 = H2 * (I3 - I_d) * (I2 - I1) / (I_d * I1 * I2 * I3)
        m = (I3 - I2) * (I_d - I1) / ((I2 - I1) * (I3 - I_d))
    m = min(max(m, 0.0), 1.0 - K_SEPARATRIX_MIN)
    return np.sqrt(np.maximum(a, 0.0)), np.sqrt(lam2), m, sam


def orbit_rates(H, I_d, I_B, u) -> np.ndarray:
    """Body rates omega_B (n, 3) rad/s at elliptic arguments u (n,) on the orbit (H, I_d).

    Columns follow the order of ``I_B`` (unsorted input is allowed). At a principal-axis spin
    (I_d = I_min or I_max) the constant principal rate is returned.
    """
    I_B = np.asarray(I_B, float)
    u = np.atleast_1d(np.asarray(u, float))
    Is, order = _sorted(I_B)
    par = _orbit_parameters(H, I_d, I_B)
    out_sorted = np.zeros((u.size, 3))
    if par is None:
        ax = 2 if I_d >= Is[1] else 0
        out_sorted[:, ax] = H / Is[ax]
    else:
        a, _, m, sam = par
        sn, cn, dn, _ = ellipj(u, m)
        if sam:
            out_sorted[:] = np.stack([a[0] * cn, a[1] * sn, a[2] * dn], -1)
        else:
            out_sorted[:] = np.stack([a[0] * dn, a[1] * sn, a[2] * cn], -1)
    out = np.empty_like(out_sorted)
    out[:, order] = out_sorted
    return out


def orbit_period(H, I_d, I_B) -> float:
    """Body-rate period 4K(k)/lambda in s (inf at a principal spin, finite at the clamped separatrix)."""
    par = _orbit_parameters(H, I_d, I_B)
    if par is None:
        return np.inf
    _, lam, m, _ = par
    return 4.0 * ellipk(m) / lam


_GL_CACHE: dict = {}


def _gauss_legendre(n):
    if n not in _GL_CACHE:
        x, w = np.polynomial.legendre.leggauss(n)
        x.setflags(write=False)
        w.setflags(write=False)
        _GL_CACHE[n] = (x, w)
    return _GL_CACHE[n]


def cycle_average(fn, H, I_d, I_B, *, panel_width: float = 1.0, n_nodes: int = 8) -> float:
    """Time average of ``fn(omega_B (n, 3)) -> (n,)`` over one torque-free body-rate cycle.

    Parameters
    ----------
    fn : callable
        Vectorised function of body rates (rad/s).
    H : float
        Angular momentum magnitude, kg m^2/s.
    I_d : float
        Dynamic inertia H^2/(2T), kg m^2, in [I_min, I_max].
    I_B : array_like (3,)
        Principal inertias, kg m^2.
    panel_width, n_nodes : float, int
        Gauss-Legendre panels of this width in u (the cycle is u in [0, 4K]).

    Notes
    -----
    <f> = (1/4K) ∫_0^{4K} f(omega(u)) du, u = lambda t.
    """
    check(H > 0, "H", H, "a positive angular momentum in kg m^2/s")
    par = _orbit_parameters(H, I_d, I_B)
    if par is None:
        return float(np.asarray(fn(orbit_rates(H, I_d, I_B, np.zeros(1)))).reshape(-1)[0])
    _, _, m, _ = par
    if m > 1.0 - SEPARATRIX_DELEGATE:
        # scipy's ellipj loses the quarter period this close to the separatrix: use the rigid
        # module's AGM-based Jacobi functions (slower, exact up to m = 1)
        from spinevo.torquefree import TorqueFreeMotion

        tf = TorqueFreeMotion.from_invariants(H, I_d, np.asarray(I_B, float))
        return float(np.asarray(tf.cycle_average(lambda om: np.asarray(fn(om), float), 64)))
    span = 4.0 * ellipk(m)
    n_pan = max(4, int(np.ceil(span / panel_width)))
    x, w = _gauss_legendre(int(n_nodes))
    edges = np.linspace(0.0, span, n_pan + 1)
    half = 0.5 * (edges[1] - edges[0])
    mid = 0.5 * (edges[1:] + edges[:-1])
    u = (mid[:, None] + half * x[None, :]).ravel()
    wts = np.tile(w * half, n_pan)
    vals = np.asarray(fn(orbit_rates(H, I_d, I_B, u)), float).reshape(-1)
    return float(vals @ wts / span)

"""Solar radiation force and torque on a facet model: numpy (analysis) and numba (right-hand side).

Per facet with outward normal n, area A, Sun direction s (unit, body -> Sun) and mu = n . s > 0
(a ``two_sided`` facet lit from behind is treated with n -> -n, which also swaps its front and
back emissivities), the force is

    F = -P A mu [ (1 - rho_s) s + ( 2 rho_s mu + 2/3 rho_d + 2/3 alpha f ) n ]

with the absorbed (alpha), specular (rho_s) and Lambertian diffuse (rho_d) parts, and the absorbed
flux re-emitted at once as Lambertian thermal radiation, split between the facet's front and back
in proportion to their emissivities: net fraction f = (eps_f - eps_b)/(eps_f + eps_b) leaves
through the front. The torque about the centre of mass is sum c x F with c the facet centroid
(uniform pressure on a flat facet acts at its centroid). Self-shadowing between facets enters as
an illumination fraction per facet (:mod:`spinevo.environment.shadowing`) scaling its intercepted
flux, applied at the centroid (the lit part's own centre is not tracked: a partly shaded facet's
torque arm is approximate).

The solar pressure at distance r is P = (Phi / c) (1 AU / r)^2 with Phi = 1361 W/m^2 at 1 AU.

References
----------
Montenbruck, O. & Gill, E. (2000), *Satellite Orbits*, Springer, §3.4 (facet SRP force).
Rubincam, D. P. (2000), Icarus 148:2 (YORP: thermal re-emission torque).
Prša, A. et al. (2016), AJ 152:41 — IAU 2015 Resolution B3: nominal total solar irradiance
1361 W/m^2. IAU 2012 Resolution B2: 1 au = 149 597 870 700 m. c = 299 792 458 m/s (SI).
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["SOLAR_IRRADIANCE_1AU", "SPEED_OF_LIGHT", "AU", "P_1AU", "SRP_COLS", "NO_SHADOW", "solar_pressure",
           "srp_force_torque", "srp_kernel_array", "srp_force_torque_nb", "srp_torque_nb",
           "srp_torque_split_nb", "srp_kink_delta_nb", "N_POLY", "srp_branch_poly_nb", "srp_torque_poly_nb"]

#: nominal total solar irradiance at 1 au [W/m^2] (IAU 2015 Resolution B3)
SOLAR_IRRADIANCE_1AU = 1361.0
#: [m/s] (exact, SI)
SPEED_OF_LIGHT = 299_792_458.0
#: astronomical unit [m] (exact, IAU 2012 Resolution B2)
AU = 149_597_870_700.0
#: solar radiation pressure at 1 au [N/m^2] (= 4.5398e-6)
P_1AU = SOLAR_IRRADIANCE_1AU / SPEED_OF_LIGHT


def solar_pressure(r_m):
    """Solar radiation pressure P = (Phi/c) (1 au / r)^2 [N/m^2] at Sun distance ``r_m`` [m]."""
    r = np.asarray(r_m, float)
    return P_1AU * (AU / r) ** 2


def srp_force_torque(facets, s_B, pressure=P_1AU, fraction=None):
    """Solar radiation force and torque on ``facets`` for Sun directions ``s_B``.

    Parameters
    ----------
    facets : spinevo.environment.facets.FacetModel
    s_B : array_like, shape (3,) or (m, 3)
        Unit vectors from the body to the Sun, body frame (normalised here).
    pressure : float or array_like (m,)
        Solar radiation pressure [N/m^2] (0 in umbra).
    fraction : array_like (k,) or (m, k), optional
        Illumination fraction of each facet (self-shadowing, :mod:`spinevo.environment.shadowing`);
        None: every facet fully lit.

    Returns
    -------
    F_B, tau_B : ndarray, shape (3,) or (m, 3)
        Force [N] and torque about the centre of mass [N m], body frame.
    """
    s = np.asarray(s_B, float)
    single = s.ndim == 1
    s = np.atleast_2d(s)
    s = s / np.linalg.norm(s, axis=1, keepdims=True)
    P = np.broadcast_to(np.asarray(pressure, float), (s.shape[0],))
    n = facets.normal_B                                   # (k, 3)
    mu = s @ n.T                                          # (m, k)
    sign = np.where((mu < 0) & facets.two_sided[None, :], -1.0, 1.0)
    mu = mu * sign
    lit = mu > 0
    mu = np.where(lit, mu, 0.0)
    f = facets.thermal_asymmetry[None, :] * sign
    pa = P[:, None] * facets.area[None, :] * mu           # (m, k) intercepted momentum flux [N]
    if fraction is not None:
        pa = pa * np.broadcast_to(np.asarray(fraction, float), pa.shape)
    cs = pa * (1.0 - facets.rho_s)[None, :]
    cn = pa * (2.0 * facets.rho_s[None, :] * mu + (2.0 / 3.0) * (facets.rho_d[None, :] + facets.alpha[None, :] * f)) * sign
    # per-facet force = -(cs s + cn n)
    F_k = -(cs[:, :, None] * s[:, None, :] + cn[:, :, None] * n[None, :, :])
    F = F_k.sum(axis=1)
    tau = np.cross(facets.centroid_B[None, :, :], F_k).sum(axis=1)
    if single:
        return F[0], tau[0]
    return F, tau


#: columns of :func:`srp_kernel_array` (the optics folded into per-facet constants)
SRP_COLS = 14


def srp_kernel_array(facets) -> np.ndarray:
    """The facets as the (n, :data:`SRP_COLS`) C-contiguous array of the compiled kernels.

    Per facet k, with the optics folded in so that the kernel does a few multiply-adds per lit facet:
    columns 0-2 the normal n_k, 3 the two-sided flag, 4-6 the centroid c_k [m], 7 A_k (1 - rho_s)
    [m^2], 8 2 A_k rho_s, 9 (2/3) A_k rho_d, 10 (2/3) A_k alpha_k f_k (thermal re-emission through the
    front, f the emissivity asymmetry), 11-13 the lever arm c_k x n_k [m]. The force on a lit facet
    (mu = n_k . s > 0, or a two-sided facet lit from behind with sg = -1) is then
    F_k = -P L_k mu [col7 s + sg (col8 mu + col9 + sg col10) n_k] (L_k its illumination fraction).
    """
    A = np.asarray(facets.area, float)
    return np.ascontiguousarray(np.column_stack([
        facets.normal_B, facets.two_sided.astype(float), facets.centroid_B, A * (1.0 - facets.rho_s),
        2.0 * A * facets.rho_s, (2.0 / 3.0) * A * facets.rho_d, (2.0 / 3.0) * A * facets.alpha * facets.thermal_asymmetry,
        np.cross(facets.centroid_B, facets.normal_B)]))


#: a shadow table of length 0: every facet fully lit (see :func:`srp_torque_nb`)
NO_SHADOW = np.zeros(0)


@numba.njit(cache=True, inline="always")
def _shadow_weights_nb(s0, s1, s2, sh):
    """Bilinear weights and the four row offsets of the shadow table ``sh`` at the unit direction s.

    Cell and weights as :meth:`spinevo.environment.shadowing.ShadowTable.fraction` (tests compare).
    """
    nt = int(sh[0])
    npp = int(sh[1])
    nf = int(sh[2])
    x = math.acos(min(1.0, max(-1.0, s2))) / math.pi * (nt - 1)
    ph = math.atan2(s1, s0)
    if ph < 0.0:
        ph += 2.0 * math.pi
    y = ph / (2.0 * math.pi) * npp
    i = int(math.floor(x))
    if i > nt - 2:
        i = nt - 2
    if i < 0:
        i = 0
    jf = math.floor(y)
    j = int(jf) % npp
    a = x - i
    b = y - jf
    j1 = (j + 1) % npp
    return ((1.0 - a) * (1.0 - b), (1.0 - a) * b, a * (1.0 - b), a * b,
            3 + (i * npp + j) * nf, 3 + (i * npp + j1) * nf, 3 + ((i + 1) * npp + j) * nf, 3 + ((i + 1) * npp + j1) * nf)


@numba.njit(cache=True, _nrt=False)
def srp_torque_nb(fac, s0, s1, s2, P, sh):
    """Torque about the centre of mass [N m] as a tuple, for a unit Sun direction s (body frame).

    ``fac`` is :func:`srp_kernel_array` (k, :data:`SRP_COLS`); ``P`` the pressure [N/m^2]; ``sh`` the
    self-shadowing table (:meth:`spinevo.environment.shadowing.ShadowTable.kernel_array`: each
    facet's flux times its illumination fraction, interpolated bilinearly in (theta, phi) of s), or
    :data:`NO_SHADOW` (length 0) for every facet fully lit. Allocation-free twin of
    :func:`srp_force_torque` (tests compare them). With F_k = -P (a_k s + b_k n_k) the sum of
    c_k x F_k is -P [(sum a_k c_k) x s + sum b_k (c_k x n_k)]: two 3-vector accumulations per lit
    facet and one cross product at the end.
    """
    shadowed = sh.shape[0] > 0
    w00 = w01 = w10 = w11 = 0.0
    r00 = r01 = r10 = r11 = 0
    if shadowed:
        w00, w01, w10, w11, r00, r01, r10, r11 = _shadow_weights_nb(s0, s1, s2, sh)
    a0 = a1 = a2 = m0 = m1 = m2 = 0.0  # the two sums: sum a_k c_k and sum b_k (c_k x n_k)
    for k in range(fac.shape[0]):
        mu = fac[k, 0] * s0 + fac[k, 1] * s1 + fac[k, 2] * s2
        lit, cs, cn = _lit_coefficients_nb(fac, k, mu)
        if not lit:
            continue
        if shadowed:
            f = w00 * sh[r00 + k] + w01 * sh[r01 + k] + w10 * sh[r10 + k] + w11 * sh[r11 + k]
            cs *= f
            cn *= f
        a0, a1, a2, m0, m1, m2 = _accumulate_nb(fac, k, cs, cn, a0, a1, a2, m0, m1, m2)
    return _torque_of_sums_nb(P, s0, s1, s2, a0, a1, a2, m0, m1, m2)


@numba.njit(cache=True, inline="always")
def _lit_coefficients_nb(fac, k, mu):
    """(lit, a_k, b_k) per unit pressure of facet k at mu = n_k . s: its force is -(a_k s + b_k n_k);
    unlit (False, 0, 0) at mu = 0 and on the back of a one-sided facet."""
    sg = 1.0
    if mu <= 0.0:
        if mu == 0.0 or fac[k, 3] == 0.0:
            return False, 0.0, 0.0
        sg = -1.0
        mu = -mu
    return True, mu * fac[k, 7], sg * mu * (fac[k, 8] * mu + fac[k, 9] + sg * fac[k, 10])


@numba.njit(cache=True, inline="always")
def _accumulate_nb(fac, k, cs, cn, a0, a1, a2, m0, m1, m2):
    """The two sums of :func:`srp_torque_nb` with facet k's (a_k, b_k) = (cs, cn) added."""
    return (a0 + cs * fac[k, 4], a1 + cs * fac[k, 5], a2 + cs * fac[k, 6],
            m0 + cn * fac[k, 11], m1 + cn * fac[k, 12], m2 + cn * fac[k, 13])


@numba.njit(cache=True, inline="always")
def _torque_of_sums_nb(P, s0, s1, s2, a0, a1, a2, m0, m1, m2):
    """-P [(sum a_k c_k) x s + sum b_k (c_k x n_k)] as a tuple."""
    return -P * ((a1 * s2 - a2 * s1) + m0), -P * ((a2 * s0 - a0 * s2) + m1), -P * ((a0 * s1 - a1 * s0) + m2)


@numba.njit(cache=True)
def srp_force_torque_nb(fac, s, P, out):
    """Force and torque for a unit Sun direction ``s`` (3,) into ``out`` (6,) = (F_B, tau_B); ``fac`` as
    :func:`srp_torque_nb` (no self-shadowing)."""
    for i in range(6):
        out[i] = 0.0
    for k in range(fac.shape[0]):
        n0, n1, n2 = fac[k, 0], fac[k, 1], fac[k, 2]
        lit, cs, cn = _lit_coefficients_nb(fac, k, n0 * s[0] + n1 * s[1] + n2 * s[2])
        if not lit:
            continue
        cs *= P
        cn *= P
        f0 = -(cs * s[0] + cn * n0)
        f1 = -(cs * s[1] + cn * n1)
        f2 = -(cs * s[2] + cn * n2)
        c0, c1, c2 = fac[k, 4], fac[k, 5], fac[k, 6]
        out[0] += f0
        out[1] += f1
        out[2] += f2
        out[3] += c1 * f2 - c2 * f1
        out[4] += c2 * f0 - c0 * f2
        out[5] += c0 * f1 - c1 * f0


@numba.njit(cache=True, _nrt=False)
def srp_torque_split_nb(fac, s0, s1, s2, P, mask):
    """Torque [N m] as :func:`srp_torque_nb` (no self-shadowing), with the facets where ``mask[k] != 0``
    reduced to the smooth branch that holds on their dark side.

    Each facet's torque is tau_k(s) = Phi_k^-(s) + [mu_k > 0] Delta_k(s) with two polynomials in s:
    Phi^- the branch of the dark side (0 for a one-sided facet, the back-lit formula continued to
    mu > 0 for a two-sided one) and Delta = Phi^+ - Phi^- (:func:`srp_kink_delta_nb`), which vanishes
    at mu = 0. A masked facet contributes Phi^- only, a function without the kink at mu = 0, so that
    the full integrator can step a smooth right-hand side across the facet's terminator and add the
    [mu > 0] Delta part as an exact quadrature (spinevo.evolve.full).
    """
    a0 = a1 = a2 = m0 = m1 = m2 = 0.0  # the two sums: sum a_k c_k and sum b_k (c_k x n_k)
    for k in range(fac.shape[0]):
        mu = fac[k, 0] * s0 + fac[k, 1] * s1 + fac[k, 2] * s2
        if mask[k] != 0.0:
            if fac[k, 3] == 0.0:
                continue
            # the back-lit branch as a polynomial in mu (valid for either sign): sg = -1, |mu| = -mu
            cs = -mu * fac[k, 7]
            cn = mu * (-fac[k, 8] * mu + fac[k, 9] - fac[k, 10])
        else:
            lit, cs, cn = _lit_coefficients_nb(fac, k, mu)
            if not lit:
                continue
        a0, a1, a2, m0, m1, m2 = _accumulate_nb(fac, k, cs, cn, a0, a1, a2, m0, m1, m2)
    return _torque_of_sums_nb(P, s0, s1, s2, a0, a1, a2, m0, m1, m2)


@numba.njit(cache=True, inline="always")
def srp_kink_delta_nb(fac, k, s0, s1, s2):
    """Delta_k(s) = Phi_k^+(s) - Phi_k^-(s) per unit pressure [m^3] as a tuple (see :func:`srp_torque_split_nb`):
    the torque facet k adds while its front is lit, minus the smooth branch the masked right-hand side keeps."""
    mu = fac[k, 0] * s0 + fac[k, 1] * s1 + fac[k, 2] * s2
    if fac[k, 3] == 0.0:
        cs = mu * fac[k, 7]
        cn = mu * (fac[k, 8] * mu + fac[k, 9] + fac[k, 10])
    else:
        cs = 2.0 * mu * fac[k, 7]
        cn = 2.0 * mu * (fac[k, 8] * mu + fac[k, 10])
    c0, c1, c2 = cs * fac[k, 4], cs * fac[k, 5], cs * fac[k, 6]
    return (-((c1 * s2 - c2 * s1) + cn * fac[k, 11]), -((c2 * s0 - c0 * s2) + cn * fac[k, 12]),
            -((c0 * s1 - c1 * s0) + cn * fac[k, 13]))


#: length of the coefficient array of :func:`srp_branch_poly_nb`
N_POLY = 36


@numba.njit(cache=True, inline="always")
def _add_outer_nb(cf, o, a0, a1, a2, n0, n1, n2):
    """cf[o:o + 9] += the outer product a n^T, row-major."""
    cf[o] += a0 * n0
    cf[o + 1] += a0 * n1
    cf[o + 2] += a0 * n2
    cf[o + 3] += a1 * n0
    cf[o + 4] += a1 * n1
    cf[o + 5] += a1 * n2
    cf[o + 6] += a2 * n0
    cf[o + 7] += a2 * n1
    cf[o + 8] += a2 * n2


@numba.njit(cache=True, _nrt=False)
def srp_branch_poly_nb(fac, s0, s1, s2, mask, cf):
    """The facet sum of :func:`srp_torque_split_nb` with every facet held on one branch, as the coefficients
    ``cf`` (:data:`N_POLY`,) of a polynomial in the Sun direction (:func:`srp_torque_poly_nb`).

    A facet with ``mask[k] != 0`` is on its dark-side branch Phi^- as in :func:`srp_torque_split_nb`; any
    other is on the branch of its side of the terminator at the unit direction s (front lit, back lit, or
    dark). On each branch a facet's coefficients are polynomials in mu = n_k . s: with sigma = +1 (front),
    -1 (back; the dark-side branch of a two-sided facet) or 0 (dark), a_k = sigma col7 mu and
    b_k = sigma col8 mu^2 + (col9 + sigma col10) mu, so the torque per unit pressure is

        -tau / P = (Ma s') x s' + Ml s' + (s'^T Q_i s')_i,
        Ma = sum sigma col7 c_k n_k^T,  Ml = sum (col9 + sigma col10) l_k n_k^T,  Q_i = sum sigma col8 l_k,i n_k n_k^T

    (l_k = c_k x n_k). For every s' at which no unmasked facet has crossed its terminator from its side at s,
    this is the facet sum itself (equal to rounding); the full integrator builds it once per step
    (spinevo.evolve.full), whose unmasked facets are those predicted to keep their side over the step
    (and checked at its end: a step across whose end a facet changed side is redone with it masked). Layout of ``cf``: Ma (9,
    row-major), Ml (9), then per component i the upper triangle of Q_i (00, 01, 02, 11, 12, 22; off-diagonal
    entries doubled).
    """
    for i in range(N_POLY):
        cf[i] = 0.0
    for k in range(fac.shape[0]):
        n0, n1, n2 = fac[k, 0], fac[k, 1], fac[k, 2]
        if mask[k] != 0.0:
            if fac[k, 3] == 0.0:
                continue
            sg = -1.0
        else:
            mu = n0 * s0 + n1 * s1 + n2 * s2
            if mu > 0.0:
                sg = 1.0
            elif mu < 0.0 and fac[k, 3] != 0.0:
                sg = -1.0
            else:
                continue
        ca = sg * fac[k, 7]
        cl = fac[k, 9] + sg * fac[k, 10]
        cq = sg * fac[k, 8]
        c0, c1, c2 = ca * fac[k, 4], ca * fac[k, 5], ca * fac[k, 6]
        l0, l1, l2 = fac[k, 11], fac[k, 12], fac[k, 13]
        _add_outer_nb(cf, 0, c0, c1, c2, n0, n1, n2)
        _add_outer_nb(cf, 9, cl * l0, cl * l1, cl * l2, n0, n1, n2)
        q00, q01, q02 = n0 * n0, 2.0 * n0 * n1, 2.0 * n0 * n2
        q11, q12, q22 = n1 * n1, 2.0 * n1 * n2, n2 * n2
        for i in range(3):
            w = cq * fac[k, 11 + i]
            o = 18 + 6 * i
            cf[o] += w * q00
            cf[o + 1] += w * q01
            cf[o + 2] += w * q02
            cf[o + 3] += w * q11
            cf[o + 4] += w * q12
            cf[o + 5] += w * q22


@numba.njit(cache=True, inline="always")
def srp_torque_poly_nb(cf, s0, s1, s2, P):
    """Torque [N m] as a tuple of the branch polynomial ``cf`` (:func:`srp_branch_poly_nb`) at the unit
    direction s (body frame) and pressure P [N/m^2]."""
    a0 = cf[0] * s0 + cf[1] * s1 + cf[2] * s2
    a1 = cf[3] * s0 + cf[4] * s1 + cf[5] * s2
    a2 = cf[6] * s0 + cf[7] * s1 + cf[8] * s2
    x00, x01, x02, x11, x12, x22 = s0 * s0, s0 * s1, s0 * s2, s1 * s1, s1 * s2, s2 * s2
    r0 = cf[9] * s0 + cf[10] * s1 + cf[11] * s2 + (cf[18] * x00 + cf[19] * x01 + cf[20] * x02 + cf[21] * x11
                                                  + cf[22] * x12 + cf[23] * x22)
    r1 = cf[12] * s0 + cf[13] * s1 + cf[14] * s2 + (cf[24] * x00 + cf[25] * x01 + cf[26] * x02 + cf[27] * x11
                                                   + cf[28] * x12 + cf[29] * x22)
    r2 = cf[15] * s0 + cf[16] * s1 + cf[17] * s2 + (cf[30] * x00 + cf[31] * x01 + cf[32] * x02 + cf[33] * x11
                                                   + cf[34] * x12 + cf[35] * x22)
    return _torque_of_sums_nb(P, s0, s1, s2, a0, a1, a2, r0, r1, r2)

"""Sunlight reflected by a facet model toward an observer: flux [W/m^2] and apparent magnitude.

Each facet of :class:`spinevo.environment.facets.FacetModel` (the same facets as the solar
torque) reflects the solar irradiance ``E`` [W/m^2] it receives with a BRDF of a Lambertian part and
a specular lobe. With unit vectors ``s`` (body -> Sun) and ``o`` (body -> observer) in the body
frame B, ``mu0 = n . s`` and ``mu = n . o`` both > 0 (lit and seen; a ``two_sided`` facet lit *and*
seen from behind is treated with ``n -> -n``), the flux at an observer at range ``d`` is

    F = (E / d^2) sum_k A_k nu_k mu0_k mu_k f_k,      f = rho_d / pi + rho_s (m + 2)/(2 pi) cos^m(beta)

with ``cos(beta) = max(0, r . o)``, ``r = 2 mu0 n - s`` the mirror direction of the Sun, ``m`` the
lobe exponent and ``nu_k`` an optional per-facet illumination fraction (self-shadowing hook, 1 by
default). The sum over facets is compiled (numba, one pass over samples x facets without
temporaries); :func:`reflected_flux_reference` is the same sum in numpy arrays, for tests.

Choice of the specular lobe: the energy-normalised (modified) Phong lobe of Lafortune & Willems
(1994). The facets carry a single specular reflectance ``rho_s`` and no roughness or refractive
index, which Cook–Torrance (1982) and Ashikhmin–Shirley (2000) need for their microfacet
distribution and Fresnel term; the normalised Phong lobe has one shape parameter (``m``: the lobe
half-width at half maximum is about ``sqrt(2 ln 2 / m)`` rad) and a closed-form energy budget.
With the factor ``(m + 2)/(2 pi)`` its directional-hemispherical reflectance is exactly ``rho_s``
at normal incidence and below ``rho_s`` at oblique incidence (the lobe is clipped by the facet's
horizon), so a facet never reflects more than ``rho_s + rho_d`` of what it receives: energy is
conserved (tested). ``m -> infinity`` is the mirror of the solar radiation torque
(:mod:`spinevo.environment.srp`); a finite ``m`` stands for the crinkled MLI and panel surfaces of
a real satellite and makes glints last long enough to be sampled. Grey surfaces: the BRDF and
``rho`` are wavelength-independent, so the magnitude is the Sun's magnitude shifted by the flux
ratio (no colour terms).

Magnitude: ``m_app = M_SUN_V - 2.5 log10(F / SOLAR_IRRADIANCE_1AU)`` with the Sun's apparent V
magnitude ``M_SUN_V = -26.76`` (Willmer 2018) and its total irradiance at 1 au.
No self-shadowing or mutual reflections between facets unless ``illumination`` is given.

References
----------
Lafortune, E. P. & Willems, Y. D. (1994), "Using the modified Phong reflectance model for
physically based rendering", report CW 197, KU Leuven. Cook, R. L. & Torrance, K. E. (1982), ACM
TOG 1:7. Ashikhmin, M. & Shirley, P. (2000), J. Graphics Tools 5:25. Willmer, C. N. A. (2018),
ApJS 236:47, Table 3 (the Sun's apparent V magnitude -26.76). IAU 2015 Resolution B3 (1361 W/m^2).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from spinevo.environment.srp import AU, SOLAR_IRRADIANCE_1AU
from spinevo.errors import check

__all__ = ["M_SUN_V", "DEFAULT_LOBE_EXPONENT", "facet_brdf", "reflected_flux", "apparent_magnitude",
           "directional_albedo", "solar_irradiance", "reflected_flux_reference"]

#: apparent V magnitude of the Sun (Willmer 2018, ApJS 236:47, Table 3)
M_SUN_V = -26.76

#: default Phong lobe exponent m: half-width at half maximum sqrt(2 ln 2 / m) = 6.7 deg (an
#: ASSUMPTION for crinkled blankets and panel cover glass, not a measurement of GOES-8)
DEFAULT_LOBE_EXPONENT = 100.0


def solar_irradiance(r_sun_m) -> np.ndarray:
    """Solar irradiance E = 1361 W/m^2 (1 au / r)^2 at Sun distance ``r_sun_m`` [m]."""
    r = np.asarray(r_sun_m, float)
    return SOLAR_IRRADIANCE_1AU * (AU / r) ** 2


def _unit_rows(v, name: str) -> np.ndarray:
    v = np.atleast_2d(np.asarray(v, float))
    check(v.ndim == 2 and v.shape[1] == 3, name, v.shape, "unit vectors of shape (3,) or (samples, 3)")
    n = np.linalg.norm(v, axis=1)
    check(bool(np.all(np.isfinite(n)) and np.all(n > 0)), name, "zero or non-finite rows", "non-zero vectors")
    return v / n[:, None]


def facet_brdf(mu0, mu, cos_beta, rho_s, rho_d, exponent=DEFAULT_LOBE_EXPONENT):
    """BRDF [1/sr] of the Lambert + normalised-Phong surface (arrays broadcast).

    Parameters
    ----------
    mu0, mu : array_like
        Cosines of the incidence and emergence angles (the BRDF is zero unless both are > 0).
    cos_beta : array_like
        Cosine of the angle between the mirror direction of the Sun and the observer.
    rho_s, rho_d : array_like
        Specular and diffuse reflectances.
    exponent : float
        Phong lobe exponent m (> 0).

    Returns
    -------
    ndarray
        ``rho_d / pi + rho_s (m + 2) / (2 pi) max(0, cos_beta)^m`` where lit and seen, else 0.
    """
    mu0, mu = np.asarray(mu0, float), np.asarray(mu, float)
    lobe = np.power(np.maximum(np.asarray(cos_beta, float), 0.0), exponent)
    f = np.asarray(rho_d) / math.pi + np.asarray(rho_s) * (exponent + 2.0) / (2.0 * math.pi) * lobe
    return np.where((mu0 > 0) & (mu > 0), f, 0.0)


def reflected_flux(facets, s_B, o_B, irradiance, range_m, *, exponent: float = DEFAULT_LOBE_EXPONENT,
                   illumination=None) -> np.ndarray:
    """Flux [W/m^2] reflected by ``facets`` at an observer, per sample.

    Parameters
    ----------
    facets : spinevo.environment.facets.FacetModel
    s_B, o_B : array_like (3,) or (N, 3)
        Directions from the body to the Sun and to the observer, body frame B (normalised here).
    irradiance : float or array_like (N,)
        Solar irradiance at the satellite [W/m^2], Earth's shadow included (0 in umbra).
    range_m : float or array_like (N,)
        Distance from the satellite to the observer [m], > 0.
    exponent : float
        Phong lobe exponent (see the module notes), > 0.
    illumination : None, array_like (n,) or (N, n), or callable
        Optional lit fraction of each facet (self-shadowing): an array, or a callable
        ``illumination(s_B) -> (N, n)`` of the Sun directions. Default: every facet fully lit
        when it faces the Sun.

    Returns
    -------
    ndarray (N,)
    """
    s = _unit_rows(s_B, "s_B")
    o = _unit_rows(o_B, "o_B")
    check(s.shape == o.shape or s.shape[0] == 1 or o.shape[0] == 1, "s_B/o_B", (s.shape, o.shape),
          "the same number of samples")
    check(isinstance(exponent, (int, float)) and math.isfinite(exponent) and exponent > 0, "exponent",
          exponent, "a Phong lobe exponent > 0")
    d = np.asarray(range_m, float)
    check(bool(np.all(np.isfinite(d)) and np.all(d > 0)), "range_m", d, "distances > 0 m")
    E = np.asarray(irradiance, float)
    check(bool(np.all(np.isfinite(E)) and np.all(E >= 0)), "irradiance", E, "irradiances >= 0 W/m^2")
    N = max(s.shape[0], o.shape[0])
    s = np.ascontiguousarray(np.broadcast_to(s, (N, 3)))
    o = np.ascontiguousarray(np.broadcast_to(o, (N, 3)))
    if illumination is None:
        nu = np.ones((1, facets.n))
    else:
        nu = illumination(s) if callable(illumination) else illumination
        nu = np.atleast_2d(np.asarray(nu, float))
        check(nu.shape in ((1, facets.n), (N, facets.n)), "illumination", nu.shape,
              f"lit fractions of shape ({facets.n},) or ({N}, {facets.n})")
        check(bool(np.all((nu >= 0) & (nu <= 1))), "illumination", "values outside [0, 1]",
              "lit fractions in [0, 1] per facet")
    E = np.ascontiguousarray(np.broadcast_to(E, (N,)))
    d = np.ascontiguousarray(np.broadcast_to(d, (N,)))
    out = np.empty(N)
    _flux_nb(facets.area, np.ascontiguousarray(facets.normal_B), facets.rho_s, facets.rho_d,
             facets.two_sided.astype(np.bool_), s, o, E, d, float(exponent), np.ascontiguousarray(nu), out)
    return out


def reflected_flux_reference(facets, s_B, o_B, irradiance, range_m, *, exponent: float = DEFAULT_LOBE_EXPONENT):
    """:func:`reflected_flux` written with numpy arrays (samples, facets) and :func:`facet_brdf`
    (an independent implementation for tests; ~10x slower)."""
    s = _unit_rows(s_B, "s_B")
    o = _unit_rows(o_B, "o_B")
    nrm = facets.normal_B
    mu0 = s @ nrm.T
    mu = o @ nrm.T
    flip = facets.two_sided[None, :] & (mu0 < 0) & (mu < 0)
    sign = np.where(flip, -1.0, 1.0)
    mu0, mu = mu0 * sign, mu * sign
    so = np.einsum("ij,ij->i", *np.broadcast_arrays(s, o))
    f = facet_brdf(mu0, mu, 2.0 * mu0 * mu - so[:, None], facets.rho_s[None, :], facets.rho_d[None, :], exponent)
    return np.asarray(irradiance, float) * (facets.area[None, :] * mu0 * mu * f).sum(axis=1) / np.asarray(range_m) ** 2


@numba.njit(cache=True)
def _flux_nb(area, normal, rho_s, rho_d, two_sided, s, o, E, d, m, nu, out):
    """Facet sum of :func:`reflected_flux` (one pass, no temporaries)."""
    n = area.size
    rows = nu.shape[0]
    inv_pi = 1.0 / math.pi
    lobe_norm = (m + 2.0) / (2.0 * math.pi)
    for i in range(s.shape[0]):
        sx, sy, sz = s[i, 0], s[i, 1], s[i, 2]
        ox, oy, oz = o[i, 0], o[i, 1], o[i, 2]
        so = sx * ox + sy * oy + sz * oz
        r = i if rows > 1 else 0
        acc = 0.0
        for k in range(n):
            mu0 = normal[k, 0] * sx + normal[k, 1] * sy + normal[k, 2] * sz
            mu = normal[k, 0] * ox + normal[k, 1] * oy + normal[k, 2] * oz
            if two_sided[k] and mu0 < 0.0 and mu < 0.0:
                mu0, mu = -mu0, -mu
            if mu0 <= 0.0 or mu <= 0.0:
                continue
            f = rho_d[k] * inv_pi
            if rho_s[k] > 0.0:
                cb = 2.0 * mu0 * mu - so
                if cb > 0.0:
                    f += rho_s[k] * lobe_norm * cb ** m
            acc += area[k] * mu0 * mu * f * nu[r, k]
        out[i] = E[i] * acc / (d[i] * d[i])


def apparent_magnitude(flux) -> np.ndarray:
    """Apparent magnitude ``M_SUN_V - 2.5 log10(F / 1361 W/m^2)`` (NaN where F <= 0 or NaN)."""
    F = np.asarray(flux, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        m = M_SUN_V - 2.5 * np.log10(F / SOLAR_IRRADIANCE_1AU)
    return np.where(F > 0, m, np.nan)


def directional_albedo(mu0: float, rho_s: float, rho_d: float, exponent: float = DEFAULT_LOBE_EXPONENT,
                       *, n_theta: int = 400, n_phi: int = 400) -> float:
    """Directional-hemispherical reflectance of the BRDF at incidence cosine ``mu0`` (quadrature).

    ``a(mu0) = integral over the hemisphere of f mu dOmega`` by Gauss–Legendre in mu and the
    trapezoid rule in azimuth (periodic: spectrally accurate); ``a <= rho_s + rho_d`` is the
    energy budget, with equality at normal incidence.
    """
    check(0 < mu0 <= 1, "mu0", mu0, "an incidence cosine in (0, 1]")
    x, w = np.polynomial.legendre.leggauss(int(n_theta))
    mu = 0.5 * (x + 1.0)
    wmu = 0.5 * w
    phi = 2.0 * math.pi * np.arange(int(n_phi)) / int(n_phi)
    st0 = math.sqrt(1.0 - mu0 * mu0)
    s = np.array([st0, 0.0, mu0])
    sin = np.sqrt(1.0 - mu * mu)
    o = np.stack(np.broadcast_arrays(sin[:, None] * np.cos(phi), sin[:, None] * np.sin(phi), mu[:, None]), -1)
    cos_beta = 2.0 * mu0 * o[..., 2] - o @ s
    f = facet_brdf(mu0, o[..., 2], cos_beta, rho_s, rho_d, exponent)
    return float(np.sum(f * mu[:, None] * wmu[:, None]) * (2.0 * math.pi / int(n_phi)))

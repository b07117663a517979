"""Reference bodies with closed-form solar radiation force and torque (for validation and benchmarks).

Flat plate, sphere (as a polyhedron, and as an exact quadrature), and a pinwheel of canted vanes,
each with its analytic force, torque or rotation-averaged spin torque.
"""

from __future__ import annotations

import math

import numpy as np

from spinevo.environment.facets import FacetModel
from spinevo.environment.optics import Optical
from spinevo.errors import check

__all__ = ["plate", "plate_force", "polyhedral_sphere", "quadrature_sphere", "sphere_force", "pinwheel",
           "pinwheel_spin_torque"]


def plate(normal, area, opt: Optical, *, center=(0.0, 0.0, 0.0), emis_back=0.0, two_sided=False,
          n_split: int = 1) -> FacetModel:
    """A square flat plate of ``area`` [m^2], split into ``n_split`` x ``n_split`` equal facets."""
    n = np.asarray(normal, float)
    n = n / np.linalg.norm(n)
    u = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    side = math.sqrt(area)
    m = int(n_split)
    g = (np.arange(m) + 0.5) / m - 0.5
    cen = np.asarray(center, float) + side * (g[:, None, None] * u + g[None, :, None] * v).reshape(-1, 3)
    k = m * m
    return FacetModel(np.full(k, area / k), np.tile(n, (k, 1)), cen, opt.rho_s, opt.rho_d, opt.emissivity,
                      emis_back, two_sided)


def plate_force(s, normal, area, opt: Optical, P, emis_back=0.0):
    """Closed-form SRP force [N] on a one-sided plate lit from its front (zero if unlit).

    F = -P A mu [(1 - rho_s) s + (2 rho_s mu + 2/3 rho_d + 2/3 alpha f) n], mu = n . s,
    f = (eps_f - eps_b)/(eps_f + eps_b).
    """
    s = np.asarray(s, float) / np.linalg.norm(s)
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    mu = float(n @ s)
    if mu <= 0:
        return np.zeros(3)
    e = opt.emissivity + emis_back
    f = (opt.emissivity - emis_back) / e if e > 0 else 0.0
    return -P * area * mu * ((1 - opt.rho_s) * s + (2 * opt.rho_s * mu + 2 / 3 * (opt.rho_d + opt.alpha * f)) * n)


def polyhedral_sphere(R, opt: Optical, n_lat: int, *, center=(0.0, 0.0, 0.0)) -> FacetModel:
    """The polyhedron inscribed in a sphere on an ``n_lat`` x 2 ``n_lat`` latitude-longitude grid.

    Each cell between two parallels and two meridians is a planar isosceles trapezoid (triangles at
    the poles); facets are one-sided, outward, heat leaving through each face (emis_back = 0).
    """
    check(int(n_lat) >= 2, "n_lat", n_lat, "an integer >= 2")
    th = np.linspace(0.0, np.pi, n_lat + 1)
    ph = np.linspace(0.0, 2 * np.pi, 2 * n_lat + 1)
    c0 = np.asarray(center, float)
    A, N, C = [], [], []
    for i in range(n_lat):
        for j in range(2 * n_lat):
            P = [R * np.array([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)])
                 for t, p in ((th[i], ph[j]), (th[i], ph[j + 1]), (th[i + 1], ph[j + 1]), (th[i + 1], ph[j]))]
            # polygon area vector and centroid by fan triangulation (degenerate pole edges drop out)
            av = np.zeros(3)
            cw = np.zeros(3)
            for k in (1, 2):
                tri = np.cross(P[k] - P[0], P[k + 1] - P[0]) / 2
                av += tri
                cw += np.linalg.norm(tri) * (P[0] + P[k] + P[k + 1]) / 3
            a = np.linalg.norm(av)
            A.append(a)
            N.append(av / a)
            C.append(c0 + cw / sum(np.linalg.norm(np.cross(P[k] - P[0], P[k + 1] - P[0]) / 2) for k in (1, 2)))
    return FacetModel(np.array(A), np.array(N), np.array(C), opt.rho_s, opt.rho_d, opt.emissivity, 0.0, False)


def quadrature_sphere(R, opt: Optical, s, *, n_mu: int = 4, n_phi: int = 8, center=(0.0, 0.0, 0.0)) -> FacetModel:
    """Sphere as small facets at Gauss–Legendre nodes in mu = n . s and uniform azimuths about ``s``.

    The SRP integrand over the lit hemisphere is a polynomial of degree <= 3 in mu times a
    trigonometric polynomial of degree <= 1 in azimuth, so ``n_mu >= 2`` nodes on [0, 1] (and the
    same on the dark side) with ``n_phi >= 3`` azimuths integrate it exactly: the facet sum equals
    the sphere's closed form to roundoff. The facets depend on ``s`` (a quadrature, not a shape).
    """
    s = np.asarray(s, float) / np.linalg.norm(s)
    u = np.cross(s, [1.0, 0.0, 0.0] if abs(s[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(s, u)
    x, w = np.polynomial.legendre.leggauss(int(n_mu))
    mu = np.concatenate([0.5 * (x + 1), -0.5 * (x + 1)])       # lit and dark hemispheres
    wm = np.concatenate([0.5 * w, 0.5 * w])
    phi = 2 * np.pi * (np.arange(n_phi) + 0.5) / n_phi
    MU, PHI = np.meshgrid(mu, phi, indexing="ij")
    W = np.repeat(wm[:, None], n_phi, axis=1) * (2 * np.pi / n_phi) * R * R   # dA = R^2 dmu dphi
    sin = np.sqrt(1 - MU ** 2)
    nrm = (MU[..., None] * s + sin[..., None] * (np.cos(PHI)[..., None] * u + np.sin(PHI)[..., None] * v)).reshape(-1, 3)
    return FacetModel(W.reshape(-1), nrm, np.asarray(center, float) + R * nrm, opt.rho_s, opt.rho_d, opt.emissivity,
                      0.0, False)


def sphere_force(s, R, opt: Optical, P):
    """Closed-form SRP force [N] on a sphere (uniform optics, heat leaving where absorbed).

    Integrating the facet force over the lit hemisphere (dA = 2 pi R^2 dmu):
    F = -P pi R^2 [1 + 4/9 (rho_d + alpha f)] s (f = 1, or 0 for eps = 0) — the specular part adds exactly what it removes
    from the absorbed one (Montenbruck & Gill 2000 §3.4: a specular sphere feels P pi R^2).
    The torque about a point at -d from the centre is d x F.
    """
    s = np.asarray(s, float) / np.linalg.norm(s)
    f = 1.0 if opt.emissivity > 0 else 0.0      # emis_back = 0: all heat through the face (none if eps = 0)
    return -P * math.pi * R * R * (1.0 + 4.0 / 9.0 * (opt.rho_d + opt.alpha * f)) * s


def pinwheel(n_vanes: int, radius, area, cant_deg, front: Optical, back: Optical) -> FacetModel:
    """``n_vanes`` square vanes at ``radius`` [m] in the x-y plane, each turned by ``cant_deg`` about its arm.

    Vane k: arm e_r = (cos psi_k, sin psi_k, 0), psi_k = 2 pi k / n, front normal
    n = cos(delta) z + sin(delta) e_t (e_t = z x e_r), a front and a back facet (the same windmill
    sense for every vane: C_n symmetry, no mirror plane containing z unless delta = 0).
    """
    d = math.radians(cant_deg)
    parts = []
    for k in range(int(n_vanes)):
        psi = 2 * math.pi * k / n_vanes
        er = np.array([math.cos(psi), math.sin(psi), 0.0])
        et = np.array([-math.sin(psi), math.cos(psi), 0.0])
        n = math.cos(d) * np.array([0.0, 0.0, 1.0]) + math.sin(d) * et
        parts.append(FacetModel([area, area], [n, -n], [radius * er, radius * er], [front.rho_s, back.rho_s],
                                [front.rho_d, back.rho_d], [front.emissivity, back.emissivity],
                                [back.emissivity, front.emissivity], False))
    return FacetModel.concatenate(parts)


def pinwheel_spin_torque(n_vanes, radius, area, cant_deg, front: Optical, back: Optical, P, beta_deg):
    """Rotation average of the spin torque tau_z [N m] of :func:`pinwheel` about z, Sun at ``beta_deg`` from +z.

    Valid while every front stays lit and every back dark, beta + |delta| < 90 deg: then
    mu = cos(d) cos(b) - sin(d) sin(b) sin(chi) > 0 over the phase chi, and averaging
    tau_z = r F . e_t over chi gives

    <tau_z> = -N P A r sin(d) [ (1 - rho_s) sin^2(b)/2 + 2 rho_s (cos^2 d cos^2 b + sin^2 d sin^2 b/2)
                                + 2/3 (rho_d + alpha f) cos(d) cos(b) ]

    with the front's optics and f = (eps_f - eps_b)/(eps_f + eps_b).
    """
    d = math.radians(cant_deg)
    b = math.radians(beta_deg)
    check(b + abs(d) < math.pi / 2 and b >= 0, "beta_deg + |cant_deg|", (beta_deg, cant_deg),
          "< 90 deg (every vane front lit through the rotation)")
    e = front.emissivity + back.emissivity
    f = (front.emissivity - back.emissivity) / e if e > 0 else 0.0
    sd, cd, sb, cb = math.sin(d), math.cos(d), math.sin(b), math.cos(b)
    return -n_vanes * P * area * radius * sd * ((1 - front.rho_s) * sb * sb / 2
                                               + 2 * front.rho_s * (cd * cd * cb * cb + sd * sd * sb * sb / 2)
                                               + 2 / 3 * (front.rho_d + front.alpha * f) * cd * cb)

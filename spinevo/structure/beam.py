"""The 12-DOF 3D Euler-Bernoulli frame element and its element-to-global rotation.

Local axes: x along the element from node 1 to node 2; the strip normal (thickness
direction) is local z; y = z x x completes the right-handed triad. Nodal DOFs, per node
and in this order: [ux, uy, uz, thx, thy, thz]; element DOFs are node 1 then node 2.

References
----------
.. [1] J. S. Przemieniecki, *Theory of Matrix Structural Analysis*, McGraw-Hill, 1968
   (Dover 1985), eqs. 5.116 (stiffness) and 11.41 (consistent mass) of the space frame
   element.
.. [2] W. McGuire, R. H. Gallagher, R. D. Ziemian, *Matrix Structural Analysis*, 2nd
   ed., Wiley, 2000, sec. 4.4 and 5.2 (transformation by direction cosines).
.. [3] Seed paper (AMOS 2019), Appendix 7.2, eqs. 26 (mass) and 27 (stiffness).
"""

from __future__ import annotations

import math

import numpy as np

from spinevo.errors import check
from spinevo.structure.material import Material, Section

__all__ = [
    "beam_element_matrices",
    "local_stiffness",
    "local_mass",
    "element_rotation",
    "transformation_matrix",
    "default_up",
    "VERTICAL_TOLERANCE",
]

VERTICAL_TOLERANCE = 1.0e-6
"""If |x_hat . Z_N| > 1 - VERTICAL_TOLERANCE the element counts as vertical (default-up rule)."""


def _check_length(L: float) -> float:
    ok = isinstance(L, (int, float, np.floating, np.integer)) and math.isfinite(float(L))
    check(ok and float(L) > 0.0, "L (element length)", L, "a finite length > 0 m")
    return float(L)


def local_stiffness(L: float, material: Material, section: Section) -> np.ndarray:
    """Stiffness matrix of the Euler-Bernoulli frame element in local axes.

    Parameters
    ----------
    L : float
        Element length [m].
    material : Material
    section : Section

    Returns
    -------
    K_e : ndarray, shape (12, 12)
        Symmetric stiffness [N/m, N, N m/rad in the respective blocks].

    Notes
    -----
    Axial EA/L, torsion GJ/L; bending in the x-y plane (uy, thz) with E Iz and in the
    x-z plane (uz, thy) with E Iy: 12EI/L^3, 6EI/L^2, 4EI/L, 2EI/L with the signs of
    Przemieniecki [1]_ (the x-z plane has opposite coupling signs because a positive
    thy rotates +z towards +x, i.e. thy = -duz/dx).

    Compared with the seed's eq. 27 [3]_ (as printed) the only entry that differs is
    row thz1 / column uy1, printed ``6 E Iy / L^2``: it must be ``6 E Iz / L^2`` (index
    slip; the printed matrix is not symmetric there). The seed also writes "L is total
    length" (it is the element length) and calls J an "area moment of inertia" (it is
    the St-Venant torsion constant).
    """
    L = _check_length(L)
    E, G = material.E, material.G
    A, Iy, Iz, J = section.area, section.Iy, section.Iz, section.J
    K = np.zeros((12, 12))
    ea, gj = E * A / L, G * J / L
    K[0, 0] = K[6, 6] = ea
    K[0, 6] = K[6, 0] = -ea
    K[3, 3] = K[9, 9] = gj
    K[3, 9] = K[9, 3] = -gj
    # bending in x-y plane: v = uy (1, 7), theta = thz (5, 11), theta = +dv/dx
    _bending_block(K, (1, 5, 7, 11), E * Iz, L, sign=+1.0)
    # bending in x-z plane: w = uz (2, 8), theta = thy (4, 10), theta = -dw/dx
    _bending_block(K, (2, 4, 8, 10), E * Iy, L, sign=-1.0)
    return K


def _bending_block(K: np.ndarray, idx: tuple[int, int, int, int], EI: float, L: float, sign: float) -> None:
    """Add the 4x4 Hermite bending stiffness on DOFs (w1, th1, w2, th2); sign = dw/dx = sign*th."""
    k = EI / L**3 * np.array(
        [
            [12.0, 6.0 * L, -12.0, 6.0 * L],
            [6.0 * L, 4.0 * L**2, -6.0 * L, 2.0 * L**2],
            [-12.0, -6.0 * L, 12.0, -6.0 * L],
            [6.0 * L, 2.0 * L**2, -6.0 * L, 4.0 * L**2],
        ]
    )
    s = np.array([1.0, sign, 1.0, sign])
    K[np.ix_(idx, idx)] += k * np.outer(s, s)


def local_mass(L: float, material: Material, section: Section) -> np.ndarray:
    """Consistent mass matrix of the Euler-Bernoulli frame element in local axes.

    Parameters
    ----------
    L : float
        Element length [m].
    material : Material
    section : Section

    Returns
    -------
    M_e : ndarray, shape (12, 12)
        Symmetric positive definite consistent mass [kg, kg m, kg m^2 blocks].

    Notes
    -----
    rho A L / 420 times: axial 140/70 (linear shape functions), bending 156, 22L, 54,
    13L, 4L^2, 3L^2 (cubic Hermite), and the torsional rotary inertia
    rho Ip L / 3 and rho Ip L / 6 (linear twist). Bending rotary inertia (the Rayleigh
    term rho I) is not included: this is the Euler-Bernoulli element of [1]_ and of the
    seed's eq. 26 [3]_. The seed's eq. 26 as printed agrees entry by entry with this
    matrix (checked in ``tests/structure/test_beam.py``).
    """
    L = _check_length(L)
    m = material.rho * section.area * L / 420.0
    M = np.zeros((12, 12))
    M[0, 0] = M[6, 6] = 140.0 * m
    M[0, 6] = M[6, 0] = 70.0 * m
    rp = material.rho * section.Ip * L
    M[3, 3] = M[9, 9] = rp / 3.0
    M[3, 9] = M[9, 3] = rp / 6.0
    for idx, sign in (((1, 5, 7, 11), +1.0), ((2, 4, 8, 10), -1.0)):
        mb = m * np.array(
            [
                [156.0, 22.0 * L, 54.0, -13.0 * L],
                [22.0 * L, 4.0 * L**2, 13.0 * L, -3.0 * L**2],
                [54.0, 13.0 * L, 156.0, -22.0 * L],
                [-13.0 * L, -3.0 * L**2, -22.0 * L, 4.0 * L**2],
            ]
        )
        s = np.array([1.0, sign, 1.0, sign])
        M[np.ix_(idx, idx)] += mb * np.outer(s, s)
    return M


def default_up(x_hat: np.ndarray) -> np.ndarray:
    """Reference "up" vector of an element when none is given.

    Global Z = [0, 0, 1], unless the element is vertical (``|x_hat . Z| > 1 - 1e-6``),
    then global X = [1, 0, 0].

    Parameters
    ----------
    x_hat : ndarray, shape (3,)
        Unit vector along the element.

    Returns
    -------
    up : ndarray, shape (3,)
    """
    if abs(x_hat[2]) > 1.0 - VERTICAL_TOLERANCE:
        return np.array([1.0, 0.0, 0.0])
    return np.array([0.0, 0.0, 1.0])


def element_rotation(p1: np.ndarray, p2: np.ndarray, up: np.ndarray | None = None) -> np.ndarray:
    """Direction-cosine matrix from global to element axes.

    Parameters
    ----------
    p1, p2 : ndarray, shape (3,)
        Node positions [m].
    up : ndarray, shape (3,), optional
        Reference vector fixing the strip normal (local z); must not be parallel to the
        element. Default: :func:`default_up`.

    Returns
    -------
    R : ndarray, shape (3, 3)
        Rows are the local unit vectors x, y, z in global components, so that
        ``v_local = R @ v_global``.

    Notes
    -----
    x = (p2 - p1)/|p2 - p1|; z = (up - (up.x) x)/|...| (Gram-Schmidt); y = z x x.
    """
    p1 = np.asarray(p1, dtype=float)
    p2 = np.asarray(p2, dtype=float)
    d = p2 - p1
    L = float(np.linalg.norm(d))
    check(L > 0.0 and math.isfinite(L), "element length |p2 - p1|", L, "a finite length > 0 m")
    x = d / L
    u = default_up(x) if up is None else np.asarray(up, dtype=float)
    check(u.shape == (3,) and bool(np.all(np.isfinite(u))), "up", up, "a finite 3-vector")
    z = u - np.dot(u, x) * x
    nz = float(np.linalg.norm(z))
    check(
        nz > 1.0e-8 * max(float(np.linalg.norm(u)), 1e-300),
        "up",
        up,
        f"a vector not parallel to the element axis {x.tolist()}",
    )
    z = z / nz
    y = np.cross(z, x)
    return np.vstack((x, y, z))


def transformation_matrix(R: np.ndarray) -> np.ndarray:
    """12x12 block-diagonal transformation T = diag(R, R, R, R), u_local = T u_global."""
    T = np.zeros((12, 12))
    for k in range(4):
        T[3 * k : 3 * k + 3, 3 * k : 3 * k + 3] = R
    return T


def beam_element_matrices(
    L: float, material: Material, section: Section, *, orientation: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and consistent mass of one 3D Euler-Bernoulli frame element.

    Parameters
    ----------
    L : float
        Element length [m] (the element's own length, not the structure's).
    material : Material
    section : Section
    orientation : ndarray, shape (3, 3), optional
        Direction-cosine matrix R from global to element axes (see
        :func:`element_rotation`). If given, the matrices are returned in global axes,
        ``T.T @ K_e @ T`` with ``T = diag(R, R, R, R)``; if None, in local axes.

    Returns
    -------
    K_e, M_e : ndarray, shape (12, 12)
        DOFs [ux1, uy1, uz1, thx1, thy1, thz1, ux2, ..., thz2].

    Notes
    -----
    See :func:`local_stiffness` and :func:`local_mass` for the entries and for the
    typos found in the seed's printed eqs. 26-27.
    """
    K = local_stiffness(L, material, section)
    M = local_mass(L, material, section)
    if orientation is None:
        return K, M
    R = np.asarray(orientation, dtype=float)
    check(R.shape == (3, 3), "orientation", getattr(R, "shape", R), "a (3, 3) rotation matrix")
    check(
        bool(np.allclose(R @ R.T, np.eye(3), atol=1e-10)) and np.linalg.det(R) > 0,
        "orientation",
        "matrix",
        "a proper orthonormal rotation matrix (R R^T = I, det R = +1)",
    )
    T = transformation_matrix(R)
    return T.T @ K @ T, T.T @ M @ T

"""Gauss-point cloud of a beam frame and the floating-frame (FFRF) inertia invariants.

Exudyn's reduced-order FFRF body describes a body by material points with lumped masses
and a displacement basis at those points. Our beam elements have 6 DOFs per node, which
Exudyn's FEM interface does not accept, so each element is represented by its Gauss
points: 4 along the axis (exact for the products of cubic Hermite functions, degree 6)
times 2 x 2 over the rectangular section (exact for the quadratic section moments). A
point (xi, y, z) of an element moves as

    u_x = u - y v' - z w',   u_y = v - z th_x,   u_z = w + y th_x        (local axes)

so the point displacements are ``T @ d`` for the beam DOFs d, and ``T^T diag(m) T`` is
the consistent mass *including* the bending rotary inertia of the section, which the
Euler–Bernoulli element omits (exactly the Rayleigh term rho I int N'^T N' dx; for the seed
strip 5e-4 of the mass matrix's norm, and the first four frequencies move by < 5e-5). The
modes are computed with this mass, so the reduced body is consistent. The cloud is built for
all elements at once and its mass product is formed sparse (a point moves with its element's
12 DOFs only).

numpy only (no Exudyn import here).

References
----------
.. [1] A. A. Shabana, *Dynamics of Multibody Systems*, 4th ed., Cambridge, 2013, ch. 5
   (floating frame of reference, inertia shape integrals).
.. [2] J. Gerstmayr, "Exudyn — a C++-based Python package for flexible multibody systems",
   Multibody System Dynamics 60, 2024 (ObjectFFRFreducedOrder invariants).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from spinevo.errors import check

__all__ = ["PointCloud", "point_cloud", "ffrf_invariants", "skew_columns"]

_G4 = np.array([-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526])
_W4 = np.array([0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538])
_G2 = 1.0 / np.sqrt(3.0)


@dataclass(frozen=True, eq=False)
class PointCloud:
    """Material points of a frame.

    Attributes
    ----------
    positions : ndarray, shape (n_p, 3)
        Undeformed positions [m] (frame axes).
    masses : ndarray, shape (n_p,)
        Lumped masses [kg].
    T : ndarray, shape (3 n_p, 6 n_nodes)
        Point displacements (stacked xyz) from the frame's beam DOFs.
    """

    positions: np.ndarray
    masses: np.ndarray
    T: np.ndarray

    def mass_matrix(self) -> np.ndarray:
        """Quadrature-equivalent consistent mass ``T^T diag(m) T``, shape (6n, 6n).

        Each point moves with the 12 DOFs of its element only, so the product is formed sparse
        (a dense one costs ~30x more and, on a busy machine, multithreaded BLAS far more still)."""
        from scipy import sparse

        Ts = sparse.csr_array(self.T)
        M = (Ts.T @ (Ts * np.repeat(self.masses, 3)[:, None])).toarray()
        return 0.5 * (M + M.T)


def _local_shape_rows(xi: np.ndarray, y: np.ndarray, z: np.ndarray, L: np.ndarray) -> np.ndarray:
    """(..., 3, 12) maps of local element DOFs to the local displacement of points (xi, y, z) of
    elements of length L (all four broadcast against each other)."""
    xi, y, z, L = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (xi, y, z, L)))
    N1, N2 = 1 - 3 * xi**2 + 2 * xi**3, L * (xi - 2 * xi**2 + xi**3)
    N3, N4 = 3 * xi**2 - 2 * xi**3, L * (-xi**2 + xi**3)
    dN1, dN2 = (-6 * xi + 6 * xi**2) / L, 1 - 4 * xi + 3 * xi**2
    dN3, dN4 = (6 * xi - 6 * xi**2) / L, -2 * xi + 3 * xi**2
    S = np.zeros(xi.shape + (3, 12))
    # v = N1 v1 + N2 thz1 + N3 v2 + N4 thz2 ; w = N1 w1 - N2 thy1 + N3 w2 - N4 thy2
    # u_x = u - y v' - z w',  u_y = v - z th_x,  u_z = w + y th_x
    S[..., 0, 0], S[..., 0, 6] = 1 - xi, xi
    S[..., 0, 1], S[..., 0, 5], S[..., 0, 7], S[..., 0, 11] = -y * dN1, -y * dN2, -y * dN3, -y * dN4
    S[..., 0, 2], S[..., 0, 4], S[..., 0, 8], S[..., 0, 10] = -z * dN1, z * dN2, -z * dN3, z * dN4
    S[..., 1, 1], S[..., 1, 5], S[..., 1, 7], S[..., 1, 11] = N1, N2, N3, N4
    S[..., 1, 3], S[..., 1, 9] = -z * (1 - xi), -z * xi
    S[..., 2, 2], S[..., 2, 4], S[..., 2, 8], S[..., 2, 10] = N1, -N2, N3, -N4
    S[..., 2, 3], S[..., 2, 9] = y * (1 - xi), y * xi
    return S


def point_cloud(frame) -> PointCloud:
    """Gauss-point cloud of a :class:`spinevo.structure.Frame` (see module notes).

    Lumped node masses become points at the nodes. Lumped node inertias are not
    representable by points without extra mass and are rejected.
    """
    check(getattr(frame, "node_inertias", None) is None, "frame.node_inertias",
          "set", "None for a flexible appendage (point clouds carry no rotary node inertia)")
    nodes = np.asarray(frame.nodes, dtype=float)
    elements = np.asarray(frame.elements)
    R = frame.element_rotations()                      # (m, 3, 3), rows: element axes
    L = frame.element_lengths()                        # (m,)
    rho, A = frame.material.rho, frame.section.area
    hb, ht = 0.5 * frame.section.width * _G2, 0.5 * frame.section.thickness * _G2
    n_dof, m = 6 * nodes.shape[0], elements.shape[0]
    # the 16 points of an element, in the order (axial Gauss point, y, z)
    xi = np.repeat(0.5 * (_G4 + 1.0), 4)
    y = np.tile(np.repeat([-hb, hb], 2), 4)
    z = np.tile([-ht, ht], 8)
    w = np.repeat(_W4, 4)
    S_loc = _local_shape_rows(xi[None, :], y[None, :], z[None, :], L[:, None])     # (m, 16, 3, 12)
    # global: R^T S_loc diag(R, R, R, R), i.e. R^T (3x3 block k of S_loc) R for each block k
    S = np.einsum("eba,epbkc,ecd->epakd", R, S_loc.reshape(m, 16, 3, 4, 3), R).reshape(m, 16, 3, 12)
    idx = np.concatenate([6 * elements[:, :1] + np.arange(6), 6 * elements[:, 1:] + np.arange(6)], axis=1)
    T_el = np.zeros((m, 16, 3, n_dof))
    T_el[np.arange(m)[:, None, None, None], np.arange(16)[None, :, None, None],
         np.arange(3)[None, None, :, None], idx[:, None, None, :]] = S
    a, b = nodes[elements[:, 0]], nodes[elements[:, 1]]
    pos = [(a[:, None, :] + xi[None, :, None] * (b - a)[:, None, :] + y[None, :, None] * R[:, None, 1, :]
            + z[None, :, None] * R[:, None, 2, :]).reshape(-1, 3)]
    mass = [(rho * A * L[:, None] * 0.5 * w[None, :] * 0.25).ravel()]
    rows = [T_el.reshape(-1, n_dof)]
    node_masses = getattr(frame, "node_masses", None)
    if node_masses is not None:
        for n, mn in enumerate(node_masses):
            if mn > 0:
                row = np.zeros((3, n_dof))
                row[:, 6 * n:6 * n + 3] = np.eye(3)
                rows.append(row)
                pos.append(nodes[n][None, :].copy())
                mass.append(np.array([float(mn)]))
    return PointCloud(positions=np.concatenate(pos), masses=np.concatenate(mass), T=np.vstack(rows))


def skew_columns(V: np.ndarray) -> np.ndarray:
    """Blockwise skew matrices of stacked 3-vectors.

    For V of shape (3 n_p, k) returns shape (3 n_p, 3 k): block (i, j) is the skew
    matrix of point i's vector in column j (``skew(a) b = a x b``).
    """
    n_p3, k = V.shape
    out = np.zeros((n_p3, 3 * k))
    a = V.reshape(-1, 3, k)
    blk = out.reshape(-1, 3, k, 3)
    blk[:, 0, :, 1] = -a[:, 2]
    blk[:, 0, :, 2] = a[:, 1]
    blk[:, 1, :, 0] = a[:, 2]
    blk[:, 1, :, 2] = -a[:, 0]
    blk[:, 2, :, 0] = -a[:, 1]
    blk[:, 2, :, 1] = a[:, 0]
    return out


def ffrf_invariants(positions: np.ndarray, masses: np.ndarray, Psi: np.ndarray) -> dict:
    """Inertia invariants of a reduced FFRF body with lumped point masses.

    Parameters
    ----------
    positions : ndarray, shape (n_p, 3)
        Reference positions in the body frame [m].
    masses : ndarray, shape (n_p,)
        [kg].
    Psi : ndarray, shape (3 n_p, n_r)
        Mode basis at the points.

    Returns
    -------
    dict
        Keys named as the ObjectFFRFreducedOrder parameters: ``mass``, ``inertia``
        (3, 3) about the frame origin, ``centerOfMass``, ``massMatrixReduced``,
        ``mPsiTildePsi``, ``mPsiTildePsiTilde``, ``mPhitTPsi``, ``mPhitTPsiTilde``,
        ``mXRefTildePsi``, ``mXRefTildePsiTilde``, ``referencePositions``.

    Notes
    -----
    With M = diag(m) (x3), Phit = [I; I; ...], X~ the stacked skew blocks of the
    positions and Psi~ of the mode columns: inertia = X~^T M X~, mass = sum m,
    chi = Phit^T M x / mass, and the coupling integrals Psi~^T M Psi, Psi~^T M Psi~,
    Phit^T M Psi, Phit^T M Psi~, X~^T M Psi, X~^T M Psi~ [2]_.
    """
    x = np.asarray(positions, dtype=float).reshape(-1)
    mm = np.repeat(np.asarray(masses, dtype=float), 3)
    Psi = np.asarray(Psi, dtype=float)
    Xt = skew_columns(x[:, None])
    Pt = skew_columns(Psi)
    MPsi = mm[:, None] * Psi
    MPt = mm[:, None] * Pt
    n_p = x.size // 3
    Phit = np.tile(np.eye(3), (n_p, 1))
    total = float(mm.sum() / 3.0)
    Mred = Psi.T @ MPsi
    return {
        "mass": total,
        "inertia": Xt.T @ (mm[:, None] * Xt),
        "centerOfMass": (Phit.T @ (mm * x)) / total,
        "massMatrixReduced": 0.5 * (Mred + Mred.T),
        "mPsiTildePsi": Pt.T @ MPsi,
        "mPsiTildePsiTilde": Pt.T @ MPt,
        "mPhitTPsi": Phit.T @ MPsi,
        "mPhitTPsiTilde": Phit.T @ MPt,
        "mXRefTildePsi": Xt.T @ MPsi,
        "mXRefTildePsiTilde": Xt.T @ MPt,
        "referencePositions": x,
    }

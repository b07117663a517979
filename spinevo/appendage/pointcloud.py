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
Euler–Bernoulli element omits (a relative difference ~ (b/L)^2/12, below 3e-4 for the
seed strip). The modes are computed with this mass, so the reduced body is consistent.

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
        """Quadrature-equivalent consistent mass ``T^T diag(m) T``, shape (6n, 6n)."""
        mm = np.repeat(self.masses, 3)
        M = self.T.T @ (mm[:, None] * self.T)
        return 0.5 * (M + M.T)


def _local_shape_rows(xi: float, y: float, z: float, L: float) -> np.ndarray:
    """(3, 12) map of local element DOFs to the local displacement of point (xi, y, z)."""
    N1, N2 = 1 - 3 * xi**2 + 2 * xi**3, L * (xi - 2 * xi**2 + xi**3)
    N3, N4 = 3 * xi**2 - 2 * xi**3, L * (-xi**2 + xi**3)
    dN1, dN2 = (-6 * xi + 6 * xi**2) / L, 1 - 4 * xi + 3 * xi**2
    dN3, dN4 = (6 * xi - 6 * xi**2) / L, -2 * xi + 3 * xi**2
    S = np.zeros((3, 12))
    # v = N1 v1 + N2 thz1 + N3 v2 + N4 thz2 ; w = N1 w1 - N2 thy1 + N3 w2 - N4 thy2
    v = np.zeros(12); v[[1, 5, 7, 11]] = [N1, N2, N3, N4]
    dv = np.zeros(12); dv[[1, 5, 7, 11]] = [dN1, dN2, dN3, dN4]
    w = np.zeros(12); w[[2, 4, 8, 10]] = [N1, -N2, N3, -N4]
    dw = np.zeros(12); dw[[2, 4, 8, 10]] = [dN1, -dN2, dN3, -dN4]
    u = np.zeros(12); u[[0, 6]] = [1 - xi, xi]
    tx = np.zeros(12); tx[[3, 9]] = [1 - xi, xi]
    S[0] = u - y * dv - z * dw
    S[1] = v - z * tx
    S[2] = w + y * tx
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
    rotations = frame.element_rotations()
    lengths = frame.element_lengths()
    rho, A = frame.material.rho, frame.section.area
    hb, ht = 0.5 * frame.section.width * _G2, 0.5 * frame.section.thickness * _G2
    n_dof = 6 * nodes.shape[0]
    pos, mass, rows = [], [], []
    for (i, j), R, L in zip(elements, rotations, lengths):
        Te = np.kron(np.eye(4), R)
        idx = np.r_[6 * i:6 * i + 6, 6 * j:6 * j + 6]
        for g, wg in zip(_G4, _W4):
            xi = 0.5 * (g + 1.0)
            for y in (-hb, hb):
                for z in (-ht, ht):
                    S = R.T @ _local_shape_rows(xi, y, z, float(L)) @ Te
                    row = np.zeros((3, n_dof))
                    row[:, idx] = S
                    rows.append(row)
                    pos.append(nodes[i] + xi * (nodes[j] - nodes[i]) + y * R[1] + z * R[2])
                    mass.append(rho * A * float(L) * 0.5 * wg * 0.25)
    node_masses = getattr(frame, "node_masses", None)
    if node_masses is not None:
        for n, m in enumerate(node_masses):
            if m > 0:
                row = np.zeros((3, n_dof))
                row[:, 6 * n:6 * n + 3] = np.eye(3)
                rows.append(row)
                pos.append(nodes[n].copy())
                mass.append(float(m))
    return PointCloud(positions=np.array(pos), masses=np.array(mass), T=np.vstack(rows))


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

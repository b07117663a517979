"""Craig–Bampton reduction of an appendage with respect to its root (hinge) node.

An appendage hangs from the bus at one root node. Its root translations and the root
rotations *not* about a hinge axis are clamped (rigid in those directions); the rotations
about the hinge axes are the interface coordinates. The reduced basis is

* one static (constraint) mode per hinge axis: unit rotation u_j of the root about the
  axis a_j, interior DOFs from the static condensation ``-K_ii^-1 K_ib`` — for an
  appendage held only at its root this is the linearised rigid rotation about the hinge;
* ``n_modes`` fixed-interface modes: the lowest eigenmodes of the appendage clamped at
  the root, mass-normalised.

The first coordinates of the reduced vector are then exactly the hinge angles, and the
hinge block of ``Phi^T K Phi`` vanishes (the joint law provides that stiffness).

numpy/scipy only.

References
----------
.. [1] R. R. Craig, M. C. C. Bampton, "Coupling of substructures for dynamic analyses",
   AIAA Journal 6(7), 1313–1319, 1968.
.. [2] R. R. Craig, A. J. Kurdila, *Fundamentals of Structural Dynamics*, 2nd ed., Wiley,
   2006, ch. 19 (component-mode synthesis).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from spinevo.errors import check

__all__ = ["CraigBamptonBasis", "craig_bampton", "clamped_modes", "hinge_axes_array"]

_AXIS_NAMES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def hinge_axes_array(hinge_axes) -> np.ndarray:
    """Hinge axes as unit vectors, shape (n_h, 3), from names ``"x"|"y"|"z"`` or vectors.

    Raises
    ------
    spinevo.errors.ParameterError
        If there are no axes, more than three, a zero/non-finite vector, an unknown name,
        or linearly dependent axes.
    """
    check(isinstance(hinge_axes, (tuple, list)) and 1 <= len(hinge_axes) <= 3,
          "hinge_axes", hinge_axes, "a tuple of 1 to 3 axis names ('x','y','z') or 3-vectors")
    rows = []
    for a in hinge_axes:
        if isinstance(a, str):
            check(a in _AXIS_NAMES, "hinge_axes", hinge_axes, "axis names among 'x', 'y', 'z'")
            rows.append(np.array(_AXIS_NAMES[a]))
        else:
            v = np.asarray(a, dtype=float)
            check(v.shape == (3,) and np.all(np.isfinite(v)) and np.linalg.norm(v) > 0,
                  "hinge_axes", hinge_axes, "non-zero finite 3-vectors")
            rows.append(v / np.linalg.norm(v))
    axes = np.array(rows)
    check(np.linalg.matrix_rank(axes, tol=1e-9) == len(rows), "hinge_axes", hinge_axes,
          "linearly independent axes")
    return axes


@dataclass(frozen=True, eq=False)
class CraigBamptonBasis:
    """Reduced basis of one appendage (beam DOFs -> reduced coordinates).

    Attributes
    ----------
    Phi : ndarray, shape (6 n_nodes, n_h + n_modes)
        Columns: n_h static hinge modes, then n_modes fixed-interface modes, in the
        appendage's beam DOFs (6 per node, ``6*node + [ux, uy, uz, thx, thy, thz]``).
    n_hinge : int
        Number of hinge (interface) coordinates, the first columns of ``Phi``.
    omega2 : ndarray, shape (n_modes,)
        Squared circular frequencies [rad^2/s^2] of the fixed-interface modes.
    axes : ndarray, shape (n_h, 3)
        Unit hinge axes in the structure axes.
    root_node : int
        Root node index in the appendage frame.
    clamp_nodes : tuple of int
        Further interface nodes moving rigidly with the root.
    """

    Phi: np.ndarray
    n_hinge: int
    omega2: np.ndarray
    axes: np.ndarray
    root_node: int
    clamp_nodes: tuple = ()

    @property
    def n_modes(self) -> int:
        """Number of fixed-interface (elastic) modes."""
        return self.Phi.shape[1] - self.n_hinge

    def reduced(self, K: np.ndarray, M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Reduced stiffness and mass ``(Phi^T K Phi, Phi^T M Phi)``, each (n_r, n_r)."""
        K_red = self.Phi.T @ K @ self.Phi
        M_red = self.Phi.T @ M @ self.Phi
        return 0.5 * (K_red + K_red.T), 0.5 * (M_red + M_red.T)


def _partition(n_dof: int, root_nodes) -> tuple[np.ndarray, np.ndarray]:
    root = np.concatenate([np.arange(6 * r, 6 * r + 6) for r in root_nodes])
    interior = np.setdiff1d(np.arange(n_dof), root)
    return root, interior


def _check_clamp(clamp_nodes, root_node, n_nodes) -> tuple[int, ...]:
    clamp = tuple(int(c) for c in clamp_nodes)
    check(all(0 <= c < n_nodes and c != root_node for c in clamp) and len(set(clamp)) == len(clamp),
          "clamp_nodes", clamp_nodes, f"distinct node indices in [0, {n_nodes - 1}] other than the root")
    return clamp


def _check_matrices(K, M, root_node):
    K = np.asarray(K, dtype=float)
    M = np.asarray(M, dtype=float)
    check(K.ndim == 2 and K.shape[0] == K.shape[1] and K.shape[0] % 6 == 0 and K.shape[0] >= 12,
          "K.shape", K.shape, "a square (6n, 6n) matrix with n >= 2 nodes")
    check(M.shape == K.shape, "M.shape", M.shape, f"the shape of K, {K.shape}")
    n_nodes = K.shape[0] // 6
    check(isinstance(root_node, (int, np.integer)) and 0 <= root_node < n_nodes,
          "root_node", root_node, f"a node index in [0, {n_nodes - 1}]")
    return K, M, int(root_node)


def clamped_modes(K, M, root_node: int, n_modes: int, clamp_nodes=()) -> tuple[np.ndarray, np.ndarray]:
    """Lowest modes of the structure clamped (all 6 DOFs) at ``root_node`` (and ``clamp_nodes``).

    Returns
    -------
    omega2 : ndarray, shape (n_modes,)
        Squared circular frequencies [rad^2/s^2], ascending.
    Phi : ndarray, shape (6 n_nodes, n_modes)
        Mass-normalised mode shapes, zero at the root DOFs.
    """
    K, M, root_node = _check_matrices(K, M, root_node)
    clamp = _check_clamp(clamp_nodes, root_node, K.shape[0] // 6)
    root, interior = _partition(K.shape[0], (root_node,) + clamp)
    check(isinstance(n_modes, (int, np.integer)) and 1 <= n_modes <= interior.size,
          "n_modes", n_modes, f"an integer in [1, {interior.size}]")
    w2, V = scipy.linalg.eigh(K[np.ix_(interior, interior)], M[np.ix_(interior, interior)],
                              subset_by_index=[0, int(n_modes) - 1])
    Phi = np.zeros((K.shape[0], int(n_modes)))
    Phi[interior] = V
    return w2, Phi


def craig_bampton(K, M, root_node: int, hinge_axes=("y", "z"), n_modes: int = 6,
                  rigid: bool = False, clamp_nodes=(), nodes=None) -> CraigBamptonBasis:
    """Craig–Bampton basis of an appendage attached at ``root_node`` through a hinge.

    Parameters
    ----------
    K, M : ndarray, shape (6n, 6n)
        Free-free stiffness [N/m, N m/rad] and mass [kg, kg m^2] of the appendage alone.
    root_node : int
        Node attached to the bus.
    hinge_axes : tuple
        Hinge axes, names ``"x"|"y"|"z"`` or 3-vectors in the structure axes (1 to 3).
    n_modes : int
        Number of fixed-interface modes (>= 1 unless ``rigid``).
    rigid : bool
        Keep the static hinge modes only (rigid appendage on an elastic hinge).
    clamp_nodes : tuple of int
        Further interface nodes tied rigidly to the root (e.g. the other end of a clamped
        root edge): they follow the rigid hinge rotation about the root node.
    nodes : array_like, shape (n, 3), optional
        Node positions [m]; required with ``clamp_nodes``.

    Returns
    -------
    CraigBamptonBasis

    Notes
    -----
    With root DOFs b and interior DOFs i, the root rotation is ``theta_b = A^T u`` for the
    hinge angles u (A the (n_h, 3) axes) and the other root DOFs are zero (a clamp node
    at offset d from the root moves as ``a_j x d`` and rotates by ``a_j``). Then::

        Phi = [[ R ,            0   ],     R = [0; A^T]  (6 n_b, n_h)
               [ -K_ii^-1 K_ib R, Phi_i ]]  K_ii Phi_i = M_ii Phi_i diag(omega^2)

    References
    ----------
    .. [1] Craig & Bampton 1968; Craig & Kurdila 2006, §19.2.
    """
    K, M, root_node = _check_matrices(K, M, root_node)
    axes = hinge_axes_array(hinge_axes)
    n_h = axes.shape[0]
    clamp = _check_clamp(clamp_nodes, root_node, K.shape[0] // 6)
    if clamp:
        check(nodes is not None and np.asarray(nodes).shape == (K.shape[0] // 6, 3), "nodes",
              None if nodes is None else np.asarray(nodes).shape, "node positions (n, 3) with clamp_nodes")
        nodes = np.asarray(nodes, dtype=float)
    root, interior = _partition(K.shape[0], (root_node,) + clamp)
    if rigid:
        n_modes = 0
    else:
        check(isinstance(n_modes, (int, np.integer)) and not isinstance(n_modes, bool)
              and 1 <= n_modes <= interior.size, "n_modes", n_modes,
              f"an integer in [1, {interior.size}] (use rigid=True for a rigid appendage)")
    R = np.zeros((6 * (1 + len(clamp)), n_h))
    R[3:6, :] = axes.T
    for b, c in enumerate(clamp, start=1):
        d = nodes[c] - nodes[root_node]
        R[6 * b:6 * b + 3, :] = np.cross(axes, d).T
        R[6 * b + 3:6 * b + 6, :] = axes.T
    K_ii = K[np.ix_(interior, interior)]
    static_i = -scipy.linalg.solve(K_ii, K[np.ix_(interior, root)] @ R, assume_a="sym")
    Phi = np.zeros((K.shape[0], n_h + int(n_modes)))
    Phi[root, :n_h] = R
    Phi[interior, :n_h] = static_i
    if n_modes:
        w2, V = scipy.linalg.eigh(K_ii, M[np.ix_(interior, interior)],
                                  subset_by_index=[0, int(n_modes) - 1])
        Phi[interior, n_h:] = V
    else:
        w2 = np.zeros(0)
    return CraigBamptonBasis(Phi=Phi, n_hinge=n_h, omega2=np.asarray(w2), axes=axes,
                             root_node=root_node, clamp_nodes=clamp)

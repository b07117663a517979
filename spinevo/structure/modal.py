"""Undamped modal analysis of an assembled structure: K phi = omega^2 M phi.

References
----------
.. [1] K.-J. Bathe, *Finite Element Procedures*, Prentice Hall, 1996, ch. 10-11
   (generalized symmetric eigenproblem, M-orthonormal modes, Rayleigh-Ritz upper bounds).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from spinevo.errors import check

__all__ = ["ModalResult", "modal_analysis", "count_rigid_body_modes", "RIGID_MODE_RTOL", "RIGID_MODE_GAP"]

RIGID_MODE_RTOL = 1.0e-12
"""Eigenvalues omega^2 below RIGID_MODE_RTOL * max|omega^2| are candidates for rigid-body (zero) modes."""

#: Smallest ratio between the first elastic and the last rigid |omega^2| (round-off vs physics: the
#: rigid ones sit at ~n eps max|omega^2|; consecutive elastic modes differ by factors < ~1e2).
RIGID_MODE_GAP = 1.0e3


@dataclass(frozen=True, eq=False)
class ModalResult:
    """Natural modes of a (possibly constrained) structure.

    Attributes
    ----------
    eigenvalues : ndarray, shape (k,)
        omega^2 [rad^2/s^2], ascending, as returned by the eigensolver (rigid-body modes
        appear as tiny numbers of either sign).
    omega : ndarray, shape (k,)
        Natural circular frequencies sqrt(max(omega^2, 0)) [rad/s], ascending.
    modes : ndarray, shape (n_dof, k)
        Mode shapes on the full DOF vector (zeros at fixed DOFs), M-orthonormal:
        modes.T @ M @ modes = I.
    fixed_dofs : tuple of int
        The constrained DOFs.
    """

    eigenvalues: np.ndarray
    omega: np.ndarray
    modes: np.ndarray
    fixed_dofs: tuple[int, ...]

    @property
    def frequency_hz(self) -> np.ndarray:
        """Natural frequencies omega / 2 pi [Hz], shape (k,)."""
        return self.omega / (2.0 * np.pi)

    @property
    def n_modes(self) -> int:
        """Number of modes k."""
        return int(self.omega.shape[0])


def _free_dofs(n: int, fixed_dofs) -> tuple[np.ndarray, tuple[int, ...]]:
    raw = np.ravel(np.asarray(tuple(fixed_dofs), dtype=float))  # accepts generators and arrays
    check(bool(np.all(raw == np.round(raw))), "fixed_dofs", raw[raw != np.round(raw)][:5].tolist(), "integer DOF indices")
    listed = tuple(int(i) for i in raw)
    fixed = np.unique(np.asarray(listed, dtype=np.int64))
    bad = fixed[(fixed < 0) | (fixed >= n)]
    check(bad.size == 0, "fixed_dofs", bad[:5].tolist(), f"DOF indices in [0, {n - 1}]")
    free = np.setdiff1d(np.arange(n), fixed)
    check(free.size > 0, "fixed_dofs", f"{fixed.size} DOFs", "at least one free DOF")
    return free, tuple(int(i) for i in fixed)


def modal_analysis(K, M, fixed_dofs=(), n_modes: int | None = None) -> ModalResult:
    """Solve the generalized eigenproblem K phi = omega^2 M phi on the free DOFs.

    Parameters
    ----------
    K, M : array_like, shape (N, N)
        Symmetric stiffness (positive semi-definite) and mass (positive definite on the
        free DOFs) matrices, e.g. from :meth:`spinevo.structure.Frame.assemble`.
    fixed_dofs : iterable of int, optional
        DOFs clamped to zero (rows/columns removed).
    n_modes : int, optional
        Number of lowest modes to return (default all free DOFs).

    Returns
    -------
    ModalResult

    Raises
    ------
    spinevo.errors.ParameterError
        Non-square or mismatched matrices, non-symmetric matrices, DOF indices out of
        range, n_modes out of range, or M not positive definite on the free DOFs.

    Notes
    -----
    Dense LAPACK ``eigh`` (``scipy.linalg.eigh`` with ``subset_by_index``); the
    eigenvectors are M-orthonormal, Phi^T M Phi = I, Phi^T K Phi = diag(omega^2).
    """
    K = np.asarray(K, dtype=float)
    M = np.asarray(M, dtype=float)
    check(K.ndim == 2 and K.shape[0] == K.shape[1], "K", K.shape, "a square matrix")
    check(M.shape == K.shape, "M", M.shape, f"the shape of K {K.shape}")
    check(bool(np.all(np.isfinite(K)) and np.all(np.isfinite(M))), "K, M", "matrices", "finite entries")
    scale_k = max(float(np.abs(K).max()), 1e-300)
    scale_m = max(float(np.abs(M).max()), 1e-300)
    check(bool(np.allclose(K, K.T, rtol=0, atol=1e-10 * scale_k)), "K", "matrix", "a symmetric matrix")
    check(bool(np.allclose(M, M.T, rtol=0, atol=1e-10 * scale_m)), "M", "matrix", "a symmetric matrix")
    n = K.shape[0]
    free, fixed = _free_dofs(n, fixed_dofs)
    nf = free.size
    if n_modes is None:
        n_modes = nf
    check(isinstance(n_modes, (int, np.integer)) and 1 <= n_modes <= nf, "n_modes", n_modes, f"an integer in [1, {nf}]")
    Kf = K[np.ix_(free, free)]
    Mf = M[np.ix_(free, free)]
    try:
        lam, phi = scipy.linalg.eigh(Kf, Mf, subset_by_index=(0, int(n_modes) - 1))
    except np.linalg.LinAlgError as exc:
        check(False, "M", "matrix", f"positive definite on the free DOFs ({exc})")
    modes = np.zeros((n, int(n_modes)))
    modes[free, :] = phi
    return ModalResult(
        eigenvalues=lam,
        omega=np.sqrt(np.clip(lam, 0.0, None)),
        modes=modes,
        fixed_dofs=fixed,
    )


def count_rigid_body_modes(result: ModalResult, rtol: float = RIGID_MODE_RTOL) -> int:
    """Number of zero-energy (rigid-body) modes of a free structure.

    A zero-energy mode's computed |omega^2| is round-off, which scales with the largest
    eigenvalue; an elastic one is physics, which does not. So the candidates are the modes with
    |omega^2| <= ``rtol`` max|omega^2|, and the rigid ones are those below the largest gap
    (a ratio of at least :data:`RIGID_MODE_GAP`) among the candidates and the next mode: a fine
    mesh (e.g. a 1.05-m strip at 200 elements) lifts max|omega^2| so far that its first elastic
    mode is also a candidate, but it sits above the gap. No gap that large means no rigid mode.

    Meaningful only if ``result`` holds all modes (the maximum sets the round-off scale).
    """
    lam = np.sort(np.abs(result.eigenvalues))
    k = int(np.count_nonzero(lam <= rtol * lam.max()))
    if k == 0:
        return 0
    head = lam[:min(k + 1, lam.size)]
    if head.size == 1:
        return 1
    ratios = head[1:] / np.maximum(head[:-1], np.finfo(float).tiny * max(lam.max(), 1.0))
    i = int(np.argmax(ratios))
    return i + 1 if ratios[i] >= RIGID_MODE_GAP else 0
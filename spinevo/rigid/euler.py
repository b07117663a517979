"""Free rigid body in principal axes: Euler's equations and the invariants of the spin state.

The body frame B is principal: the inertia tensor is ``diag(I_B)``, with ``I_B`` a (3,)
array of principal moments in kg m², in any order. Every function is vectorised over leading
axes of ``omega_B`` (``(..., 3)``, rad/s); ``I_B`` is ``(3,)`` or broadcasts with it.

Vocabulary (Samarasinha & A'Hearn 1991; Landau & Lifshitz §37):

- ``H = |I ω|`` (kg m²/s), ``T = ½ ω·I ω`` (J);
- dynamic inertia ``I_d = H²/(2T)``, with ``I_min <= I_d <= I_max``;
- LAM (long-axis mode, ``I_d < I_int``): the body circulates about its minimum-inertia axis;
  SAM (short-axis mode, ``I_d > I_int``): about its maximum-inertia axis; the separatrix
  ``I_d = I_int`` divides them.

References
----------
.. [1] L. D. Landau, E. M. Lifshitz, *Mechanics*, 3rd ed., §§36–37.
.. [2] N. H. Samarasinha, M. F. A'Hearn, "Observational and dynamical constraints on the
   rotation of comet P/Halley", Icarus 93, 194–225, 1991.
"""

from __future__ import annotations

import numpy as np

from spinevo.errors import check
from spinevo.rotations import quat_to_dcm

__all__ = [
    "euler_rhs",
    "angular_momentum_B",
    "angular_momentum_N",
    "kinetic_energy",
    "dynamic_inertia",
    "energy_ratio",
    "nutation_angle",
    "regime",
]


def _inertia(I_B) -> np.ndarray:
    I = np.asarray(I_B, dtype=float)
    # Validation kept cheap (this sits inside right-hand sides): build messages only on failure.
    if I.ndim < 1 or I.shape[-1] != 3:
        check(False, "I_B.shape", I.shape, "(..., 3) principal moments of inertia")
    if not (np.isfinite(I).all() and (I > 0.0).all()):
        check(False, "I_B", I.tolist(), "finite, positive moments (kg m^2)")
    # The triangle inequality of real bodies is not enforced: Euler's equations hold for any
    # positive moments and textbook test cases often violate it.
    return I


def _omega(omega_B, name: str = "omega_B") -> np.ndarray:
    w = np.asarray(omega_B, dtype=float)
    if w.ndim < 1 or w.shape[-1] != 3:
        check(False, f"{name}.shape", w.shape, "(..., 3) body angular velocity, rad/s")
    if not np.isfinite(w).all():
        check(False, name, "non-finite entries", "finite numbers")
    return w


def euler_rhs(omega_BN_B, I_B, torque_B=0.0) -> np.ndarray:
    """Angular acceleration from Euler's equations in principal axes.

    Parameters
    ----------
    omega_BN_B : array_like, shape (..., 3)
        Body angular velocity, rad/s.
    I_B : array_like, shape (3,)
        Principal moments of inertia, kg m², any order.
    torque_B : array_like, shape (..., 3) or scalar 0, optional
        External (or internal dissipative) torque in B components, N m.

    Returns
    -------
    omega_dot : ndarray, shape (..., 3), rad/s²

    Notes
    -----
    ``I ω̇ = −ω × (I ω) + τ``, i.e. ``I_1 ω̇_1 = (I_2 − I_3) ω_2 ω_3 + τ_1`` and cyclically.
    """
    w = _omega(omega_BN_B, "omega_BN_B")
    I = _inertia(I_B)
    tau = np.asarray(torque_B, dtype=float)
    w1, w2, w3 = w[..., 0], w[..., 1], w[..., 2]
    I1, I2, I3 = I[..., 0], I[..., 1], I[..., 2]
    # (I ω) × ω written out: np.cross costs more than the whole right-hand side.
    gyro = np.stack([(I2 - I3) * w2 * w3, (I3 - I1) * w3 * w1, (I1 - I2) * w1 * w2], axis=-1)
    return (gyro + tau) / I


def angular_momentum_B(omega_B, I_B) -> np.ndarray:
    """Angular momentum ``H_B = I ω`` in body components, kg m²/s, shape (..., 3)."""
    return _inertia(I_B) * _omega(omega_B)


def angular_momentum_N(q_BN, omega_B, I_B) -> np.ndarray:
    """Angular momentum in inertial components ``H_N = dcm_BN.T @ (I ω)``, shape (..., 3).

    Parameters
    ----------
    q_BN : array_like, shape (..., 4)
        Scalar-first attitude (see :mod:`spinevo.rotations`).
    omega_B : array_like, shape (..., 3)
        Body angular velocity, rad/s.
    I_B : array_like, shape (3,)
        Principal moments, kg m².
    """
    H_B = angular_momentum_B(omega_B, I_B)
    dcm_BN = quat_to_dcm(q_BN)
    return np.einsum("...ji,...j->...i", dcm_BN, H_B)


def kinetic_energy(omega_B, I_B) -> np.ndarray:
    """Rotational kinetic energy ``T = ½ Σ I_i ω_i²``, J, shape (...)."""
    I = _inertia(I_B)
    w = _omega(omega_B)
    return 0.5 * np.sum(I * w * w, axis=-1)


def dynamic_inertia(omega_B, I_B) -> np.ndarray:
    """Dynamic inertia ``I_d = |H|²/(2T)``, kg m², shape (...).

    Notes
    -----
    ``I_d = Σ I_i² ω_i² / Σ I_i ω_i²`` is an ω²-weighted mean of the moments, so
    ``I_min <= I_d <= I_max``. It is conserved in torque-free motion and rises toward
    ``I_max`` as T falls at fixed H (internal dissipation).
    ``I_d`` is undefined (0/0) at ω = 0; a ParameterError is raised there.
    """
    I = _inertia(I_B)
    w = _omega(omega_B)
    two_T = np.sum(I * w * w, axis=-1)
    check(bool(np.all(two_T > 0.0)), "omega_B", "zero angular velocity", "a non-zero spin (I_d is 0/0 at rest)")
    return np.sum((I * w) ** 2, axis=-1) / two_T


def energy_ratio(omega_B, I_B) -> np.ndarray:
    """``E/E0 = T / (H²/(2 I_max)) = I_max / I_d`` (>= 1; 1 at major-axis spin), shape (...)."""
    I = _inertia(I_B)
    return np.max(I, axis=-1) / dynamic_inertia(omega_B, I)


def nutation_angle(omega_B, I_B) -> np.ndarray:
    """Angle between H and the major (maximum-inertia) body axis, rad, in [0, π/2].

    Notes
    -----
    ``θ = atan2(|H_⊥|, |H_major|)``: the sign of H along the axis is ignored (the axis is an
    undirected line). For an axisymmetric body with two equal *maximum* moments the major
    axis is not unique and the angle to the nearest major direction (the plane) is returned.
    """
    I = _inertia(I_B)
    H = angular_momentum_B(omega_B, I)
    H2 = H * H
    is_major = np.isclose(I, np.max(I, axis=-1, keepdims=True), rtol=1e-12, atol=0.0)
    par2 = np.sum(np.where(is_major, H2, 0.0), axis=-1)
    perp2 = np.sum(np.where(is_major, 0.0, H2), axis=-1)
    check(bool(np.all(par2 + perp2 > 0.0)), "omega_B", "zero angular velocity", "a non-zero spin")
    return np.arctan2(np.sqrt(perp2), np.sqrt(par2))


def regime(omega_B, I_B, tol: float = 1e-9) -> np.ndarray:
    """Classify the torque-free spin state: "SAM", "LAM", "principal" or "separatrix".

    Parameters
    ----------
    omega_B : array_like, shape (..., 3)
        Body angular velocity, rad/s.
    I_B : array_like, shape (3,)
        Principal moments, kg m², any order.
    tol : float
        Relative tolerance (a fraction of ``I_max``) on ``I_d``.

    Returns
    -------
    ndarray of str, shape (...)
        "principal" if ``I_d`` is within ``tol·I_max`` of ``I_max`` or ``I_min`` (checked
        first), "separatrix" if within it of ``I_int``, else "SAM" (``I_d > I_int``) or
        "LAM" (``I_d < I_int``).

    Notes
    -----
    The differences ``I_d − I_k = Σ I_i (I_i − I_k) ω_i² / (2T)`` are evaluated in this form,
    which has no cancellation near the principal axes. For an axisymmetric body ``I_int``
    coincides with ``I_min`` (oblate: every nutating state is a SAM) or with ``I_max``
    (prolate: every nutating state is a LAM).
    """
    check(np.isfinite(tol) and 0.0 <= tol < 1.0, "tol", tol, "a relative tolerance in [0, 1)")
    I = _inertia(I_B)
    w = _omega(omega_B)
    Is = np.sort(I, axis=-1)
    two_T = np.sum(I * w * w, axis=-1)
    check(bool(np.all(two_T > 0.0)), "omega_B", "zero angular velocity", "a non-zero spin")
    Iw2 = I * w * w

    def dist(k):
        return np.sum(Iw2 * (I - Is[..., k : k + 1]), axis=-1) / two_T

    d_min, d_int, d_max = dist(0), dist(1), dist(2)
    scale = tol * Is[..., 2]
    out = np.where(d_int > 0.0, "SAM", "LAM").astype("<U10")
    out = np.where(np.abs(d_int) <= scale, "separatrix", out)
    out = np.where((np.abs(d_max) <= scale) | (np.abs(d_min) <= scale), "principal", out)
    return out

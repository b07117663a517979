"""Attitude conventions of spinevo and adapters to scipy and Exudyn (the one place for them).

Convention
----------
The attitude of the body frame B relative to the inertial frame N is the unit quaternion
``q_BN = (w, x, y, z)`` (scalar first). Its direction cosine matrix maps N components into
B components::

    v_B = dcm_BN @ v_N,        dcm_NB = dcm_BN.T

``q_BN`` is the Euler-parameter set of Schaub & Junkins ("beta_BN"); read as a Hamilton
quaternion it rotates body vectors into inertial ones, ``v_N = q ⊗ (0, v_B) ⊗ q*``, so its
*active* Hamilton rotation matrix is ``dcm_NB``. Consequences used by the adapters:

- scipy's ``Rotation`` stores Hamilton quaternions scalar-last and ``as_matrix()`` returns
  the active matrix, here ``dcm_NB`` (body to inertial);
- Exudyn's Euler parameters ``(e0, e1, e2, e3)`` and its rotation matrix describe the
  body-to-global rotation: they are ``q_BN`` itself and ``dcm_NB``.

Composition (Hamilton product ``quat_multiply``): if ``q_CB`` relates a frame C to B, then
``q_CN = quat_multiply(q_BN, q_CB)``, matching ``dcm_CN = dcm_CB @ dcm_BN``.

All functions are vectorised over leading axes: quaternions are ``(..., 4)``, vectors
``(..., 3)``, matrices ``(..., 3, 3)``. Nothing here imports Exudyn.

References
----------
.. [1] H. Schaub, J. L. Junkins, *Analytical Mechanics of Space Systems*, 4th ed., AIAA,
   2018, §3.5 (Euler parameters, their DCM and kinematic differential equation).
.. [2] J. Gerstmayr, Exudyn documentation, ``exudyn.rigidBodyUtilities``
   (``EulerParameters2RotationMatrix``: body-to-global rotation).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from spinevo.errors import check

if TYPE_CHECKING:  # scipy.spatial costs ~0.4 s to import: only the scipy adapters need it
    from scipy.spatial.transform import Rotation

__all__ = [
    "quat_to_dcm",
    "dcm_to_quat",
    "quat_multiply",
    "quat_conjugate",
    "quat_normalise",
    "quat_rate",
    "to_scipy",
    "from_scipy",
    "to_exudyn_rotation_matrix",
    "from_exudyn_rotation_matrix",
    "to_exudyn_euler_parameters",
    "from_exudyn_euler_parameters",
]


def _as_quat(q, name: str = "q_BN") -> np.ndarray:
    q = np.asarray(q, dtype=float)
    # Cheap validation (used inside right-hand sides): messages are built only on failure.
    if q.ndim < 1 or q.shape[-1] != 4:
        check(False, f"{name}.shape", q.shape, "(..., 4) scalar-first quaternion")
    if not np.isfinite(q).all():
        check(False, name, "non-finite entries", "finite numbers")
    return q


def _as_matrix(m, name: str) -> np.ndarray:
    m = np.asarray(m, dtype=float)
    check(m.ndim >= 2 and m.shape[-2:] == (3, 3), f"{name}.shape", m.shape, "(..., 3, 3)")
    check(bool(np.all(np.isfinite(m))), name, "non-finite entries", "finite numbers")
    return m


def quat_normalise(q) -> np.ndarray:
    """Return ``q / |q|``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternion(s), any norm > 0.

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternion(s), same sign as ``q``.
    """
    q = _as_quat(q, "q")
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    check(bool(np.all(n > 0.0)), "|q|", float(np.min(n)), "> 0 (a zero quaternion has no attitude)")
    return q / n


def quat_conjugate(q) -> np.ndarray:
    """Conjugate ``(w, -x, -y, -z)``; for a unit ``q_BN`` this is ``q_NB``.

    Parameters
    ----------
    q : array_like, shape (..., 4)

    Returns
    -------
    ndarray, shape (..., 4)
    """
    q = _as_quat(q, "q")
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_multiply(p, q) -> np.ndarray:
    """Hamilton product ``p ⊗ q`` of scalar-first quaternions.

    Parameters
    ----------
    p, q : array_like, shape (..., 4)
        Broadcast against each other.

    Returns
    -------
    ndarray, shape (..., 4)

    Notes
    -----
    ``(p0, p) ⊗ (q0, q) = (p0 q0 − p·q, p0 q + q0 p + p × q)``. With the spinevo convention,
    ``q_CN = quat_multiply(q_BN, q_CB)`` corresponds to ``dcm_CN = dcm_CB @ dcm_BN``.
    """
    p = _as_quat(p, "p")
    q = _as_quat(q, "q")
    p0, pv = p[..., :1], p[..., 1:]
    q0, qv = q[..., :1], q[..., 1:]
    w = p0 * q0 - np.sum(pv * qv, axis=-1, keepdims=True)
    v = p0 * qv + q0 * pv + np.cross(pv, qv)
    return np.concatenate([w, v], axis=-1)


def quat_to_dcm(q_BN) -> np.ndarray:
    """Direction cosine matrix ``dcm_BN`` (maps N components into B) of ``q_BN``.

    Parameters
    ----------
    q_BN : array_like, shape (..., 4)
        Scalar-first attitude quaternion; normalised here.

    Returns
    -------
    dcm_BN : ndarray, shape (..., 3, 3)

    Notes
    -----
    With ``q = (w, x, y, z)`` ([1]_ eq. 3.98)::

        dcm_BN = [[w²+x²−y²−z², 2(xy+wz),    2(xz−wy)],
                  [2(xy−wz),    w²−x²+y²−z², 2(yz+wx)],
                  [2(xz+wy),    2(yz−wx),    w²−x²−y²+z²]]

    References
    ----------
    .. [1] H. Schaub, J. L. Junkins, *Analytical Mechanics of Space Systems*, 2018, §3.5.
    """
    q = quat_normalise(q_BN)
    w, x, y, z = np.moveaxis(q, -1, 0)
    dcm = np.empty(q.shape[:-1] + (3, 3))
    dcm[..., 0, 0] = w * w + x * x - y * y - z * z
    dcm[..., 0, 1] = 2.0 * (x * y + w * z)
    dcm[..., 0, 2] = 2.0 * (x * z - w * y)
    dcm[..., 1, 0] = 2.0 * (x * y - w * z)
    dcm[..., 1, 1] = w * w - x * x + y * y - z * z
    dcm[..., 1, 2] = 2.0 * (y * z + w * x)
    dcm[..., 2, 0] = 2.0 * (x * z + w * y)
    dcm[..., 2, 1] = 2.0 * (y * z - w * x)
    dcm[..., 2, 2] = w * w - x * x - y * y + z * z
    return dcm


def dcm_to_quat(dcm_BN) -> np.ndarray:
    """Quaternion ``q_BN`` of a rotation matrix ``dcm_BN``, with the sign chosen so ``w >= 0``.

    Parameters
    ----------
    dcm_BN : array_like, shape (..., 3, 3)
        Proper orthogonal matrix mapping N components into B.

    Returns
    -------
    q_BN : ndarray, shape (..., 4)
        Unit, scalar-first, ``w >= 0``.

    Notes
    -----
    Shepperd's method: of the four squared components
    ``4w² = 1 + tr``, ``4x² = 1 + 2C00 − tr`` etc., the largest is taken as pivot and the
    others follow from off-diagonal sums/differences, which is accurate for every rotation.

    References
    ----------
    .. [1] S. W. Shepperd, "Quaternion from rotation matrix", J. Guidance and Control 1(3),
       223–224, 1978.
    """
    C = _as_matrix(dcm_BN, "dcm_BN")
    det = np.linalg.det(C)
    check(bool(np.all(np.abs(det - 1.0) < 1e-6)), "det(dcm_BN)", float(np.max(np.abs(det - 1.0)) + 1.0),
          "1 (a proper rotation matrix)")
    tr = C[..., 0, 0] + C[..., 1, 1] + C[..., 2, 2]
    # Squares of 2w, 2x, 2y, 2z (times 1): b_i^2 * 4
    sq = np.stack([1.0 + tr,
                   1.0 + 2.0 * C[..., 0, 0] - tr,
                   1.0 + 2.0 * C[..., 1, 1] - tr,
                   1.0 + 2.0 * C[..., 2, 2] - tr], axis=-1)
    piv = np.argmax(sq, axis=-1)
    # Products 4*b_i*b_j from off-diagonals, for dcm_BN in the Schaub layout.
    w_x = C[..., 1, 2] - C[..., 2, 1]
    w_y = C[..., 2, 0] - C[..., 0, 2]
    w_z = C[..., 0, 1] - C[..., 1, 0]
    x_y = C[..., 0, 1] + C[..., 1, 0]
    x_z = C[..., 2, 0] + C[..., 0, 2]
    y_z = C[..., 1, 2] + C[..., 2, 1]
    prod = np.stack([
        np.stack([sq[..., 0], w_x, w_y, w_z], axis=-1),
        np.stack([w_x, sq[..., 1], x_y, x_z], axis=-1),
        np.stack([w_y, x_y, sq[..., 2], y_z], axis=-1),
        np.stack([w_z, x_z, y_z, sq[..., 3]], axis=-1),
    ], axis=-2)  # (..., 4, 4): 4 b_i b_j
    row = np.take_along_axis(prod, piv[..., None, None], axis=-2)[..., 0, :]
    q = row / (2.0 * np.sqrt(np.take_along_axis(sq, piv[..., None], axis=-1)))
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0.0, -q, q)


def quat_rate(q_BN, omega_BN_B) -> np.ndarray:
    """Time derivative of ``q_BN`` for the body angular velocity ``omega_BN_B``.

    Parameters
    ----------
    q_BN : array_like, shape (..., 4)
        Attitude (not renormalised: the rate is linear in ``q``).
    omega_BN_B : array_like, shape (..., 3)
        Angular velocity of B relative to N, in B components, rad/s.

    Returns
    -------
    q_dot : ndarray, shape (..., 4), 1/s

    Notes
    -----
    From ``d/dt dcm_NB = dcm_NB [ω×]`` and ``dcm_NB`` being the active matrix of ``q_BN``:
    ``q̇ = ½ q ⊗ (0, ω_B)``, i.e. ``ẇ = −½ q_v·ω``, ``q̇_v = ½ (w ω + q_v × ω)``
    ([1]_ eq. 3.104, ``β̇ = ½ [B(β)] ω``).

    References
    ----------
    .. [1] H. Schaub, J. L. Junkins, *Analytical Mechanics of Space Systems*, 2018, §3.5.
    """
    q = _as_quat(q_BN)
    w = np.asarray(omega_BN_B, dtype=float)
    if w.ndim < 1 or w.shape[-1] != 3:
        check(False, "omega_BN_B.shape", w.shape, "(..., 3)")
    q0, q1, q2, q3 = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    w1, w2, w3 = w[..., 0], w[..., 1], w[..., 2]
    # ½ [B(q)] ω written out (np.cross and concatenate dominate the cost otherwise).
    return 0.5 * np.stack([-q1 * w1 - q2 * w2 - q3 * w3,
                           q0 * w1 - q3 * w2 + q2 * w3,
                           q3 * w1 + q0 * w2 - q1 * w3,
                           -q2 * w1 + q1 * w2 + q0 * w3], axis=-1)


def to_scipy(q_BN) -> Rotation:
    """scipy ``Rotation`` of ``q_BN``; its ``as_matrix()`` is ``dcm_NB`` (body to inertial).

    Parameters
    ----------
    q_BN : array_like, shape (4,) or (N, 4)

    Returns
    -------
    scipy.spatial.transform.Rotation
        ``rot.apply(v_B) == v_N``.
    """
    q = quat_normalise(q_BN)
    from scipy.spatial.transform import Rotation

    return Rotation.from_quat(q[..., [1, 2, 3, 0]])


def from_scipy(rot: Rotation) -> np.ndarray:
    """``q_BN`` (scalar-first, ``w >= 0``) of a scipy ``Rotation`` mapping B to N.

    Parameters
    ----------
    rot : scipy.spatial.transform.Rotation
        Rotation whose ``apply`` maps body components to inertial components.

    Returns
    -------
    q_BN : ndarray, shape (4,) or (N, 4)
    """
    from scipy.spatial.transform import Rotation

    check(isinstance(rot, Rotation), "rot", type(rot).__name__, "a scipy.spatial.transform.Rotation")
    xyzw = np.asarray(rot.as_quat(), dtype=float)
    q = xyzw[..., [3, 0, 1, 2]]
    return np.where(q[..., :1] < 0.0, -q, q)


def to_exudyn_rotation_matrix(q_BN) -> np.ndarray:
    """Exudyn's body-to-global rotation matrix, i.e. ``dcm_NB = dcm_BN.T``.

    Parameters
    ----------
    q_BN : array_like, shape (..., 4)

    Returns
    -------
    R : ndarray, shape (..., 3, 3)
        ``v_global = R @ v_local``.
    """
    return np.swapaxes(quat_to_dcm(q_BN), -1, -2)


def from_exudyn_rotation_matrix(R) -> np.ndarray:
    """``q_BN`` (``w >= 0``) from Exudyn's body-to-global rotation matrix ``R = dcm_NB``.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)

    Returns
    -------
    q_BN : ndarray, shape (..., 4)
    """
    R = _as_matrix(R, "R")
    return dcm_to_quat(np.swapaxes(R, -1, -2))


def to_exudyn_euler_parameters(q_BN) -> np.ndarray:
    """Exudyn Euler parameters ``(e0, e1, e2, e3)`` of the body-to-global rotation.

    Parameters
    ----------
    q_BN : array_like, shape (..., 4)

    Returns
    -------
    ep : ndarray, shape (..., 4)
        Unit, scalar-first; numerically equal to the normalised ``q_BN`` (the spinevo
        quaternion *is* Exudyn's parameter set, see the module notes).
    """
    return quat_normalise(q_BN)


def from_exudyn_euler_parameters(ep) -> np.ndarray:
    """``q_BN`` (unit, sign kept) from Exudyn Euler parameters ``(e0, e1, e2, e3)``.

    Parameters
    ----------
    ep : array_like, shape (..., 4)

    Returns
    -------
    q_BN : ndarray, shape (..., 4)
    """
    return quat_normalise(_as_quat(ep, "ep"))

"""Energy sink: the internal torque that removes kinetic energy at fixed inertial angular momentum.

Internal dissipation cannot change the inertial angular momentum H_N; it lowers the kinetic
energy T at fixed |H|. In body axes (H_B = I_B omega) the sink torque

    tau_d = -mu (omega |H|^2 - H (H . omega)) = -mu H x (omega x H),
    mu = P_d / (|omega|^2 |H|^2 - (H . omega)^2) = P_d / |omega x H|^2,

satisfies tau_d . H = 0 (|H| is kept) and omega . tau_d = -P_d (T drops at the rate P_d).
Applied alone in I omega_dot = H x omega + tau_d it would turn H_N; the attitude is therefore
integrated with omega_att = omega + delta, delta = (tau_d x H_B)/|H_B|^2, which represents the
internal relative motion and keeps H_N = dcm_NB H_B fixed exactly
(d H_B/dt = tau_d - omega x H_B = -(omega + delta) x H_B because H x delta = tau_d when tau_d . H = 0).

At principal-axis spin omega ∥ H the direction is undefined (mu is 0/0) and the law's P_d is zero:
the torque is set to zero explicitly when |omega x H| <= PRINCIPAL_TOL |omega| |H|.

References
----------
Sharma, Burns & Hui (2005), Nutational damping times in solids
of revolution, MNRAS 359, 79-92 (dissipation at fixed angular momentum).
"""

from __future__ import annotations

import numpy as np

from spinevo.errors import check

__all__ = ["sink_torque", "attitude_correction", "PRINCIPAL_TOL"]

#: |omega x H| / (|omega||H|) below which the spin counts as principal-axis (torque set to zero).
PRINCIPAL_TOL = 1e-13


def _as_vec3(name, v):
    v = np.asarray(v, dtype=float)
    check(v.shape[-1:] == (3,), name, v.shape, "an array of shape (..., 3)")
    return v


def sink_torque(omega_B, I_B, P_d) -> np.ndarray:
    """Body-frame sink torque removing power ``P_d`` at fixed angular momentum.

    Parameters
    ----------
    omega_B : array_like, shape (..., 3)
        Body angular velocity omega_BN_B in rad/s.
    I_B : array_like, shape (3,)
        Principal inertias in kg m^2.
    P_d : array_like, shape (...)
        Dissipated power in W (>= 0).

    Returns
    -------
    tau_d_B : ndarray, shape (..., 3)
        Torque in N m with tau_d . H_B = 0 and omega . tau_d = -P_d (zero at principal-axis spin).

    Notes
    -----
    tau_d = -P_d H x (omega x H) / |omega x H|^2 (module docstring); |omega x H|^2 is computed
    as a cross product, free of the cancellation in |omega|^2|H|^2 - (H . omega)^2.
    """
    omega_B = _as_vec3("omega_B", omega_B)
    I_B = np.asarray(I_B, dtype=float)
    check(I_B.shape == (3,) and bool(np.all(I_B > 0)), "I_B", I_B, "three positive principal inertias (3,)")
    P_d = np.asarray(P_d, dtype=float)
    check(bool(np.all(P_d >= 0)), "P_d", P_d, "dissipated powers >= 0 in W")
    H = omega_B * I_B
    wxH = np.cross(omega_B, H)
    n2 = np.einsum("...i,...i->...", wxH, wxH)
    scale2 = np.einsum("...i,...i->...", omega_B, omega_B) * np.einsum("...i,...i->...", H, H)
    principal = n2 <= (PRINCIPAL_TOL**2) * scale2
    safe = np.where(principal, 1.0, n2)
    mu = np.where(principal, 0.0, P_d / safe)
    return -mu[..., None] * np.cross(H, wxH)


def attitude_correction(tau_d_B, H_B) -> np.ndarray:
    """Rate correction delta_B = (tau_d x H_B)/|H_B|^2 (rad/s) so the attitude keeps H_N fixed.

    Parameters
    ----------
    tau_d_B : array_like, shape (..., 3)
        Sink torque in N m (perpendicular to H_B).
    H_B : array_like, shape (..., 3)
        Body-frame angular momentum in kg m^2/s (non-zero).

    Returns
    -------
    delta_B : ndarray, shape (..., 3)
        Add to omega_BN_B in the quaternion kinematics: omega_att = omega + delta.
    """
    tau_d_B = _as_vec3("tau_d_B", tau_d_B)
    H_B = _as_vec3("H_B", H_B)
    H2 = np.einsum("...i,...i->...", H_B, H_B)
    check(bool(np.all(H2 > 0)), "H_B", H_B, "a non-zero angular momentum")
    return np.cross(tau_d_B, H_B) / H2[..., None]

"""Body-frame inertial acceleration field of a rotating body (seed paper eq. 6 and its general form).

A material point at body position ``r_B`` of a body rotating with angular velocity ``omega_BN_B``
(about its centre of mass, which is the origin) feels, in the body frame, the fictitious field

    a_B(r) = -omega_dot x r - omega x (omega x r)

(the Coriolis term vanishes for the undeformed, body-fixed point; the deformation velocities are
tiny). The second term is the centrifugal field; written as a matrix it is
``(|omega|^2 I - omega omega^T) r``. The seed paper's eq. 6 is exactly that centrifugal matrix for
the body rate ``omega(t) = (w_perp cos w0 t, w_perp sin w0 t, w0)`` with ``w_perp = alpha w0``;
the seed drops the Euler term ``-omega_dot x r`` (of order ``alpha w0^2 |r|``, the same order as
eq. 6's time-varying off-diagonal entries), so the seed reproduction keeps it off by default and
exposes it as an option.
"""

from __future__ import annotations

import numpy as np

from spinevo.errors import check

SEED_SPIN_PERIODS_S = (600.0, 1800.0, 3600.0)
"""The seed's spin-rate cases, omega_0 = 2 pi / P with P in seconds (seed eq. 6, Table 3)."""

SEED_ALPHA = 0.01
"""Seed ratio of perpendicular to nominal rate, w_perp = alpha w0 (seed Table 1)."""


def centrifugal_matrix(omega_B):
    """Matrix ``Q`` with ``Q r = -omega x (omega x r)`` (the centrifugal field).

    Parameters
    ----------
    omega_B : array_like, shape (3,) or (nt, 3), rad/s
        Angular velocity of the body frame relative to inertial space, body components.

    Returns
    -------
    numpy.ndarray, shape (3, 3) or (nt, 3, 3), 1/s^2

    Notes
    -----
    ``-omega x (omega x r) = |omega|^2 r - omega (omega . r) = (|omega|^2 I - omega omega^T) r``.
    """
    w = np.asarray(omega_B, dtype=float)
    check(w.shape[-1:] == (3,), "omega_B", w.shape, "shape (3,) or (nt, 3)")
    w2 = np.einsum("...i,...i->...", w, w)
    return w2[..., None, None] * np.eye(3) - w[..., :, None] * w[..., None, :]


def acceleration_field(omega_B, omega_dot_B, r_B):
    """General body-frame field ``a = -omega_dot x r - omega x (omega x r)`` at points ``r_B``.

    Parameters
    ----------
    omega_B : array_like, shape (3,), rad/s
        Body angular velocity, body components.
    omega_dot_B : array_like, shape (3,), rad/s^2
        Its time derivative (body frame; equal in B and N for the angular velocity of B).
        Pass zeros for the centrifugal part only.
    r_B : array_like, shape (..., 3), m
        Points relative to the centre of mass, body components.

    Returns
    -------
    numpy.ndarray, shape (..., 3), m/s^2

    Notes
    -----
    Fictitious (Euler + centrifugal) field of the rotating frame; Coriolis is omitted because
    the points are body-fixed in the undeformed configuration.

    References
    ----------
    Seed paper eq. 6 (centrifugal part for its omega(t)); any dynamics text, e.g. Goldstein,
    *Classical Mechanics*, sec. 4.10.
    """
    w = np.asarray(omega_B, dtype=float)
    wd = np.asarray(omega_dot_B, dtype=float)
    r = np.asarray(r_B, dtype=float)
    check(w.shape == (3,), "omega_B", w.shape, "shape (3,)")
    check(wd.shape == (3,), "omega_dot_B", wd.shape, "shape (3,)")
    check(r.shape[-1:] == (3,), "r_B", r.shape, "shape (..., 3)")
    return -np.cross(wd, r) + r @ centrifugal_matrix(w).T


def seed_omega(t, omega0, alpha=SEED_ALPHA):
    """The seed's body rate ``omega(t) = (w_perp cos w0 t, w_perp sin w0 t, w0)`` and its derivative.

    Parameters
    ----------
    t : array_like, shape (nt,) or scalar, s
    omega0 : float, rad/s
        Nominal spin rate ``w0 = 2 pi / P``.
    alpha : float
        ``w_perp = alpha w0`` (seed: 0.01).

    Returns
    -------
    omega_B, omega_dot_B : numpy.ndarray, shape (nt, 3) (or (3,) for scalar t), rad/s, rad/s^2
    """
    check(np.isfinite(omega0) and omega0 > 0, "omega0", omega0, "a finite rate > 0 rad/s")
    check(np.isfinite(alpha) and alpha >= 0, "alpha", alpha, "a finite ratio >= 0")
    t = np.asarray(t, dtype=float)
    wp = alpha * omega0
    c, s = np.cos(omega0 * t), np.sin(omega0 * t)
    omega = np.stack([wp * c, wp * s, np.full_like(c, omega0)], axis=-1)
    omega_dot = np.stack([-wp * omega0 * s, wp * omega0 * c, np.zeros_like(c)], axis=-1)
    return omega, omega_dot


def seed_acceleration_matrix(t, omega0, alpha=SEED_ALPHA):
    """Seed eq. 6 written out entry by entry: ``f(t) = Q(t) r``.

    Parameters
    ----------
    t : array_like, shape (nt,) or scalar, s
    omega0 : float, rad/s
    alpha : float

    Returns
    -------
    numpy.ndarray, shape (nt, 3, 3) or (3, 3), 1/s^2

    Notes
    -----
    With ``w^2 = w0^2 + w_perp^2``, eq. 6 is::

        [[w^2 - w_p^2 cos^2,   -w_p^2 sin cos,      -w_p w0 cos],
         [-w_p^2 sin cos,       w^2 - w_p^2 sin^2,   -w_p w0 sin],
         [-w_p w0 cos,         -w_p w0 sin,          w^2 - w0^2 ]]

    which equals :func:`centrifugal_matrix` of :func:`seed_omega` (the identity is tested).

    References
    ----------
    Seed paper, eq. 6.
    """
    check(np.isfinite(omega0) and omega0 > 0, "omega0", omega0, "a finite rate > 0 rad/s")
    check(np.isfinite(alpha) and alpha >= 0, "alpha", alpha, "a finite ratio >= 0")
    t = np.asarray(t, dtype=float)
    w0 = omega0
    wp = alpha * w0
    w2 = w0**2 + wp**2
    c, s = np.cos(w0 * t), np.sin(w0 * t)
    q = np.empty(t.shape + (3, 3))
    q[..., 0, 0] = w2 - wp**2 * c**2
    q[..., 0, 1] = q[..., 1, 0] = -(wp**2) * s * c
    q[..., 0, 2] = q[..., 2, 0] = -wp * w0 * c
    q[..., 1, 1] = w2 - wp**2 * s**2
    q[..., 1, 2] = q[..., 2, 1] = -wp * w0 * s
    q[..., 2, 2] = w2 - w0**2
    return q


def seed_field_history(t, nodes_B, omega0, alpha=SEED_ALPHA, euler=False):
    """Field at every node and time for the seed's omega(t).

    Parameters
    ----------
    t : array_like, shape (nt,), s
    nodes_B : array_like, shape (n, 3), m
        Node positions relative to the centre of mass.
    omega0, alpha : float
        See :func:`seed_omega`.
    euler : bool
        Add the Euler term ``-omega_dot x r`` (the seed omits it).

    Returns
    -------
    numpy.ndarray, shape (nt, n, 3), m/s^2
    """
    r = np.asarray(nodes_B, dtype=float)
    check(r.ndim == 2 and r.shape[1] == 3, "nodes_B", r.shape, "shape (n, 3)")
    t = np.atleast_1d(np.asarray(t, dtype=float))
    omega, omega_dot = seed_omega(t, omega0, alpha)
    a = np.einsum("tij,nj->tni", centrifugal_matrix(omega), r)
    if euler:
        a -= np.cross(omega_dot[:, None, :], r[None, :, :])
    return a

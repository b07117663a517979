r"""Initial spin state of a scenario from (spin rate, nutation angle or I_d, regime).

Convention.  Order the principal inertias :math:`I_1 \le I_2 \le I_3` (minor, intermediate,
major axis).  The initial angular momentum lies in the plane of the major and minor axes, at the
nutation angle :math:`\theta` from the major axis:

.. math::

    \mathbf H_B = H\,(\sin\theta\,\mathbf e_1 + \cos\theta\,\mathbf e_3),\qquad
    \omega_i = H_i / I_i,\qquad
    \frac{1}{I_d} = \frac{2T}{H^2} = \frac{\sin^2\theta}{I_1} + \frac{\cos^2\theta}{I_3},

and :math:`H` is scaled so that :math:`|\omega| = \omega_0` (the scenario's spin rate).  Every
torque-free polhode except the separatrix crosses this plane, so any state can be started here;
the crossing is where theta is smallest along the cycle (for a triaxial body theta then
oscillates above the given value).
Along this plane the state is a short-axis mode (SAM, :math:`I_d > I_2`) for
:math:`\theta < \theta_s` and a long-axis mode (LAM, :math:`I_d < I_2`) for
:math:`\theta > \theta_s`, with the separatrix angle

.. math:: \sin^2\theta_s = \frac{1/I_2 - 1/I_3}{1/I_1 - 1/I_3}.

Given :math:`I_d` instead of :math:`\theta`, the same relation is solved for
:math:`\sin^2\theta`.  ``theta`` here is measured from the major axis in both regimes
(the angle ``spinevo.rigid.euler.nutation_angle`` reports).

References
----------
.. [1] Landau L. D. & Lifshitz E. M., Mechanics, 3rd ed., §37 (polhodes, the separatrix).
.. [2] Samarasinha N. H. & A'Hearn M. F. (1991), Icarus 93, 194-225 (SAM/LAM naming).
"""

from __future__ import annotations

import math

import numpy as np


def principal_order(I_B) -> tuple[int, int, int]:
    """Indices (minor, intermediate, major) of the principal inertias ``I_B`` (3,) [kg m^2]."""
    order = np.argsort(np.asarray(I_B, dtype=float), kind="stable")
    return int(order[0]), int(order[1]), int(order[2])


def separatrix_sin2(I_B) -> float:
    """:math:`\\sin^2\\theta_s` for inertias ``I_B`` (3,); nan for a spherical inertia."""
    i1, i2, i3 = principal_order(I_B)
    a, b, c = (1.0 / float(I_B[i]) for i in (i1, i2, i3))
    if a - c <= 1e-12 * a:
        return math.nan
    return (b - c) / (a - c)


def sin2_from_inertia_ratio(I_B, ratio: float) -> float:
    """:math:`\\sin^2\\theta` of the in-plane state with ``I_d = ratio * I_max``."""
    i1, _, i3 = principal_order(I_B)
    a, c = 1.0 / float(I_B[i1]), 1.0 / float(I_B[i3])
    if a - c <= 1e-12 * a:
        return 0.0
    Id = ratio * float(I_B[i3])
    return min(max((1.0 / Id - c) / (a - c), 0.0), 1.0)


def regime_of(I_B, sin2: float, tol: float = 1e-12) -> str:
    """'SAM', 'LAM', 'principal' or 'separatrix' of the in-plane state with ``sin^2 theta``."""
    s2 = separatrix_sin2(I_B)
    if math.isnan(s2) or sin2 <= tol or sin2 >= 1.0 - tol:
        return "principal"
    if abs(sin2 - s2) <= tol:
        return "separatrix"
    return "SAM" if sin2 < s2 else "LAM"


def initial_omega(I_B, spin_rate: float, sin2: float) -> np.ndarray:
    """Body rates ``omega0_BN_B`` (3,) [rad/s] of the in-plane state (see module notes).

    Parameters
    ----------
    I_B : array_like, shape (3,)
        Principal inertias [kg m^2], any order.
    spin_rate : float
        |omega| [rad/s].
    sin2 : float
        :math:`\\sin^2\\theta`, theta the angle of H from the major axis.
    """
    I_B = np.asarray(I_B, dtype=float)
    i1, _, i3 = principal_order(I_B)
    h = np.zeros(3)
    h[i1] = math.sqrt(min(max(sin2, 0.0), 1.0))
    h[i3] = math.sqrt(min(max(1.0 - sin2, 0.0), 1.0))
    w = h / I_B
    return spin_rate * w / np.linalg.norm(w)


def kappa_from_relaxation_time(I_B, omega_B, tau: float) -> float:
    """Viscous-law coefficient with the small-angle e-folding time ``tau`` [s].

    Notes
    -----
    For the linear law :math:`P_d = \\kappa\\theta^2` near spin about the major axis of an
    axisymmetric body (axial :math:`I_a`, transverse :math:`I_t`),
    :math:`\\theta(t) = \\theta_0 e^{-t/\\tau}` with
    :math:`\\tau = H^2 (I_a - I_t)/(\\kappa I_a I_t)`.  Here :math:`I_a = I_3`,
    :math:`I_t = I_2` and :math:`H` is the initial :math:`|H|`; for a triaxial body this is a
    calibration convention, not an exact decay time.
    """
    I_B = np.asarray(I_B, dtype=float)
    _, i2, i3 = principal_order(I_B)
    H2 = float(np.sum((I_B * np.asarray(omega_B, dtype=float)) ** 2))
    Ia, It = float(I_B[i3]), float(I_B[i2])
    return H2 * (Ia - It) / (tau * Ia * It)


def table_nodes(I_B, n_per_regime: int) -> np.ndarray:
    """Interior I_d nodes [kg m^2]: Chebyshev points in (I_min, I_int) and in (I_int, I_max).

    Chebyshev points cluster toward the principal-axis boundaries (where P_d -> 0) and toward
    the separatrix (where the cycle period diverges), and never land on either.
    """
    Imin, Iint, Imax = np.sort(np.asarray(I_B, dtype=float))
    k = np.arange(1, n_per_regime + 1)
    f = 0.5 * (1.0 - np.cos(np.pi * (k - 0.5) / n_per_regime))
    nodes = [Imin + (Iint - Imin) * f] if Iint > Imin else []
    nodes += [Iint + (Imax - Iint) * f] if Imax > Iint else []
    return np.concatenate(nodes)

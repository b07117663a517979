"""Finite-rotation hinge layout of the reduced satellite: appendage frames, bases, invariants.

numpy only. In this layout (built in Exudyn by :func:`spinevo.flexible.finite.build_finite_system`)
every appendage has its own floating frame P_k that rotates with the hinge:

* origin at the hinge point (the appendage's root node), orientation ``C_k`` in the structure
  axes S at zero hinge angles, ``C_k = [a_1, a_2, a_1 x a_2]`` for two hinge axes (which must be
  orthogonal) or ``[a_1, b, a_1 x b]`` (b any unit vector normal to a_1) for one;
* the hinge rotation is exact: the relative rotation of P_k with respect to the bus, written in
  the joint frame (= the P_k axes at zero angle), is the **Cardan sequence**

      R_J = Rx(theta_1) Ry(theta_2)         (theta_2 = 0 for a single axis)

  i.e. the first axis is fixed in the bus and the second is carried by the first rotation: a
  point r of the appendage (S axes, relative to the hinge point, at zero angles) is at
  ``R(a_1, theta_1) R(a_2, theta_2) r`` relative to the hinge point in the bus axes;
* the appendage's elastic coordinates are its fixed-interface (clamped-root) modes only, in P_k;
  a rigid appendage has none (a rigid body with the point cloud's mass properties).

For an appendage held only at its root (and at clamp nodes moving rigidly with it) the
Craig–Bampton static hinge modes of the modal layout are exactly the linearisation of this rigid
hinge rotation, so both layouts share the same fixed-interface modes and agree to first order in
the hinge angle.

The elastic modes stay linear in P_k (no geometric stiffness of the panel's own bending under
the centrifugal preload): see :mod:`spinevo.flexible.finite` for the guard that limits the spin
against the first elastic mode.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from spinevo.appendage.model import ReducedSatellite
from spinevo.errors import check

__all__ = ["FiniteAppendage", "FiniteSatellite", "finite_layout", "cardan_matrix", "cardan_angles",
           "cardan_rates", "finite_state_invariants"]


def _rx(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def cardan_matrix(theta) -> np.ndarray:
    """Joint-frame relative rotation ``Rx(theta_1) Ry(theta_2)`` (theta of length 1 or 2) [rad]."""
    th = np.atleast_1d(np.asarray(theta, dtype=float))
    R = _rx(th[0])
    return R @ _ry(th[1]) if th.size > 1 else R


def cardan_angles(R_J: np.ndarray, n_hinge: int) -> np.ndarray:
    """Hinge angles from the joint-frame relative rotation (inverse of :func:`cardan_matrix`).

    ``Rx(a) Ry(b) = [[cb, 0, sb], [sa sb, ca, -sa cb], [-ca sb, sa, ca cb]]``, so
    ``a = atan2(R[2,1], R[1,1])`` and ``b = atan2(R[0,2], R[0,0])`` (exact while |b| < 90 deg).
    """
    a = np.arctan2(R_J[2, 1], R_J[1, 1])
    if n_hinge == 1:
        return np.array([a])
    return np.array([a, np.arctan2(R_J[0, 2], R_J[0, 0])])


def cardan_rates(theta, w_rel_J: np.ndarray, n_hinge: int) -> np.ndarray:
    """Hinge rates from the relative angular velocity in the joint (bus-side) frame [rad/s].

    ``w_rel = e_x theta_1' + Rx(theta_1) e_y theta_2'`` (the two vectors are orthogonal).
    """
    if n_hinge == 1:
        return np.array([w_rel_J[0]])
    a = float(theta[0])
    return np.array([w_rel_J[0], w_rel_J[1] * np.cos(a) + w_rel_J[2] * np.sin(a)])


@dataclass(frozen=True, eq=False)
class FiniteAppendage:
    """One appendage in its own floating frame P (finite-rotation layout).

    Attributes
    ----------
    C : (3, 3)
        Columns: P axes in S at zero hinge angles (joint frame).
    hinge : (3,)
        Hinge point in S [m] (origin of P).
    positions : (n_p, 3)
        Point-cloud positions in P [m].
    masses : (n_p,) [kg]
    Psi : (3 n_p, n_e)
        Fixed-interface mode shapes at the points, P axes (n_e = 0 for a rigid appendage).
    K_el, M_el : (n_e, n_e)
        Reduced stiffness and mass of the elastic coordinates.
    omega2 : (n_e,)
        Squared clamped-root frequencies [rad^2/s^2].
    n_hinge : int
        1 (revolute) or 2 (Cardan).
    """

    C: np.ndarray
    hinge: np.ndarray
    positions: np.ndarray
    masses: np.ndarray
    Psi: np.ndarray
    K_el: np.ndarray
    M_el: np.ndarray
    omega2: np.ndarray
    n_hinge: int

    @property
    def n_el(self) -> int:
        return self.Psi.shape[1]

    @property
    def mass(self) -> float:
        return float(self.masses.sum())

    @property
    def center_of_mass(self) -> np.ndarray:
        """Centre of mass in P [m]."""
        return self.masses @ self.positions / self.mass

    def inertia_about_com(self) -> np.ndarray:
        """Undeformed inertia about the appendage's centre of mass, P axes [kg m^2]."""
        r = self.positions - self.center_of_mass
        rr = np.einsum("pk,pk->p", r, r)
        return np.einsum("p,pij->ij", self.masses, rr[:, None, None] * np.eye(3) - r[:, :, None] * r[:, None, :])


@dataclass(frozen=True, eq=False)
class FiniteSatellite:
    """The reduced satellite in the finite-rotation hinge layout (wraps the :class:`ReducedSatellite`)."""

    reduced: ReducedSatellite
    appendages: tuple

    @property
    def structure(self):
        return self.reduced.structure

    @property
    def first_elastic_frequency(self) -> float:
        """Lowest clamped-root elastic frequency of any flexible appendage [rad/s] (inf if all rigid)."""
        w = [float(np.sqrt(fa.omega2[0])) for fa in self.appendages if fa.n_el > 0]
        return min(w) if w else float("inf")


def _joint_frame(axes: np.ndarray, where: str) -> np.ndarray:
    a1 = axes[0]
    if axes.shape[0] == 2:
        a2 = axes[1]
        check(abs(float(a1 @ a2)) <= 1e-9, f"{where}.hinge_axes", axes.tolist(),
              "two orthogonal axes for the finite-rotation (Cardan) hinge")
    else:
        e = np.eye(3)[int(np.argmin(np.abs(a1)))]
        a2 = e - (e @ a1) * a1
        a2 = a2 / np.linalg.norm(a2)
    a3 = np.cross(a1, a2)
    return np.column_stack([a1, a2, a3 / np.linalg.norm(a3)])


def finite_layout(reduced: ReducedSatellite) -> FiniteSatellite:
    """Frames, clouds and elastic bases of every appendage for the finite-rotation layout.

    Raises
    ------
    spinevo.errors.ParameterError
        For an appendage with three hinge axes (a spherical hinge: not supported) or two
        non-orthogonal axes.
    """
    out = []
    for k, (app, am) in enumerate(zip(reduced.structure.appendages, reduced.appendages)):
        where = f"appendages[{k}]"
        n_h = am.n_hinge
        check(n_h in (1, 2), f"{where}.hinge_axes", app.hinge_axes,
              "1 axis (revolute) or 2 axes (Cardan) for hinge='finite'")
        C = _joint_frame(am.basis.axes, where)
        hinge = np.asarray(app.root_position, dtype=float)
        pos = (am.cloud.positions - hinge) @ C
        n_p = pos.shape[0]
        Psi_S = am.Psi[:, n_h:]
        Psi = np.einsum("ji,pjm->pim", C, Psi_S.reshape(n_p, 3, -1)).reshape(3 * n_p, -1)
        out.append(FiniteAppendage(C=C, hinge=hinge, positions=pos, masses=np.asarray(am.cloud.masses),
                                   Psi=Psi, K_el=am.K_red[n_h:, n_h:].copy(), M_el=am.M_red[n_h:, n_h:].copy(),
                                   omega2=np.asarray(am.basis.omega2, dtype=float), n_hinge=n_h))
    return FiniteSatellite(reduced=reduced, appendages=tuple(out))


def finite_state_invariants(fs: FiniteSatellite, bus_state, panel_states):
    """Kinetic energy and angular momentum about the CoM from the nodes' states.

    Parameters
    ----------
    fs : FiniteSatellite
    bus_state : tuple (p, R, v, w_loc)
        Bus node position, rotation (v_N = R v_S), velocity and angular velocity in S.
    panel_states : sequence of tuple (p, R, v, w_loc, q, qd)
        Each appendage node's position, rotation (v_N = R v_P), velocity, angular velocity
        in P, and its elastic coordinates and rates.

    Returns
    -------
    T : float [J]; H_N : (3,) [N m s]; r_cm, v_cm : (3,)

    Notes
    -----
    Point i of appendage k: r_i = p_k + R_k (x_i + Psi_i q), v_i = v_k + R_k (w_k x (x_i + Psi_i q)
    + Psi_i q'); the bus as in :func:`spinevo.appendage.invariants.state_invariants`.
    """
    bus = fs.structure.bus
    p, R, v, w = (np.asarray(a, dtype=float) for a in bus_state)
    rc = p + R @ bus.center
    vc = v + R @ np.cross(w, bus.center)
    T = 0.5 * bus.mass * vc @ vc + 0.5 * w @ bus.inertia @ w
    H = bus.mass * np.cross(rc, vc) + R @ (bus.inertia @ w)
    msum, mr, mv = bus.mass, bus.mass * rc, bus.mass * vc
    for fa, (pk, Rk, vk, wk, q, qd) in zip(fs.appendages, panel_states):
        x = fa.positions
        vl = np.cross(wk, x)
        if fa.n_el:
            x = x + (fa.Psi @ q).reshape(-1, 3)
            vl = np.cross(wk, x) + (fa.Psi @ qd).reshape(-1, 3)
        r = pk + x @ Rk.T
        vv = vk + vl @ Rk.T
        m = fa.masses
        T += 0.5 * float(m @ np.einsum("pk,pk->p", vv, vv))
        H = H + (m[:, None] * np.cross(r, vv)).sum(axis=0)
        msum += float(m.sum())
        mr = mr + m @ r
        mv = mv + m @ vv
    r_cm, v_cm = mr / msum, mv / msum
    return T, H - msum * np.cross(r_cm, v_cm), r_cm, v_cm

"""Closed-form invariants of a flexible satellite state: kinetic energy, momentum, centre of mass."""

from __future__ import annotations

import numpy as np

from spinevo.appendage.model import ReducedSatellite

__all__ = ["state_invariants"]


def state_invariants(reduced: ReducedSatellite, p, R, v, w_loc, qs, qds):
    """Kinetic energy, angular momentum about the CoM, CoM position and velocity.

    Parameters
    ----------
    reduced : ReducedSatellite
    p, v : (3,) node position and velocity, inertial [m, m/s]
    R : (3, 3) node rotation, v_N = R v_S
    w_loc : (3,) angular velocity in S [rad/s]
    qs, qds : sequence of (n_r,) reduced coordinates and rates per appendage

    Returns
    -------
    T : float [J]; H_N : (3,) [N m s]; r_cm, v_cm : (3,)

    Notes
    -----
    Point i of an appendage: r_i = p + R (x_i + Psi_i q), v_i = v + R (w x (x_i + Psi_i q)
    + Psi_i q'); bus: r_c = p + R c, v_c = v + R (w x c), H = m r_c x v_c + R J_c w.
    H about the CoM = sum m r x v - M r_cm x v_cm.
    """
    bus = reduced.structure.bus
    rc = p + R @ bus.center
    vc = v + R @ np.cross(w_loc, bus.center)
    T = 0.5 * bus.mass * vc @ vc + 0.5 * w_loc @ bus.inertia @ w_loc
    H = bus.mass * np.cross(rc, vc) + R @ (bus.inertia @ w_loc)
    msum = bus.mass
    mr = bus.mass * rc
    mv = bus.mass * vc
    for am, q, qd in zip(reduced.appendages, qs, qds):
        x = am.cloud.positions + (am.Psi @ q).reshape(-1, 3)
        vl = np.cross(w_loc, x) + (am.Psi @ qd).reshape(-1, 3)
        r = p + x @ R.T
        vv = v + vl @ R.T
        m = am.cloud.masses
        T += 0.5 * float(m @ np.einsum("pk,pk->p", vv, vv))
        H = H + (m[:, None] * np.cross(r, vv)).sum(axis=0)
        msum += float(m.sum())
        mr = mr + m @ r
        mv = mv + m @ vv
    r_cm, v_cm = mr / msum, mv / msum
    return T, H - msum * np.cross(r_cm, v_cm), r_cm, v_cm

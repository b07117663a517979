"""Closed-form invariants of a flexible satellite state: kinetic energy, momentum, centre of mass."""

from __future__ import annotations

import numpy as np

from spinevo.appendage.model import ReducedSatellite

__all__ = ["state_invariants", "initial_invariants", "joint_potential"]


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


def joint_potential(reduced: ReducedSatellite, qs, z) -> float:
    """Elastic + recoverable hysteretic energy of all hinges [J].

    Hinge j of appendage k has angle u = q_k[j] (its Craig–Bampton static-mode coordinate); the
    linear part stores k_el u^2/2 and the Bouc–Wen part (1 - a) k z^2 / (2 A), the energy its
    hysteretic state gives back on unloading; ``z`` lists the states hinge by hinge (zeros when
    None or for a hinge without hysteresis).
    """
    V, i = 0.0, 0
    for app, am, q in zip(reduced.structure.appendages, reduced.appendages, qs):
        bw = app.joint.bouc_wen
        for j in range(am.n_hinge):
            u = float(q[j])
            V += 0.5 * app.joint.elastic_stiffness * u * u
            if bw is not None and z is not None:
                V += (1.0 - bw.a) * bw.k * float(z[i]) ** 2 / (2.0 * bw.A)
            i += 1
    return V


def initial_invariants(reduced: ReducedSatellite, omega_B, initial=None) -> tuple[float, float]:
    """(|H_N| [kg m^2/s], E [J]) of a flexible state before it moves, in closed form.

    The state is the one :func:`spinevo.flexible.run.run_flexible` starts from: the bus node at
    p = -R c (c the model's centre of mass in S), moving rigidly with the body rate, v = omega x p;
    the appendages at ``initial`` (its dict ``{"q", "qd", "z"}``; None: undeformed, at rest in
    the bus frame, z = 0). E = T + sum q K_red q / 2 + the hinge potential. |H_N| and E do not
    depend on the attitude, so it is taken as the identity.

    Parameters
    ----------
    reduced : ReducedSatellite
    omega_B : array_like, shape (3,)
        Body rates of the undeformed assembly in B [rad/s].
    initial : dict, optional
    """
    initial = {} if initial is None else initial
    _, dcm_BS = reduced.structure.principal_inertia()
    w_S = dcm_BS.T @ np.asarray(omega_B, dtype=float)
    zero = [np.zeros(am.n_red) for am in reduced.appendages]
    qs = [np.asarray(q, dtype=float) for q in initial.get("q") or zero]
    qds = [np.asarray(q, dtype=float) for q in initial.get("qd") or zero]
    R = np.eye(3)
    p = -reduced.center_of_mass
    v = np.cross(w_S, p)
    T, H, _, _ = state_invariants(reduced, p, R, v, w_S, qs, qds)
    elastic = sum(0.5 * float(q @ am.K_red @ q) for am, q in zip(reduced.appendages, qs))
    return float(np.linalg.norm(H)), float(T + elastic + joint_potential(reduced, qs, initial.get("z")))

"""Steady spin of the deformed flexible satellite about its deformed major axis.

A flexible satellite spinning about the major axis of its *undeformed* inertia is not in a
steady state: the centrifugal load deflects the appendages, the deflection tilts the
principal axes (products of inertia appear) and shifts the centre of mass, so the body
nutates slightly about the new axis, the hinges cycle and the Bouc–Wen joints dissipate.
The steady state that the "no dissipation for pure spin about the major axis" claim refers
to is the fixed point

    K_red q + M_hinge(u) = -Psi^T m [omega x (omega x (x + Psi q - c(q)))]    (every appendage)
    omega  parallel to the major principal axis of J(q) about c(q),  |omega| given

with x the undeformed point positions, c(q) the deformed system CoM and J(q) the deformed
inertia (bus + point clouds). In it every point moves on a circle about the CoM at a
constant deflection, so u' = 0: nothing cycles and the exact dissipation rate is zero. The
hinge moment is taken on the virgin curve (one monotone loading from u = 0, z = 0), which is
how a slowly spun-up satellite reaches its deflection.

The fixed point is found by Picard iteration (deflection from the loads of the previous
deflection, then the spin axis from the deformed inertia); it contracts roughly like
(spin rate / hinge frequency)^2, small wherever the quasi-static picture applies (seed
asymmetric model at 0.31 rad/s: 9 iterations to a 4e-16 change).
"""

from __future__ import annotations

import numpy as np

from spinevo.appendage.model import ReducedSatellite
from spinevo.errors import check

__all__ = ["steady_spin_state"]


def _deformed_mass_properties(reduced: ReducedSatellite, qs):
    """Deformed point positions per appendage, system CoM c and inertia J about c (in S)."""
    bus = reduced.structure.bus
    xs = [am.cloud.positions + (am.Psi @ q).reshape(-1, 3) for am, q in zip(reduced.appendages, qs)]
    m_tot = bus.mass + sum(float(am.cloud.masses.sum()) for am in reduced.appendages)
    c = bus.mass * bus.center
    for am, x in zip(reduced.appendages, xs):
        c = c + am.cloud.masses @ x
    c = c / m_tot
    d = bus.center - c
    J = bus.inertia + bus.mass * (d @ d * np.eye(3) - np.outer(d, d))
    for am, x in zip(reduced.appendages, xs):
        r = x - c
        J = J + np.einsum("p,pij->ij", am.cloud.masses,
                          np.einsum("pk,pk->p", r, r)[:, None, None] * np.eye(3) - r[:, :, None] * r[:, None, :])
    return xs, c, 0.5 * (J + J.T)


def _static_deflection(reduced: ReducedSatellite, omega_S, xs, c):
    """Reduced coordinates and Bouc–Wen states balancing the centrifugal loads of (xs, c)."""
    from spinevo.appendage.quasistatic import _qs_hinge_n1  # the static hinge solver (virgin loading)

    qs, zs = [], []
    for app, am, x in zip(reduced.structure.appendages, reduced.appendages, xs):
        r = x - c
        a = np.cross(omega_S, np.cross(omega_S, r))
        Q = -am.Psi.T @ (am.cloud.masses[:, None] * a).reshape(-1)
        nh = am.n_hinge
        q = np.zeros(am.n_red)
        if am.n_red > nh:
            q[nh:] = np.linalg.solve(am.K_red[nh:, nh:], Q[nh:])
        law, bw = app.joint, app.joint.bouc_wen
        for j in range(nh):
            if bw is None:
                q[j] = Q[j] / law.elastic_stiffness
                zs.append(0.0)
            else:
                u, z = _qs_hinge_n1(np.array([Q[j]]), np.array([float(law.elastic_stiffness)]), (1.0 - bw.a) * bw.k, 0.0,
                                    bw.A, bw.beta, bw.gamma, bw.u_y, True)
                q[j] = u[0]
                zs.append(float(z[0]))
        qs.append(q)
    return qs, zs


def steady_spin_state(reduced: ReducedSatellite, spin_rate: float, *,
                      tol: float = 1e-14, max_iter: int = 200, axis: str = "major"):
    """Steady spin about the deformed major (or intermediate, or minor) axis at ``spin_rate``.

    Parameters
    ----------
    reduced : ReducedSatellite
    spin_rate : float
        |omega| [rad/s].
    tol : float
        Convergence of the iteration: relative change of the reduced coordinates and of the
        spin axis per iteration.
    max_iter : int
    axis : {"major", "intermediate", "minor"}
        Principal axis of the deformed inertia to spin about. The intermediate-axis state is
        the (unstable) fixed point whose energy at given |H| bounds the separatrix of the
        deformed assembly; the major-axis state is the relaxed one (minimum energy at |H|).

    Returns
    -------
    omega_B : (3,) ndarray
        Angular velocity [rad/s] in the principal frame B of the *undeformed* structure
        (the input frame of :func:`spinevo.flexible.run_flexible`).
    initial : dict
        ``{"q", "qd", "z"}`` for ``run_flexible(initial=...)`` (qd = 0).
    info : dict
        iterations, tilt [rad] of the deformed axis from the undeformed one,
        CoM shift [m], residual.

    Notes
    -----
    See the module docstring for the fixed-point equations. ``run_flexible`` starts the
    assembly as a rigid rotation about the *undeformed* CoM; with the deformed CoM shifted
    by dc the system then also translates uniformly at omega x dc, which does not change the
    motion relative to the CoM.
    """
    check(np.isfinite(spin_rate) and spin_rate > 0, "spin_rate", spin_rate, "a rate > 0 rad/s")
    axes = {"minor": 0, "intermediate": 1, "major": 2}
    check(axis in axes, "axis", axis, "'major', 'intermediate' or 'minor'")
    k = axes[axis]
    _, dcm_BS = reduced.structure.principal_inertia()
    e0 = dcm_BS[k]                      # undeformed principal axis in S
    e = e0.copy()
    qs = [np.zeros(am.n_red) for am in reduced.appendages]
    zs: list = []
    res = np.inf
    it = 0
    for it in range(1, max_iter + 1):
        xs, c, _ = _deformed_mass_properties(reduced, qs)
        qs_new, zs = _static_deflection(reduced, spin_rate * e, xs, c)
        _, _, J_new = _deformed_mass_properties(reduced, qs_new)
        _, V = np.linalg.eigh(J_new)
        e_new = V[:, k] * np.sign(V[:, k] @ e)
        # relative change, floored at 1e-4 (rad / modal units): a spin that leaves the panels
        # unloaded (deflection ~1e-18, e.g. about a symmetric panel axis, or every appendage in line
        # with the spin's centrifugal field) has only round-off to compare, whose noise (~1e-18)
        # must stay below tol; with the floor tol = 1e-14 still asks 1e-18 absolute of a small
        # deflection (a 1e-9 floor let that noise fail the check at random, by BLAS threading)
        scale = max(max(float(np.max(np.abs(q))) for q in qs_new), 1e-4)
        res = max(max(float(np.max(np.abs(a - b))) for a, b in zip(qs_new, qs)) / scale,
                  float(np.linalg.norm(e_new - e)))
        qs, e = qs_new, e_new
        if res <= tol:
            break
    check(res <= max(tol, 1e-10), "steady_spin_state", f"residual {res:.2e} after {it} iterations",
          "a converging fixed point (spin rate far below the post-yield hinge frequency)")
    _, c, _ = _deformed_mass_properties(reduced, qs)
    omega_B = dcm_BS @ (spin_rate * e)
    info = {"iterations": it, "residual": res, "tilt": float(np.arccos(min(1.0, abs(e @ e0)))),
            "com_shift": float(np.linalg.norm(c - reduced.center_of_mass))}
    return omega_B, {"q": qs, "qd": [np.zeros_like(q) for q in qs], "z": zs}, info

"""Period-averaged integrator: steps the slow variables (T, H_N) over many rotations.

Between save times the state is the torque-free orbit labelled by (H_N, T); internal dissipation
only drains T at fixed H_N:

    dT/dt = -<P_d>(|H|, I_d) + (2T/|H|^2) H_N . <tau_ext_N>,   dH_N/dt = <tau_ext_N>,
    dE_diss/dt = <P_d>,      I_d = |H|^2 / (2T),

where <.> is the time average over one body-rate cycle of the torque-free motion (Jacobi
elliptic form, :mod:`spinevo.rigid.torquefree`). For a :class:`~spinevo.dissipation.laws.TabulatedLaw`
the table already holds cycle averages and is used directly. The external-power term is the
secular average for an inertially fixed torque: over the precession about H the transverse part
of omega_N averages out, leaving <omega_N> = (2T/|H|^2) H_N (so a torque along H spins the body
up at constant I_d).

Separatrix: at I_d = I_int the period diverges like ln(4/k'), but <P_d> stays bounded and
continuous (it tends to its value at intermediate-axis spin), so dT/dt is finite there and the
adaptive step shrinks only as far as the log-singular derivative requires: the crossing is
neither stalled on nor stepped over. The cycle quadrature grows with K(k) (fixed-width panels).
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from spinevo.dissipation.laws import table_power_nb
from spinevo.errors import check
from spinevo.evolve.cycle_nb import averaged_power_nb
from spinevo.evolve.types import ExternalTorque, SolverSettings, Trajectory
from spinevo.rigid.torquefree import TorqueFreeMotion
from spinevo.rotations import quat_to_dcm

__all__ = ["integrate_averaged", "averaged_power", "averaged_power_function", "phase0_rates",
           "representative_attitude"]


def averaged_power_function(law, I_B, settings: SolverSettings | None = None):
    """Return ``f(H, I_d) -> <P_d>`` (W), the cycle-averaged power on the torque-free orbit (H, I_d).

    Table laws already hold cycle averages; compiled laws use :func:`averaged_power_nb`; any
    other law object with ``power(omega_B, I_B)`` uses :meth:`spinevo.rigid.torquefree.TorqueFreeMotion.cycle_average`.
    """
    I_B = np.ascontiguousarray(I_B, dtype=float)
    Imin, Imax = float(I_B.min()), float(I_B.max())
    panel_width = float(settings.panel_width) if settings else 1.0
    n_nodes = int(settings.n_nodes) if settings else 8
    if getattr(law, "is_cycle_average", False):
        spec = law.numba_spec()

        def f(H, I_d):
            if I_d >= Imax or I_d <= Imin:
                return 0.0
            return table_power_nb(float(H), float(I_d), spec.H_grid, spec.Id_grid, spec.P_table)
    elif hasattr(law, "numba_spec"):
        spec = law.numba_spec()
        x, w = np.polynomial.legendre.leggauss(n_nodes)

        def f(H, I_d):
            return averaged_power_nb(spec.kind, spec.params, spec.H_grid, spec.Id_grid, spec.P_table,
                                     float(H), float(I_d), I_B, x, w, panel_width)
    else:
        def f(H, I_d):
            if I_d >= Imax or I_d <= Imin:
                return 0.0
            motion = TorqueFreeMotion.from_invariants(float(H), float(I_d), I_B)
            return float(motion.cycle_average(lambda om: law.power(om, I_B)))
    return f


def averaged_power(law, H, I_d, I_B, settings: SolverSettings | None = None) -> float:
    """Cycle-averaged dissipated power <P_d> in W on the torque-free orbit (H, I_d)."""
    return float(averaged_power_function(law, I_B, settings)(H, I_d))


def phase0_rates(H, I_d, I_B) -> np.ndarray:
    """Body rates (n, 3) rad/s at elliptic phase u = 0 of the orbits (H (n,), I_d (n,)).

    With sn = 0, cn = dn = 1 both branches give omega = (a_1, 0, a_3) in sorted axes, with
    a_1^2 = H^2 (I_3 - I_d)/(I_d I_1 (I_3 - I_1)) and a_3^2 = H^2 (I_d - I_1)/(I_d I_3 (I_3 - I_1)).
    """
    I_B = np.asarray(I_B, float)
    H = np.atleast_1d(np.asarray(H, float))
    I_d = np.atleast_1d(np.asarray(I_d, float))
    order = np.argsort(I_B, kind="stable")
    I1, _, I3 = I_B[order]
    out = np.zeros((H.size, 3))
    if I3 - I1 <= 1e-15 * I3:  # sphere: any axis
        out[:, order[2]] = H / I3
        return out
    out[:, order[0]] = H * np.sqrt(np.clip((I3 - I_d) / (I_d * I1 * (I3 - I1)), 0.0, None))
    out[:, order[2]] = H * np.sqrt(np.clip((I_d - I1) / (I_d * I3 * (I3 - I1)), 0.0, None))
    return out


def representative_attitude(H_N, H_B) -> np.ndarray:
    """Scalar-first q_BN (..., 4) of the smallest rotation with dcm_BN H_N/|H_N| = H_B/|H_B|.

    H_N, H_B : (..., 3). A passive dcm about e by angle phi turns vectors actively by -phi, so the
    axis is e = -(a x b)/|a x b| with a = H_N^, b = H_B^ (antiparallel: a half turn about a
    perpendicular axis).
    """
    a = np.asarray(H_N, float)
    b = np.asarray(H_B, float)
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    axis = np.cross(a, b)
    s = np.linalg.norm(axis, axis=-1)
    c = np.clip(np.sum(a * b, axis=-1), -1.0, 1.0)
    angle = np.arctan2(s, c)
    e = -axis / np.where(s > 0, s, 1.0)[..., None]
    anti = (s < 1e-15) & (c < 0)
    if np.any(anti):
        trial = np.cross(a, [1.0, 0.0, 0.0])
        trial = np.where((np.linalg.norm(trial, axis=-1) < 1e-8)[..., None], np.cross(a, [0.0, 1.0, 0.0]), trial)
        trial /= np.linalg.norm(trial, axis=-1, keepdims=True)
        e = np.where(anti[..., None], trial, e)
        angle = np.where(anti, np.pi, angle)
    return np.concatenate([np.cos(angle / 2)[..., None], e * np.sin(angle / 2)[..., None]], axis=-1)


def integrate_averaged(omega0_B, q0_BN, I_B, law, t_save, settings: SolverSettings,
                       external_torque: ExternalTorque | None = None) -> Trajectory:
    """Averaged evolution through the save times ``t_save`` (s); see :func:`spinevo.evolve.evolve`."""
    wall = time.perf_counter()
    I_B = np.asarray(I_B, float)
    ext = external_torque or ExternalTorque.none()
    check(ext.kind in (0, 1), "external_torque", f"kind {ext.kind}",
          "no torque or a constant inertial torque for method = 'averaged' (the solar torque runs with "
          "method = 'full'; its orbit average is spinevo.environment.averaging, not yet in this integrator)")
    tau_N = ext.tau_N if ext.kind == 1 else np.zeros(3)
    omega0_B = np.asarray(omega0_B, float)
    q0 = np.asarray(q0_BN, float)
    q0 = q0 / np.linalg.norm(q0)
    H_B0 = I_B * omega0_B
    H_N0 = quat_to_dcm(q0).T @ H_B0
    T0 = 0.5 * float(omega0_B @ H_B0)
    Imax = float(I_B.max())
    has_ext = bool(np.any(tau_N != 0.0))
    power = averaged_power_function(law, I_B, settings)
    n_rhs = [0]

    def rhs(t, y):
        n_rhs[0] += 1
        T = y[0]
        H_N = y[1:4]
        H2 = float(H_N @ H_N)
        H = np.sqrt(H2)
        T_floor = H2 / (2.0 * Imax)
        P = 0.0 if T <= T_floor * (1 + 1e-15) else power(H, H2 / (2.0 * T))
        ext_power = (2.0 * T / H2) * float(H_N @ tau_N) if has_ext else 0.0
        return np.array([-P + ext_power, tau_N[0], tau_N[1], tau_N[2], P])

    y0 = np.concatenate([[T0], H_N0, [0.0]])
    t_save = np.asarray(t_save, float)
    scale = np.array([T0, *([np.linalg.norm(H_N0)] * 3), T0])
    sol = solve_ivp(rhs, (t_save[0], t_save[-1]), y0, method="DOP853", t_eval=t_save,
                    rtol=settings.rtol, atol=settings.atol * scale, max_step=settings.max_step)
    Y = sol.y.T
    n = Y.shape[0]
    omega = np.empty((n, 3))
    q = np.empty((n, 4))
    P = np.empty(n)
    H2 = np.sum(Y[:, 1:4] ** 2, axis=1)
    H = np.sqrt(H2)
    I_d = np.minimum(H2 / (2.0 * Y[:, 0]), Imax)
    omega[:] = phase0_rates(H, I_d, I_B)
    q[:] = representative_attitude(Y[:, 1:4], I_B * omega)
    for i in range(n):
        P[i] = power(H[i], I_d[i])
    status = "ok" if sol.status == 0 else "error"
    # mean rate about H is 2T/|H|: count of revolutions about H
    rate = 2.0 * Y[:, 0] / np.linalg.norm(Y[:, 1:4], axis=1)
    turns = float(np.trapezoid(rate, t_save[:n]) / (2 * np.pi)) if n > 1 else 0.0
    # DOP853 in solve_ivp spends 12 evaluations per step (plus 3 per dense-output interval)
    # wall time includes building the representative states at the save times
    stats = {"n_steps": int(sol.nfev // 12), "n_rhs": int(n_rhs[0]), "n_rejected": -1,
             "n_rotations": turns, "wall_s": time.perf_counter() - wall, "method": "averaged"}
    return Trajectory(t=t_save[:n].copy(), omega_BN_B=omega, q_BN=q, P_d=P, E_diss=Y[:, 4].copy(),
                      H_N=Y[:, 1:4].copy(), I_B=I_B, status=status,
                      message="reached t_end" if status == "ok" else str(sol.message), stats=stats)

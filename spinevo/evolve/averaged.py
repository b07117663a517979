"""Period-averaged integrator: steps the slow variables (T, H_N) over many rotations.

Between save times the state is the torque-free orbit labelled by (H_N, T); internal dissipation
only drains T at fixed H_N:

    dT/dt = -<P_d>(|H|, I_d) + (2T/|H|^2) H_N . <tau_ext_N>,   dH_N/dt = <tau_ext_N>,
    dE_diss/dt = <P_d>,      I_d = |H|^2 / (2T),

where <.> is the time average over one body-rate cycle of the torque-free motion (Jacobi
elliptic form, :mod:`spinevo.evolve.cycle`). For a :class:`~spinevo.dissipation.TabulatedLaw`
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

from spinevo.evolve.cycle import cycle_average, orbit_rates
from spinevo.evolve.full import _quat_to_dcm
from spinevo.evolve.types import ExternalTorque, SolverSettings, Trajectory

__all__ = ["integrate_averaged", "averaged_power", "representative_attitude"]


def averaged_power(law, H, I_d, I_B, settings: SolverSettings | None = None) -> float:
    """Cycle-averaged dissipated power <P_d> in W on the torque-free orbit (H, I_d)."""
    I_B = np.asarray(I_B, float)
    if I_d >= I_B.max() or I_d <= I_B.min():
        return 0.0
    if getattr(law, "is_cycle_average", False):
        return float(law.power_at(H, I_d))
    s = settings or SolverSettings(method="averaged")
    return cycle_average(lambda om: law.power(om, I_B), H, I_d, I_B,
                         panel_width=s.panel_width, n_nodes=s.n_nodes)


def representative_attitude(H_N, H_B) -> np.ndarray:
    """Scalar-first q_BN of the smallest rotation with dcm_BN H_N/|H_N| = H_B/|H_B|."""
    a = np.asarray(H_N, float) / np.linalg.norm(H_N)
    b = np.asarray(H_B, float) / np.linalg.norm(H_B)
    axis = np.cross(a, b)
    s = np.linalg.norm(axis)
    c = float(np.clip(a @ b, -1.0, 1.0))
    if s < 1e-15:
        if c > 0:
            return np.array([1.0, 0.0, 0.0, 0.0])
        # antiparallel: half turn about any axis perpendicular to a
        perp = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(perp) < 1e-8:
            perp = np.cross(a, [0.0, 1.0, 0.0])
        perp /= np.linalg.norm(perp)
        return np.concatenate([[0.0], perp])
    angle = np.arctan2(s, c)
    # a passive dcm about e by angle phi turns vectors actively by -phi: use e = -(a x b)/|a x b|
    e = -axis / s
    return np.concatenate([[np.cos(angle / 2)], e * np.sin(angle / 2)])


def integrate_averaged(omega0_B, q0_BN, I_B, law, t_save, settings: SolverSettings,
                       external_torque: ExternalTorque | None = None) -> Trajectory:
    """Averaged evolution through the save times ``t_save`` (s); see :func:`spinevo.evolve.evolve`."""
    I_B = np.asarray(I_B, float)
    ext = external_torque or ExternalTorque.none()
    tau_N = ext.tau_N if ext.kind == 1 else np.zeros(3)
    omega0_B = np.asarray(omega0_B, float)
    q0 = np.asarray(q0_BN, float)
    q0 = q0 / np.linalg.norm(q0)
    H_B0 = I_B * omega0_B
    H_N0 = _quat_to_dcm(q0).T @ H_B0
    T0 = 0.5 * float(omega0_B @ H_B0)
    Imax = float(I_B.max())
    has_ext = bool(np.any(tau_N != 0.0))
    n_rhs = [0]

    def rhs(t, y):
        n_rhs[0] += 1
        T = y[0]
        H_N = y[1:4]
        H2 = float(H_N @ H_N)
        H = np.sqrt(H2)
        T_floor = H2 / (2.0 * Imax)
        P = 0.0 if T <= T_floor * (1 + 1e-15) else averaged_power(law, H, H2 / (2.0 * T), I_B, settings)
        ext_power = (2.0 * T / H2) * float(H_N @ tau_N) if has_ext else 0.0
        return np.array([-P + ext_power, tau_N[0], tau_N[1], tau_N[2], P])

    y0 = np.concatenate([[T0], H_N0, [0.0]])
    t_save = np.asarray(t_save, float)
    scale = np.array([T0, *([np.linalg.norm(H_N0)] * 3), T0])
    wall = time.perf_counter()
    sol = solve_ivp(rhs, (t_save[0], t_save[-1]), y0, method="DOP853", t_eval=t_save,
                    rtol=settings.rtol, atol=settings.atol * scale, max_step=settings.max_step)
    wall = time.perf_counter() - wall
    Y = sol.y.T
    n = Y.shape[0]
    omega = np.empty((n, 3))
    q = np.empty((n, 4))
    P = np.empty(n)
    for i in range(n):
        T = Y[i, 0]
        H_N = Y[i, 1:4]
        H2 = float(H_N @ H_N)
        H = np.sqrt(H2)
        I_d = min(H2 / (2.0 * T), Imax)
        omega[i] = orbit_rates(H, I_d, I_B, np.zeros(1))[0]
        q[i] = representative_attitude(H_N, I_B * omega[i])
        P[i] = averaged_power(law, H, I_d, I_B, settings)
    status = "ok" if sol.status == 0 else "error"
    # mean rate about H is 2T/|H|: count of revolutions about H
    rate = 2.0 * Y[:, 0] / np.linalg.norm(Y[:, 1:4], axis=1)
    turns = float(np.trapezoid(rate, t_save[:n]) / (2 * np.pi)) if n > 1 else 0.0
    # DOP853 in solve_ivp spends 12 evaluations per step (plus 3 per dense-output interval)
    stats = {"n_steps": int(sol.nfev // 12), "n_rhs": int(n_rhs[0]), "n_rejected": -1,
             "n_rotations": turns, "wall_s": wall, "method": "averaged"}
    return Trajectory(t=t_save[:n].copy(), omega_BN_B=omega, q_BN=q, P_d=P, E_diss=Y[:, 4].copy(),
                      H_N=Y[:, 1:4].copy(), I_B=I_B, status=status,
                      message="reached t_end" if status == "ok" else str(sol.message), stats=stats)

"""Dissipated power at a spin state, quasi-static: the appendages' response to the inertial field.

``quasi_static_power`` solves the appendage response to the body-frame inertial field of
the rigid torque-free motion, a = omega' x r + omega x (omega x r) (r from the system
CoM), statically: the hinge law with its hysteresis balances the hinge moment of the
d'Alembert loads -m a, the elastic modes follow K eta = F. Valid when the tumbling
frequencies are far below the first appendage mode; the ratio is returned. numpy/numba
only; the direct Exudyn estimate is :func:`spinevo.flexible.power.dissipated_power`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np
from scipy.integrate import solve_ivp

from spinevo.appendage.model import ReducedSatellite, reduce_satellite
from spinevo.errors import check
from spinevo.hysteresis.n1 import dissipated_increment, increment_n1
from spinevo.rigid.euler import euler_rhs
from spinevo.rigid.torquefree import TorqueFreeMotion

__all__ = ["PowerEstimate", "QuasiStaticResponse", "quasi_static_power",
           "quasi_static_response", "quasi_static_initial", "first_appendage_frequency",
           "body_rate_period"]


@dataclass(frozen=True, eq=False)
class PowerEstimate:
    """Mean dissipated power at a spin state.

    Attributes
    ----------
    P_d : float [W]
    sigma : float [W] (1-sigma uncertainty: cycle-to-cycle spread and energy-ledger residual
        for the direct method; discretisation estimate for the quasi-static one)
    method : "direct" | "quasi-static"
    details : dict (period [s], frequency_ratio, per-cycle energies [J], ...)
    status : str
        "ok", or the failed run's status ("ledger", "momentum", "solver") for the direct
        method: a P_d whose run did not close its energy ledger relative to its own
        dissipation is reported, but flagged (also in ``details["status"]``).
    message : str
    """

    P_d: float
    sigma: float
    method: str
    details: dict = field(default_factory=dict)
    status: str = "ok"
    message: str = ""

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def body_rate_period(structure, omega_B) -> float:
    """Period of omega_B(t) of the rigid torque-free motion [s]; 2 pi/|omega| at a principal spin."""
    I, _ = structure.principal_inertia()
    w = np.asarray(omega_B, dtype=float)
    H_B = I * w
    H = float(np.linalg.norm(H_B))
    T2 = float(w @ H_B)
    motion = TorqueFreeMotion.from_invariants(H, H * H / T2, I)
    P = motion.period_omega
    if motion.regime == "principal" or not np.isfinite(P):
        return 2 * np.pi / float(np.linalg.norm(w))
    return float(P)


def first_appendage_frequency(model) -> float:
    """Lowest natural frequency [rad/s] of any appendage on its hinge (initial joint stiffness, bus fixed).

    ``model`` is a :class:`ReducedSatellite` (its cached
    :attr:`~ReducedSatellite.first_appendage_frequency`) or a structure, reduced here once: the
    form for a caller that holds only the structure (the scenario's regime warning).
    """
    if not isinstance(model, ReducedSatellite):
        model = reduce_satellite(model)
    return model.first_appendage_frequency


def _rigid_rates(I, omega_B, t):
    """omega_B(t) and its derivative from the torque-free Euler equations (DOP853, tight)."""
    sol = solve_ivp(lambda _, w: euler_rhs(w, I), (t[0], t[-1]), np.asarray(omega_B, float), method="DOP853",
                    t_eval=t, rtol=1e-12, atol=1e-15 * np.linalg.norm(omega_B))
    w = sol.y.T
    return w, euler_rhs(w, I)


@numba.njit(cache=True)
def _qs_hinge_n1(F, k_el, kh, c_dt, A, beta, gamma, u_y, has_bw):
    """Static hinge history: solve k_el u + kh z(u) + c_dt (u - u_prev) = F_i step by step.

    Safeguarded Newton on a strictly increasing function (tangent >= k_el + c_dt > 0, and
    kh dz/du >= 0 for an admissible set); z(u) is the exact n = 1 increment from the
    previous sample. Returns u, z.
    """
    n = F.size
    u = np.zeros(n)
    z = np.zeros(n)
    u0 = 0.0
    z0 = 0.0
    for i in range(n):
        cd = c_dt if i > 0 else 0.0
        slope_min = k_el + cd
        x = u0 + (F[i] - (k_el * u0 + kh * z0)) / (k_el + cd + kh * A)
        zz = increment_n1(z0, x - u0, A, beta, gamma, u_y) if has_bw else 0.0
        g = k_el * x + kh * zz + cd * (x - u0) - F[i]
        # g increases with slope >= slope_min: the root lies within |g|/slope_min of x
        d = 1.01 * abs(g) / slope_min + 1e-300
        lo = x - d
        hi = x + d
        for _ in range(200):
            if g == 0.0 or hi - lo <= 4e-16 * max(abs(lo), abs(hi)):
                break
            if g > 0.0:
                hi = x
            else:
                lo = x
            y = (zz / u_y) * (1.0 if x >= u0 else -1.0)
            cc = beta + gamma if y >= 0.0 else beta - gamma
            dg = slope_min + (kh * (A - cc * y) if has_bw else 0.0)
            xn = x - g / dg
            if not (lo < xn < hi):
                xn = 0.5 * (lo + hi)
            x = xn
            zz = increment_n1(z0, x - u0, A, beta, gamma, u_y) if has_bw else 0.0
            g = k_el * x + kh * zz + cd * (x - u0) - F[i]
        u[i] = x
        z[i] = increment_n1(z0, x - u0, A, beta, gamma, u_y) if has_bw else 0.0
        u0 = x
        z0 = z[i]
    return u, z


@dataclass(frozen=True, eq=False)
class QuasiStaticResponse:
    """Quasi-static history: t (n,), hinge angles u (n, n_h), z (n, n_h), modal eta per
    appendage, E_diss (n,) [J], hinge moments F (n, n_h) [N m]."""

    t: np.ndarray
    u: np.ndarray
    z: np.ndarray
    eta: tuple
    E_diss: np.ndarray
    F: np.ndarray
    period: float


def _hinge_loads(reduced: ReducedSatellite, omega_S, omegad_S):
    """Generalised inertial loads on every appendage's reduced coordinates, (n, n_r) each."""
    c = reduced.center_of_mass
    loads = []
    for am in reduced.appendages:
        r = am.cloud.positions - c
        m = am.cloud.masses
        PsiT = am.Psi.T.reshape(am.n_red, -1, 3)           # (n_r, n_p, 3)
        # a = wd x r + w x (w x r) = wd x r + w (w.r) - r |w|^2  (per time, per point)
        a = (np.cross(omegad_S[:, None, :], r[None]) + omega_S[:, None, :] * (r @ omega_S.T).T[:, :, None]
             - r[None] * np.einsum("tk,tk->t", omega_S, omega_S)[:, None, None])
        loads.append(-np.einsum("rpk,p,tpk->tr", PsiT, m, a))
    return loads


def quasi_static_response(reduced: ReducedSatellite, omega_B, t_end: float, steps_per_cycle: int = 2000, *,
                          rates_S=None, period: float | None = None) -> QuasiStaticResponse:
    """Quasi-static appendage response of ``reduced`` along the rigid torque-free motion from omega_B.

    ``rates_S`` (optional) replaces the torque-free motion by a prescribed kinematic one:
    a callable ``t (n,) -> (omega_S (n, 3), omega_dot_S (n, 3))`` in the structure axes
    (e.g. the seed's coning motion); then ``period`` [s] sets the sampling cycle.
    """
    structure = reduced.structure
    I, dcm_BS = structure.principal_inertia()
    if period is None:
        period = body_rate_period(structure, omega_B)
    n = max(8, int(round(t_end / period * steps_per_cycle)))
    t = np.linspace(0.0, t_end, n + 1)
    if rates_S is None:
        w_B, wd_B = _rigid_rates(I, omega_B, t)
        w_S, wd_S = w_B @ dcm_BS, wd_B @ dcm_BS
    else:
        w_S, wd_S = (np.asarray(a, dtype=float) for a in rates_S(t))
    loads = _hinge_loads(reduced, w_S, wd_S)
    dt = t[1] - t[0]
    us, zs, Fs, etas = [], [], [], []
    E = np.zeros(n + 1)
    for app, am, Q in zip(structure.appendages, reduced.appendages, loads):
        nh = am.n_hinge
        K_ff = am.K_red[nh:, nh:]
        etas.append(np.linalg.solve(K_ff, Q[:, nh:].T).T if K_ff.size else np.zeros((n + 1, 0)))
        law = app.joint
        bw = law.bouc_wen
        for j in range(nh):
            F = Q[:, j]
            u = np.zeros(n + 1)
            z = np.zeros(n + 1)
            k_el, c = law.elastic_stiffness, law.c
            kh = 0.0 if bw is None else (1.0 - bw.a) * bw.k
            if bw is None and c == 0.0:
                u[:] = F / k_el
            else:
                bwp = (bw.A, bw.beta, bw.gamma, bw.u_y) if bw is not None else (1.0, 1.0, 0.0, 1.0)
                u, z = _qs_hinge_n1(np.ascontiguousarray(F), k_el, kh, c / dt, *bwp, bw is not None)
                du = np.diff(u)
                if bw is not None:
                    for i in range(n):
                        E[i + 1] += dissipated_increment(bw, z[i], du[i])[2]
                if c > 0:
                    E[1:] += c * du**2 / dt
            us.append(u)
            zs.append(z)
            Fs.append(F)
    return QuasiStaticResponse(t=t, u=np.array(us).T, z=np.array(zs).T, eta=tuple(etas),
                               E_diss=np.cumsum(E), F=np.array(Fs).T, period=period)


def quasi_static_power(reduced: ReducedSatellite, omega_B, I_B=None, *, n_cycles: int = 2, transient: int = 1,
                       steps_per_cycle: int = 2000) -> PowerEstimate:
    """Quasi-static dissipated power at a spin state (see module notes).

    Parameters
    ----------
    reduced : ReducedSatellite
    omega_B : (3,) body rates in B [rad/s]
    I_B : ignored if None (the structure's principal inertia is used); accepted for the
        evolution side's signature
    n_cycles, transient : int
        Averaged and discarded body-rate cycles.
    steps_per_cycle : int
        Load samples per cycle (loop-area error ~ 1/N^2; sigma compares N and N/2).

    Returns
    -------
    PowerEstimate with details: period, frequency_ratio (2 pi/period over the first
    appendage frequency), E_cycle (per-cycle energies).
    """
    check(isinstance(n_cycles, int) and n_cycles >= 1, "n_cycles", n_cycles, "an integer >= 1")
    check(isinstance(transient, int) and transient >= 0, "transient", transient, "an integer >= 0")
    period = body_rate_period(reduced.structure, omega_B)
    w_app = reduced.first_appendage_frequency
    ratio = 2 * np.pi / period / w_app

    def run(spc):
        qs = quasi_static_response(reduced, omega_B, (transient + n_cycles) * period, spc)
        idx = [int(round((transient + k) * spc)) for k in range(n_cycles + 1)]
        idx = [min(i, qs.t.size - 1) for i in idx]
        e = np.diff(qs.E_diss[idx])
        return float((qs.E_diss[idx[-1]] - qs.E_diss[idx[0]]) / (qs.t[idx[-1]] - qs.t[idx[0]])), e, qs

    P, e_cycle, qs = run(steps_per_cycle)
    P_half, _, _ = run(steps_per_cycle // 2)
    sigma = abs(P - P_half) / 3.0  # Richardson: error of N ~ (P_N - P_N/2)/(2^2 - 1)
    return PowerEstimate(P_d=P, sigma=sigma, method="quasi-static",
                         details={"period": period, "frequency_ratio": ratio, "E_cycle": e_cycle,
                                  "first_appendage_frequency": w_app, "max_hinge_angle": float(np.abs(qs.u).max())})


def quasi_static_initial(reduced: ReducedSatellite, omega_B, transient: int = 1,
                         steps_per_cycle: int = 2000) -> dict:
    """Initial state for :func:`run_flexible` on the quasi-static steady loop at phase 0.

    The quasi-static solve runs ``transient`` whole body-rate cycles (so z is on its
    steady loop; the motion is periodic, so the state at t = transient*P belongs to phase
    0), and the reduced coordinates, their rates (one-sided difference) and z are taken
    at its end. ``transient = 0`` gives the static state at t = 0 on the virgin curve.
    """
    period = body_rate_period(reduced.structure, omega_B)
    t_end = max(transient, 1e-3) * period
    return initial_from_response(quasi_static_response(reduced, omega_B, t_end, steps_per_cycle), reduced)


def initial_from_response(qs: QuasiStaticResponse, reduced: ReducedSatellite) -> dict:
    """``run_flexible(initial=...)`` state at the end of a quasi-static response: the reduced
    coordinates, their rates (one-sided second-order difference) and the Bouc–Wen states z."""
    dt = qs.t[1] - qs.t[0]
    q, qd, col = [], [], 0
    for am, eta in zip(reduced.appendages, qs.eta):
        nh = am.n_hinge
        u = qs.u[:, col:col + nh]
        col += nh
        full = np.hstack([u, eta])
        q.append(full[-1].copy())
        qd.append((3 * full[-1] - 4 * full[-2] + full[-3]) / (2 * dt))
    return {"q": q, "qd": qd, "z": list(qs.z[-1])}



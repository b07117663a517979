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
from spinevo.errors import ParameterError, check
from spinevo.hysteresis.n1 import dissipated_n1_array, increment_n1
from spinevo.rigid.euler import euler_rhs
from spinevo.rigid.torquefree import TorqueFreeMotion

__all__ = ["HingeUnstableError", "PowerEstimate", "QuasiStaticResponse", "quasi_static_power",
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
def _qs_hinge_n1(F, k_el_t, kh, c_dt, A, beta, gamma, u_y, has_bw):
    """Static hinge history: solve k_el_i u + kh z(u) + c_dt (u - u_prev) = F_i step by step.

    ``k_el_t`` (n,): the elastic hinge stiffness at each sample (the joint's own, plus the
    geometric stiffness of the inertial field where it is included; > 0 — the caller checks).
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
        k_el = k_el_t[i]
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
    """Generalised inertial loads on every appendage's reduced coordinates, (n, n_r) each.

    Q_r = -sum_p m_p Psi_rp . a_p with a = omega_dot x r + omega (omega . r) - r |omega|^2 is linear
    in omega_dot and quadratic in omega: the point sums are constant tensors (:func:`_load_tensors`),
    so a sample costs two small products instead of a pass over the point cloud.
    """
    omega_S = np.asarray(omega_S, dtype=float)
    omegad_S = np.asarray(omegad_S, dtype=float)
    ww = (omega_S[:, :, None] * omega_S[:, None, :]).reshape(-1, 9)
    return [omegad_S @ B1 + ww @ B2 for B1, B2 in _load_tensors(reduced)]


def _load_tensors(reduced: ReducedSatellite):
    """Per appendage (B1 (3, n_r), B2 (9, n_r)): Q(t) = omega_dot @ B1 + (omega omega^T).ravel() @ B2."""
    c = reduced.center_of_mass
    out = []
    for am in reduced.appendages:
        r = am.cloud.positions - c
        m = am.cloud.masses
        Psi = am.Psi.T.reshape(am.n_red, -1, 3)                        # (n_r, n_p, 3)
        B1 = -np.einsum("p,rpk->kr", m, np.cross(r[None], Psi))          # -omega_dot . (r x Psi)
        rPsi = np.einsum("p,pk,rpk->r", m, r, Psi)
        B2 = -np.einsum("p,rpa,pb->abr", m, Psi, r) + np.eye(3)[:, :, None] * rPsi[None, None]
        out.append((B1, B2.reshape(9, am.n_red)))
    return out


def hinge_geometric_stiffness(reduced: ReducedSatellite, omega_S, omegad_S):
    """Geometric (centrifugal) stiffness of every appendage's hinge coordinates, (n, n_h, n_h) each [N m/rad].

    The inertial field's hinge moment depends on the hinge angles themselves: the panel turns on
    circles about the hinge axis. With d = x - p (p the hinge point), v_j = a_j x d the hinge mode
    and exact rotation kinematics to second order (r(u) = c_p + d + sum u_j v_j + 1/2 sum u_j u_l
    (A_j A_l + A_l A_j)/2 d, A_j = [a_j x]), the linearised d'Alembert load Q(u) = Q(0) - K u has

        K_jl = sum m [omega_dot . (v_l x v_j) - (omega x v_l) . (omega x v_j)]
               + sum m a_rig . (A_j A_l + A_l A_j)/2 d,     a_rig = omega_dot x r + omega x (omega x r),

    the first part the spin softening a linear floating-frame model has, the second the
    centrifugal stiffening of the second-order kinematics it lacks (Kane, Ryan & Banerjee 1987,
    J. Guid. Control Dyn. 10:139: the linear model's missing geometric stiffness). For one hinge axis
    normal to a panel spinning about an in-plane axis this is the classic J (omega_z^2 - omega_x^2).
    Left out: the elastic modes' own geometric stiffness and the system CoM's shift with the hinge
    angle (a second-order effect of the panel/bus mass ratio).

    The point sums are done once per appendage as constant tensors: K(t) = omega_dot_k C1[k, j, l]
    + omega_a omega_b C2[a, b, j, l], so the cost per sample is that of two small contractions.
    """
    omega_S = np.asarray(omega_S, dtype=float)
    omegad_S = np.asarray(omegad_S, dtype=float)
    ww = (omega_S[:, :, None] * omega_S[:, None, :]).reshape(-1, 9)        # (n, 9): omega_a omega_b
    out = []
    for C1, C2 in _geometric_tensors(reduced):
        nh = C1.shape[1]
        out.append((omegad_S @ C1.reshape(3, -1) + ww @ C2.reshape(9, -1)).reshape(-1, nh, nh))
    return out


def _geometric_tensors(reduced: ReducedSatellite):
    """Per appendage the constant tensors (C1 (3, n_h, n_h), C2 (3, 3, n_h, n_h)) of
    :func:`hinge_geometric_stiffness` (point sums over its cloud)."""
    c = reduced.center_of_mass
    eye = np.eye(3)
    out = []
    for app, am in zip(reduced.structure.appendages, reduced.appendages):
        m = am.cloud.masses
        x = am.cloud.positions
        d = x - np.asarray(app.frame.nodes[am.basis.root_node], dtype=float)
        r = x - c
        a = np.asarray(am.basis.axes, dtype=float)                      # (n_h, 3)
        v = np.cross(a[:, None, :], d[None])                            # (n_h, n_p, 3): the hinge modes
        # second-order kinematics, symmetrised: s_jl = 1/2 (a_j x (a_l x d) + a_l x (a_j x d))
        s = 0.5 * (np.cross(a[:, None, None, :], np.cross(a[None, :, None, :], d[None, None]))
                   + np.cross(a[None, :, None, :], np.cross(a[:, None, None, :], d[None, None])))
        # omega_dot . (v_l x v_j)  +  omega_dot . (r x s_jl)      (Euler part of a_rig . s)
        C1 = (np.einsum("p,ljpk->kjl", m, np.cross(v[:, None], v[None]))
              + np.einsum("p,jlpk->kjl", m, np.cross(r[None, None], s)))
        # -(omega x v_l).(omega x v_j) = -omega_a omega_b [delta_ab v_l.v_j - v_l,a v_j,b]
        vv = np.einsum("p,lpk,jpk->jl", m, v, v)
        G2 = eye[:, :, None, None] * vv[None, None] - np.einsum("p,lpa,jpb->abjl", m, v, v)
        # centripetal part of a_rig . s: omega (omega . r) . s - |omega|^2 r . s
        G4 = np.einsum("p,jlpa,pb->abjl", m, s, r)
        G5 = np.einsum("p,pk,jlpk->jl", m, r, s)
        C2 = -G2 + G4 - eye[:, :, None, None] * G5[None, None]
        C2 = 0.5 * (C2 + C2.transpose(1, 0, 2, 3))                      # only omega_a omega_b's symmetric part acts
        out.append((C1, C2))
    return out


def quasi_static_response(reduced: ReducedSatellite, omega_B, t_end: float, steps_per_cycle: int = 2000, *,
                          rates_S=None, period: float | None = None, geometric: bool = False) -> QuasiStaticResponse:
    """Quasi-static appendage response of ``reduced`` along the rigid torque-free motion from omega_B.

    ``rates_S`` (optional) replaces the torque-free motion by a prescribed kinematic one:
    a callable ``t (n,) -> (omega_S (n, 3), omega_dot_S (n, 3))`` in the structure axes
    (e.g. the seed's coning motion); then ``period`` [s] sets the sampling cycle.
    ``geometric``: add the hinges' geometric stiffness of the inertial field
    (:func:`hinge_geometric_stiffness`) to the joint's elastic stiffness at every sample (the
    coupling between two axes of one hinge by fixed-point iteration over the histories). A
    sample where the total goes non-positive (the panel statically unstable under the spin)
    raises ParameterError.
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
    geo = hinge_geometric_stiffness(reduced, w_S, wd_S) if geometric else [None] * len(loads)
    dt = t[1] - t[0]
    us, zs, Fs, etas = [], [], [], []
    E = np.zeros(n + 1)
    for app, am, Q, K_geo in zip(structure.appendages, reduced.appendages, loads, geo):
        nh = am.n_hinge
        K_ff = am.K_red[nh:, nh:]
        etas.append(np.linalg.solve(K_ff, Q[:, nh:].T).T if K_ff.size else np.zeros((n + 1, 0)))
        law = app.joint
        u, z = _hinge_histories(law, Q[:, :nh], K_geo, dt, app.name)
        bw = law.bouc_wen
        for j in range(nh):
            du = np.diff(u[:, j])
            if bw is not None:
                E[1:] += dissipated_n1_array(np.ascontiguousarray(z[:-1, j]), du, bw.A, bw.beta, bw.gamma, bw.u_y,
                                             (1.0 - bw.a) * bw.k)
            if law.c > 0:
                E[1:] += law.c * du**2 / dt
            us.append(u[:, j])
            zs.append(z[:, j])
            Fs.append(Q[:, j])
    return QuasiStaticResponse(t=t, u=np.array(us).T, z=np.array(zs).T, eta=tuple(etas),
                               E_diss=np.cumsum(E), F=np.array(Fs).T, period=period)


class HingeUnstableError(ParameterError):
    """The spin makes a panel statically unstable on its hinge (elastic + geometric stiffness <= 0):
    the quasi-static model does not apply there."""


#: fixed-point iterations over the histories for the geometric coupling of two axes of one hinge
_COUPLING_ITERATIONS = 50


def _hinge_histories(law, F, K_geo, dt: float, name: str):
    """Static hinge angles u (n, n_h) and Bouc-Wen states z (n, n_h) under the loads F (n, n_h).

    Without ``K_geo`` each axis is independent (the joint law acts per axis). With it, the diagonal
    joins each axis' stiffness and the off-diagonal part moves to the load side, iterated over the
    whole histories until the angles change by < 1e-12 of their range (a contraction while the
    coupling is small against the diagonal, as for any physical hinge).
    """
    n, nh = F.shape
    bw = law.bouc_wen
    k_el, c = law.elastic_stiffness, law.c
    kh = 0.0 if bw is None else (1.0 - bw.a) * bw.k
    bwp = (bw.A, bw.beta, bw.gamma, bw.u_y) if bw is not None else (1.0, 1.0, 0.0, 1.0)
    k_t = np.full((n, nh), float(k_el))
    off = None
    if K_geo is not None:
        k_t = k_t + np.einsum("tjj->tj", K_geo)
        off = K_geo.copy()
        off[:, np.arange(nh), np.arange(nh)] = 0.0
        worst = float(k_t.min())
        if not worst > 0.0:
            raise HingeUnstableError(
                f"appendage {name!r} hinge = 'elastic + geometric stiffness {worst:.3g} N m/rad' is invalid: expected "
                "a positive total stiffness at every phase of the motion (the spin makes the panel statically "
                "unstable on this hinge: the quasi-static model does not apply)")
    u = np.zeros((n, nh))
    z = np.zeros((n, nh))
    for _ in range(_COUPLING_ITERATIONS if off is not None and np.any(off) else 1):
        u_prev = u.copy()
        load = F if off is None else F - np.einsum("tjl,tl->tj", off, u)
        for j in range(nh):
            if bw is None and c == 0.0:
                u[:, j] = load[:, j] / k_t[:, j]
            else:
                u[:, j], z[:, j] = _qs_hinge_n1(np.ascontiguousarray(load[:, j]), np.ascontiguousarray(k_t[:, j]),
                                                kh, c / dt, *bwp, bw is not None)
        scale = max(float(np.ptp(u)), 1e-300)
        if float(np.max(np.abs(u - u_prev))) <= 1e-12 * scale:
            break
    return u, z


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



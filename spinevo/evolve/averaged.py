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

The solar radiation torque (``ExternalTorque.solar(model)``). The secular rates are

    dH_N/dt = <tau_N>,   dT/dt = <omega . tau> - <P_d>(|H|, I_d),   dE_diss/dt = <P_d>,

with <.> the phase-space average over the torque-free motion, the Sun held fixed over it
(:mod:`spinevo.environment.averaging`). It depends on the state only through the branch, I_d and
the angle between h = H_N/|H| and the Sun, and <omega . tau> is proportional to |H|, so it is read
from a table built once per (facets, inertia shape) and cached
(:mod:`spinevo.environment.averaged_table`, interpolation error ~1e-3 of the torque, measured in its
tests) inside a compiled right-hand side. What goes in and what is left out:

* Sun: direction and distance from the model's Sun table at the current time (geocentric: the
  ~3e-4 rad parallax of GEO is ignored). Earth's shadow: always the lit fraction averaged over one
  orbit (a table one orbital period apart, :func:`lit_fraction_table`), never resolved within an
  orbit, whatever the step — so eclipses scale the torque smoothly through a season.
* Branch: for a given (|H|, T) there are two polhodes (LAM about +/- the minor axis, SAM about
  +/- the major axis) with different torques for a non-symmetric facet model. Their sign s (of
  omega on the circulation axis, :attr:`TorqueFreeMotion.sign`) is part of the state: taken from
  the initial rates, kept constant. The regime (LAM/SAM) follows I_d.
* Separatrix: all four branch averages tend to the same saddle-point mean (spin about +/- the
  intermediate axis), so the rates are continuous across I_d = I_int and the crossing needs no
  special step. Rule: the sign index s is kept across a crossing (LAM+ -> SAM+). This is a
  convention: which SAM (or LAM) orbit a real body is captured into depends on the fast phase at the
  crossing (a probabilistic outcome in the sense of separatrix-crossing theory), which the averaged
  state does not carry; every crossing time is reported (``stats["separatrix_crossings"]``, message).
* Uniform rotation is the limit of the same average (I_d = I_min or I_max: the polhode shrinks to a
  point and only the precession angle is averaged); there <omega . tau> = (|H|/I) h . <tau> exactly,
  so uniform rotation is an invariant of the averaged flow (it may be unstable).
* Resonances: the phase-space average is the limit of incommensurate P_psi and P_phi. Near a
  commensurability the true time average depends on the phases (resonance lock) and may differ; at
  the checked saves (below) the run compares P_psi/P_phi against p/q (1 <= p, q <= 4, relative distance
  :data:`RESONANCE_TOL`) and reports the episodes (``stats["near_resonances"]``, message); it does
  not change the rates.
* Validity: the average needs the state to change little over the slowest fast period (the
  precession period, or 2 pi/lambda of the elliptic motion, finite at the separatrix). At the checked saves
  the relative change of |H| from the torque, of T from the torque's power and the sink, and the
  Sun's motion over that period are compared with :data:`VALIDITY_EPS` (at up to :data:`MAX_CHECKS`
  saves spread evenly over the run, as are the resonance checks); beyond it the run gets status
  ``"outside_validity"`` and a message naming the cause and the remedy (``method = "full"``).
  The run also stops, with that status, where :data:`STALL_STEPS` steps in a row fall below one
  rotation (:class:`_StallEvent`): where the flows of both regimes drive I_d onto the separatrix
  the averaged state is held there and the measure, which watches |H| and T, stays small.

The representative state at a save time is the branch's state at phase u = 0 (on the run's branch:
a restart from it continues the same orbit) and the attitude mapping H_N onto it.
"""

from __future__ import annotations

import time

import numba
import numpy as np
from scipy.integrate import solve_ivp

from spinevo.dissipation.laws import table_power_nb
from spinevo.environment.averaged_table import frame_rates_nb
from spinevo.environment.srp import AU, P_1AU
from spinevo.environment.sun import sun_position_nb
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
                       external_torque: ExternalTorque | None = None, *, stop_at_limit: float | None = None) -> Trajectory:
    """Averaged evolution through the save times ``t_save`` (s); see :func:`spinevo.evolve.evolve`.

    ``external_torque``: none, a constant inertial torque, or the solar radiation torque (times are
    then seconds from the Sun table's epoch and must lie inside it; see the module notes for what the
    averaged solar torque includes, its branch and separatrix rules, resonance flags and the
    ``"outside_validity"`` status). With the solar torque ``stats`` also holds ``branch_sign``,
    ``separatrix_crossings`` (times, s), ``near_resonances`` ([(t, "q:p")]), ``max_validity_eps``,
    ``table_digest``, ``table_s`` and ``lit_table_s`` (wall time to get the averaged-torque table and
    to tabulate the lit fraction), and ``limit_t``. ``stop_at_limit`` (solar torque only): a validity
    measure (at most :data:`VALIDITY_EPS`) at which to stop rather than run on (the hybrid method's
    hand-over, :mod:`spinevo.evolve.hybrid`); ``stats["limit_t"]`` is then that time (None if never
    reached).
    """
    wall = time.perf_counter()
    I_B = np.asarray(I_B, float)
    ext = external_torque or ExternalTorque.none()
    if ext.kind == 2:
        return _integrate_averaged_solar(omega0_B, q0_BN, I_B, law, t_save, settings, ext.model, wall,
                                         stop_at_limit=stop_at_limit)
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


# ------------------------------------------------------------------------------------------------
# The solar radiation torque (ExternalTorque.solar) in the averaged integrator

#: averaging validity: largest allowed change of |H| (or of T) per slow period, and of the Sun direction [rad]
VALIDITY_EPS = 0.05
#: flag P_psi/P_phi within this relative distance of p/q (1 <= p, q <= 4)
RESONANCE_TOL = 2e-3
_YEAR = 365.25 * 86400.0
#: the validity and resonance checks run at up to this many save times, evenly spread
MAX_CHECKS = 200
#: the averaged solar run stops (outside its validity) after this many steps in a row shorter than a
#: rotation (:class:`_StallEvent`; the longest such run in the GOES-8 history scenario and four
#: calibration cases that are not held was 4 steps, at chunk starts, measured 2026-12-18)
STALL_STEPS = 200
#: a stalled state this close to I_int (a fraction of I_max - I_min) is reported held on the separatrix
SEPARATRIX_BAND = 1e-3


def lit_fraction_table(model, t_lo: float, t_hi: float, n_window: int = 120) -> np.ndarray:
    """Orbit-mean lit fraction tabulated one orbital period apart over [t_lo, t_hi] (s from the Sun table's epoch).

    Returns the flat array [t0, step, n, nu_0 .. nu_{n-1}] read by :func:`_lit_nb` (Catmull-Rom
    cubic in time, C1, clamped at the ends). Without an orbit, with eclipses off or with a fixed Sun:
    [0, 1, 1, 1]. Each node is the mean of :func:`spinevo.environment.orbit.shadow_fraction` over
    the orbital period centred on it. Earth's shadow can only be met within an arc of half-width
    w = asin(R_E / r_perigee) + 1.5 deg (the Sun's radius, parallax and its motion over a node
    spacing as margin) about the anti-Sun point of the orbit, and only when the Sun is within w of
    the orbit plane; circular orbits (e < 1e-3) are sampled on that arc only (``n_window`` points,
    0.16 deg apart at GEO: a lit fraction to ~5e-5, the Sun linear in time over the arc),
    eccentric ones over the whole period (:meth:`SolarTorqueModel.orbit_lit_fraction`, 2880 samples).
    """
    from spinevo.environment.orbit import R_EARTH, shadow_fraction

    if model.sun is None or model.orbit is None or not model.eclipses:
        return np.array([0.0, 1.0, 1.0, 1.0])
    orb = model.orbit
    step = float(orb.period)
    n = int(np.ceil((t_hi - t_lo) / step)) + 3
    nodes = t_lo - step + step * np.arange(n)
    # the samples reach half a period either side: keep the nodes inside the Sun table
    nodes = np.clip(nodes, model.sun.t0 + 0.5 * step, model.sun.t_end - 0.5 * step)
    r_sun = model.sun.position(nodes)
    s = r_sun / np.linalg.norm(r_sun, axis=1, keepdims=True)
    u = orb.position(nodes)
    v = orb.position(nodes + 0.25 * step)
    normal = np.cross(u, v)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    beta = np.arcsin(np.clip(np.abs(np.sum(s * normal, axis=1)), 0.0, 1.0))
    w = np.arcsin(min(R_EARTH / (orb.a * (1.0 - orb.e)), 1.0)) + np.radians(1.5)
    nu = np.ones(n)
    near = np.nonzero(beta < w)[0]
    if near.size and orb.e >= 1e-3:
        nu[near] = model.orbit_lit_fraction(nodes[near])
    elif near.size:
        uu = u[near] / np.linalg.norm(u[near], axis=1, keepdims=True)
        vv = v[near] / np.linalg.norm(v[near], axis=1, keepdims=True)
        # phase (from the node) of the anti-Sun point, wrapped into the period centred on the node
        a_star = np.arctan2(-np.sum(s[near] * vv, axis=1), -np.sum(s[near] * uu, axis=1))
        off = w * (2.0 * (np.arange(int(n_window)) + 0.5) / int(n_window) - 1.0)
        alpha = a_star[:, None] + off[None, :]
        r_sat = orb.a * (np.cos(alpha)[..., None] * uu[:, None, :] + np.sin(alpha)[..., None] * vv[:, None, :])
        # the Sun linear in time over the ~80-min arc about its centre (its motion, ~1/360 of the satellite's,
        # sets the eclipse duration at first order; the curvature of its path over 80 min does not matter)
        t_mid = np.clip(nodes[near] + a_star / orb.mean_motion, model.sun.t0 + 600.0, model.sun.t_end - 600.0)
        v_s = (model.sun.position(t_mid + 600.0) - model.sun.position(t_mid - 600.0)) / 1200.0
        dt = (alpha - a_star[:, None]) / orb.mean_motion
        r_s = model.sun.position(t_mid)[:, None, :] + dt[..., None] * v_s[:, None, :]
        mean_win = shadow_fraction(r_sat.reshape(-1, 3), r_s.reshape(-1, 3)).reshape(near.size, -1).mean(axis=1)
        nu[near] = 1.0 - (2.0 * w / (2.0 * np.pi)) * (1.0 - mean_win)
    return np.concatenate([[t_lo - step, step, float(n)], nu])


@numba.njit(cache=True)
def _lit_nb(lit, t):
    """Catmull-Rom interpolation of the table of :func:`lit_fraction_table` at t [s] (clamped ends)."""
    n = int(lit[2])
    if n == 1:
        return lit[3]
    x = (t - lit[0]) / lit[1]
    if x <= 0.0:
        return lit[3]
    if x >= n - 1:
        return lit[3 + n - 1]
    k = int(np.floor(x))
    f = x - k
    p0 = lit[3 + max(k - 1, 0)]
    p1 = lit[3 + k]
    p2 = lit[3 + min(k + 1, n - 1)]
    p3 = lit[3 + min(k + 2, n - 1)]
    return 0.5 * ((2.0 * p1) + (-p0 + p2) * f + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * f * f
                  + (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * f * f * f)


@numba.njit(cache=True)
def _solar_secular_nb(t, T, H0, H1, H2, sign, I1, I2, I3, vals, mode, sun_tab, s_fix, lit, out):
    """out = (<tau_N> (3) [N m], <omega . tau> [W]) on the orbit (T, H_N, sign) at time t [s]."""
    HH = H0 * H0 + H1 * H1 + H2 * H2
    I_d = HH / (2.0 * T)
    I_d = min(max(I_d, I1), I3)
    sam = I_d > I2 or I2 <= I1
    span = (I3 - I2) if sam else (I2 - I1)
    delta = abs(I_d - I2) / span if span > 0.0 else 1.0
    xi = 0.0 if delta <= 0.0 else 1.0 / (1.0 - np.log(min(delta, 1.0)))
    b = (2 if sam else 0) + (0 if sign > 0 else 1)
    if mode == 0:
        s0, s1, s2, P = s_fix[0], s_fix[1], s_fix[2], P_1AU
    else:
        r0, r1, r2 = sun_position_nb(sun_tab, t)
        d2 = r0 * r0 + r1 * r1 + r2 * r2
        d = np.sqrt(d2)
        s0, s1, s2 = r0 / d, r1 / d, r2 / d
        P = P_1AU * AU * AU / d2 * _lit_nb(lit, t)
    frame_rates_nb(vals, b, xi, H0, H1, H2, s0, s1, s2, P, 1.0 / I3, out)


@numba.njit(cache=True)
def _solar_rhs_nb(t, y, sign, I_B, I1, I2, I3, vals, mode, sun_tab, s_fix, lit, law_mode, kind, params, H_grid,
                  Id_grid, P_table, x, w, panel_width, P_given, dy, buf):
    """dy/dt of (T, H_N, E_diss) with the averaged solar torque and <P_d> (law_mode 0: a cycle-average
    table, 1: a compiled law averaged over the cycle, 2: ``P_given`` computed by the caller)."""
    T = y[0]
    HH = y[1] * y[1] + y[2] * y[2] + y[3] * y[3]
    I_d = HH / (2.0 * T)
    P = 0.0
    if law_mode == 2:
        P = P_given
    elif I1 < I_d < I3:
        if law_mode == 0:
            P = table_power_nb(np.sqrt(HH), I_d, H_grid, Id_grid, P_table)
        else:
            P = averaged_power_nb(kind, params, H_grid, Id_grid, P_table, np.sqrt(HH), I_d, I_B, x, w, panel_width)
    _solar_secular_nb(t, T, y[1], y[2], y[3], sign, I1, I2, I3, vals, mode, sun_tab, s_fix, lit, buf)
    dy[0] = buf[3] - P
    dy[1] = buf[0]
    dy[2] = buf[1]
    dy[3] = buf[2]
    dy[4] = P


def _solar_setup(model, I_B, t_lo: float, t_hi: float):
    """What the averaged solar rates need over [t_lo, t_hi]: ``(table, mode, sun_tab, s_fix, lit, t_table,
    t_lit)`` (the averaged-torque table, the Sun as a fixed direction or a table, the orbit-mean lit
    fraction, and the wall times to get the two tables)."""
    from spinevo.environment.averaged_table import averaged_solar_table

    t_build = time.perf_counter()
    table = averaged_solar_table(model.facets, I_B, shadow=model.shadow)
    t_build = time.perf_counter() - t_build
    if model.sun is None:
        mode, sun_tab, s_fix = 0, np.zeros(3), np.asarray(model.fixed_sun_N, float)
    else:
        mode, sun_tab, s_fix = 1, np.ascontiguousarray(model.sun.kernel_array()), np.zeros(3)
        check(model.sun.t0 <= t_lo and t_hi <= model.sun.t_end, "t_end", t_hi,
              f"a span inside the Sun table [{model.sun.t0:.6g}, {model.sun.t_end:.6g}] s (extend sun_table's duration)")
    t_lit = time.perf_counter()
    lit = lit_fraction_table(model, t_lo, t_hi)
    return table, mode, sun_tab, s_fix, lit, t_build, time.perf_counter() - t_lit


def averaging_validity(t: float, omega_B, q_BN, I_B, law, settings: SolverSettings, model, *,
                       full_cycle: bool = True) -> tuple[float, str, float]:
    """How well the averaged solar torque holds at one state: ``(eps, cause, slowest fast period [s])``.

    The measure of the averaged run's validity check (:data:`VALIDITY_EPS`) at time ``t`` [s from the
    Sun table's epoch] for the body rates ``omega_B`` [rad/s] and attitude ``q_BN`` under the torque of
    ``model`` and the sink ``law``; ``cause`` names the fastest-changing slow variable ("|H|", "T" or
    "Sun"). ``full_cycle`` (default): over the whole elliptic period, infinite on the separatrix (the
    hybrid method's measure, :mod:`spinevo.evolve.hybrid`, to hand a full-method stretch back to the
    averaged one); False: the averaged run's post-run check.
    """
    I_B = np.asarray(I_B, float)
    omega_B = np.asarray(omega_B, float)
    q = np.asarray(q_BN, float) / np.linalg.norm(q_BN)
    H_N = quat_to_dcm(q).T @ (I_B * omega_B)
    T = 0.5 * float(omega_B @ (I_B * omega_B))
    sign = int(TorqueFreeMotion.from_state(omega_B, I_B).sign)
    span = float(model.orbit.period) if getattr(model, "orbit", None) is not None else 86400.0
    lo = max(float(t) - span, model.sun.t0) if model.sun is not None else float(t) - span
    hi = min(float(t) + span, model.sun.t_end) if model.sun is not None else float(t) + span
    table, mode, sun_tab, s_fix, lit, _, _ = _solar_setup(model, I_B, lo, hi)
    power = averaged_power_function(law, I_B, settings)
    eps, cause, slow = _validity(float(t), np.array([T, *H_N, 0.0]), sign, I_B, power, table.values, mode, sun_tab,
                                 s_fix, lit, np.empty(4), full_cycle)
    return eps, ("|H|", "T", "Sun")[cause], slow


def _validity(t, y, sign, I_B, power, vals, mode, sun_tab, s_fix, lit, buf, full_cycle: bool = False, motion=None):
    """``(eps, cause, slowest fast period [s])`` of the averaged state y = (T, H_N, ...) at time t.

    eps is the largest of the relative changes over the slowest fast period (the precession period,
    or 2 pi/lambda of the elliptic motion) of |H| by the torque (cause 0), of T by the torque's power
    and the sink (1), and of the Sun direction (2); the averaging holds while eps <= VALIDITY_EPS.
    ``full_cycle``: take the whole elliptic period P_psi = 4 K(m)/lambda instead of 2 pi/lambda — it
    grows without bound at the separatrix, where the body lingers near the intermediate axis and the
    average over the cycle stops meaning anything (the hybrid method's measure; the averaged method's
    post-run check keeps the finite scale, so that a quick crossing does not fail a whole run).
    ``motion``: the state's :class:`TorqueFreeMotion` when the caller has it already.
    """
    I1, I2, I3 = (float(x) for x in np.sort(I_B))
    H2 = y[1] * y[1] + y[2] * y[2] + y[3] * y[3]
    H = np.sqrt(H2)
    I_d = min(max(H2 / (2.0 * y[0]), I1), I3)
    m = motion if motion is not None else TorqueFreeMotion.from_invariants(float(H), float(I_d), I_B, sign=sign)
    _solar_secular_nb(float(t), float(y[0]), y[1], y[2], y[3], sign, I1, I2, I3, vals, mode, sun_tab, s_fix, lit, buf)
    if full_cycle and m.regime in ("LAM", "SAM", "separatrix"):
        elliptic = m.period_omega  # infinite on the separatrix
    else:
        elliptic = 2 * np.pi / m.omega_p if m.omega_p > 0 else 0.0
    slow = max(m.period_precession if np.isfinite(m.period_precession) else 0.0, elliptic)
    terms = slow * np.array([np.linalg.norm(buf[:3]) / H, abs(buf[3] - power(H, I_d)) / y[0], 2 * np.pi / _YEAR])
    terms = np.where(np.isnan(terms), np.inf, terms)  # an unbounded period times a zero rate: unbounded
    return float(terms.max()), int(np.argmax(terms)), float(slow)


def _first_per_episode(times, labels):
    """Collapse consecutive equal labels: [(t_first, label), ...]."""
    out = []
    for t, lab in zip(times, labels):
        if not out or out[-1][1] != lab:
            out.append((float(t), lab))
    return out


#: what the validity measure's cause index names
_WHY = ("the solar torque changes |H|", "the torque's power and the dissipation change T", "the Sun moves")


class _StallEvent:
    """A terminal ``solve_ivp`` event: fires at the end of the :data:`STALL_STEPS`-th step in a row
    shorter than one rotation (pi |H|/T) and shorter than half ``max_step`` (steps held short by the
    error control, not by the cap).

    An averaged solution that needs steps shorter than the rotation it averages over has left the
    averaging, whatever the validity measure says. It happens at the separatrix, where spin about
    the intermediate axis leaves I_d unchanged: under the solar torque the averaged flows of both
    regimes can drive I_d towards I_int, and the state is then held there while every step that
    reaches across meets the rates' kink and is cut down (a GOES-8 calibration case with weak slosh
    advanced ~1 s of model time per step and did not finish in hours; the validity measure stayed
    below its limit there, as |H| and T change slowly).

    ``solve_ivp`` (scipy <= 1.17 at least) evaluates each event once at the start and once at the end
    of every accepted step, and during root finding only events that changed sign: the count reads
    those calls. Once it has fired the event is ``t - t_fired`` (zero at that step's end, where the
    root is found).
    """

    terminal = True
    direction = 0.0

    def __init__(self, max_step: float):
        self.cap = 0.5 * float(max_step)
        self.count, self.t_prev, self.fired, self.period, self.longest = 0, None, None, float("nan"), 0

    def __call__(self, t, y):
        if self.fired is not None:
            return t - self.fired
        if self.t_prev is not None:
            H2 = y[1] * y[1] + y[2] * y[2] + y[3] * y[3]
            period = np.pi * np.sqrt(H2) / y[0]
            h = t - self.t_prev
            self.count = self.count + 1 if 0.0 < h < min(period, self.cap) else 0
            self.period, self.longest = period, max(self.longest, self.count)
        self.t_prev = t
        if self.count >= STALL_STEPS:
            self.fired = t
            return 0.0
        return -1.0


def _integrate_averaged_solar(omega0_B, q0_BN, I_B, law, t_save, settings: SolverSettings, model, wall,
                              stop_at_limit: float | None = None) -> Trajectory:
    """Averaged evolution under the solar radiation torque of ``model`` (see :func:`integrate_averaged`).

    ``stop_at_limit``: end the integration where the validity measure reaches this value (<=
    :data:`VALIDITY_EPS`; a terminal event), the measure taken over the whole elliptic period (it
    grows without bound at the separatrix, see :func:`_validity`), instead of running on to t_end; the trajectory then holds the saves reached, status ``"outside_validity"`` and
    ``stats["limit_t"]`` (the event time, s).
    """

    I_B = np.asarray(I_B, float)
    I1, I2, I3 = (float(x) for x in np.sort(I_B))
    check(I3 - I1 > 1e-12 * I3, "I_B", I_B, "a body that is not a sphere for the averaged solar torque (use method = 'full')")
    omega0_B = np.asarray(omega0_B, float)
    q0 = np.asarray(q0_BN, float)
    q0 = q0 / np.linalg.norm(q0)
    H_B0 = I_B * omega0_B
    H_N0 = quat_to_dcm(q0).T @ H_B0
    T0 = 0.5 * float(omega0_B @ H_B0)
    sign = int(TorqueFreeMotion.from_state(omega0_B, I_B).sign)
    t_save = np.asarray(t_save, float)
    table, mode, sun_tab, s_fix, lit, t_build, t_lit = _solar_setup(model, I_B, float(t_save[0]), float(t_save[-1]))
    power = averaged_power_function(law, I_B, settings)
    vals = table.values
    buf = np.empty(4)
    n_rhs = [0]
    if getattr(law, "is_cycle_average", False):
        law_mode, spec = 0, law.numba_spec()
    elif hasattr(law, "numba_spec"):
        law_mode, spec = 1, law.numba_spec()
    else:
        law_mode, spec = 2, None
    kind, params, H_grid, Id_grid, P_table = ((spec.kind, spec.params, spec.H_grid, spec.Id_grid, spec.P_table)
                                              if spec is not None else (0, np.zeros(1), np.zeros(1), np.zeros(1),
                                                                        np.zeros((1, 1))))
    gx, gw = np.polynomial.legendre.leggauss(int(settings.n_nodes))
    width = float(settings.panel_width)
    I_Bc = np.ascontiguousarray(I_B)

    def rhs(t, y):
        n_rhs[0] += 1
        P_given = 0.0
        if law_mode == 2:
            H2 = y[1] * y[1] + y[2] * y[2] + y[3] * y[3]
            P_given = 0.0 if y[0] <= H2 / (2.0 * I3) * (1 + 1e-15) else power(np.sqrt(H2), H2 / (2.0 * y[0]))
        dy = np.empty(5)
        _solar_rhs_nb(t, y, sign, I_Bc, I1, I2, I3, vals, mode, sun_tab, s_fix, lit, law_mode, kind, params, H_grid,
                      Id_grid, P_table, gx, gw, width, P_given, dy, buf)
        return dy

    def separatrix(t, y):
        return (y[1] * y[1] + y[2] * y[2] + y[3] * y[3]) / (2.0 * y[0]) - I2

    ebuf = np.empty(4)

    def validity(t, y, full_cycle=False, motion=None):
        return _validity(t, y, sign, I_B, power, vals, mode, sun_tab, s_fix, lit, ebuf, full_cycle, motion)

    if stop_at_limit is not None:
        check(0 < stop_at_limit <= VALIDITY_EPS, "stop_at_limit", stop_at_limit, f"a validity measure in (0, {VALIDITY_EPS}]")

    def limit(t, y):
        return stop_at_limit - min(validity(t, y, True)[0], 1e300)

    limit.terminal = True
    triaxial = I1 < I2 < I3
    stall = _StallEvent(settings.max_step)
    events = ([separatrix] if triaxial else []) + ([limit] if stop_at_limit is not None else []) + [stall]
    y0 = np.concatenate([[T0], H_N0, [0.0]])
    scale = np.array([T0, *([np.linalg.norm(H_N0)] * 3), T0])
    sol = solve_ivp(rhs, (t_save[0], t_save[-1]), y0, method="DOP853", t_eval=t_save, rtol=settings.rtol,
                    atol=settings.atol * scale, max_step=settings.max_step, events=events)
    Y = sol.y.T
    n = Y.shape[0]
    H2 = np.sum(Y[:, 1:4] ** 2, axis=1)
    H = np.sqrt(H2)
    I_d = np.clip(H2 / (2.0 * Y[:, 0]), I1, I3)
    omega = np.empty((n, 3))
    P = np.empty(n)
    eps = np.zeros(n)
    cause = np.zeros(n, dtype=int)
    slow_at = np.zeros(n)
    res_t, res_lab = [], []
    # representative rates at u = 0 on the run's branch: (a1, 0, a3) in sorted axes with the sign s on the
    # circulation axis (minor in LAM, major in SAM); the sorted frame's flip only ever touches the middle axis
    order = np.argsort(I_B, kind="stable")
    omega[:] = phase0_rates(H, I_d, I_B)
    lam = I_d < I2
    omega[lam, order[0]] *= sign
    omega[~lam, order[2]] *= sign
    for i in range(n):
        P[i] = power(H[i], I_d[i])
    # validity and resonance checks at up to MAX_CHECKS saves (each builds the torque-free motion, ~1 ms)
    checks = np.unique(np.linspace(0, n - 1, min(n, MAX_CHECKS)).round().astype(int)) if n else np.zeros(0, int)
    for i in checks:
        m = TorqueFreeMotion.from_invariants(float(H[i]), float(I_d[i]), I_B, sign=sign)
        # slowest fast period: the precession and the elliptic time scale 2 pi/lambda (finite at the separatrix)
        eps[i], cause[i], slow_at[i] = validity(t_save[i], Y[i], motion=m)
        if m.regime in ("LAM", "SAM") and np.isfinite(m.period_omega):
            r = m.period_omega / m.period_precession
            for p_ in range(1, 5):
                q_ = int(round(r * p_))
                if 1 <= q_ <= 4 and abs(r - q_ / p_) <= RESONANCE_TOL * (q_ / p_):
                    res_t.append(t_save[i])
                    res_lab.append(f"{q_}:{p_}")
                    break
    q = representative_attitude(Y[:, 1:4], I_B * omega)
    crossings = [float(x) for x in sol.t_events[0]] if triaxial else []
    k_lim = events.index(limit) if stop_at_limit is not None else None
    limit_t = float(sol.t_events[k_lim][0]) if k_lim is not None and len(sol.t_events[k_lim]) else None
    stall_t = float(sol.t_events[-1][0]) if len(sol.t_events[-1]) else None
    resonances = _first_per_episode(res_t, res_lab)
    notes = []
    status = "ok" if sol.status in (0, 1) else "error"
    message = "reached t_end" if status == "ok" else str(sol.message)
    bad = np.nonzero(eps > VALIDITY_EPS)[0]
    if stall_t is not None:
        ys = sol.y_events[-1][0]
        I_ds = (ys[1] ** 2 + ys[2] ** 2 + ys[3] ** 2) / (2.0 * ys[0])
        where = (f"I_d is {abs(I_ds - I2) / (I3 - I1):.1e} of I_max - I_min from I_int: the torque and the sink drive "
                 "I_d towards the separatrix from both regimes and the averaged state is held there, so the average "
                 "over a rotation no longer says where the body goes" if abs(I_ds - I2) < SEPARATRIX_BAND * (I3 - I1)
                 else "the averaged rates change within a rotation")
        if bad.size:  # the validity check names the cause at an earlier save
            i = int(bad[0])
            where = (f"{where}; at t = {t_save[i]:.6g} s, over the slowest fast period ({slow_at[i]:.4g} s), "
                     f"{_WHY[cause[i]]} by {eps[i]:.3g} of itself (limit {VALIDITY_EPS})")
        status = "outside_validity"
        limit_t = stall_t  # the hybrid method hands over here as at the validity limit
        message = (f"the averaged solar torque stalled at t = {stall_t:.6g} s: {STALL_STEPS} steps in a row shorter "
                   f"than a rotation ({stall.period:.4g} s) — {where} (the saves after it are not computed); "
                   "use method = 'hybrid' (full-method stretches there) or method = 'full'")
    elif limit_t is not None:
        _, c_lim, slow_lim = validity(limit_t, sol.y_events[k_lim][0], True)
        why = _WHY[c_lim]
        status = "outside_validity"
        message = (f"the averaged solar torque reached the validity measure {stop_at_limit:g} at t = {limit_t:.6g} s: "
                   f"over the slowest fast period ({slow_lim:.4g} s) {why} by that fraction of itself; stopped there "
                   "(the saves after it are not computed)")
    elif status == "ok" and bad.size:
        i = int(bad[0])
        status = "outside_validity"
        why = _WHY[cause[i]]
        message = (f"the averaged solar torque is outside its validity at t = {t_save[i]:.6g} s: over the slowest fast "
                   f"period ({slow_at[i]:.4g} s) {why} by {eps[i]:.3g} of itself (limit {VALIDITY_EPS}: the "
                   f"averaging needs slow changes against the rotation); use method = 'full' there")
    if crossings:
        notes.append(f"crossed the separatrix {len(crossings)} time(s), first at t = {crossings[0]:.6g} s (branch rule: "
                     f"the sign index s = {sign:+d} is kept across a crossing, a convention)")
    if resonances:
        notes.append("near resonance P_psi/P_phi = " + ", ".join(f"{lab} at t = {t:.6g} s" for t, lab in resonances[:5])
                     + " (the phase-space average is the incommensurate limit)")
    if notes:
        message = message + "; " + "; ".join(notes)
    rate = 2.0 * Y[:, 0] / H
    turns = float(np.trapezoid(rate, t_save[:n]) / (2 * np.pi)) if n > 1 else 0.0
    stats = {"n_steps": int(sol.nfev // 12), "n_rhs": int(n_rhs[0]), "n_rejected": -1, "n_rotations": turns,
             "wall_s": time.perf_counter() - wall, "method": "averaged", "branch_sign": sign,
             "separatrix_crossings": crossings, "near_resonances": resonances, "max_validity_eps": float(eps.max()),
             "table_digest": table.digest, "table_s": t_build, "lit_table_s": t_lit, "limit_t": limit_t,
             "short_steps": stall.longest}
    return Trajectory(t=t_save[:n].copy(), omega_BN_B=omega, q_BN=q, P_d=P, E_diss=Y[:, 4].copy(),
                      H_N=Y[:, 1:4].copy(), I_B=I_B, status=status, message=message, stats=stats)

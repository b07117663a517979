"""Damped FEM dynamics with per-DOF Bouc-Wen hysteresis (seed eqs. 3-5 and 16-17) and its energy ledger.

The seed's combined model (its eq. 17) has the state ``(r, v, g)`` of size ``3 N``::

    r' = v
    M v' = f(t) - C v - a K r - (1 - a) K g
    g' = A v - beta |v| |g|^(n-1) g - gamma v |g|^n        (per DOF, scaled by u_y)

``a = 1`` is the purely elastic FEM of eq. 3. The structure is stiff (axial modes at kHz) and the
forcing is at mHz, so the integrator is implicit: the trapezoidal rule (Newmark average
acceleration) for ``(r, v)``, which has no numerical damping and satisfies a discrete energy
identity exactly, and the *exact* rate-independent ``n = 1`` Bouc-Wen increment for ``g`` over
each step (``g`` is a function of the path of ``r``; within one step ``r`` is taken monotone per
DOF). Each step solves for ``r_{k+1}`` by Newton's method with the analytic Jacobian
``4M/h^2 + 2C/h + K (a I + (1 - a) D)``, ``D = diag(dg/dr)``, refactorised only when ``D`` moves,
with a backtracking line search (the increment has a kink at a velocity reversal) and, should
Newton still fail, recursive step halving. For the seed case (u_y = 1) one factorisation serves
the whole run and a step takes ~1.4 iterations.

Energy ledger per step (exact for the scheme, up to the Newton tolerance)::

    W_f = dr . (f0 + f1)/2             work of the applied load
    E_v = dr . C (v0 + v1)/2           viscous dissipation  (= h/4 (v0+v1) C (v0+v1) >= 0)
    E_h = (1-a) dr . K (g0 + g1)/2     hysteretic work (absorbed energy, seed eq. 15)
    W_f = dT + dV_el + E_v + E_h,      T = v M v / 2,  V_el = a r K r / 2

Decisions (stated in REPORT.md too): ``C = c M`` with ``c = 0.1 1/s`` (mass-proportional), the
load is a force ``f = P M a(r)`` (node mass times field), and the free-floating structure is
restrained by inertia relief: ``P = I - M Phi_r Phi_r^T`` removes the load's rigid-body part so
the rigid-body coordinates stay at rest (mean-axis frame).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from spinevo.errors import check
from spinevo.hysteresis.boucwen import admissibility_violation
from spinevo.hysteresis.n1 import increment_n1_array


@dataclass(frozen=True)
class HystereticFEM:
    """Matrices and Bouc-Wen parameters of eq. 17 (n = 1).

    Parameters
    ----------
    M, C, K : numpy.ndarray, shape (N, N)
        Mass (kg, kg m^2), damping (N s/m), stiffness (N/m) in the same DOF ordering.
    a : float
        Ratio of the elastic part, 0 < a <= 1 (a = 1: linear FEM, eq. 3).
    A, beta, gamma : float
        Bouc-Wen shape parameters (seed: A = 1, gamma = 1 - beta).
    u_y : float or numpy.ndarray, shape (N,)
        Yield scale per DOF (m or rad); ``g`` saturates at ``u_y A/(beta+gamma)``. Seed: 1.
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    a: float = 1.0
    A: float = 1.0
    beta: float = 0.5
    gamma: float = 0.5
    u_y: object = 1.0

    def __post_init__(self):
        n = np.shape(self.M)[0]
        for name in ("M", "C", "K"):
            mat = getattr(self, name)
            check(np.shape(mat) == (n, n), name, np.shape(mat), f"shape ({n}, {n})")
            check(bool(np.all(np.isfinite(mat))), name, "non-finite entries", "finite matrix")
        check(0.0 < self.a <= 1.0, "a", self.a, "0 < a <= 1")
        check(self.A > 0, "A", self.A, "A > 0")
        violated = admissibility_violation(self.beta, self.gamma)
        if violated is not None:
            quantity, value = violated
            check(False, quantity, value, {"beta + gamma": "> 0 (bounded z)", "beta - gamma":
                  ">= 0 (the exact n = 1 increment assumes unloading toward zero)"}[quantity])
        uy = np.broadcast_to(np.asarray(self.u_y, dtype=float), (n,))
        check(bool(np.all(uy > 0)), "u_y", self.u_y, "yield scale > 0")

    @property
    def n_dof(self) -> int:
        return np.shape(self.M)[0]

    @property
    def hysteretic(self) -> bool:
        return self.a < 1.0


def bouc_wen_increment_n1(z0, du, A, beta, gamma):
    """Exact ``n = 1`` Bouc-Wen increment for a monotone displacement step, vectorised.

    Parameters
    ----------
    z0 : numpy.ndarray, shape (N,)
        Hysteretic variable at the start (in units of the yield scale).
    du : numpy.ndarray, shape (N,)
        Displacement increment (same units), monotone within the step.
    A, beta, gamma : float
        Bouc-Wen parameters with ``beta + gamma > 0`` and ``beta - gamma >= 0``.

    Returns
    -------
    z1, dz1_ddu : numpy.ndarray, shape (N,)
        End value and its derivative with respect to ``du`` (equal to the rate law at ``z1``).

    Notes
    -----
    With ``s = sign(du)``, ``dz/du = A - beta s z - gamma |z| = A - mu z`` with
    ``mu = s beta + sign(z) gamma`` constant while ``z`` keeps its sign, so
    ``z(u) = z0 e^{-mu du} + A (1 - e^{-mu du})/mu``. Unloading (``s z0 < 0``) reaches ``z = 0``
    after ``|du*| = ln(1 + (beta - gamma)|z0|/A)/(beta - gamma)``; the rest is virgin loading.
    Evaluated by :func:`spinevo.hysteresis.boucwen.increment_n1_array` (the one implementation of the
    closed form); the tangent follows from the rate law at ``z1``.
    """
    z0 = np.asarray(z0, dtype=float)
    du = np.asarray(du, dtype=float)
    z0b, dub = np.broadcast_arrays(z0, du)
    z1 = increment_n1_array(np.ascontiguousarray(z0b).ravel(), np.ascontiguousarray(dub).ravel(),
                            A, beta, gamma, 1.0).reshape(z0b.shape)
    s = np.where(dub >= 0.0, 1.0, -1.0)
    dz = A - beta * s * z1 - gamma * np.abs(z1)
    return z1, dz


@dataclass(frozen=True)
class Trajectory:
    """Output of :func:`integrate`: saved states, observables and the energy ledger.

    Attributes
    ----------
    t : (ns,) s — save times.
    r, v, g : (ns, N) — saved states (every ``save_every`` steps).
    t_obs : (nt,) s — every step.
    obs_disp, obs_force : (nt, p) — ``W r`` and ``W K (a r + (1-a) g)`` (restoring force).
    obs_hyst : (nt, p) — ``(1-a) W K g``, the hysteretic part of ``obs_force``.
    work, viscous, hysteretic : (nt,) J — cumulative ledger terms from t_obs[0].
    kinetic, elastic : (nt,) J — ``v M v/2`` and ``a r K r/2``.
    newton_iterations : int — total over the run; ``factorizations`` : int.
    """

    t: np.ndarray
    r: np.ndarray
    v: np.ndarray
    g: np.ndarray
    t_obs: np.ndarray
    obs_disp: np.ndarray
    obs_force: np.ndarray
    obs_hyst: np.ndarray
    work: np.ndarray
    viscous: np.ndarray
    hysteretic: np.ndarray
    kinetic: np.ndarray
    elastic: np.ndarray
    newton_iterations: int = 0
    factorizations: int = 0
    extra: dict = field(default_factory=dict)

    def ledger_residual(self):
        """``W_f - (dT + dV_el + E_v + E_h)`` at every step, J (zero for an exact ledger)."""
        d_t = self.kinetic - self.kinetic[0]
        d_v = self.elastic - self.elastic[0]
        return self.work - (d_t + d_v + self.viscous + self.hysteretic)


def integrate(system, load_basis, load_coeffs, h, r0=None, v0=None, g0=None, observe=None,
              save_every=1, rtol=1e-11, max_iter=50):
    """Integrate eq. 17 with the trapezoidal rule and exact Bouc-Wen increments.

    Parameters
    ----------
    system : HystereticFEM
    load_basis : numpy.ndarray, shape (m, N), N
        Load vectors; the load at step k is ``load_coeffs[k] @ load_basis``.
    load_coeffs : numpy.ndarray, shape (nt, m)
        Coefficients at the step times ``t_k = k h`` (k = 0 .. nt-1).
    h : float, s
        Step size.
    r0, v0, g0 : numpy.ndarray, shape (N,), optional
        Initial state (default: rest, ``g = 0``).
    observe : numpy.ndarray, shape (p, N), optional
        Weights of the observed displacement/force combinations (default: identity on DOF 0).
    save_every : int
        Decimation of the saved full states.
    rtol : float
        Newton tolerance on the step increment, relative to the largest displacement.

    Returns
    -------
    Trajectory
    """
    check(np.isfinite(h) and h > 0, "h", h, "a step > 0 s")
    check(int(save_every) >= 1, "save_every", save_every, "an integer >= 1")
    M, C, K = (np.asarray(x, dtype=float) for x in (system.M, system.C, system.K))
    n = system.n_dof
    basis = np.asarray(load_basis, dtype=float)
    coeffs = np.asarray(load_coeffs, dtype=float)
    check(basis.ndim == 2 and basis.shape[1] == n, "load_basis", basis.shape, f"shape (m, {n})")
    check(coeffs.ndim == 2 and coeffs.shape[1] == basis.shape[0], "load_coeffs", coeffs.shape,
          f"shape (nt, {basis.shape[0]})")
    nt = coeffs.shape[0]
    check(nt >= 2, "load_coeffs", coeffs.shape, "at least 2 time steps")
    W = np.zeros((1, n)) if observe is None else np.atleast_2d(np.asarray(observe, dtype=float))
    if observe is None:
        W[0, 0] = 1.0
    check(W.shape[1] == n, "observe", W.shape, f"shape (p, {n})")
    a, A, beta, gamma = system.a, system.A, system.beta, system.gamma
    uy = np.broadcast_to(np.asarray(system.u_y, dtype=float), (n,)).copy()
    hyst = system.hysteretic

    r = np.zeros(n) if r0 is None else np.array(r0, dtype=float)
    v = np.zeros(n) if v0 is None else np.array(v0, dtype=float)
    g = np.zeros(n) if g0 is None else np.array(g0, dtype=float)

    def gstep(g_old, dr):
        if not hyst:
            return g_old, np.ones(n)
        z1, dz = bouc_wen_increment_n1(g_old / uy, dr / uy, A, beta, gamma)
        return z1 * uy, dz

    def restoring(r_, g_):
        return K @ (a * r_ + (1.0 - a) * g_) if hyst else K @ r_

    n_save = (nt - 1) // save_every + 1
    t_save = np.arange(n_save) * save_every * h
    r_s, v_s, g_s = (np.empty((n_save, n)) for _ in range(3))
    obs_d = np.empty((nt, W.shape[0]))
    obs_f = np.empty((nt, W.shape[0]))
    obs_h = np.zeros((nt, W.shape[0]))
    WK = W @ K
    work, visc, hys = np.zeros(nt), np.zeros(nt), np.zeros(nt)
    kin, ela = np.empty(nt), np.empty(nt)

    f0 = coeffs[0] @ basis
    q0 = restoring(r, g)
    F0 = f0 - C @ v - q0
    Kr = K @ r
    kin[0], ela[0] = 0.5 * v @ (M @ v), 0.5 * a * r @ Kr
    obs_d[0], obs_f[0] = W @ r, W @ q0
    if hyst:
        obs_h[0] = (1.0 - a) * (WK @ g)
    r_s[0], v_s[0], g_s[0] = r, v, g

    cache = {}  # step size -> [A_dyn, lu, D used in lu]
    counts = dict(fact=0, iter=0)

    def factor(hs, d):
        entry = cache.get(hs)
        if entry is None:
            entry = cache[hs] = [4.0 / hs**2 * M + 2.0 / hs * C, None, None]
        Jm = entry[0] + (K * (a + (1.0 - a) * d)[None, :] if hyst else K)
        entry[1], entry[2] = sla.lu_factor(Jm), (d.copy() if hyst else None)
        counts["fact"] += 1
        return entry

    def newton(r, v, g, F0, f1, hs, dr):
        """One trapezoidal step of size hs; returns (dr, converged).

        Newton with the analytic Jacobian and a backtracking line search on the residual norm:
        the Bouc-Wen increment has a kink at du = 0 (its slope jumps at a velocity reversal),
        where plain Newton can cycle between the two sides.
        """
        entry = cache.get(hs) or factor(hs, np.ones(n))
        rhs_const = 4.0 / hs * (M @ v) + F0 + f1

        def residual(d):
            g1, dz = gstep(g, d)
            return (4.0 / hs**2 * (M @ d) + C @ (2.0 / hs * d - v) + restoring(r + d, g1)
                    - rhs_const), dz

        res, dz = residual(dr)
        nrm = np.linalg.norm(res)
        for it in range(max_iter):
            if hyst and np.max(np.abs(dz - entry[2])) > 0.05 * max(1.0, np.max(np.abs(entry[2]))):
                entry = factor(hs, dz)
            delta = sla.lu_solve(entry[1], res)
            lam = 1.0
            while True:
                trial = dr - lam * delta
                res_t, dz_t = residual(trial)
                nrm_t = np.linalg.norm(res_t)
                if nrm_t <= (1.0 - 1e-4 * lam) * nrm or lam < 1.0 / 64:
                    break
                lam *= 0.5
            dr, res, dz, nrm = trial, res_t, dz_t, nrm_t
            counts["iter"] += 1
            scale = max(np.max(np.abs(r + dr)), np.max(np.abs(dr)), 1e-300)
            err = np.max(np.abs(delta))
            force_scale = max(np.linalg.norm(rhs_const), 1e-300)
            # residual 1e-10 of the force balance: the step's energy error is then ~1e-10 of
            # its work, far inside the ledger tolerances
            if nrm <= 1e-10 * force_scale:
                return dr, True
            if lam == 1.0 and err <= rtol * scale:
                return dr, True
            # no decrease possible any more: the round-off floor of the stiff solve (cond ~ 1e8)
            if lam < 1.0 / 64 and nrm <= 1e-7 * force_scale:
                return dr, True
        return dr, False

    def advance(state, f0, f1, hs, depth):
        """Step of size hs from state; on Newton failure, two half steps (load interpolated
        linearly), recursively: the exact increments need each DOF monotone within a step, which
        fails where velocities reverse under strong hysteresis."""
        r, v, g, F0, dr_guess = state
        dr, ok = newton(r, v, g, F0, f1, hs, dr_guess)
        if not ok:
            if depth >= 10:
                raise RuntimeError(f"Newton did not converge near t = {k * h:.6g} s even with "
                                   f"step {hs:.3g} s; reduce h")
            fm = 0.5 * (f0 + f1)
            st, l1 = advance(state[:4] + (0.5 * dr_guess,), f0, fm, 0.5 * hs, depth + 1)
            st, l2 = advance(st, fm, f1, 0.5 * hs, depth + 1)
            return st, l1 + l2
        v1 = 2.0 / hs * dr - v
        g1, _ = gstep(g, dr)
        r1 = r + dr
        q1 = restoring(r1, g1)
        ledger = np.array([dr @ (0.5 * (f0 + f1)), dr @ (C @ (0.5 * (v + v1))),
                           (1.0 - a) * dr @ (K @ (0.5 * (g + g1))) if hyst else 0.0])
        return (r1, v1, g1, f1 - C @ v1 - q1, dr), ledger

    state = (r, v, g, F0, h * v)  # predictor: constant velocity
    for k in range(1, nt):
        f1 = coeffs[k] @ basis
        state, ledger = advance(state, f0, f1, h, 0)
        r1, v1, g1 = state[0], state[1], state[2]
        q1 = f1 - C @ v1 - state[3]
        work[k] = work[k - 1] + ledger[0]
        visc[k] = visc[k - 1] + ledger[1]
        hys[k] = hys[k - 1] + ledger[2]
        kin[k] = 0.5 * v1 @ (M @ v1)
        ela[k] = 0.5 * a * r1 @ (K @ r1)
        obs_d[k], obs_f[k] = W @ r1, W @ q1
        if hyst:
            obs_h[k] = (1.0 - a) * (WK @ g1)
        if k % save_every == 0:
            j = k // save_every
            r_s[j], v_s[j], g_s[j] = r1, v1, g1
        f0 = f1
    n_iter, n_fact = counts["iter"], counts["fact"]
    return Trajectory(t=t_save, r=r_s, v=v_s, g=g_s, t_obs=np.arange(nt) * h, obs_disp=obs_d,
                      obs_force=obs_f, obs_hyst=obs_h, work=work, viscous=visc, hysteretic=hys, kinetic=kin,
                      elastic=ela, newton_iterations=n_iter, factorizations=n_fact)


def eq17_rhs(t, y, M_inv, C, K, a, A, beta, gamma, u_y, load):
    """Plain right-hand side of seed eq. 17 (n = 1), for the ``solve_ivp`` baseline and cross-checks.

    Parameters
    ----------
    t : float, s
    y : numpy.ndarray, shape (3N,)
        ``[r, v, g]``.
    M_inv, C, K : numpy.ndarray, shape (N, N)
    a, A, beta, gamma : float
    u_y : float or numpy.ndarray, shape (N,)
    load : callable ``load(t) -> (N,)``

    Returns
    -------
    numpy.ndarray, shape (3N,)
    """
    n = C.shape[0]
    r, v, g = y[:n], y[n:2 * n], y[2 * n:]
    acc = M_inv @ (load(t) - C @ v - K @ (a * r + (1.0 - a) * g))
    z = g / u_y
    gdot = A * v - beta * np.abs(v) * z - gamma * v * np.abs(z)
    return np.concatenate([v, acc, gdot])


def eq17_jacobian(t, y, M_inv, C, K, a, A, beta, gamma, u_y, load=None):
    """Analytic Jacobian of :func:`eq17_rhs` (dense), for the stiff ``solve_ivp`` baselines.

    Parameters
    ----------
    t : float, s (unused: the load does not depend on the state)
    y : numpy.ndarray, shape (3N,)
        ``[r, v, g]``.
    M_inv, C, K : numpy.ndarray, shape (N, N)
    a, A, beta, gamma : float
    u_y : float or numpy.ndarray, shape (N,)
    load : ignored (same signature as :func:`eq17_rhs`, so both take the same ``args``)

    Returns
    -------
    numpy.ndarray, shape (3N, 3N)

    Notes
    -----
    With ``z = g / u_y``::

        d r'/d v = I
        d v'/d r = -a M^-1 K,   d v'/d v = -M^-1 C,   d v'/d g = -(1 - a) M^-1 K
        d g'/d v = diag(A - beta sign(v) z - gamma |z|)
        d g'/d g = diag(-(beta |v| + gamma v sign(z)) / u_y)

    The last two are one-sided at ``v = 0`` and ``z = 0`` (the rate law is not differentiable
    there); ``sign(0) = 0`` is used.
    """
    n = C.shape[0]
    v, g = y[n:2 * n], y[2 * n:]
    uy = np.broadcast_to(np.asarray(u_y, dtype=float), (n,))
    z = g / uy
    MK = M_inv @ K
    J = np.zeros((3 * n, 3 * n))
    J[:n, n:2 * n] = np.eye(n)
    J[n:2 * n, :n] = -a * MK
    J[n:2 * n, n:2 * n] = -(M_inv @ C)
    J[n:2 * n, 2 * n:] = -(1.0 - a) * MK
    i = np.arange(n)
    J[2 * n + i, n + i] = A - beta * np.sign(v) * z - gamma * np.abs(z)
    J[2 * n + i, 2 * n + i] = -(beta * np.abs(v) + gamma * v * np.sign(z)) / uy
    return J


def mass_proportional_damping(M, c=0.1):
    """``C = c M`` (seed Table 1 ``C = 0.1`` read as ``C/M = 0.1 1/s``; see REPORT.md).

    Parameters
    ----------
    M : numpy.ndarray, shape (N, N), kg
    c : float, 1/s

    Returns
    -------
    numpy.ndarray, shape (N, N), N s/m
    """
    check(np.isfinite(c) and c >= 0, "c", c, "a damping rate >= 0 1/s")
    return c * np.asarray(M, dtype=float)


def rigid_body_modes(K, M, n_rigid=6):
    """Mass-normalised rigid-body and elastic modes of a free structure.

    Parameters
    ----------
    K, M : numpy.ndarray, shape (N, N)
    n_rigid : int
        Number of zero-energy modes (6 for a free 3D frame).

    Returns
    -------
    omega : (N,) rad/s — natural frequencies (the first ``n_rigid`` set to 0);
    Phi : (N, N) — mass-normalised modes, ``Phi^T M Phi = I``.
    """
    lam, phi = sla.eigh(K, M)
    omega = np.sqrt(np.clip(lam, 0.0, None))
    omega[:n_rigid] = 0.0
    return omega, phi


def inertia_relief_projector(M, Phi_r):
    """``P = I - M Phi_r Phi_r^T``: removes the rigid-body part of a load (inertia relief).

    Parameters
    ----------
    M : numpy.ndarray, shape (N, N)
    Phi_r : numpy.ndarray, shape (N, 6)
        Mass-normalised rigid-body modes.

    Returns
    -------
    numpy.ndarray, shape (N, N)

    Notes
    -----
    ``Phi_r^T P f = 0`` for every ``f``, so a structure started at rest with zero rigid-body
    velocity keeps it: the elastic response is measured in the mean-axis frame. The removed part
    is exactly the load that accelerates the body as a whole.
    """
    n = M.shape[0]
    return np.eye(n) - M @ Phi_r @ Phi_r.T

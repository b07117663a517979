"""Solve a free-floating flexible satellite; invariants, energy ledger and run status.

Every run reports, at its save times: the bus angular velocity and attitude in the
principal frame B of the undeformed satellite, the total angular momentum H_N of bus +
appendages about the system centre of mass, the total mechanical energy E (rigid and
elastic kinetic, modal strain energy, joint spring and recoverable hysteretic energy),
the cumulated hysteretic dissipation E_diss and viscous dissipation E_visc, and the
ledger E(0) - E(t) - E_diss(t) - E_visc(t), which must stay within
``settings.ledger_tolerance * E(0)`` and, for a model with a dissipative joint, within
``settings.dissipation_tolerance`` of the energy dissipated in the run (plus a round-off
floor ``settings.ledger_floor * E(0)``); otherwise the run's status is "ledger" and the
message names the bound that failed.

H_N and the kinetic energy are computed from the state through the same point cloud that
defines the FFRF bodies (sum of m_i r_i x v_i), so they are the model's exact invariants;
Exudyn's own ``KineticEnergy`` output is an independent check (tests).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np

from spinevo.appendage.invariants import state_invariants
from spinevo.appendage.model import ReducedSatellite
from spinevo.errors import check
from spinevo.flexible.model import ExudynSystem, build_system
from spinevo.flexible.settings import FlexibleSettings
from spinevo.rotations import from_exudyn_rotation_matrix, to_exudyn_rotation_matrix

__all__ = ["FlexibleRun", "run_flexible", "mechanical_energy",
           "ledger_status"]


@dataclass(frozen=True, eq=False)
class FlexibleRun:
    """Result of :func:`run_flexible` (arrays over the n save times).

    Attributes
    ----------
    t : (n,) [s]
    omega_B : (n, 3) bus angular velocity in B [rad/s]
    q_BN : (n, 4) scalar-first attitude of B
    H_N : (n, 3) total angular momentum about the system CoM, inertial [N m s]
    energy : (n,) total mechanical energy [J]
    kinetic, elastic, joint : (n,) its parts [J] (joint includes the recoverable
        hysteretic energy (1-a) k z^2 / 2A)
    E_diss : (n,) cumulated hysteretic dissipation [J] (non-decreasing)
    E_visc : (n,) cumulated viscous joint dissipation [J]
    W_h : (n,) cumulated absorbed hysteretic work (1-a) k int z du [J] (seed eq. 15)
    ledger : (n,) E(0) - E(t) - E_diss(t) - E_visc(t) [J]
    hinge_angles : (n, n_hinge) [rad]; z : (n, n_hinge) Bouc–Wen states [rad]
    modal : tuple of (n, n_r) reduced coordinates per appendage
    status : "ok" | "ledger" | "momentum" | "solver" (bounds: :func:`ledger_status`)
    message : str (names the failed bound)
    wall_time : float [s]; steps : int
    """

    t: np.ndarray
    omega_B: np.ndarray
    q_BN: np.ndarray
    H_N: np.ndarray
    energy: np.ndarray
    kinetic: np.ndarray
    elastic: np.ndarray
    joint: np.ndarray
    E_diss: np.ndarray
    E_visc: np.ndarray
    W_h: np.ndarray
    ledger: np.ndarray
    hinge_angles: np.ndarray
    z: np.ndarray
    modal: tuple
    status: str
    message: str
    wall_time: float
    steps: int
    settings: FlexibleSettings = field(default_factory=FlexibleSettings)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def momentum_drift(self) -> float:
        """max_t |H_N(t) - H_N(0)| / |H_N(0)|."""
        return float(np.max(np.linalg.norm(self.H_N - self.H_N[0], axis=1)) / np.linalg.norm(self.H_N[0]))

    @property
    def dynamic_inertia(self) -> np.ndarray:
        """I_d = |H_N|^2 / (2 T) with the total kinetic energy, (n,) [kg m^2].

        It relaxes toward the (deformed) major moment as the joints dissipate; note that a
        centrifugally deflected structure can have I_d slightly above the undeformed I_max.
        """
        return np.einsum("ij,ij->i", self.H_N, self.H_N) / (2.0 * self.kinetic)

    def ledger_drift(self) -> float:
        """max_t |ledger(t)| / E(0)."""
        return float(np.max(np.abs(self.ledger)) / abs(self.energy[0]))

    def ledger_over_dissipation(self) -> float:
        """max_t |ledger(t)| / (E_diss + E_visc)(t_end) (inf if nothing was dissipated)."""
        loss = float(self.E_diss[-1] + self.E_visc[-1])
        L = float(np.max(np.abs(self.ledger)))
        return L / loss if loss > 0 else (0.0 if L == 0 else float("inf"))


def mechanical_energy(system: ExudynSystem, qs, T: float):
    """(E, elastic, joint) from the kinetic energy and the reduced coordinates."""
    el = sum(0.5 * float(q @ am.K_red @ q) for am, q in zip(system.reduced.appendages, qs))
    u = np.array([qs[a][j] for a, j in system.hinge_index])
    jt = system.bank.joint_potential(u, system.bank.z)
    return T + el + jt, el, jt


def _simulation_settings(settings: FlexibleSettings, t_end: float, n_steps: int):
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.startTime = 0.0
    ti.endTime = t_end
    ti.numberOfSteps = n_steps
    ti.automaticStepSize = False
    # fixed step; optionally halve it (down to dt/64) where Newton fails, e.g. at a sharp
    # Bouc-Wen reversal with a tiny yield scale, instead of failing the run
    ti.adaptiveStep = bool(settings.step_reduction)
    ti.minimumStepSize = settings.dt / 64.0
    ti.verboseMode = 0
    ti.generalizedAlpha.spectralRadius = settings.spectral_radius
    ti.newton.relativeTolerance = settings.newton_tolerance
    ti.newton.absoluteTolerance = 1e-14
    ti.newton.maxIterations = 25
    ss.solution.file.write = False
    ss.show.statistics = False
    ss.show.computationTime = False
    ss.parallel.numberOfThreads = 1
    return ss


_SOLVER_TYPES = {"GA": exu.DynamicSolverType.GeneralizedAlpha, "RK44": exu.DynamicSolverType.RK44,
                 "RK67": exu.DynamicSolverType.RK67}


def _attitude_S(structure, q_BN):
    """dcm_BS and Exudyn's R_NS from the attitude of B."""
    _, dcm_BS = structure.principal_inertia()
    R_NB = to_exudyn_rotation_matrix(np.asarray(q_BN, dtype=float))
    return dcm_BS, R_NB @ dcm_BS


def run_flexible(reduced: ReducedSatellite, omega_B, q_BN=(1.0, 0.0, 0.0, 0.0), t_end: float = 600.0,
                 settings: FlexibleSettings | None = None, *, save_every: float | None = None,
                 initial=None) -> FlexibleRun:
    """Integrate the free-floating flexible satellite (torque-free, no gravity).

    Parameters
    ----------
    reduced : ReducedSatellite
        The reduced satellite (:func:`spinevo.appendage.model.reduce_satellite`; reuse it
        across runs of the same structure).
    omega_B : array_like, shape (3,)
        Initial angular velocity of the undeformed assembly in B [rad/s].
    q_BN : array_like, shape (4,)
        Initial attitude (scalar-first, N -> B).
    t_end : float
        Simulated time [s].
    settings : FlexibleSettings
    save_every : float, optional
        Save interval [s] (rounded to whole steps); default ~200 saves. Long runs (hours of
        simulated time, e.g. the loop-closure regime) only need a coarse ``save_every``:
        the energy accounts are committed every step, saving is decimated, memory grows
        with the number of saves only.
    initial : dict, optional
        ``{"q": [q_k], "qd": [qd_k], "z": [z_j]}`` initial reduced coordinates/rates per
        appendage and Bouc–Wen states per hinge (default: undeformed, z = 0); see
        :func:`spinevo.appendage.quasistatic.quasi_static_initial`.

    Returns
    -------
    FlexibleRun
    """
    settings = FlexibleSettings() if settings is None else settings
    omega_B = np.asarray(omega_B, dtype=float)
    check(omega_B.shape == (3,) and np.all(np.isfinite(omega_B)), "omega_B", omega_B, "a finite 3-vector [rad/s]")
    check(isinstance(t_end, (int, float)) and np.isfinite(t_end) and t_end > 0, "t_end", t_end, "a time > 0 s")
    n_steps = max(1, int(round(t_end / settings.dt)))
    dt = t_end / n_steps
    stride = max(1, n_steps // 200) if save_every is None else max(1, int(round(save_every / dt)))
    dcm_BS, R_NS = _attitude_S(reduced.structure, q_BN)
    initial = {} if initial is None else initial
    system = build_system(reduced, dcm_BS.T @ omega_B, R_NS, settings.joint_callback,
                          q0=initial.get("q"), qd0=initial.get("qd"), z0=initial.get("z"))
    mbs, bank = system.mbs, system.bank
    OV = exu.OutputVariableType
    rec = {k: [] for k in ("t", "w", "R", "H", "E", "T", "el", "jt", "Ed", "Ev", "Wh", "u", "z", "q")}

    def record(t):
        p, R, v, w, qs, qds = system.read_state()
        T, H, _, _ = state_invariants(reduced, p, R, v, w, qs, qds)
        E, el, jt = mechanical_energy(system, qs, T)
        u, _ = system.hinge_values(qs, qds)
        for key, val in (("t", t), ("w", w), ("R", R), ("H", H), ("E", E), ("T", T), ("el", el),
                         ("jt", jt), ("Ed", bank.E_diss), ("Ev", bank.E_visc), ("Wh", bank.W_h),
                         ("u", u), ("z", bank.z.copy()), ("q", [np.array(q) for q in qs])):
            rec[key].append(val)

    counter = [0]
    clock = {"t_prev": 0.0, "next": stride * dt}
    n_mod = system.n_mod
    hidx = system.hinge_index

    # global ODE2 indices of the hinge coordinates: one vector read per step instead of one
    # call per node (the post-step runs every step)
    gidx = np.array([mbs.GetNodeODE2Index(n_mod[a]) + j for a, j in hidx], dtype=int)
    sd = mbs.systemData

    def post_step(mbs_, t):
        # the actual step: with settings.step_reduction a failed step is retried at dt/2, dt/4, ...
        h = t - clock["t_prev"]
        clock["t_prev"] = t
        bank.commit(np.asarray(sd.GetODE2Coordinates())[gidx], np.asarray(sd.GetODE2Coordinates_t())[gidx], h)
        counter[0] += 1
        if t >= clock["next"] - 1e-6 * dt or t >= t_end - 1e-6 * dt:
            record(t)
            while clock["next"] <= t + 1e-6 * dt:
                clock["next"] += stride * dt
        return True

    record(0.0)
    mbs.SetPostStepUserFunction(post_step)
    ss = _simulation_settings(settings, float(t_end), n_steps)
    status, message = "ok", ""
    wall = time.perf_counter()
    try:
        mbs.SolveDynamic(ss, solverType=_SOLVER_TYPES[settings.solver])
    except Exception as exc:  # Exudyn raises plain RuntimeError/ValueError on Newton failure
        status, message = "solver", f"Exudyn solver failed after {counter[0]} steps: {exc}"
    wall = time.perf_counter() - wall
    if (clock["t_prev"] < t_end - 1e-6 * dt) and status == "ok":
        status, message = "solver", f"solver stopped at t = {clock['t_prev']:.6g} s of {t_end:.6g} s"
    R_NS_t = np.array(rec["R"])
    dcm_BN = dcm_BS[None] @ np.swapaxes(R_NS_t, 1, 2)
    if np.all(np.isfinite(dcm_BN)):
        q_out = from_exudyn_rotation_matrix(np.swapaxes(dcm_BN, 1, 2))
    else:  # a diverged explicit run: report it through the status, not a conversion error
        q_out = np.full((dcm_BN.shape[0], 4), np.nan)
        if status == "ok":
            status, message = "solver", f"non-finite attitude: the integration diverged (dt = {dt:.3g} s)"
    E = np.array(rec["E"])
    Ed, Ev = np.array(rec["Ed"]), np.array(rec["Ev"])
    ledger = E[0] - E - Ed - Ev
    H = np.array(rec["H"])
    run = dict(t=np.array(rec["t"]), omega_B=np.array(rec["w"]) @ dcm_BS.T, q_BN=q_out, H_N=H,
               energy=E, kinetic=np.array(rec["T"]), elastic=np.array(rec["el"]), joint=np.array(rec["jt"]),
               E_diss=Ed, E_visc=Ev, W_h=np.array(rec["Wh"]), ledger=ledger,
               hinge_angles=np.array(rec["u"]), z=np.array(rec["z"]),
               modal=tuple(np.array([q[k] for q in rec["q"]]) for k in range(len(n_mod))),
               wall_time=wall, steps=counter[0], settings=settings)
    if status == "ok":
        status, message = ledger_status(ledger, E, Ed[-1] + Ev[-1], H, settings, dt,
                                        dissipative=bank_is_dissipative(bank))
    return FlexibleRun(status=status, message=message, **run)


def bank_is_dissipative(bank) -> bool:
    """True if any hinge carries a Bouc–Wen part or a viscous damper."""
    return any(s.bw is not None or s.c > 0.0 for s in bank.specs)


def ledger_status(ledger, energy, E_loss: float, H_N, settings: FlexibleSettings, dt: float,
                  dissipative: bool = True) -> tuple[str, str]:
    """Status and message of a finished run from its ledger and momentum.

    Parameters
    ----------
    ledger, energy : (n,) [J]
    E_loss : float
        Energy dissipated over the run, (E_diss + E_visc)(t_end) [J].
    H_N : (n, 3) [N m s]
    settings : FlexibleSettings
    dt : float
        Step of the run [s] (for the message).
    dissipative : bool
        Whether the model has a dissipative joint (then the ledger is also bounded
        relative to E_loss).

    Returns
    -------
    (status, message) : status "ok" | "ledger" | "momentum" | "solver".

    Notes
    -----
    Bounds (all max over the saves):

        |L| <= ledger_tolerance E(0)                                   always
        |L| <= dissipation_tolerance E_loss + ledger_floor E(0)        dissipative models
        |H_N(t) - H_N(0)| <= momentum_tolerance |H_N(0)|
    """
    ledger = np.asarray(ledger, dtype=float)
    energy = np.asarray(energy, dtype=float)
    H_N = np.asarray(H_N, dtype=float)
    if not (np.all(np.isfinite(energy)) and np.all(np.isfinite(ledger)) and np.isfinite(E_loss)):
        return "solver", "non-finite energy: the integration diverged"
    E0 = abs(float(energy[0]))
    L = float(np.max(np.abs(ledger)))
    led = L / E0 if E0 > 0 else (0.0 if L == 0 else np.inf)
    rel = L / E_loss if E_loss > 0 else (0.0 if L == 0 else np.inf)
    dH = float(np.max(np.linalg.norm(H_N - H_N[0], axis=1)) / max(np.linalg.norm(H_N[0]), 1e-300))
    bound_d = settings.dissipation_tolerance * E_loss + settings.ledger_floor * E0
    hint = f"the step (dt = {dt:.3g} s) does not resolve the motion, or the hysteresis is broken"
    if led > settings.ledger_tolerance:
        return "ledger", (f"energy ledger drifted to {led:.3e} E(0) > tolerance {settings.ledger_tolerance:.1e} E(0): "
                          f"{hint}")
    if dissipative and L > bound_d:
        return "ledger", (f"energy ledger max|L| = {L:.3e} J = {rel:.3g} of the dissipated energy "
                          f"E_diss + E_visc = {E_loss:.3e} J > bound dissipation_tolerance "
                          f"{settings.dissipation_tolerance:.3g} x E_loss + ledger_floor "
                          f"{settings.ledger_floor:.1e} x E(0) = {bound_d:.3e} J: the run does not resolve its own "
                          f"dissipation; {hint}")
    if dH > settings.momentum_tolerance:
        return "momentum", f"|H_N| drift {dH:.3e} > tolerance {settings.momentum_tolerance:.1e}"
    tail = f", {rel:.2e} of E_diss + E_visc" if dissipative and E_loss > 0 else ""
    return "ok", f"ledger {led:.2e} E(0){tail}, |dH_N|/|H_N| {dH:.2e}"

"""A hinge joint driven through a prescribed sinusoidal motion in Exudyn.

The in-solver Bouc–Wen joint of :mod:`spinevo.flexible.joints` on one coordinate of a
small mass, the coordinate prescribed as u(t) = X sin(2 pi t / P) by an
``ObjectConnectorCoordinate`` with an offset user function. Two independent measures of
the energy absorbed per cycle come out: the committed dissipation ``E_diss`` of the
joint's own accounts, and the work of the driving constraint, W = int F_drive du, from
its reaction force (which knows nothing about the hysteresis code). Over a steady cycle
both equal the closed-form loop area (``BoucWen.cycle_energy``).
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (MarkerNodeCoordinate, NodeGenericODE2, NodePointGround,
                                  ObjectConnectorCoordinate, ObjectConnectorCoordinateSpringDamper,
                                  ObjectGenericODE2)

from spinevo.errors import check
from spinevo.flexible.joints import HingeBank, HingeSpec, check_bouc_wen_for_solver
from spinevo.flexible.run import _simulation_settings
from spinevo.flexible.settings import FlexibleSettings

__all__ = ["PrescribedCycles", "prescribed_hinge_cycles"]


@dataclass(frozen=True, eq=False)
class PrescribedCycles:
    """Per-step record of a prescribed-motion run.

    Attributes
    ----------
    t, u, force : (n,) time [s], hinge angle [rad], drive reaction moment [N m]
    E_diss, W_h : (n,) committed dissipation and absorbed work [J]
    period : float [s]
    """

    t: np.ndarray
    u: np.ndarray
    force: np.ndarray
    E_diss: np.ndarray
    W_h: np.ndarray
    period: float

    def last_cycle(self) -> tuple[float, float]:
        """(E_diss over the last full period, drive work int F du over it) [J]."""
        i0 = int(np.argmin(np.abs(self.t - (self.t[-1] - self.period))))
        ed = self.E_diss[-1] - self.E_diss[i0]
        u, f = self.u[i0:], self.force[i0:]
        return float(ed), float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(u)))


def prescribed_hinge_cycles(joint, amplitude: float, period: float, n_cycles: int = 3,
                            steps_per_cycle: int = 400, settings: FlexibleSettings | None = None,
                            mass: float = 1e-3, phase: float = 0.0) -> PrescribedCycles:
    """Drive one hinge with u = X sin(2 pi t / P + phase) for ``n_cycles`` periods.

    Parameters
    ----------
    joint : JointLaw
    amplitude : float
        X [rad], > 0.
    period : float
        P [s], > 0.
    n_cycles : int
    steps_per_cycle : int
        Multiple of 4, so the peaks are sampled exactly.
    settings : FlexibleSettings
        Only ``solver`` ("GA"), ``spectral_radius``, ``joint_callback`` and ``branch`` (the in-step
        Bouc–Wen law, default "exact" here) are used.
    mass : float
        Inertia of the driven coordinate [kg m^2] (its kinetic energy is periodic and
        drops out of the cycle work).
    phase : float
        Phase of the sinusoid [rad] (0: the peaks fall on samples; otherwise a step straddles each peak).
    """
    settings = FlexibleSettings() if settings is None else settings
    check(amplitude > 0 and np.isfinite(amplitude), "amplitude", amplitude, "X > 0 rad")
    check(period > 0 and np.isfinite(period), "period", period, "P > 0 s")
    check(isinstance(steps_per_cycle, int) and steps_per_cycle % 4 == 0 and steps_per_cycle >= 8,
          "steps_per_cycle", steps_per_cycle, "a multiple of 4, >= 8")
    check(settings.solver == "GA", "settings.solver", settings.solver,
          "'GA' (explicit solvers ignore prescribed-offset constraints)")
    bw = joint.bouc_wen
    if bw is not None:
        check_bouc_wen_for_solver(bw, "joint")
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    u0, ud0 = amplitude * np.sin(phase), amplitude * 2 * np.pi / period * np.cos(phase)
    n_q = mbs.AddNode(NodeGenericODE2(numberOfODE2Coordinates=1, referenceCoordinates=[0.0],
                                      initialCoordinates=[u0], initialCoordinates_t=[ud0]))
    mbs.AddObject(ObjectGenericODE2(nodeNumbers=[n_q], massMatrix=np.array([[mass]]),
                                    stiffnessMatrix=np.zeros((1, 1))))
    n_g = mbs.AddNode(NodePointGround())
    m_g = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_g, coordinate=0))
    m_q = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_q, coordinate=0))
    spec = HingeSpec(appendage=0, axis=0, node=n_q, k_el=joint.elastic_stiffness, c=joint.c, bw=bw)
    bank = HingeBank([spec], branch=settings.branch)
    bank.set_initial(np.array([u0]), np.array([ud0]))
    kwargs = {}
    if bw is not None:
        kwargs["springForceUserFunction"] = (bank.symbolic_force(mbs, 0) if settings.joint_callback == "symbolic"
                                             else bank.python_force(0))
    mbs.AddObject(ObjectConnectorCoordinateSpringDamper(markerNumbers=[m_g, m_q], stiffness=spec.k_el,
                                                        damping=spec.c, **kwargs))
    w = 2 * np.pi / period

    def offset(mbs_, t, itemNumber, lOffset):
        return amplitude * np.sin(w * t + phase)

    o_drive = mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[m_g, m_q], offsetUserFunction=offset))
    mbs.Assemble()
    n_steps = n_cycles * steps_per_cycle
    dt = period / steps_per_cycle
    OV = exu.OutputVariableType
    rec = {"t": [0.0], "u": [u0], "f": [0.0], "ed": [0.0], "wh": [0.0]}

    def post_step(mbs_, t):
        u = float(mbs_.GetNodeOutput(n_q, OV.Coordinates))
        ud = float(mbs_.GetNodeOutput(n_q, OV.Coordinates_t))
        bank.commit(np.array([u]), np.array([ud]), dt)
        rec["t"].append(t)
        rec["u"].append(u)
        # the constraint's Force is the Lagrange multiplier acting on marker 1 (the coordinate):
        # the moment the drive applies is its negative
        rec["f"].append(-float(mbs_.GetObjectOutput(o_drive, OV.Force)))
        rec["ed"].append(bank.E_diss)
        rec["wh"].append(bank.W_h)
        return True

    mbs.SetPostStepUserFunction(post_step)
    ss = _simulation_settings(settings, n_cycles * period, n_steps)
    if settings.bouc_wen_branch == "checked" and bw is not None:
        bank.install_branch_check(mbs, ss, lambda: np.array([float(mbs.GetNodeOutput(n_q, OV.Coordinates))]))
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    rec["f"][0] = rec["f"][1]
    return PrescribedCycles(t=np.array(rec["t"]), u=np.array(rec["u"]), force=np.array(rec["f"]),
                            E_diss=np.array(rec["ed"]), W_h=np.array(rec["wh"]), period=float(period))

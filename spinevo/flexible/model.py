"""Builder of the free-floating Exudyn model: rigid bus + FFRF appendages + hinge joints.

Layout ("modal hinge"): the bus ``ObjectRigidBody`` and every appendage's
``ObjectFFRFreducedOrder`` share one ``NodeRigidBodyRotVecLG``, so the floating frame of
each appendage *is* the bus frame (structure axes S). An appendage's reduced basis is
Craig–Bampton with respect to its root: the first coordinates are the hinge angles (static
modes = linearised rigid rotation about the hinge), the rest fixed-interface modes. The
hinge laws act on those coordinates through ``ObjectConnectorCoordinateSpringDamper``
objects against a constant ground coordinate (no physical ground: nothing else touches
it). There is no constraint and no penalty stiffness, so the same model runs with the
implicit generalized-alpha and the explicit Lie-group solvers. No gravity.

Why this layout rather than a separate FFRF frame node plus a 6-DOF penalty joint: the
penalty joint makes the system stiff (explicit steps ~1e-4 s) and diverged with Bouc–Wen
at production steps; the shared node has neither problem and is 6–12x cheaper
(measured when the layout was chosen; re-checked by the conservation tests).
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (
    MarkerNodeCoordinate,
    NodeGenericODE2,
    NodePointGround,
    ObjectConnectorCoordinateSpringDamper,
    ObjectFFRFreducedOrder,
    ObjectRigidBody,
    VObjectFFRFreducedOrder,
    VObjectRigidBody,
)
from exudyn.rigidBodyUtilities import GetRigidBodyNode, RigidBodyInertia

from spinevo.appendage.model import ReducedSatellite
from spinevo.appendage.pointcloud import ffrf_invariants
from spinevo.errors import check
from spinevo.flexible.joints import HingeBank, HingeSpec, check_bouc_wen_for_solver

__all__ = ["ExudynSystem", "build_system"]


class ExudynSystem:
    """An assembled Exudyn system of one run and the handles to read it.

    Attributes
    ----------
    SC, mbs : Exudyn system container and main system.
    n_bus, o_bus : int
        Shared rigid node and bus object.
    n_mod, o_ffrf : tuple of int
        Modal node and FFRF object of each appendage.
    bank : HingeBank
        Committed Bouc–Wen state and energy accounts.
    hinge_index : tuple of (int, int)
        (appendage, coordinate) of each hinge in ``bank.specs`` order.
    """

    def __init__(self, SC, mbs, n_bus, o_bus, n_mod, o_ffrf, bank, hinge_index, reduced):
        self.SC = SC
        self.mbs = mbs
        self.n_bus = n_bus
        self.o_bus = o_bus
        self.n_mod = tuple(n_mod)
        self.o_ffrf = tuple(o_ffrf)
        self.bank = bank
        self.hinge_index = tuple(hinge_index)
        self.reduced = reduced

    def read_state(self):
        """(p, R, v, w_loc, [q_k], [qd_k]) of the current configuration."""
        OV = exu.OutputVariableType
        g = self.mbs.GetNodeOutput
        p = np.asarray(g(self.n_bus, OV.Position))
        R = np.asarray(g(self.n_bus, OV.RotationMatrix)).reshape(3, 3)
        v = np.asarray(g(self.n_bus, OV.Velocity))
        w = np.asarray(g(self.n_bus, OV.AngularVelocityLocal))
        qs = [np.atleast_1d(np.asarray(g(n, OV.Coordinates), dtype=float)) for n in self.n_mod]
        qds = [np.atleast_1d(np.asarray(g(n, OV.Coordinates_t), dtype=float)) for n in self.n_mod]
        return p, R, v, w, qs, qds

    def hinge_values(self, qs, qds):
        u = np.array([qs[a][j] for a, j in self.hinge_index])
        ud = np.array([qds[a][j] for a, j in self.hinge_index])
        return u, ud


def _matrix_container(A: np.ndarray):
    mc = exu.MatrixContainer()
    mc.SetWithDenseMatrix(np.asarray(A, dtype=float), useDenseMatrix=True)
    return mc


def add_ffrf_body(mbs, frame_node: int, modal_node: int, positions, masses, Psi, M, K) -> int:
    """Add an ``ObjectFFRFreducedOrder`` on ``frame_node`` (its floating frame) and ``modal_node``
    (its reduced coordinates) for the point cloud (``positions``, ``masses``) with mode basis
    ``Psi`` and reduced mass/stiffness ``M``, ``K``; returns the object number. Shared by the modal
    layout (frame = the bus node) and the finite-rotation layout (frame = the appendage's node)."""
    inv = ffrf_invariants(positions, masses, Psi)
    return mbs.AddObject(ObjectFFRFreducedOrder(
        nodeNumbers=[frame_node, modal_node], massMatrixReduced=_matrix_container(M),
        stiffnessMatrixReduced=_matrix_container(K), dampingMatrixReduced=[],
        modeBasis=Psi, referencePositions=inv["referencePositions"], mass=inv["mass"],
        inertia=inv["inertia"], centerOfMass=inv["centerOfMass"],
        mPsiTildePsi=inv["mPsiTildePsi"], mPsiTildePsiTilde=inv["mPsiTildePsiTilde"],
        mPhitTPsi=inv["mPhitTPsi"], mPhitTPsiTilde=inv["mPhitTPsiTilde"],
        mXRefTildePsi=inv["mXRefTildePsi"], mXRefTildePsiTilde=inv["mXRefTildePsiTilde"],
        computeFFRFterms=True, visualization=VObjectFFRFreducedOrder(show=False)))


def build_system(reduced: ReducedSatellite, omega_S: np.ndarray, R_NS: np.ndarray,
                 joint_callback: str = "symbolic", q0=None, qd0=None, z0=None, branch: str = "exact") -> ExudynSystem:
    """Assemble the free-floating system.

    Parameters
    ----------
    reduced : ReducedSatellite
    omega_S : ndarray, shape (3,)
        Initial angular velocity of the (undeformed) assembly in S [rad/s].
    R_NS : ndarray, shape (3, 3)
        Initial attitude, ``v_N = R_NS v_S`` (Exudyn's rotation matrix of the node).
    joint_callback : {"symbolic", "python"}
    q0, qd0 : sequence of ndarray, optional
        Initial reduced coordinates and rates of each appendage (default 0).
    z0 : sequence of float, optional
        Initial Bouc–Wen states, one per hinge axis in appendage/axis order.
    branch : {"exact", "fixed"}
        In-step Bouc–Wen law of the hinges (:class:`spinevo.flexible.joints.HingeBank`).

    Notes
    -----
    The model's centre of mass is placed at the inertial origin and the whole assembly
    starts as a rigid rotation about it: v_node = omega_N x (p_node - 0).
    """
    structure = reduced.structure
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    omega_S = np.asarray(omega_S, dtype=float)
    R_NS = np.asarray(R_NS, dtype=float)
    omega_N = R_NS @ omega_S
    p0 = -R_NS @ reduced.center_of_mass
    node = GetRigidBodyNode(exu.NodeType.RotationRotationVector, position=list(p0),
                            velocity=list(np.cross(omega_N, p0)), rotationMatrix=R_NS,
                            angularVelocity=list(omega_N))
    n_bus = mbs.AddNode(node)
    bus = structure.bus
    rbi = RigidBodyInertia(mass=bus.mass, inertiaTensor=bus.inertia, com=bus.center,
                           inertiaTensorAtCOM=True)
    o_bus = mbs.AddObject(ObjectRigidBody(nodeNumber=n_bus, mass=bus.mass,
                                          inertia=list(rbi.GetInertia6D()),
                                          centerOfMass=list(bus.center),
                                          visualization=VObjectRigidBody(show=False)))
    n_ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))
    specs, index, n_mod, o_ffrf = [], [], [], []
    for k, (app, am) in enumerate(zip(structure.appendages, reduced.appendages)):
        n_r = am.n_red
        qk = np.zeros(n_r) if q0 is None else np.asarray(q0[k], dtype=float)
        qdk = np.zeros(n_r) if qd0 is None else np.asarray(qd0[k], dtype=float)
        check(qk.shape == (n_r,) and qdk.shape == (n_r,), f"q0/qd0[{k}]", (qk.shape, qdk.shape),
              f"shape ({n_r},)")
        nm = mbs.AddNode(NodeGenericODE2(numberOfODE2Coordinates=n_r, referenceCoordinates=[0.0] * n_r,
                                         initialCoordinates=list(qk), initialCoordinates_t=list(qdk)))
        of = add_ffrf_body(mbs, n_bus, nm, am.cloud.positions, am.cloud.masses, am.Psi, am.M_red, am.K_red)
        n_mod.append(nm)
        o_ffrf.append(of)
        bw = app.joint.bouc_wen
        if bw is not None:
            check_bouc_wen_for_solver(bw, f"appendages[{k}].joint")
        for j in range(am.n_hinge):
            specs.append(HingeSpec(appendage=k, axis=j, node=nm, k_el=app.joint.elastic_stiffness,
                                   c=app.joint.c, bw=bw))
            index.append((k, j))
    bank = HingeBank(specs, z0=z0, branch=branch)
    u_init = np.array([float(q0[a][j]) if q0 is not None else 0.0 for a, j in index])
    ud_init = np.array([float(qd0[a][j]) if qd0 is not None else 0.0 for a, j in index])
    bank.set_initial(u_init, ud_init)
    for i, s in enumerate(specs):
        m_q = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=s.node, coordinate=s.axis))
        kwargs = {}
        if s.bw is not None:
            kwargs["springForceUserFunction"] = (bank.symbolic_force(mbs, i) if joint_callback == "symbolic"
                                                 else bank.python_force(i))
        mbs.AddObject(ObjectConnectorCoordinateSpringDamper(markerNumbers=[m_ground, m_q],
                                                            stiffness=s.k_el, damping=s.c, **kwargs))
    mbs.Assemble()
    return ExudynSystem(SC, mbs, n_bus, o_bus, n_mod, o_ffrf, bank, index, reduced)

"""Numpy-only description of a satellite: a rigid bus plus hinged flexible appendages.

The spin-evolution and scenario code use these objects without touching Exudyn; the
floating-frame model in :mod:`spinevo.flexible` is built from them.

Geometry is given in the *structure axes* S (the axes the beam nodes are written in).
:meth:`SatelliteStructure.principal_inertia` gives the rotation to the principal body
frame B of the undeformed satellite.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field

import numpy as np

from spinevo.errors import check
from spinevo.structure.reduction import CraigBamptonBasis, craig_bampton, hinge_axes_array

__all__ = ["JointLaw", "Appendage", "Bus", "SatelliteStructure", "seed_satellite",
           "subframe"]


def _finite_nonneg(name: str, value) -> float:
    ok = isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool)
    check(ok and math.isfinite(float(value)) and float(value) >= 0.0, name, value,
          "a finite number >= 0")
    return float(value)


@dataclass(frozen=True)
class JointLaw:
    """Rotational law of one hinge axis: linear spring + viscous damper + Bouc–Wen.

    Parameters
    ----------
    k : float
        Linear rotational stiffness [N m/rad], >= 0.
    c : float
        Viscous damping [N m s/rad], >= 0.
    bouc_wen : spinevo.hysteresis.boucwen.BoucWen or None
        Hysteretic part (its own stiffness, ``a``, yield scale ``u_y``).

    Notes
    -----
    Moment on the hinge coordinate u (angle [rad])::

        M(u, u', z) = k u + c u' + a k_bw u + (1 - a) k_bw z,    z from the Bouc–Wen law.

    A law with every part off (k = c = 0, no Bouc–Wen) is a free hinge — a mechanism —
    and is rejected.
    """

    k: float
    c: float = 0.0
    bouc_wen: object | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "k", _finite_nonneg("JointLaw.k", self.k))
        object.__setattr__(self, "c", _finite_nonneg("JointLaw.c", self.c))
        if self.bouc_wen is not None:
            check(all(hasattr(self.bouc_wen, n) for n in ("k", "a", "beta", "gamma", "increment")),
                  "JointLaw.bouc_wen", self.bouc_wen, "a spinevo.hysteresis.boucwen.BoucWen or None")
        check(self.k > 0 or self.bouc_wen is not None, "JointLaw", self,
              "a restoring part: k > 0 or a Bouc–Wen law (a free hinge is a mechanism)")

    @property
    def elastic_stiffness(self) -> float:
        """Stiffness of the purely elastic part, k + a k_bw [N m/rad]."""
        bw = self.bouc_wen
        return self.k + (0.0 if bw is None else bw.a * bw.k)

    @property
    def initial_stiffness(self) -> float:
        """Small-amplitude tangent stiffness k + a k_bw + (1 - a) k_bw A [N m/rad]."""
        bw = self.bouc_wen
        if bw is None:
            return self.k
        return self.k + bw.a * bw.k + (1.0 - bw.a) * bw.k * getattr(bw, "A", 1.0)

    def digest_fields(self) -> tuple:
        bw = self.bouc_wen
        bwf = None if bw is None else tuple(float(getattr(bw, n)) for n in
                                             ("k", "beta", "gamma", "a", "A", "n", "u_y"))
        return (self.k, self.c, bwf)


@dataclass(frozen=True, eq=False)
class Appendage:
    """A flexible (or rigid) appendage hinged to the bus at one root node.

    Parameters
    ----------
    frame : spinevo.structure.Frame
        Beam model of the appendage alone, nodes in the structure axes [m].
    root_node : int
        Node of ``frame`` attached to the bus (the hinge point).
    hinge_axes : tuple
        Hinge rotation axes (names ``"x"|"y"|"z"`` or 3-vectors, structure axes). The root
        translations and the remaining root rotations are rigid.
    joint : JointLaw
        Law applied to every hinge axis.
    n_modes : int
        Fixed-interface (cantilever) modes kept, >= 1 unless ``rigid``.
    rigid : bool
        Static hinge modes only: a rigid panel on an elastic hinge.
    name : str
    clamp_nodes : tuple of int
        Further frame nodes tied rigidly to the root (a clamped root edge): they follow
        the hinge rotation about the root node.
    """

    frame: object
    root_node: int
    joint: JointLaw
    hinge_axes: tuple = ("y", "z")
    n_modes: int = 6
    rigid: bool = False
    name: str = ""
    clamp_nodes: tuple = ()

    def __post_init__(self) -> None:
        check(hasattr(self.frame, "assemble") and hasattr(self.frame, "nodes"),
              "Appendage.frame", type(self.frame).__name__, "a spinevo.structure.Frame")
        n_nodes = len(self.frame.nodes)
        check(isinstance(self.root_node, (int, np.integer)) and 0 <= self.root_node < n_nodes,
              "Appendage.root_node", self.root_node, f"a node index in [0, {n_nodes - 1}]")
        check(isinstance(self.joint, JointLaw), "Appendage.joint", self.joint, "a JointLaw")
        hinge_axes_array(self.hinge_axes)
        if not self.rigid:
            check(isinstance(self.n_modes, (int, np.integer)) and not isinstance(self.n_modes, bool)
                  and self.n_modes >= 1, "Appendage.n_modes", self.n_modes,
                  "an integer >= 1 (or rigid=True for a rigid appendage)")

    @property
    def axes(self) -> np.ndarray:
        """Unit hinge axes, shape (n_h, 3), structure axes."""
        return hinge_axes_array(self.hinge_axes)

    @property
    def root_position(self) -> np.ndarray:
        """Hinge point in the structure axes, shape (3,) [m]."""
        return np.asarray(self.frame.nodes, dtype=float)[self.root_node]

    def reduce(self, M=None) -> CraigBamptonBasis:
        """Craig–Bampton basis (static hinge modes + ``n_modes`` clamped modes).

        ``M`` overrides the frame's consistent mass (e.g. a quadrature-equivalent one).
        """
        K, M0 = self.frame.assemble()
        return craig_bampton(K, M0 if M is None else M, self.root_node, self.hinge_axes,
                             self.n_modes, rigid=self.rigid, clamp_nodes=self.clamp_nodes,
                             nodes=self.frame.nodes)


@dataclass(frozen=True, eq=False)
class Bus:
    """Rigid bus.

    Parameters
    ----------
    mass : float
        [kg], > 0.
    inertia : array_like, shape (3, 3)
        Inertia about the bus centre of mass, structure axes [kg m^2] (symmetric, positive
        definite, triangle inequalities).
    center : array_like, shape (3,)
        Bus centre of mass in the structure axes [m].
    half_extents : array_like, shape (3,)
        Half sizes of the bus box along the structure axes [m] (geometry only).
    """

    mass: float
    inertia: np.ndarray
    center: np.ndarray = field(default_factory=lambda: np.zeros(3))
    half_extents: np.ndarray = field(default_factory=lambda: np.full(3, 0.5))

    def __post_init__(self) -> None:
        m = float(self.mass) if isinstance(self.mass, (int, float, np.number)) else float("nan")
        check(math.isfinite(m) and m > 0, "Bus.mass", self.mass, "a finite number > 0 [kg]")
        J = np.asarray(self.inertia, dtype=float)
        check(J.shape == (3, 3) and np.all(np.isfinite(J)) and np.allclose(J, J.T, atol=1e-12 * max(1.0, np.abs(J).max())),
              "Bus.inertia", self.inertia, "a finite symmetric (3, 3) matrix [kg m^2]")
        ev = np.linalg.eigvalsh(J)
        check(ev[0] > 0 and ev[0] + ev[1] >= ev[2] * (1 - 1e-9), "Bus.inertia eigenvalues", ev,
              "positive and satisfying the triangle inequality")
        c = np.asarray(self.center, dtype=float)
        h = np.asarray(self.half_extents, dtype=float)
        check(c.shape == (3,) and np.all(np.isfinite(c)), "Bus.center", self.center, "a finite 3-vector [m]")
        check(h.shape == (3,) and np.all(h > 0), "Bus.half_extents", self.half_extents, "three sizes > 0 [m]")
        object.__setattr__(self, "mass", m)
        object.__setattr__(self, "inertia", 0.5 * (J + J.T))
        object.__setattr__(self, "center", c)
        object.__setattr__(self, "half_extents", h)


def _frame_mass_props(frame) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass [kg], centre of mass (3,) [m] and inertia about it (3, 3) [kg m^2]."""
    m = float(frame.mass())
    c = np.asarray(frame.center_of_mass(), dtype=float)
    J = np.asarray(frame.inertia(about=c), dtype=float)
    return m, c, J


def _section_rotary_inertia(frame) -> np.ndarray:
    """Bending rotary inertia of the sections, sum rho L (Iy y y^T + Iz z z^T), (3, 3).

    The Euler–Bernoulli element (and ``Frame.inertia``) omits it; the floating-frame
    model's Gauss-point cloud carries it, so the satellite's inertia includes it to make
    the principal frame B the same in both (relative size ~ (b/L)^2/12 < 3e-4 here).
    """
    rho, sec = frame.material.rho, frame.section
    J = np.zeros((3, 3))
    for R, L in zip(frame.element_rotations(), frame.element_lengths()):
        J += rho * float(L) * (sec.Iy * np.outer(R[1], R[1]) + sec.Iz * np.outer(R[2], R[2]))
    return J


def _shift(J_c: np.ndarray, m: float, d: np.ndarray) -> np.ndarray:
    """Parallel-axis theorem: inertia about a point at offset -d from the CoM."""
    return J_c + m * (float(d @ d) * np.eye(3) - np.outer(d, d))


@dataclass(frozen=True, eq=False)
class SatelliteStructure:
    """A rigid bus plus appendages.

    Parameters
    ----------
    bus : Bus
    appendages : tuple of Appendage
    name : str
    """

    bus: Bus
    appendages: tuple
    name: str = ""

    def __post_init__(self) -> None:
        check(isinstance(self.bus, Bus), "SatelliteStructure.bus", self.bus, "a Bus")
        apps = tuple(self.appendages)
        check(all(isinstance(a, Appendage) for a in apps), "SatelliteStructure.appendages",
              self.appendages, "a tuple of Appendage")
        object.__setattr__(self, "appendages", apps)

    def mass(self) -> float:
        """Total mass [kg]."""
        return self.bus.mass + sum(float(a.frame.mass()) for a in self.appendages)

    def center_of_mass(self) -> np.ndarray:
        """System centre of mass in the structure axes, shape (3,) [m]."""
        s = self.bus.mass * self.bus.center
        for a in self.appendages:
            s = s + float(a.frame.mass()) * np.asarray(a.frame.center_of_mass(), dtype=float)
        return s / self.mass()

    def inertia_B(self) -> np.ndarray:
        """Undeformed inertia about the system CoM, structure axes, shape (3, 3) [kg m^2]."""
        c = self.center_of_mass()
        J = _shift(self.bus.inertia, self.bus.mass, self.bus.center - c)
        for a in self.appendages:
            m, ca, Ja = _frame_mass_props(a.frame)
            J = J + _shift(Ja + _section_rotary_inertia(a.frame), m, ca - c)
        return 0.5 * (J + J.T)

    def principal_inertia(self) -> tuple[np.ndarray, np.ndarray]:
        """Principal moments (3,) ascending [kg m^2] and ``dcm_BS`` (3, 3).

        ``v_B = dcm_BS @ v_S``: rows of ``dcm_BS`` are the principal axes in structure
        components, signs chosen so that B is right-handed and each axis has a
        non-negative largest component.
        """
        I, V = np.linalg.eigh(self.inertia_B())
        for j in range(3):
            if V[np.argmax(np.abs(V[:, j])), j] < 0:
                V[:, j] = -V[:, j]
        if np.linalg.det(V) < 0:
            V[:, 2] = -V[:, 2]
        return I, V.T.copy()

    def digest(self) -> str:
        """Stable SHA-256 digest of everything that defines the structure."""
        h = hashlib.sha256()
        h.update(repr(("bus", self.bus.mass)).encode())
        for arr in (self.bus.inertia, self.bus.center, self.bus.half_extents):
            h.update(np.round(np.asarray(arr, dtype=float), 15).tobytes())
        for a in self.appendages:
            fd = a.frame.digest() if hasattr(a.frame, "digest") else repr(a.frame)
            h.update(repr((fd, int(a.root_node), a.joint.digest_fields(),
                           np.round(a.axes, 15).tolist(), int(a.n_modes), bool(a.rigid))).encode())
        return h.hexdigest()


def subframe(frame, element_indices):
    """The sub-frame made of the given elements of ``frame`` (nodes renumbered).

    Returns
    -------
    sub : Frame
    node_map : dict
        Original node index -> node index in ``sub``.
    """
    elements = np.asarray(frame.elements)[np.asarray(element_indices, dtype=int)]
    used = np.unique(elements)
    node_map = {int(n): i for i, n in enumerate(used)}
    new_el = np.vectorize(node_map.__getitem__)(elements)
    kwargs = {"element_up": np.asarray(frame.element_up)[np.asarray(element_indices, dtype=int)]}
    if frame.node_masses is not None:
        kwargs["node_masses"] = np.asarray(frame.node_masses)[used]
    if frame.node_inertias is not None:
        kwargs["node_inertias"] = np.asarray(frame.node_inertias)[used]
    sub = type(frame)(np.asarray(frame.nodes, dtype=float)[used], new_el, frame.material,
                      frame.section, **kwargs)
    return sub, node_map


def seed_satellite(name: str = "asymmetric", joint: JointLaw | None = None, *,
                   n_modes: int = 6, hinge_axes=None, rigid: bool = False) -> SatelliteStructure:
    """The seed's beam model split into a rigid bus and hinged flexible panel(s).

    The bus elements become the rigid bus (their consistent mass gives its mass and
    inertia). Each panel's elements form an appendage whose root edge (both bus nodes it
    is welded to) moves rigidly with a hinge at the edge's first node; the panel's
    fixed-interface modes are those of the panel clamped along that edge, as in the
    seed's FE model.

    Parameters
    ----------
    name : {"asymmetric", "symmetric"}
    joint : JointLaw
        Law of every hinge axis. Default: stiff linear hinge, k = 100 N m/rad.
    n_modes : int
        Fixed-interface modes per panel.
    hinge_axes : tuple, optional
        Default: flap (about the root edge) and lag (about the panel-plane normal).
    rigid : bool
        Rigid panels (static hinge modes only).
    """
    from spinevo.structure import seed_model

    joint = JointLaw(k=100.0) if joint is None else joint
    model = seed_model(name)
    frame = model.frame
    bus_frame, _ = subframe(frame, model.bus_elements)
    m, c, J = _frame_mass_props(bus_frame)
    nodes = np.asarray(frame.nodes, dtype=float)
    bn = nodes[list(model.bus_nodes)]
    half = np.maximum(0.5 * (bn.max(axis=0) - bn.min(axis=0)), 1e-3)
    bus = Bus(mass=m, inertia=J, center=c, half_extents=half)
    apps = []
    for k, (elements, edge) in enumerate(zip(model.panel_elements, model.root_edges)):
        pf, node_map = subframe(frame, elements)
        root, other = int(edge[0]), int(edge[1])
        if hinge_axes is None:
            e = nodes[other] - nodes[root]
            e /= np.linalg.norm(e)
            d = pf.center_of_mass() - nodes[root]
            normal = np.cross(e, d)
            normal /= np.linalg.norm(normal)
            axes = (tuple(e), tuple(normal))
        else:
            axes = hinge_axes
        apps.append(Appendage(frame=pf, root_node=node_map[root], joint=joint, hinge_axes=axes,
                              n_modes=n_modes, rigid=rigid, name=f"panel{k}",
                              clamp_nodes=(node_map[other],)))
    return SatelliteStructure(bus=bus, appendages=tuple(apps), name=f"seed-{name}")

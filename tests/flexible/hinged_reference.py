"""Independent reference: a free-floating rigid hub with rigid panels on spring–damper hinges.

This module is written for the tests, from the Lagrangian, and shares no code with spinevo
(no ``import spinevo``: its own rotation maths, its own mass properties). It is the independent
method the Exudyn finite-rotation hinge model is checked against (issue 11, item 2). It is exact
for rigid bodies at any hinge angle; the only error is the integrator's (scipy ``solve_ivp``,
DOP853, tight tolerances).

Model
-----
Bodies: a hub (mass ``m_h``, inertia ``J_h`` about its centre of mass in the hub frame B, centre of
mass ``c_h`` in B) and N panels. Panel j: mass ``m_j``, inertia ``J_j`` about its own centre of
mass in the panel frame P_j (P_j coincides with B at zero hinge angles), centre of mass ``c_j``
in B at zero angles, hinge point ``h_j`` in B, one or two hinge axes ``a_j1[, a_j2]`` (unit
vectors in B at zero angles), stiffness ``k`` and viscous coefficient ``c`` per axis.

Hinge kinematics (Cardan sequence, right-hand rotations): the panel's rotation relative to
the hub is ::

    R_j(θ) = R(a_1, θ_1) · R(a_2, θ_2)         (R_j = R(a_1, θ_1) for a revolute hinge)

with R(a, θ) = I cos θ + sin θ [a×] + (1 − cos θ) a aᵀ (Rodrigues): a panel-fixed vector r (hub
components at θ = 0) is at R_j r relative to the hinge point. The first axis is fixed in the hub,
the second is carried by the first rotation. The panel's centre of mass is at
p_j = h_j + R_j (c_j − h_j), its angular velocity relative to the hub is (B components)
ω_rel,j = S_j θ̇_j, S_j = [a_1, R(a_1, θ_1) a_2], and ṗ_j = ω_rel,j × (p_j − h_j).

Translation eliminated: the system centre of mass is at rest at the origin of N (no external
force, total linear momentum zero), so with r_c = (m_h c_h + Σ m_j p_j)/M and ρ_i = r_i − r_c
(body i's centre of mass relative to the system's, B components) the inertial velocity of
body i's centre of mass in B components is v_i = ω × ρ_i + ρ̇_i. With the generalised speeds
u = (ω, θ̇) (ω = ω_BN_B, the hub's angular velocity in B) v_i = A_i(θ) u and the body's angular
velocity ω_i = B_i(θ) u are linear in u, and ::

    T = ½ uᵀ M(θ) u,   M = Σ_i m_i A_iᵀ A_i + B_iᵀ (R_i J_i R_iᵀ) B_i,
    V = ½ Σ k θ²,      dissipation function D = ½ Σ c θ̇².

The Lagrangian T − V does not depend on the hub attitude (free floating), so the reduced
(Euler–Poincaré / Hamel) equations with the body-frame quasi-velocity ω are ::

    d/dt (∂T/∂ω)  = (∂T/∂ω) × ω                         (3 equations; ∂T/∂ω = H_B)
    d/dt (∂T/∂θ̇) − ∂T/∂θ = −K θ − C θ̇                 (one per hinge axis; ∂T/∂θ at fixed u)

The spring and damper act on the Cardan angles as generalised forces; for orthogonal axes that
is the torque −k₁θ₁ a₁ − k₂θ₂ R(a₁, θ₁) a₂ between hub and panel (a₁ ⊥ R(a₁, θ₁) a₂).

Here ∂T/∂ω = Σ m_i ρ_i × v_i + R_i J_i R_iᵀ ω_i = H_B is the angular momentum about the system
centre of mass in B, so the first line is Ḣ_N = 0. Written out, M u̇ = f − Ṁ u with
f = (H_B × ω, ½ uᵀ (∂M/∂θ_k) u − k θ_k − c θ̇_k) and Ṁ = Σ_k (∂M/∂θ_k) θ̇_k. The partial
derivatives ∂M/∂θ_k are taken by complex-step differentiation (M is built from analytic
functions only, so Im M(θ + i h e_k)/h equals ∂M/∂θ_k to rounding: no truncation error).
Attitude: q̇ = ½ q ⊗ (0, ω) for the scalar-first quaternion q_BN (Schaub & Junkins Euler
parameters: dcm_BN(q) maps N components into B; H_N = dcm_BN(q)ᵀ H_B); q is renormalised in
the outputs. The cumulated viscous dissipation E_visc = ∫ Σ c θ̇² dt is an extra ODE state.
The right-hand side is written twice: :func:`rhs` (numpy, M summed body by body, the
definition) and :func:`rhs_compiled` (numba, M assembled by blocks, what :func:`simulate` runs
by default); the self-tests check they agree.

Validity: exact rigid-body dynamics at any hinge angle (the two-axis Cardan hinge is singular
only if a_2 ∥ a_1, which is refused). The initial state has the system centre of mass at rest
(each body moves with v_i = ω × ρ_i + ρ̇_i): a model it is compared with must start so too.

Units: SI throughout (kg, m, s, rad, N m, J).

References
----------
Kane, T. R., Ryan, R. R. & Banerjee, A. K. (1987), "Dynamics of a cantilever beam attached to a
moving base", J. Guidance, Control, and Dynamics 10(2), 139–151 (the spin-softening error this
reference exposes). Marsden, J. E. & Ratiu, T. S. (1999), *Introduction to Mechanics and
Symmetry*, 2nd ed., ch. 13 (Euler–Poincaré reduction). Schaub, H. & Junkins, J. L. (2018),
*Analytical Mechanics of Space Systems*, 4th ed., eq. 3.104 (Euler-parameter kinematics).
Martins, J. R. R. A., Sturdza, P. & Alonso, J. J. (2003), "The complex-step derivative
approximation", ACM TOMS 29(3), 245–262.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numba
import numpy as np
from scipy.integrate import solve_ivp

__all__ = [
    "Panel",
    "HingedSystem",
    "ReferenceRun",
    "rotation",
    "dcm_BN",
    "panel_rotation",
    "mass_matrix",
    "system_com",
    "composite_inertia",
    "kinetic_energy",
    "spring_energy",
    "angular_momentum_B",
    "BodyState",
    "body_states",
    "rhs",
    "rhs_compiled",
    "simulate",
    "hinge_frequencies",
    "rigid_minimum_energy",
    "relaxation_time",
    "box_inertia",
    "issue_case",
    "Case",
    "comparison_cases",
]

_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0),
         "-x": (-1.0, 0.0, 0.0), "-y": (0.0, -1.0, 0.0), "-z": (0.0, 0.0, -1.0)}
_H_CS = 1e-30  # complex step; any tiny h works (no subtraction), 1e-30 keeps h² far below rounding


def _vec3(name, value):
    a = np.asarray(value, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} = {value!r}: expected 3 finite numbers (m)")
    return a


def _inertia(name, value):
    J = np.asarray(value, dtype=float)
    if J.shape == (3,):
        J = np.diag(J)
    if J.shape != (3, 3) or not np.all(np.isfinite(J)):
        raise ValueError(f"{name} = {value!r}: expected a 3x3 matrix or 3 principal values (kg m^2)")
    if not np.allclose(J, J.T, rtol=1e-12, atol=1e-12 * np.abs(J).max()):
        raise ValueError(f"{name} = {value!r}: expected a symmetric inertia matrix")
    ev = np.linalg.eigvalsh(J)
    if ev[0] <= 0.0 or ev[2] > ev[0] + ev[1] + 1e-12 * ev[2]:
        raise ValueError(f"{name}: principal moments {ev} must be > 0 and satisfy the triangle inequality")
    return J


@dataclass(frozen=True)
class Panel:
    """A rigid panel on a one- or two-axis spring–damper hinge.

    Parameters
    ----------
    mass : float
        Panel mass (kg), > 0.
    inertia : array_like, shape (3, 3) or (3,)
        Inertia about the panel's centre of mass in the panel frame (kg m^2); the panel frame
        coincides with the hub frame at zero hinge angles.
    com : array_like, shape (3,)
        Panel centre of mass at zero hinge angles, hub frame (m).
    hinge_point : array_like, shape (3,)
        A point on the hinge axes, hub frame (m).
    axes : sequence of str or array_like, length 1 or 2
        Hinge axes (hub frame at zero angles): "x", "-y", ... or 3-vectors (normalised here).
        Two axes form the Cardan sequence R(a_1, θ_1) R(a_2, θ_2).
    k, c : float or sequence of float
        Stiffness (N m/rad) and viscous coefficient (N m s/rad) per axis, both ≥ 0.
    """

    mass: float
    inertia: np.ndarray
    com: np.ndarray
    hinge_point: np.ndarray
    axes: np.ndarray
    k: np.ndarray
    c: np.ndarray

    def __post_init__(self):
        m = float(self.mass)
        if not np.isfinite(m) or m <= 0.0:
            raise ValueError(f"Panel.mass = {self.mass!r}: expected a mass > 0 (kg)")
        object.__setattr__(self, "mass", m)
        object.__setattr__(self, "inertia", _inertia("Panel.inertia", self.inertia))
        object.__setattr__(self, "com", _vec3("Panel.com", self.com))
        object.__setattr__(self, "hinge_point", _vec3("Panel.hinge_point", self.hinge_point))
        raw = [self.axes] if isinstance(self.axes, str) else list(self.axes)
        if len(raw) == 3 and all(isinstance(x, (int, float, np.number)) for x in raw):
            raw = [raw]  # a single axis given as a 3-vector
        axes = []
        for a in raw:
            if isinstance(a, str) and a not in _AXES:
                raise ValueError(f"Panel.axes entry {a!r}: expected one of {sorted(_AXES)} or a 3-vector")
            v = np.array(_AXES[a] if isinstance(a, str) else a, dtype=float)
            if v.shape != (3,) or not np.all(np.isfinite(v)) or np.linalg.norm(v) == 0.0:
                raise ValueError(f"Panel.axes entry {a!r}: expected 'x', '-y', ... or a non-zero 3-vector")
            axes.append(v / np.linalg.norm(v))
        if len(axes) not in (1, 2):
            raise ValueError(f"Panel.axes = {self.axes!r}: expected 1 (revolute) or 2 (Cardan) axes")
        if len(axes) == 2 and np.linalg.norm(np.cross(axes[0], axes[1])) < 1e-6:
            raise ValueError(f"Panel.axes = {self.axes!r}: the two Cardan axes are parallel (singular hinge)")
        axes = np.array(axes)
        object.__setattr__(self, "axes", axes)
        for name in ("k", "c"):
            v = np.broadcast_to(np.asarray(getattr(self, name), dtype=float), (len(axes),)).copy()
            if not np.all(np.isfinite(v)) or np.any(v < 0.0):
                raise ValueError(f"Panel.{name} = {getattr(self, name)!r}: expected values >= 0, one per axis")
            object.__setattr__(self, name, v)

    @property
    def n_axes(self) -> int:
        """Number of hinge angles of this panel (1 or 2)."""
        return len(self.axes)


@dataclass(frozen=True)
class HingedSystem:
    """A rigid hub plus rigid hinged panels, free floating.

    Parameters
    ----------
    hub_mass : float
        Hub mass (kg), > 0.
    hub_inertia : array_like, shape (3, 3) or (3,)
        Hub inertia about the hub's centre of mass, hub frame (kg m^2).
    hub_com : array_like, shape (3,)
        Hub centre of mass in the hub frame (m).
    panels : tuple of Panel
    """

    hub_mass: float
    hub_inertia: np.ndarray
    hub_com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    panels: tuple = ()

    def __post_init__(self):
        m = float(self.hub_mass)
        if not np.isfinite(m) or m <= 0.0:
            raise ValueError(f"HingedSystem.hub_mass = {self.hub_mass!r}: expected a mass > 0 (kg)")
        object.__setattr__(self, "hub_mass", m)
        object.__setattr__(self, "hub_inertia", _inertia("HingedSystem.hub_inertia", self.hub_inertia))
        object.__setattr__(self, "hub_com", _vec3("HingedSystem.hub_com", self.hub_com))
        panels = tuple(self.panels)
        if not all(isinstance(p, Panel) for p in panels):
            raise ValueError(f"HingedSystem.panels = {self.panels!r}: expected a sequence of Panel")
        object.__setattr__(self, "panels", panels)

    @cached_property
    def n_theta(self) -> int:
        """Total number of hinge angles."""
        return sum(p.n_axes for p in self.panels)

    @cached_property
    def total_mass(self) -> float:
        """System mass (kg)."""
        return self.hub_mass + sum(p.mass for p in self.panels)

    @cached_property
    def k(self) -> np.ndarray:
        """Hinge stiffnesses, shape (n_theta,), N m/rad, in the order of the angles."""
        return np.concatenate([p.k for p in self.panels]) if self.panels else np.zeros(0)

    @cached_property
    def c(self) -> np.ndarray:
        """Hinge viscous coefficients, shape (n_theta,), N m s/rad."""
        return np.concatenate([p.c for p in self.panels]) if self.panels else np.zeros(0)

    @cached_property
    def slices(self):
        """Slice of each panel's angles in the angle vector θ (a tuple)."""
        out, i = [], 0
        for p in self.panels:
            out.append(slice(i, i + p.n_axes))
            i += p.n_axes
        return tuple(out)


# --- rotation maths (own; complex-safe: analytic functions and plain transposes only) ---------


def _skew(v):
    """[v×], shape (3, 3); dtype follows v (complex for the complex step)."""
    z = np.zeros((), dtype=v.dtype)
    return np.array([[z, -v[2], v[1]], [v[2], z, -v[0]], [-v[1], v[0], z]])


def rotation(axis, angle):
    """Rodrigues rotation R(a, θ) = I cos θ + sin θ [a×] + (1 − cos θ) a aᵀ, shape (3, 3).

    ``axis`` a unit 3-vector; ``angle`` in rad (real or complex).
    """
    a = np.asarray(axis)
    c, s = np.cos(angle), np.sin(angle)
    return c * np.eye(3) + s * _skew(a.astype(np.result_type(a, angle))) + (1.0 - c) * np.outer(a, a)


def dcm_BN(q):
    """Direction cosine matrix mapping N components into B for the scalar-first q_BN, shape (3, 3).

    Euler parameters (Schaub & Junkins 2018): C = (q0² − ε·ε) I + 2 ε εᵀ − 2 q0 [ε×].
    """
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q)
    e = q[1:]
    return (q[0] ** 2 - e @ e) * np.eye(3) + 2.0 * np.outer(e, e) - 2.0 * q[0] * _skew(e)


def _cross(a, b):
    """a × b for 3-vectors (np.cross costs ~10x more on such small arrays)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _quat_rate(q, w):
    """q̇ = ½ q ⊗ (0, ω_B) for q_BN (Schaub & Junkins 2018 eq. 3.104)."""
    return 0.5 * np.array([-q[1:] @ w, *(q[0] * w + _cross(q[1:], w))])


def panel_rotation(panel: Panel, theta):
    """Rotation of the panel relative to the hub, R(a_1, θ_1) [R(a_2, θ_2)], shape (3, 3).

    ``theta`` the panel's own angles, shape (n_axes,), rad.
    """
    theta = np.asarray(theta).reshape(-1)
    R = rotation(panel.axes[0], theta[0])
    if panel.n_axes == 2:
        R = R @ rotation(panel.axes[1], theta[1])
    return R


def _skew_b(v):
    """[v×] for a stack of vectors v (b, 3) -> (b, 3, 3); dtype follows v."""
    K = np.zeros(v.shape[:-1] + (3, 3), dtype=v.dtype)
    K[..., 0, 1], K[..., 0, 2], K[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    K[..., 1, 0], K[..., 2, 0], K[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return K


def _rotation_b(axis, angles):
    """R(a, θ) for a stack of angles (b,) -> (b, 3, 3) (Rodrigues, as :func:`rotation`)."""
    c, s = np.cos(angles)[:, None, None], np.sin(angles)[:, None, None]
    return c * np.eye(3) + s * _skew(axis) + (1.0 - c) * np.outer(axis, axis)


def _panel_kinematics(panel: Panel, theta):
    """(R, S, p) for a stack of panel angles theta (b, n_axes): rotation (b, 3, 3), relative-rate
    matrix S (b, 3, n_axes) with ω_rel = S θ̇, centre of mass p (b, 3)."""
    R1 = _rotation_b(panel.axes[0], theta[:, 0])
    a1 = np.broadcast_to(panel.axes[0], (theta.shape[0], 3))
    if panel.n_axes == 2:
        R = R1 @ _rotation_b(panel.axes[1], theta[:, 1])
        S = np.stack([a1, R1 @ panel.axes[1]], axis=-1)
    else:
        R, S = R1, a1[:, :, None].astype(R1.dtype)
    p = panel.hinge_point + R @ (panel.com - panel.hinge_point)
    return R, S, p


def _bodies(system: HingedSystem, theta):
    """Per body (hub first), for a stack of angle vectors theta (b, n): mass, A (b, 3, 3+n) with
    v = A u, Bm (b, 3, 3+n) with ω_i = Bm u, inertia in the hub frame I_B (b, 3, 3), ρ (b, 3)."""
    b, n = theta.shape
    dt = np.result_type(theta, float)
    kin = []
    r_c = np.broadcast_to(system.hub_mass * system.hub_com, (b, 3)).astype(dt)
    G_c = np.zeros((b, 3, n), dtype=dt)
    for p, sl in zip(system.panels, system.slices):
        R, S, pos = _panel_kinematics(p, theta[:, sl])
        g = np.zeros((b, 3, n), dtype=dt)
        g[:, :, sl] = -_skew_b(pos - p.hinge_point) @ S  # ṗ = ω_rel × (p − h) = −[(p − h)×] S θ̇
        kin.append((R, S, pos, g, sl))
        r_c = r_c + p.mass * pos
        G_c = G_c + p.mass * g
    r_c, G_c = r_c / system.total_mass, G_c / system.total_mass  # system CoM and ṙ_c = G_c θ̇
    eye_b = np.broadcast_to(np.eye(3), (b, 3, 3))
    rho = system.hub_com - r_c
    A = np.concatenate([-_skew_b(rho), -G_c], axis=-1)
    Bm = np.concatenate([eye_b, np.zeros((b, 3, n))], axis=-1).astype(dt)
    out = [(system.hub_mass, A, Bm, np.broadcast_to(system.hub_inertia, (b, 3, 3)), rho)]
    for p, (R, S, pos, g, sl) in zip(system.panels, kin):
        rho = pos - r_c
        A = np.concatenate([-_skew_b(rho), g - G_c], axis=-1)
        Bm = np.concatenate([eye_b, np.zeros((b, 3, n))], axis=-1).astype(dt)
        Bm[:, :, 3 + sl.start:3 + sl.stop] = S
        out.append((p.mass, A, Bm, R @ p.inertia @ R.transpose(0, 2, 1), rho))
    return out


def _mass_matrix_b(system: HingedSystem, theta):
    """M for a stack of angle vectors theta (b, n) -> (b, 3+n, 3+n); plain transposes only."""
    M = 0.0
    for m, A, Bm, I, _ in _bodies(system, theta):
        M = M + m * A.transpose(0, 2, 1) @ A + Bm.transpose(0, 2, 1) @ I @ Bm
    return M


def _theta_row(system, theta):
    th = np.asarray(theta, dtype=float).reshape(-1)
    if th.shape != (system.n_theta,):
        raise ValueError(f"theta = {theta!r}: expected {system.n_theta} hinge angles (rad)")
    return th[None, :]


def _speeds(omega_B, theta_dot):
    return np.concatenate([np.asarray(omega_B, float).reshape(3), np.asarray(theta_dot, float).reshape(-1)])


def mass_matrix(system: HingedSystem, theta):
    """Mass matrix M(θ) of T = ½ uᵀ M u, u = (ω_BN_B, θ̇), shape (3+n, 3+n), SI units.

    The ω–ω block is the composite inertia about the system centre of mass (kg m^2).
    """
    return _mass_matrix_b(system, _theta_row(system, theta))[0]


def system_com(system: HingedSystem, theta):
    """System centre of mass in the hub frame, shape (3,), m."""
    th = _theta_row(system, theta)
    r = system.hub_mass * system.hub_com
    for p, sl in zip(system.panels, system.slices):
        r = r + p.mass * _panel_kinematics(p, th[:, sl])[2][0]
    return r / system.total_mass


def composite_inertia(system: HingedSystem, theta):
    """Inertia of the system frozen at θ, about its centre of mass, hub frame, shape (3, 3), kg m^2.

    Built by the parallel-axis theorem (independently of the mass matrix).
    """
    th = _theta_row(system, theta)
    rc = system_com(system, theta)

    def shifted(m, J, r):
        d = r - rc
        return J + m * ((d @ d) * np.eye(3) - np.outer(d, d))

    I = shifted(system.hub_mass, system.hub_inertia, system.hub_com)
    for p, sl in zip(system.panels, system.slices):
        R, _, pos = _panel_kinematics(p, th[:, sl])
        I = I + shifted(p.mass, R[0] @ p.inertia @ R[0].T, pos[0])
    return I


def kinetic_energy(system: HingedSystem, theta, omega_B, theta_dot):
    """Total kinetic energy about the system centre of mass (J): Σ ½ m |v|² + ½ ω_iᵀ I_i ω_i."""
    u = _speeds(omega_B, theta_dot)
    T = 0.0
    for m, A, Bm, I, _ in _bodies(system, _theta_row(system, theta)):
        v, w = A[0] @ u, Bm[0] @ u
        T += 0.5 * m * (v @ v) + 0.5 * w @ I[0] @ w
    return float(T)


def spring_energy(system: HingedSystem, theta):
    """Hinge spring energy ½ Σ k θ² (J)."""
    theta = np.asarray(theta, float)
    return 0.5 * float(system.k @ theta**2)


def angular_momentum_B(system: HingedSystem, theta, omega_B, theta_dot):
    """Angular momentum about the system centre of mass, hub components (N m s), shape (3,).

    H_B = Σ m_i ρ_i × v_i + I_i ω_i, summed body by body.
    """
    u = _speeds(omega_B, theta_dot)
    H = np.zeros(3)
    for m, A, Bm, I, rho in _bodies(system, _theta_row(system, theta)):
        H += m * _cross(rho[0], A[0] @ u) + I[0] @ (Bm[0] @ u)
    return H


@dataclass(frozen=True)
class BodyState:
    """One body's state, hub-frame components (what a compared model sets as its initial state).

    Attributes
    ----------
    r : ndarray, shape (3,)
        Centre of mass relative to the system centre of mass (m).
    v : ndarray, shape (3,)
        Inertial velocity of the centre of mass (m/s); Σ m v = 0.
    omega : ndarray, shape (3,)
        Inertial angular velocity of the body (rad/s).
    R : ndarray, shape (3, 3)
        Rotation of the body relative to the hub (identity for the hub).
    """

    r: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    R: np.ndarray


def body_states(system: HingedSystem, theta, omega_B, theta_dot):
    """Positions, velocities and angular velocities of the hub and each panel (hub first).

    With the hub attitude dcm_BN these give each body's inertial state (x_N = dcm_BNᵀ r, ...),
    the initial conditions under which a compared model starts as the reference does.
    """
    u = _speeds(omega_B, theta_dot)
    out = []
    R_all = [np.eye(3)] + [panel_rotation(p, np.asarray(theta, float).reshape(-1)[sl])
                           for p, sl in zip(system.panels, system.slices)]
    for (m, A, Bm, I, rho), R in zip(_bodies(system, _theta_row(system, theta)), R_all):
        out.append(BodyState(r=rho[0].copy(), v=A[0] @ u, omega=Bm[0] @ u, R=R))
    return out


def _mass_matrix_and_derivatives(system: HingedSystem, theta):
    """M(θ) (3+n, 3+n) and ∂M/∂θ_k stacked (n, 3+n, 3+n), by complex step, in one batched pass.

    Row k of the batch is M(θ + i h e_k): its imaginary part / h is ∂M/∂θ_k, its real part is
    M(θ) (cos(θ + ih) = cos θ cosh h − i sin θ sinh h and cosh h = 1 in floating point).
    """
    n = system.n_theta
    if n == 0:
        return _mass_matrix_b(system, theta[None, :])[0], np.zeros((0, 3, 3))
    Mc = _mass_matrix_b(system, theta[None, :] + 1j * _H_CS * np.eye(n))
    return Mc[0].real, Mc.imag / _H_CS


def rhs(t, y, system: HingedSystem):
    """Right-hand side of y = (q_BN (4), ω_BN_B (3), θ (n), θ̇ (n), E_visc (1)); SI units."""
    n = system.n_theta
    q, w = y[0:4], y[4:7]
    th, thd = y[7:7 + n], y[7 + n:7 + 2 * n]
    M, dM = _mass_matrix_and_derivatives(system, th)
    u = y[4:7 + 2 * n][np.r_[0:3, 3 + n:3 + 2 * n]] if n else w
    p = M @ u
    dMu = dM @ u  # (n, 3+n): row k is (∂M/∂θ_k) u
    k, c = system.k, system.c
    f = np.concatenate([_cross(p[:3], w), dMu @ u / 2.0 - k * th - c * thd]) - thd @ dMu  # − Ṁ u
    udot = np.linalg.solve(M, f)
    return np.concatenate([_quat_rate(q, w), udot[:3], thd, udot[3:], [c @ thd**2]])


# --- the same right-hand side compiled (numba): M assembled by blocks, not body by body; checked against `rhs`


@numba.njit(cache=True)
def _nb_rot(a, th):
    """R(a, θ) (Rodrigues) for a real axis and a complex angle."""
    c, s = np.cos(th), np.sin(th)
    R = np.empty((3, 3), np.complex128)
    for i in range(3):
        for j in range(3):
            R[i, j] = (1.0 - c) * a[i] * a[j]
        R[i, i] += c
    R[0, 1] -= s * a[2]
    R[0, 2] += s * a[1]
    R[1, 0] += s * a[2]
    R[1, 2] -= s * a[0]
    R[2, 0] -= s * a[1]
    R[2, 1] += s * a[0]
    return R


@numba.njit(cache=True)
def _nb_mm(A, B):
    """A B for complex 3x3 matrices (loops: cheaper to compile than a complex matmul)."""
    C = np.zeros((3, 3), np.complex128)
    for i in range(3):
        for j in range(3):
            for k in range(3):
                C[i, j] += A[i, k] * B[k, j]
    return C


@numba.njit(cache=True)
def _nb_mv(A, v):
    """A v for a complex 3x3 matrix and a 3-vector."""
    out = np.zeros(3, np.complex128)
    for i in range(3):
        for k in range(3):
            out[i] += A[i, k] * v[k]
    return out


@numba.njit(cache=True)
def _nb_cross(a, b):
    out = np.empty(3, np.complex128)
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


@numba.njit(cache=True)
def _nb_mass_matrix(th, m_h, J_h, c_h, m_p, J_p, com, hinge, naxes, axes, off):
    """M(θ) for complex θ, assembled by blocks (the sums over bodies done by hand).

    Σ m_i ρ_i = 0 removes the hub's and the CoM shift's share of the ω–θ block, and
    Σ m_i D_iᵀ D_i = Σ_j m_j g_jᵀ g_j − M_tot G_cᵀ G_c (D_i the θ̇ columns of A_i, g_j the
    panel's own ṗ_j = g_j θ̇_j, ṙ_c = G_c θ̇).
    """
    P = m_p.shape[0]
    n = th.shape[0]
    M_tot = m_h + m_p.sum()
    M = np.zeros((3 + n, 3 + n), np.complex128)
    pos = np.zeros((P, 3), np.complex128)
    Rs = np.zeros((P, 3, 3), np.complex128)
    S = np.zeros((P, 3, 2), np.complex128)
    g = np.zeros((P, 3, 2), np.complex128)
    r_c = m_h * c_h + 0j
    G_c = np.zeros((3, n), np.complex128)
    for j in range(P):
        R1 = _nb_rot(axes[j, 0], th[off[j]])
        for i in range(3):
            S[j, i, 0] = axes[j, 0, i]
        if naxes[j] == 2:
            R = _nb_mm(R1, _nb_rot(axes[j, 1], th[off[j] + 1]))
            S[j, :, 1] = _nb_mv(R1, axes[j, 1])
        else:
            R = R1
        Rs[j] = R
        d = _nb_mv(R, com[j] - hinge[j])
        pos[j] = hinge[j] + d
        for a in range(naxes[j]):
            g[j, :, a] = _nb_cross(S[j, :, a].copy(), d)
            G_c[:, off[j] + a] += m_p[j] * g[j, :, a]
        r_c += m_p[j] * pos[j]
    r_c /= M_tot
    G_c /= M_tot
    I_ww = J_h + 0j
    rho = c_h - r_c
    rr = rho[0] * rho[0] + rho[1] * rho[1] + rho[2] * rho[2]  # no conjugate: complex step
    for i in range(3):
        for k in range(3):
            I_ww[i, k] -= m_h * rho[i] * rho[k]
        I_ww[i, i] += m_h * rr
    for j in range(P):
        rho = pos[j] - r_c
        rr = rho[0] * rho[0] + rho[1] * rho[1] + rho[2] * rho[2]
        I_j = _nb_mm(_nb_mm(Rs[j], J_p[j] + 0j), Rs[j].T.copy())
        for i in range(3):
            for k in range(3):
                I_ww[i, k] += I_j[i, k] - m_p[j] * rho[i] * rho[k]
            I_ww[i, i] += m_p[j] * rr
        for a in range(naxes[j]):
            col = 3 + off[j] + a
            M[:3, col] = m_p[j] * _nb_cross(rho, g[j, :, a].copy()) + _nb_mv(I_j, S[j, :, a].copy())
            for b in range(naxes[j]):
                v = m_p[j] * (g[j, 0, a] * g[j, 0, b] + g[j, 1, a] * g[j, 1, b] + g[j, 2, a] * g[j, 2, b])
                IS = _nb_mv(I_j, S[j, :, b].copy())
                v += S[j, 0, a] * IS[0] + S[j, 1, a] * IS[1] + S[j, 2, a] * IS[2]
                M[col, 3 + off[j] + b] = v
    M[:3, :3] = I_ww
    for a in range(n):
        for b in range(n):
            M[3 + a, 3 + b] -= M_tot * (G_c[0, a] * G_c[0, b] + G_c[1, a] * G_c[1, b] + G_c[2, a] * G_c[2, b])
        for i in range(3):
            M[3 + a, i] = M[i, 3 + a]
    return M


@numba.njit(cache=True)
def _nb_rhs(y, k, c, m_h, J_h, c_h, m_p, J_p, com, hinge, naxes, axes, off):
    """Compiled twin of :func:`rhs` (same state layout, same equations)."""
    n = k.shape[0]
    q, w = y[0:4], y[4:7]
    th, thd = y[7:7 + n], y[7 + n:7 + 2 * n]
    u = np.empty(3 + n)
    u[:3] = w
    u[3:] = thd
    M = np.empty((3 + n, 3 + n))
    dM = np.empty((n, 3 + n, 3 + n))
    if n == 0:
        M[:, :] = _nb_mass_matrix(th.astype(np.complex128), m_h, J_h, c_h, m_p, J_p, com, hinge, naxes, axes, off).real
    for i in range(n):
        tc = th.astype(np.complex128)
        tc[i] += 1j * _H_CS
        Mc = _nb_mass_matrix(tc, m_h, J_h, c_h, m_p, J_p, com, hinge, naxes, axes, off)
        dM[i] = Mc.imag / _H_CS
        if i == 0:
            M[:, :] = Mc.real
    p = M @ u
    f = np.zeros(3 + n)
    f[0] = p[1] * w[2] - p[2] * w[1]
    f[1] = p[2] * w[0] - p[0] * w[2]
    f[2] = p[0] * w[1] - p[1] * w[0]
    for i in range(n):
        dMu = dM[i] @ u
        f -= thd[i] * dMu  # − Ṁ u
        f[3 + i] += 0.5 * (u @ dMu) - k[i] * th[i] - c[i] * thd[i]
    udot = np.linalg.solve(M, f)
    out = np.empty(y.shape[0])
    out[0] = 0.5 * (-q[1] * w[0] - q[2] * w[1] - q[3] * w[2])
    out[1] = 0.5 * (q[0] * w[0] + q[2] * w[2] - q[3] * w[1])
    out[2] = 0.5 * (q[0] * w[1] + q[3] * w[0] - q[1] * w[2])
    out[3] = 0.5 * (q[0] * w[2] + q[1] * w[1] - q[2] * w[0])
    out[4:7] = udot[:3]
    out[7:7 + n] = thd
    out[7 + n:7 + 2 * n] = udot[3:]
    out[-1] = (c * thd * thd).sum()
    return out


def _nb_args(system: HingedSystem):
    """The system as the plain arrays the compiled right-hand side takes."""
    P = len(system.panels)
    axes = np.zeros((P, 2, 3))
    for j, p in enumerate(system.panels):
        axes[j, :p.n_axes] = p.axes
    return (system.k, system.c, system.hub_mass, system.hub_inertia, system.hub_com,
            np.array([p.mass for p in system.panels], float).reshape(P),
            np.array([p.inertia for p in system.panels], float).reshape(P, 3, 3),
            np.array([p.com for p in system.panels], float).reshape(P, 3),
            np.array([p.hinge_point for p in system.panels], float).reshape(P, 3),
            np.array([p.n_axes for p in system.panels], np.int64).reshape(P), axes,
            np.array([sl.start for sl in system.slices], np.int64).reshape(P))


def rhs_compiled(t, y, system: HingedSystem):
    """:func:`rhs` compiled with numba (same state, same equations; ~30× faster per call)."""
    return _nb_rhs(np.asarray(y, float), *_nb_args(system))


@dataclass(frozen=True)
class ReferenceRun:
    """Outputs of :func:`simulate` at the requested times (SI units).

    Attributes
    ----------
    t : ndarray, shape (m,)
        Times (s).
    q_BN : ndarray, shape (m, 4)
        Hub attitude, scalar-first, unit norm (dcm_BN maps N components into B).
    omega_BN_B : ndarray, shape (m, 3)
        Hub angular velocity, hub frame (rad/s).
    theta, theta_dot : ndarray, shape (m, n)
        Hinge angles (rad) and rates (rad/s), panels in order, Cardan axes in order.
    T, V, E, E_visc : ndarray, shape (m,)
        Kinetic, spring and total energy, cumulated viscous dissipation ∫ Σ c θ̇² dt (J).
    H_N : ndarray, shape (m, 3)
        Angular momentum about the system centre of mass, inertial frame (N m s).
    I_dyn : ndarray, shape (m,)
        Dynamic inertia |H|² / 2T (kg m^2); nan where T = 0.
    status : str
        "ok" or "failed"; ``message`` says why.
    nfev, n_steps : int
        Right-hand-side evaluations and accepted steps of the integrator.
    rtol, atol : float
        Tolerances used.
    dense : scipy.integrate.OdeSolution
        Dense output of the raw state y = (q_BN, ω_BN_B, θ, θ̇, E_visc) over the whole run (for
        event times between the output times, e.g. the times to 50 % / 90 % of a relaxation).
    """

    t: np.ndarray
    q_BN: np.ndarray
    omega_BN_B: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    T: np.ndarray
    V: np.ndarray
    E: np.ndarray
    E_visc: np.ndarray
    H_N: np.ndarray
    I_dyn: np.ndarray
    status: str
    message: str
    nfev: int
    n_steps: int
    rtol: float
    atol: float
    dense: object = None

    @property
    def ok(self) -> bool:
        """True when the integration succeeded."""
        return self.status == "ok"

    @property
    def H_B(self) -> np.ndarray:
        """Angular momentum in hub components, shape (m, 3) (N m s)."""
        return np.einsum("tij,tj->ti", np.array([dcm_BN(q) for q in self.q_BN]), self.H_N)

    def momentum_drift(self) -> float:
        """max_t |H_N(t) − H_N(0)| / |H_N(0)|."""
        return float(np.max(np.linalg.norm(self.H_N - self.H_N[0], axis=1)) / np.linalg.norm(self.H_N[0]))

    def ledger_error(self) -> float:
        """max_t |E(0) − E(t) − E_visc(t)| / E(0)."""
        return float(np.max(np.abs(self.E[0] - self.E - self.E_visc)) / self.E[0])


def simulate(system: HingedSystem, t_eval, omega0_B, theta0=None, theta_dot0=None,
             q0_BN=(1.0, 0.0, 0.0, 0.0), *, rtol=1e-11, atol=1e-13, max_step=np.inf,
             compiled=True) -> ReferenceRun:
    """Integrate the free-floating hub + hinged panels with scipy DOP853.

    Parameters
    ----------
    system : HingedSystem
    t_eval : array_like, shape (m,)
        Increasing output times (s); the integration runs from ``t_eval[0]`` to ``t_eval[-1]``.
    omega0_B : array_like, shape (3,)
        Initial hub angular velocity ω_BN_B (rad/s).
    theta0, theta_dot0 : array_like, shape (n,), optional
        Initial hinge angles (rad) and rates (rad/s); zero by default. The system centre of mass
        is at rest (total linear momentum zero).
    q0_BN : array_like, shape (4,)
        Initial hub attitude, scalar-first (normalised here).
    rtol, atol : float
        DOP853 tolerances; atol applies to every state (quaternion, rad/s, rad, J).
    max_step : float
        Largest step (s).
    compiled : bool
        Integrate with the numba twin of the right-hand side (:func:`rhs_compiled`, checked
        against :func:`rhs` by the self-tests; compiled once, then cached next to this file)
        or with the numpy :func:`rhs` itself.

    Returns
    -------
    ReferenceRun
    """
    n = system.n_theta
    t_eval = np.asarray(t_eval, dtype=float)
    if t_eval.ndim != 1 or t_eval.size < 2 or np.any(np.diff(t_eval) <= 0.0) or not np.all(np.isfinite(t_eval)):
        raise ValueError(f"t_eval = {t_eval!r}: expected >= 2 finite, strictly increasing times (s)")
    w0 = _vec3("omega0_B", omega0_B)
    th0 = np.zeros(n) if theta0 is None else np.asarray(theta0, float).reshape(-1)
    thd0 = np.zeros(n) if theta_dot0 is None else np.asarray(theta_dot0, float).reshape(-1)
    for name, v in (("theta0", th0), ("theta_dot0", thd0)):
        if v.shape != (n,) or not np.all(np.isfinite(v)):
            raise ValueError(f"{name} = {v!r}: expected {n} finite values (one per hinge axis)")
    q0 = np.asarray(q0_BN, float)
    if q0.shape != (4,) or not np.all(np.isfinite(q0)) or np.linalg.norm(q0) == 0.0:
        raise ValueError(f"q0_BN = {q0_BN!r}: expected a non-zero scalar-first quaternion")
    y0 = np.concatenate([q0 / np.linalg.norm(q0), w0, th0, thd0, [0.0]])
    if compiled:
        nb_args = _nb_args(system)

        def fun(t, y):
            return _nb_rhs(y, *nb_args)
    else:
        def fun(t, y):
            return rhs(t, y, system)
    sol = solve_ivp(fun, (t_eval[0], t_eval[-1]), y0, method="DOP853", t_eval=t_eval,
                    rtol=rtol, atol=atol, max_step=max_step, dense_output=True)
    Y = sol.y.T
    m = Y.shape[0]
    q = Y[:, 0:4] / np.linalg.norm(Y[:, 0:4], axis=1, keepdims=True)
    w, th, thd, Ev = Y[:, 4:7], Y[:, 7:7 + n], Y[:, 7 + n:7 + 2 * n], Y[:, -1]
    T = np.array([kinetic_energy(system, th[i], w[i], thd[i]) for i in range(m)])
    V = np.array([spring_energy(system, th[i]) for i in range(m)])
    H_B = np.array([angular_momentum_B(system, th[i], w[i], thd[i]) for i in range(m)])
    H_N = np.einsum("tji,tj->ti", np.array([dcm_BN(qi) for qi in q]), H_B)  # H_N = dcm_BNᵀ H_B
    ok = bool(sol.success) and m == t_eval.size
    n_steps = len(sol.sol.ts) - 1 if sol.sol is not None else 0
    with np.errstate(invalid="ignore", divide="ignore"):  # at rest T = 0: I_dyn is nan there
        I_dyn = np.where(T > 0.0, np.einsum("ti,ti->t", H_B, H_B) / (2.0 * T), np.nan)
    return ReferenceRun(t=sol.t, q_BN=q, omega_BN_B=w, theta=th, theta_dot=thd, T=T, V=V, E=T + V,
                        E_visc=Ev, H_N=H_N, I_dyn=I_dyn,
                        status="ok" if ok else "failed", message=str(sol.message), nfev=int(sol.nfev),
                        n_steps=n_steps, rtol=float(rtol), atol=float(atol), dense=sol.sol)


# --- mass properties and the issue's case ------------------------------------------------------


def box_inertia(mass, a, b, c):
    """Principal inertias of a homogeneous box with edges a, b, c (m) along x, y, z, shape (3,), kg m^2."""
    return mass / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])


def issue_case(k=0.5, c=0.05, axes=("y",), hub_mass=500.0, hub_size=(1.0, 1.2, 0.8),
               panel_mass=50.0, panel_size=(2.0, 1.0, 0.02)) -> HingedSystem:
    """The issue-11 case: a 500-kg box hub with one 50-kg 2 m × 1 m rigid plate on a soft hinge.

    Hub: homogeneous box ``hub_size`` (m, along x, y, z), centre of mass at the hub-frame origin.
    Panel: homogeneous plate ``panel_size`` (length along x, width along y, thickness along z)
    rooted at the hub's +x face: hinge point (hub_size[0]/2, 0, 0), panel centre of mass at
    (hub_size[0]/2 + panel_size[0]/2, 0, 0) = (1.5, 0, 0) m by default. Hinge axes default to
    "y" (the root edge: the panel flaps out of its plane); ("y", "z") adds an in-plane axis
    (Cardan sequence). With spin about z (the panel normal) the flap is centrifugally stiffened.

    Parameters
    ----------
    k, c : float or sequence
        Hinge stiffness (N m/rad) and viscous coefficient (N m s/rad), per axis.
    """
    x_h = hub_size[0] / 2.0
    panel = Panel(mass=panel_mass, inertia=box_inertia(panel_mass, *panel_size),
                  com=(x_h + panel_size[0] / 2.0, 0.0, 0.0), hinge_point=(x_h, 0.0, 0.0),
                  axes=axes, k=k, c=c)
    return HingedSystem(hub_mass=hub_mass, hub_inertia=box_inertia(hub_mass, *hub_size),
                        hub_com=np.zeros(3), panels=(panel,))


def hinge_frequencies(system: HingedSystem, theta=None):
    """Linearised hinge frequencies of the non-spinning, free-floating system (rad/s), ascending.

    At rest (ω = 0, H = 0) the hub's rotation follows the hinges, ω = −M_ωω⁻¹ M_ωθ θ̇, so the
    hinge motion has the reduced mass matrix M_θθ − M_θω M_ωω⁻¹ M_ωθ (a Schur complement of M at
    θ, zero by default) against the stiffness diag(k): ω² are the generalised eigenvalues. This is
    the scale of "spin faster or slower than the hinge frequency" (spin changes it: see the
    self-tests for the centrifugal stiffening).
    """
    from scipy.linalg import eigh

    th = np.zeros(system.n_theta) if theta is None else np.asarray(theta, float)
    M = mass_matrix(system, th)
    M_red = M[3:, 3:] - M[3:, :3] @ np.linalg.solve(M[:3, :3], M[:3, 3:])
    return np.sqrt(np.clip(eigh(np.diag(system.k), M_red, eigvals_only=True), 0.0, None))


def rigid_minimum_energy(system: HingedSystem, H, theta=None):
    """|H|² / (2 I_max) of the system frozen at θ (zero by default), J.

    The energy floor of a relaxation at angular momentum |H| = ``H`` (N m s) when the relaxed
    state is a major-axis spin with the hinges at θ (at θ = 0 when the spin exerts no hinge
    moment there, e.g. the issue case's flap and in-plane hinges with the panel on a principal
    plane through the system centre of mass).
    """
    th = np.zeros(system.n_theta) if theta is None else theta
    H = float(np.linalg.norm(H))
    return H * H / (2.0 * np.linalg.eigvalsh(composite_inertia(system, th))[-1])


def relaxation_time(run: ReferenceRun, fraction, E_end):
    """First time (s) at which the run has dissipated ``fraction`` of E(0) − ``E_end`` (J).

    Found on the dense output of the cumulated dissipation E_visc (monotone, and equal to
    E(0) − E(t) to the integration tolerance) by Brent's method to 1e-9 s. Returns nan when the
    run ends before that.
    """
    from scipy.optimize import brentq

    if not 0.0 < fraction < 1.0:
        raise ValueError(f"fraction = {fraction!r}: expected a number in (0, 1)")
    target = fraction * (run.E[0] - float(E_end))
    if not target > 0.0:
        raise ValueError(f"E_end = {E_end!r}: expected an energy below E(0) = {run.E[0]!r} J")
    i = int(np.searchsorted(run.E_visc, target))
    if i >= run.t.size:
        return float("nan")
    if i == 0:
        return float(run.t[0])
    return float(brentq(lambda t: run.dense(t)[-1] - target, run.t[i - 1], run.t[i], xtol=1e-9))


@dataclass(frozen=True)
class Case:
    """A named comparison case: system, initial state and horizon (SI units).

    Attributes
    ----------
    name : str
    system : HingedSystem
    omega0_B : ndarray, shape (3,)
        Initial hub angular velocity (rad/s); the hinge rates start at zero.
    theta0 : ndarray, shape (n,)
        Initial hinge angles (rad).
    t_end : float
        Horizon (s): long enough for 90 % of the relaxation to E_end = rigid_minimum_energy.
    note : str
        The regime, in words.
    """

    name: str
    system: HingedSystem
    omega0_B: np.ndarray
    theta0: np.ndarray
    t_end: float
    note: str


def comparison_cases() -> dict:
    """The issue-11 comparison regimes on the Cardan issue case (k = 0.5 N m/rad, c = 0.05 N m s/rad).

    Both start tumbling about (0.3, 0.5, 0.8)/|·| (no principal axis) from q_BN = (1, 0, 0, 0).
    The free–free hinge frequencies at rest are 0.127 and 0.145 rad/s.

    - ``"fast_spin"``: 0.3 rad/s (about 2× the hinge frequencies) from θ = 0. The hinges swing to
      23° and 29°. Measured (rtol 1e-9): t50 ≈ 1333 s and t90 ≈ 5981 s.
    - ``"slow_spin"``: 0.05 rad/s (about 0.4× the hinge frequencies) from θ = (0.5, 0.3) rad
      (29°, 17°). The hinge ring-down and the nutation both relax. Measured: t50 ≈ 396 s and
      t90 ≈ 1733 s.
    """
    s = issue_case(k=0.5, c=0.05, axes=("y", "z"))
    axis = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])
    return {
        "fast_spin": Case("fast_spin", s, 0.3 * axis, np.zeros(2), 8000.0,
                          "tumble at ~2x the hinge frequencies, hinge angles of tens of degrees"),
        "slow_spin": Case("slow_spin", s, 0.05 * axis, np.array([0.5, 0.3]), 4000.0,
                          "tumble at ~0.4x the hinge frequencies, hinges released at 29 and 17 degrees"),
    }

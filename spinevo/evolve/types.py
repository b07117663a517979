"""Small immutable objects of the spin-evolution solvers: settings, external torque, trajectory."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from spinevo.errors import check

__all__ = ["SolverSettings", "ExternalTorque", "Trajectory"]


@dataclass(frozen=True)
class SolverSettings:
    """How to integrate (not what): method, tolerances, output cadence.

    Parameters
    ----------
    method : {"full", "averaged", "hybrid"}
        ``"full"`` resolves every rotation (compiled DOP853); ``"averaged"`` steps the slow
        variables (T, H_N) with the dissipation averaged over the torque-free cycle;
        ``"hybrid"`` (with the solar torque) is averaged where the averaging holds and full where it
        does not (:mod:`spinevo.evolve.hybrid`).
    rtol, atol : float
        Relative tolerance; absolute tolerance *relative to each component's natural scale*
        (|omega0| for omega, 1 for q, T0 for E_diss).
    max_step : float
        Largest step in s (full) or in simulated time (averaged).
    save_every : float or None
        Output cadence in s (ignored when ``t_save`` is passed to :func:`evolve`); None saves
        only t = 0 and t_end.
    max_steps : int
        Step budget; exhausting it returns status ``"max_steps"`` with the states reached.
    fixed_step : float or None
        Full method only: take fixed steps of this size (s) with no error control (for
        convergence-order tests).
    project_invariants : bool
        Full method: after each accepted step restore the exactly known H_N(t) (no torque:
        H_N0; constant inertial torque: H_N0 + tau_N t): |H_B| by the smallest change of omega
        at fixed T, the direction by tilting q by the small rotation that re-aligns dcm_NB H_B with H_N (a manifold
        projection, Hairer, Lubich & Wanner 2006, Geometric Numerical Integration §IV.4). The
        largest correction is reported as ``stats["max_projection"]`` (it measures the
        integrator's own drift). Off: H_N is conserved only to the integration accuracy.
        Never applied with the solar torque (its H_N(t) is not known in closed form; the run
        reports the angular impulse instead, ``Trajectory.impulse_N``).
    panel_width : float
        Averaged method: width of a Gauss-Legendre panel in the elliptic argument u (the cycle
        spans 4K(k), which grows like ln(4/k') near the separatrix).
    n_nodes : int
        Averaged method: Gauss-Legendre nodes per panel.
    """

    method: str = "full"
    rtol: float = 1e-10
    atol: float = 1e-12
    max_step: float = np.inf
    save_every: float | None = None
    max_steps: int = 100_000_000
    fixed_step: float | None = None
    project_invariants: bool = True
    panel_width: float = 1.0
    n_nodes: int = 8

    def __post_init__(self):
        check(self.method in ("full", "averaged", "hybrid"), "method", self.method, '"full", "averaged" or "hybrid"')
        check(0 < self.rtol < 1, "rtol", self.rtol, "a relative tolerance in (0, 1)")
        check(self.atol > 0, "atol", self.atol, "a positive absolute tolerance")
        check(self.max_step > 0, "max_step", self.max_step, "a positive step in s")
        check(self.save_every is None or self.save_every > 0, "save_every", self.save_every, "None or a positive cadence in s")
        check(int(self.max_steps) >= 1, "max_steps", self.max_steps, "a positive integer")
        check(self.fixed_step is None or self.fixed_step > 0, "fixed_step", self.fixed_step, "None or a positive step in s")
        check(self.panel_width > 0, "panel_width", self.panel_width, "a positive width in the elliptic argument")
        check(2 <= int(self.n_nodes) <= 64, "n_nodes", self.n_nodes, "an integer number of Gauss nodes in [2, 64]")


@dataclass(frozen=True, eq=False)
class ExternalTorque:
    """External torque seam: a kind code plus parameters evaluated inside the compiled RHS.

    Kinds: 0 none; 1 constant inertial torque tau_N (params = tau_N, N m), i.e.
    tau_ext_B = dcm_BN(q) tau_N, for which dH_N/dt = tau_N exactly; 2 solar radiation torque of a
    :class:`spinevo.environment.solar.SolarTorqueModel` (facets, tabulated Sun, orbit, Earth's
    shadow), evaluated by :func:`spinevo.environment.solar.solar_torque_nb` from the flat array of
    ``model.kernel_params()`` in the full method, and averaged over the torque-free motion (a table,
    :mod:`spinevo.environment.averaged_table`) in the averaged one; time t is seconds from the Sun
    table's epoch.
    """

    kind: int = 0
    params: tuple = (0.0, 0.0, 0.0)
    model: object | None = None

    def __post_init__(self):
        check(self.kind in (0, 1, 2), "external_torque.kind", self.kind,
              "0 (none), 1 (constant inertial) or 2 (solar radiation)")
        if self.kind == 2:
            check(hasattr(self.model, "kernel_params"), "external_torque.model", type(self.model).__name__,
                  "a spinevo.environment.solar.SolarTorqueModel for kind 2")
            object.__setattr__(self, "_arrays", np.ascontiguousarray(self.model.kernel_params(), float))
            return
        p = np.asarray(self.params, float)
        check(p.shape == (3,) and bool(np.all(np.isfinite(p))), "external_torque.params", self.params, "three finite numbers")
        object.__setattr__(self, "_arrays", p)

    @classmethod
    def none(cls) -> "ExternalTorque":
        return cls(0, (0.0, 0.0, 0.0))

    @classmethod
    def constant_inertial(cls, tau_N) -> "ExternalTorque":
        """A torque fixed in the inertial frame, tau_N (3,) in N m."""
        tau_N = np.asarray(tau_N, float)
        check(tau_N.shape == (3,), "tau_N", tau_N, "shape (3,) in N m")
        return cls(1, tuple(float(x) for x in tau_N))

    @classmethod
    def solar(cls, model) -> "ExternalTorque":
        """The solar radiation torque of ``model`` (a SolarTorqueModel), in the full integrator's RHS.

        The facet torque has kinks where facets cross the terminator. Without self-shadowing the
        full integrator steps them exactly (``spinevo.evolve.full``: the facets that may cross within a
        step on their smooth branch in the stages, their lit part located, integrated along the step
        and carried through the step's variational equations), so the steps are the torque-free ones
        and the error is the tolerance's (measured on ``spinevo bench solar``'s 32-facet tumbler over
        2 days at rtol 1e-10: H_N change within 1.3e-7 of a 1-s-step reference, momentum budget 1.7e-9,
        the torque-free run's own unprojected H_N drift at that rtol).
        With self-shadowing (a table with kinks on every cell edge) the plain stages step them: the
        step control, driven by the torque-free part of omega, then under-resolves them when the
        torque is a small perturbation (secular rate ~1e-3 off at ~12 steps per rotation); set
        ``SolverSettings.max_step`` to ~1/60 of the rotation period there (then ~2e-5).
        """
        return cls(2, (0.0, 0.0, 0.0), model)

    @property
    def tau_N(self) -> np.ndarray:
        check(self.kind in (0, 1), "external_torque.kind", self.kind, "a constant torque (kind 0 or 1) for tau_N")
        return np.asarray(self.params, float)

    def as_arrays(self):
        return int(self.kind), self._arrays


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Saved states of a spin-evolution run.

    Attributes
    ----------
    t : ndarray (N,)
        Save times in s.
    omega_BN_B : ndarray (N, 3)
        Body rates in rad/s. For the averaged method: a representative state on the current
        torque-free orbit, at elliptic phase u = 0 (not the actual rotation phase).
    q_BN : ndarray (N, 4)
        Scalar-first attitude. Averaged method: the attitude that maps H_N onto the
        representative H_B with the smallest rotation (phase 0; not the actual attitude).
    P_d : ndarray (N,)
        Dissipated power in W (averaged method: the cycle average).
    E_diss : ndarray (N,)
        Dissipated energy since t[0] in J (integrated alongside the state).
    H_N : ndarray (N, 3)
        Inertial angular momentum in kg m^2/s.
    I_B : ndarray (3,)
        Principal inertias in kg m^2.
    status : str
        ``"ok"``, ``"max_steps"``, ``"error"`` or (averaged method with the solar torque)
        ``"outside_validity"``; ``message`` says more.
    stats : dict
        ``n_steps``, ``n_rejected`` (-1: not reported), ``n_rotations`` (full: ∫|omega| dt / 2 pi;
        averaged: revolutions about H, ∫(2T/|H|) dt / 2 pi), ``wall_s``, ``method``; full method
        also ``projected`` and ``max_projection``; averaged also ``n_rhs`` (cycle averages).
    impulse_N : ndarray (N, 3) or None
        Full method with a solar torque: the angular impulse int_0^t tau_ext_N dt [N m s],
        integrated as three extra states alongside the spin state, so that the momentum budget
        H_N(t) - H_N(0) - impulse_N(t) can be checked. None otherwise.
    """

    t: np.ndarray
    omega_BN_B: np.ndarray
    q_BN: np.ndarray
    P_d: np.ndarray
    E_diss: np.ndarray
    H_N: np.ndarray
    I_B: np.ndarray
    status: str = "ok"
    message: str = ""
    stats: dict = field(default_factory=dict)
    impulse_N: np.ndarray | None = None

    @property
    def kinetic_energy(self) -> np.ndarray:
        """T = 1/2 omega . I omega in J, shape (N,)."""
        return 0.5 * np.einsum("ni,i,ni->n", self.omega_BN_B, self.I_B, self.omega_BN_B)

    @property
    def dynamic_inertia(self) -> np.ndarray:
        """I_d = |H|^2 / (2T) in kg m^2, shape (N,)."""
        H_B = self.omega_BN_B * self.I_B
        return np.einsum("ni,ni->n", H_B, H_B) / (2.0 * self.kinetic_energy)

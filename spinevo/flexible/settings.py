"""Solver settings of a flexible run (frozen, validated)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from spinevo.errors import check

__all__ = ["FlexibleSettings", "SOLVERS", "HINGES"]

SOLVERS = ("GA", "RK44", "RK67")
"""GA: implicit generalized-alpha (production); RK44/RK67: explicit Lie-group Runge–Kutta
(reference runs; the step must resolve the highest retained mode)."""

HINGES = ("modal", "finite", "tree")
"""Hinge layouts: linearised Craig–Bampton hinge on a shared node, finite-rotation joints, or a
minimal-coordinate kinematic tree (rigid appendages, linear hinges)."""


@dataclass(frozen=True)
class FlexibleSettings:
    """How to integrate the free-floating flexible satellite.

    Parameters
    ----------
    solver : {"GA", "RK44", "RK67"}
    dt : float
        Fixed step [s].
    spectral_radius : float
        Generalized-alpha rho_inf. 1.0 = no numerical damping (never Exudyn's default
        0.9 in the modal layout, which damps the appendage modes and fakes dissipation). With
        ``hinge="finite"``, rho_inf < 1 switches from the trapezoidal rule to Chung–Hulbert
        generalized-alpha with index-3 constraints, which damps the modes the step does not resolve
        (omega dt >> 1) and leaves the slow response (omega dt << 1) all but untouched: on the
        GOES-like period the fast settings (:mod:`spinevo.flexible.finite`, "Speed"); the energy it
        removes shows in the ledger, which bounds it as any integration error. Used with
        ``newton_tolerance`` 1e-8 (the bench's): at the default 1e-10 one test run (hub + stiff plate, the
        vibration damped away) stopped with "SolveDynamic terminated" after 4.4 of 5 s.
    ledger_tolerance : float
        A run fails (status "ledger") when max_t |E(0) - E(t) - E_diss(t) - E_visc(t)|
        exceeds ``ledger_tolerance * E(0)`` (energy conservation; the only ledger bound of
        a model without dissipative joints, where E_diss = E_visc = 0 identically).
    dissipation_tolerance : float
        Models with a dissipative joint (Bouc–Wen or c > 0) must also close the ledger
        relative to what they dissipate: the run fails (status "ledger") when
        max_t |ledger(t)| > dissipation_tolerance * (E_diss + E_visc)(t_end)
        + ledger_floor * E(0). Default 5 %: the energy the mechanical state actually lost
        must confirm the joints' dissipation accounts to 5 %, so an E_diss (and a P_d)
        from a run that passes is not an artefact of integration error (which, e.g., in
        the GOES-like tumble at GA dt = 0.2 s is 21 % of E_diss over a period).
    ledger_floor : float
        Absolute floor of that bound, relative to E(0). Default 1e-10: the energy-integration
        noise of a run that dissipates nothing is ~1e-11 E(0) (GA rho_inf = 1, dt = 0.05 s,
        steady spin of the deformed seed model about its major axis: 1.1e-11; 2.7e-12 at
        0.025 s), so such a run passes with a 10x margin, while every dissipation this
        bound is meant to police is far above it (GOES-like tumble: 6.5e-8 E(0) per period).
    momentum_tolerance : float
        A run fails (status "momentum") when |H_N(t) - H_N(0)| > tol * |H_N(0)|. GA
        conserves H_N only to ~(omega dt)^2 per radian turned; RK44 to ~1e-11.
    joint_callback : {"symbolic", "python"}
        In-step Bouc–Wen force: exudyn.symbolic expression (fast path) or Python.
    newton_tolerance : float
        Relative Newton tolerance of GA.
    step_reduction : bool
        Let GA halve a step (down to dt/64) where Newton fails instead of failing the run
        (needed for very sharp yielding, u_y << hinge angle, at large dt).
    hinge : {"modal", "finite"}
        Hinge layout. "modal" (default, faster): appendages share the bus node and the hinge
        angles are linearised Craig–Bampton coordinates (:mod:`spinevo.flexible.model`); valid at
        small angles and spin well below the hinge frequency (the run is guarded, status
        "validity" outside). "finite": every appendage on its own node, joined by a revolute or
        Cardan joint, exact at any hinge angle (:mod:`spinevo.flexible.finite`). The joints are
        constraints: "finite" needs ``solver="GA"``, which it runs as the trapezoidal (Newmark
        beta = 1/4, gamma = 1/2) scheme with index-2 constraints, free of numerical damping, at
        ``spectral_radius`` 1.0 (default), as generalized-alpha with index-3 constraints below.
        "tree": hub and rigid appendages as one minimal-coordinate kinematic tree
        (:mod:`spinevo.flexible.tree`), exact at any hinge angle like "finite" but without constraints,
        so it runs with the explicit RK44/RK67 (required) at large steps (the fastest accurate layout
        where it applies); rigid appendages and linear spring–damper hinges only.
    settle : int
        Finite layout only: whole body-rate periods of a settling pre-run before the run
        (:func:`spinevo.flexible.run.settle_finite_start`; default 0, start as given). The pre-run
        integrates the same model from the given start with Newmark gamma 0.51 (damping the free
        vibrations a start from another model leaves, ~1e-10 rad from the quasi-static start) and the
        run starts from its end state, bus rates and attitude included (the same tumble, phase set by the
        flexible model). Needed for sharply yielding Bouc–Wen hinges (u_y below
        ``spinevo.flexible.run.FINITE_MIN_YIELD``), whose E_diss is first order in such a vibration: the
        GOES-like period's E_diss over round-off-level perturbed starts moves from +46..+103 % of the
        reference to +0.3..+1.3 % with ``settle=1``, at the cost of one body-rate period of pre-run.
    jacobian_epsilon : float or None
        Relative step of Exudyn's forward-difference Newton Jacobian (``numericalDifferentiation.relativeEpsilon``;
        None: Exudyn's 1e-7). A Bouc–Wen hinge whose per-step increment is far below the step Exudyn perturbs
        by (1e-7 x max(|q|, 0.01), ~1e-7 rad on node rotations, against ~1e-11 rad per step on the GOES-like
        hinge) gets Jacobian columns with whichever branch slope the perturbation lands on; 1e-12 keeps them
        on the state's own side (:mod:`spinevo.flexible.finite`, "Speed").
    modified_newton_iterations : int or None
        Newton iterations of a step on the kept Jacobian before it is rebuilt (Exudyn's
        ``maxModifiedNewtonIterations``). None: the layout's default (Exudyn's 8; 20 for the finite layout
        with a Bouc–Wen hinge, ``spinevo.flexible.run.FINITE_MODIFIED_NEWTON_ITERATIONS``). A small value pays
        where a fresh Jacobian is accurate for the step, as with ``jacobian_epsilon`` 1e-12 on the GOES-like
        period (5: 5.1 iterations and 299 Jacobians per 600 s against 7.0 and 65 with 20).
    bouc_wen_branch : {"exact", "fixed", "checked"}
        In-step Bouc–Wen law (:mod:`spinevo.flexible.joints`). "exact" (default): the exact n = 1
        increment from the committed state, whose loading/unloading branch follows the sign of the in-step
        increment (a kink at the committed angle). "fixed": the branch is chosen once per step from the sign
        of the hinge rate at the step's start and kept inside it (smooth for Newton; not exact Bouc–Wen on
        steps whose increment goes against that rate). "checked": "fixed", and a step whose converged
        increment went against its branch is solved again on the other one (exact Bouc–Wen; one Python
        call per step). Measured on the GOES-like period neither is faster than "exact"
        (:mod:`spinevo.flexible.finite`, "Speed"); they are kept as the measured alternatives.
    """

    solver: str = "GA"
    dt: float = 0.05
    spectral_radius: float = 1.0
    ledger_tolerance: float = 1e-5
    dissipation_tolerance: float = 0.05
    ledger_floor: float = 1e-10
    momentum_tolerance: float = 1e-4
    joint_callback: str = "symbolic"
    newton_tolerance: float = 1e-10
    step_reduction: bool = True
    hinge: str = "modal"
    settle: int = 0
    bouc_wen_branch: str = "exact"
    jacobian_epsilon: float | None = None
    modified_newton_iterations: int | None = None

    @property
    def branch(self) -> str:
        """The hinge bank's in-step law (:class:`spinevo.flexible.joints.HingeBank`): "fixed" for
        ``bouc_wen_branch`` "fixed" or "checked", else "exact"."""
        return "exact" if self.bouc_wen_branch == "exact" else "fixed"

    def __post_init__(self) -> None:
        check(self.solver in SOLVERS, "FlexibleSettings.solver", self.solver, f"one of {SOLVERS}")
        for name in ("dt", "ledger_tolerance", "dissipation_tolerance", "ledger_floor", "momentum_tolerance",
                     "newton_tolerance"):
            v = getattr(self, name)
            check(isinstance(v, (int, float)) and math.isfinite(v) and v > 0,
                  f"FlexibleSettings.{name}", v, "a finite number > 0")
        check(isinstance(self.spectral_radius, (int, float)) and 0.0 <= self.spectral_radius <= 1.0,
              "FlexibleSettings.spectral_radius", self.spectral_radius, "a number in [0, 1]")
        check(self.hinge in HINGES, "FlexibleSettings.hinge", self.hinge, f"one of {HINGES}")
        if self.hinge == "finite":
            check(self.solver == "GA", "FlexibleSettings.solver", self.solver,
                  "'GA' with hinge='finite' (its joints are algebraic constraints, which the explicit "
                  "RK44/RK67 solvers cannot integrate; use hinge='modal' for an explicit reference run)")
        if self.hinge == "tree":
            check(self.solver in ("RK44", "RK67"), "FlexibleSettings.solver", self.solver,
                  "'RK44' or 'RK67' with hinge='tree' (its minimal coordinates are an ODE without constraints, "
                  "integrated explicitly at large steps; GA's second order loses that advantage)")
        check(isinstance(self.settle, int) and not isinstance(self.settle, bool) and self.settle >= 0,
              "FlexibleSettings.settle", self.settle, "a whole number of body-rate periods >= 0")
        check(self.settle == 0 or self.hinge == "finite", "FlexibleSettings.settle", self.settle,
              "0 unless hinge='finite' (the settling pre-run is the finite layout's start)")
        check(self.joint_callback in ("symbolic", "python"), "FlexibleSettings.joint_callback",
              self.joint_callback, "'symbolic' or 'python'")
        if self.jacobian_epsilon is not None:
            check(isinstance(self.jacobian_epsilon, (int, float)) and 0.0 < self.jacobian_epsilon < 1e-3,
                  "FlexibleSettings.jacobian_epsilon", self.jacobian_epsilon,
                  "None (Exudyn's 1e-7) or a relative difference step in (0, 1e-3)")
        if self.modified_newton_iterations is not None:
            n = self.modified_newton_iterations
            check(isinstance(n, int) and not isinstance(n, bool) and 1 <= n <= 20,
                  "FlexibleSettings.modified_newton_iterations", n,
                  "None (the layout's default) or a whole number in [1, 20] (below Newton's 25 iterations per step)")
        check(self.bouc_wen_branch in ("exact", "fixed", "checked"), "FlexibleSettings.bouc_wen_branch",
              self.bouc_wen_branch, "'exact', 'fixed' or 'checked'")

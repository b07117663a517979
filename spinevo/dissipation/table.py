"""The Bouc–Wen-derived dissipation law: P_d(|H|, I_d) tabulated from the flexible model.

For a :class:`~spinevo.structure.satellite.SatelliteStructure` the cycle-averaged dissipated
power is computed at every node of a (|H|, I_d) grid — by the quasi-static hysteretic solve of
the appendages driven by the rigid torque-free motion (default), or by short direct Exudyn
runs — and returned as a :class:`spinevo.dissipation.laws.TabulatedLaw`, cached on disk under a key
made of the structure digest (which covers the joint and Bouc–Wen parameters), the grid, the
method and its options.

Steady hysteresis loops, not the virgin curve
--------------------------------------------
A Bouc–Wen hinge (n = 1) driven by a load with a large mean (the centrifugal part) and a small
oscillating part (the wobble) does not sit on a closed loop after one cycle: loading and
unloading tangents differ, 1 - (beta + gamma)|z| against 1 + (beta - gamma)|z|, so z ratchets
toward the centre of the oscillation over many cycles and the elastic part a k u takes over the
mean load ("shakedown"). The energy dissipated meanwhile is not a property of the spin state.
A satellite relaxing over thousands of cycles lives on the *steady* loops, so every node here is
run until consecutive cycle energies agree to ``shakedown_rtol``; near principal-axis spin this
takes tens of cycles, and a one-cycle transient overestimates P_d by up to an order of magnitude
(measured 16x at 0.5 % of the SAM width from the major axis for the loop-closure structure).

Labelling a flexible state as a rigid one
-----------------------------------------
The rigid model carries the undeformed inertia; a flexible assembly at the same body rates
carries more |H| and energy (its deformed inertia is larger, by ~(spin / first mode)^2 of the
appendage share). :class:`spinevo.dissipation.equivalent.EquivalentRigidMap` maps a flexible state to the rigid state with the
same total energy and the same energy excess over the relaxed (steady deformed major-axis)
spin; ``TableOptions(label="equivalent")`` places every node there, and the loop-closure
validation reads the direct run through the same map.

The table in |H| and near the axes
----------------------------------
Internal dissipation conserves |H|, so a run without external torques needs one |H| row, at its
own |H|: exact there (the row's P_d(I_d) is the law at that |H|). Where |H| can change (external
torques) pass ``varying_H=True``: the grid must then have at least two |H| rows, between and
beyond which :class:`~spinevo.dissipation.laws.TabulatedLaw` interpolates and extrapolates a
power law in |H| (fitted to the two outermost rows beyond the grid). Between an axis and the
nearest I_d node the law is the power law P ∝ d^p through the two nodes nearest the axis
(``TabulatedLaw.end_exponents``), not a straight line to zero.

Hinges whose Bouc–Wen pair can dissipate negatively (beta < |gamma|) are refused: a table of
"dissipated" power is energy accounting (:func:`spinevo.hysteresis.boucwen.admissibility_violation`).

Only functions import :mod:`spinevo.flexible` (and so Exudyn); the module itself is numpy-only.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from spinevo.dissipation.equivalent import EquivalentRigidMap, equivalent_rigid_map
from spinevo.dissipation.laws import TabulatedLaw, default_cache_dir
from spinevo.errors import check
from spinevo.rigid.euler import euler_rhs
from spinevo.rigid.torquefree import TorqueFreeMotion

__all__ = ["TableOptions", "NodePower", "TableBuild", "state_from_invariants", "id_nodes", "node_power",
           "build_table", "table_key", "bouc_wen_law", "check_energy_admissible"]

_KEY_VERSION = "spinevo.dissipation.table v1"


@dataclass(frozen=True)
class TableOptions:
    """How each table node is computed.

    Parameters
    ----------
    method : {"quasi-static", "direct"}
        ``spinevo.appendage.quasistatic.quasi_static_response`` along the analytic torque-free motion
        (fast; valid for tumbling frequencies far below the first appendage mode, error
        ~ (ratio)^2: for the loop-closure structure at spin/first-mode = 0.2 direct runs give
        0.84-1.06 times it at the same body rates and 1.03-1.12 times it at the same
        rigid-equivalent state, and the relaxation on it reaches 0.99 I_max 7 % later than on
        the direct table — see validation/loop_closure/REPORT.md), or
        short direct Exudyn runs (see :func:`node_power`; slow; the state relaxes
        during the run, and the GA step must resolve the hinge response — for the loop-closure
        structure dt = 0.025 s inflated it by ~20 %, 6.25 ms is converged).
    steps_per_cycle : int
        Load samples per body-rate cycle (quasi-static; loop-area error ~ 1/N^2).
    n_cycles : int
        Steady cycles averaged.
    transient : int
        Discarded cycles of the first attempt; doubled until the shakedown has converged.
    max_transient : int
        Largest transient tried; a node that has not converged by then keeps the last value
        and reports ``converged = False``.
    shakedown_rtol : float
        Relative agreement of the cycle energies (last two cycles, and this attempt against
        the one with half the transient) that counts as a steady loop.
    dt : float or None
        Direct method: fixed Exudyn step [s] (None: period/2000 capped at 0.05 s).
    direct_discard : int
        Direct method: body-rate cycles of the Exudyn run discarded before the ``n_cycles``
        averaged ones. The run starts on the quasi-static loop after ``transient`` shakedown
        cycles (``quasi_static_initial``), so only the quasi-static-to-dynamic adjustment is
        discarded; the run is kept short because the state relaxes while it runs.
    label : {"node", "equivalent"}
        Where each node's power is placed in the table. "node": at the rigid state whose body
        rates drive the node. "equivalent": at the rigid-equivalent state
        (:class:`EquivalentRigidMap`: same total energy, same minimum energy at that |H|) of
        the flexible assembly the node measured — for the direct method the run's mean |H_N|
        and E over its averaging window, for the quasi-static method the flexible state made of
        the node's body rates and the quasi-static panel state at phase 0 of its steady loop.
        Use it wherever the deformed assembly's inertia differs noticeably from the undeformed
        one (spin / first mode >~ 0.1): a flexible assembly with a rigid state's bus rates
        carries more |H| and energy than that rigid state.
    geometric : bool
        Quasi-static method: include the hinges' geometric stiffness of the inertial field
        (exact circular hinge kinematics to second order: the spin softening and the centrifugal
        stiffening, :func:`spinevo.appendage.quasistatic.hinge_geometric_stiffness`). Without it
        the hinge sees its joint stiffness alone.
    hinge : {"modal", "finite"}
        Direct method: the flexible model's hinge layout (:class:`spinevo.flexible.FlexibleSettings`).
    """

    method: str = "quasi-static"
    steps_per_cycle: int = 600
    n_cycles: int = 2
    transient: int = 2
    max_transient: int = 256
    shakedown_rtol: float = 1e-3
    dt: float | None = None
    direct_discard: int = 1
    label: str = "node"
    geometric: bool = False
    hinge: str = "modal"

    def __post_init__(self) -> None:
        check(self.method in ("quasi-static", "direct"), "TableOptions.method", self.method,
              "'quasi-static' or 'direct'")
        for name, lo in (("steps_per_cycle", 16), ("n_cycles", 1), ("transient", 1), ("max_transient", 1)):
            v = getattr(self, name)
            check(isinstance(v, int) and not isinstance(v, bool) and v >= lo, f"TableOptions.{name}", v,
                  f"an integer >= {lo}")
        check(self.max_transient >= self.transient, "TableOptions.max_transient", self.max_transient,
              f"an integer >= transient = {self.transient}")
        check(0 < self.shakedown_rtol < 1, "TableOptions.shakedown_rtol", self.shakedown_rtol, "a number in (0, 1)")
        check(self.dt is None or (math.isfinite(self.dt) and self.dt > 0), "TableOptions.dt", self.dt,
              "None or a step > 0 s")
        check(isinstance(self.direct_discard, int) and not isinstance(self.direct_discard, bool)
              and self.direct_discard >= 0, "TableOptions.direct_discard", self.direct_discard, "an integer >= 0")
        check(self.label in ("node", "equivalent"), "TableOptions.label", self.label, "'node' or 'equivalent'")
        check(isinstance(self.geometric, bool), "TableOptions.geometric", self.geometric, "True or False")
        check(self.hinge in ("modal", "finite"), "TableOptions.hinge", self.hinge, "'modal' or 'finite'")

    def key(self) -> str:
        base = (self.method, self.steps_per_cycle, self.n_cycles, self.transient,
                self.max_transient, self.shakedown_rtol, self.dt)
        # direct_discard and label join the key only where they act (older cache keys unchanged)
        label = () if self.label == "node" else (self.label,)
        # the geometric stiffness and the finite hinge likewise (default off: keys unchanged)
        if self.method != "direct":
            return repr(base + label + (("geometric",) if self.geometric else ()))
        return repr(base + (self.direct_discard,) + label + (("finite",) if self.hinge == "finite" else ()))


@dataclass(frozen=True)
class NodePower:
    """Cycle-averaged power at one (|H|, I_d) node.

    Attributes
    ----------
    P_d : float [W] (>= 0)
    sigma : float [W] (shakedown residual: largest change of the cycle energy over the last
        cycle or against the previous attempt, per period; direct method: PowerEstimate.sigma)
    frequency_ratio : float (body-rate frequency / first appendage frequency)
    transient : int (discarded cycles actually used)
    converged : bool
    period : float [s] (body-rate period)
    I_d_label : float or None [kg m^2]
        Direct method: mean energy-equivalent dynamic inertia H^2 / (2 (T_node - E_diss(t)))
        over the averaging window (the node run relaxes while it runs, so its power belongs
        to this label rather than to the node); None for the quasi-static method.
    I_d_bus_label : float or None [kg m^2]
        Direct method: mean over the averaging window of the bus-rate dynamic inertia
        (omega_B . I_B^2 omega_B) / (omega_B . I_B omega_B) with the undeformed I_B (the
        flexible assembly does not conserve it, so it differs from the node); None otherwise.
    H_flex, E_flex : float or None [kg m^2/s], [J]
        |H_N| and total mechanical energy E of the flexible state the node measured (the input
        of :meth:`EquivalentRigidMap.rigid`): direct method, means over the averaging window;
        quasi-static method with ``label="equivalent"``, the state at phase 0 of the steady
        loop; None otherwise.
    """

    P_d: float
    sigma: float
    frequency_ratio: float
    transient: int
    converged: bool
    period: float
    I_d_label: float | None = None
    I_d_bus_label: float | None = None
    H_flex: float | None = None
    E_flex: float | None = None


@dataclass(frozen=True, eq=False)
class TableBuild:
    """A freshly built table with its per-node diagnostics, arrays of shape (nH, nI)."""

    law: TabulatedLaw
    sigma: np.ndarray
    frequency_ratio: np.ndarray
    transient: np.ndarray
    converged: np.ndarray
    wall_s: float
    nodes: tuple = field(default=(), repr=False)
    rigid_map: "EquivalentRigidMap | None" = field(default=None, repr=False)


def _equivalent_law(nodes, P, emap: EquivalentRigidMap, I_B, key: str) -> TabulatedLaw:
    """The table with every node's power placed at its run's rigid-equivalent state."""
    shape = P.shape
    Hr, Ir = (np.array(a).reshape(shape) for a in zip(*(emap.rigid(n.H_flex, n.E_flex) for n in nodes)))
    check(bool(np.all(np.diff(Ir, axis=1) > 0)) and bool(np.all((Ir > I_B[0]) & (Ir < I_B[2]))),
          "TableOptions.label", "equivalent",
          "node runs whose rigid-equivalent I_d keep the node order inside (I_min, I_max) (runs that relax "
          "past their neighbours: use fewer cycles or a coarser I_d grid)")
    H_lab = Hr.mean(axis=1)
    check(bool(np.all(np.diff(H_lab) > 0)), "TableOptions.label", "equivalent",
          "rigid-equivalent |H| labels that keep the H_grid order")
    if shape[0] == 1:
        return TabulatedLaw(H_lab, Ir[0], P, I_B, digest=key)
    # several |H| rows: one common I_d grid (the rows' mean labels), each row interpolated onto it
    # geometrically (linearly next to a zero node); the ends are held at the end nodes
    grid = Ir.mean(axis=0)
    rows = [np.exp(np.interp(grid, Ir[i], np.log(P[i]))) if np.all(P[i] > 0) else np.interp(grid, Ir[i], P[i])
            for i in range(shape[0])]
    return TabulatedLaw(H_lab, grid, np.array(rows), I_B, digest=key)


def state_from_invariants(I_B, H: float, I_d: float) -> np.ndarray:
    """Body rates (3,) [rad/s] of a torque-free state with |H| = H and I_d = H^2/(2T).

    The state is the reference point (phase 0) of
    :meth:`spinevo.rigid.torquefree.TorqueFreeMotion.from_invariants`.
    """
    return np.asarray(TorqueFreeMotion.from_invariants(float(H), float(I_d), np.asarray(I_B, float)).omega_B(0.0),
                      dtype=float)


def id_nodes(I_B, n_lam: int = 8, n_sam: int = 10, *, inner: float = 0.005, outer: float = 0.97) -> np.ndarray:
    """Interior I_d nodes [kg m^2], geometrically clustered toward the principal axes.

    In each regime the distance from the stable axis (I_max for SAM, I_min for LAM) runs
    geometrically from ``outer`` to ``inner`` times the regime's width (I_max - I_int or
    I_int - I_min): P_d falls like a power of that distance toward the axis (the small-amplitude loop area ~ X^(n+2) of Bouc–Wen), and the
    table interpolates geometrically between nodes, so geometric spacing keeps the relative
    interpolation error uniform. ``outer`` < 1 keeps nodes off the separatrix.

    Parameters
    ----------
    I_B : (3,) principal inertias [kg m^2]
    n_lam, n_sam : int (>= 0; 0 drops that regime)
    inner, outer : float, 0 < inner < outer < 1
    """
    I = np.sort(np.asarray(I_B, dtype=float))
    check(I.shape == (3,) and bool(np.all(I > 0)), "I_B", I_B, "three positive inertias [kg m^2]")
    check(0 < inner < outer < 1, "inner, outer", (inner, outer), "0 < inner < outer < 1")
    for name, n in (("n_lam", n_lam), ("n_sam", n_sam)):
        check(isinstance(n, int) and n >= 0, name, n, "an integer >= 0")
    check(n_lam + n_sam >= 1, "n_lam + n_sam", n_lam + n_sam, ">= 1 node")
    f_sam = np.geomspace(outer, inner, n_sam) if n_sam > 1 else np.array([outer] * n_sam)
    f_lam = np.geomspace(outer, inner, n_lam) if n_lam > 1 else np.array([outer] * n_lam)
    nodes = []
    if I[1] > I[0]:
        nodes.append(I[0] + (I[1] - I[0]) * f_lam)
    if I[2] > I[1]:
        nodes.append(I[2] - (I[2] - I[1]) * f_sam)
    return np.unique(np.concatenate(nodes))


def _torque_free_rates(motion: TorqueFreeMotion, I_B: np.ndarray, dcm_BS: np.ndarray):
    """Callable t -> (omega_S, omega_dot_S) in structure axes from the analytic motion."""
    def rates(t):
        w = motion.omega_B(t)
        return w @ dcm_BS, euler_rhs(w, I_B) @ dcm_BS

    return rates


def _qs_cycles(reduced, motion, I_B, dcm_BS, n_total: int, steps_per_cycle: int, *, geometric: bool = False):
    """Per-cycle dissipated energies (n_total,) [J] of one quasi-static history from the virgin
    state, and the history itself (its end is phase 0 of the motion)."""
    from spinevo.appendage.quasistatic import quasi_static_response
    period = float(motion.period_omega)
    qs = quasi_static_response(reduced, None, n_total * period, steps_per_cycle,
                               rates_S=_torque_free_rates(motion, I_B, dcm_BS), period=period, geometric=geometric)
    idx = np.minimum(np.arange(n_total + 1) * steps_per_cycle, qs.t.size - 1)
    return np.diff(qs.E_diss[idx]), qs


def node_power(reduced, H: float, I_d: float, options: TableOptions | None = None) -> NodePower:
    """Steady cycle-averaged dissipated power of the reduced satellite at (|H|, I_d).

    Parameters
    ----------
    reduced : ReducedSatellite (:func:`spinevo.appendage.model.reduce_satellite`; reuse it
        across nodes)
    H : float [kg m^2/s]; I_d : float [kg m^2], strictly between I_min and I_max and off the
        separatrix
    options : TableOptions

    Returns
    -------
    NodePower

    Notes
    -----
    Quasi-static method: the history starts from the undeformed, virgin state; the transient
    N is doubled (from ``options.transient``) until both the last two cycle energies and the
    mean cycle energy of this and of the previous attempt (N/2) agree to ``shakedown_rtol``;
    P_d is the mean of the last ``n_cycles`` cycle energies divided by the body-rate period.

    Direct method: :func:`spinevo.flexible.power.dissipated_power` at the rigid state's bus
    rates: the free-floating Exudyn model starts with its panels on the quasi-static loop after
    ``options.transient`` shakedown cycles, runs ``direct_discard + n_cycles`` body-rate periods
    at step ``options.dt`` (50 saves per period), and P_d is the slope of E_diss + E_visc over
    the last ``n_cycles`` periods. ``sigma`` combines the cycle-to-cycle scatter and the
    energy-ledger residual over that window; ``converged`` is False when the run's status is
    not "ok". The state relaxes during the run (it is labelled by its start), which is why the
    run is kept short.
    """
    options = TableOptions() if options is None else options
    I_B, dcm_BS = reduced.structure.principal_inertia()
    I_B = np.asarray(I_B, dtype=float)
    check(math.isfinite(H) and H > 0, "H", H, "an angular momentum > 0 kg m^2/s")
    check(I_B[0] < I_d < I_B[2], "I_d", I_d, f"a dynamic inertia strictly inside ({I_B[0]}, {I_B[2]}) kg m^2")
    motion = TorqueFreeMotion.from_invariants(float(H), float(I_d), I_B)
    period = float(motion.period_omega)
    check(math.isfinite(period), "I_d", I_d, "a dynamic inertia off the separatrix (finite cycle period)")
    ratio = 2 * math.pi / period / reduced.first_appendage_frequency
    if options.method == "direct":
        return _direct_node(reduced, motion, options, ratio, period)
    n_tr, e_prev = options.transient, None
    while True:
        e, qs = _qs_cycles(reduced, motion, I_B, dcm_BS, n_tr + options.n_cycles, options.steps_per_cycle,
                           geometric=options.geometric)
        last = float(np.mean(e[-options.n_cycles:]))
        # a slowly ratcheting z changes little from one cycle to the next yet is far from its
        # limit: require agreement with the attempt of half the transient as well
        resid = max(abs(float(e[-1]) - float(e[-2])), abs(last - e_prev) if e_prev is not None else np.inf)
        converged = resid <= options.shakedown_rtol * abs(last) or last == 0.0
        if converged or 2 * n_tr > options.max_transient:
            break
        n_tr, e_prev = 2 * n_tr, last
    P = last / period
    H_flex = E_flex = None
    if options.label == "equivalent":
        H_flex, E_flex = _qs_flexible_state(reduced, motion, qs)
    return NodePower(max(P, 0.0), resid / period, ratio, n_tr, bool(converged), period, None, None, H_flex, E_flex)


def _qs_flexible_state(reduced, motion, qs):
    """|H_N| and E of the flexible assembly with the motion's body rates at phase 0 and the panels
    in the state that ends the quasi-static history ``qs``."""
    from spinevo.appendage.invariants import initial_invariants
    from spinevo.appendage.quasistatic import initial_from_response
    return initial_invariants(reduced, np.asarray(motion.omega_B(0.0), dtype=float),
                              initial_from_response(qs, reduced))


def _direct_node(reduced, motion, options: TableOptions, ratio: float, period: float) -> NodePower:
    """Direct Exudyn estimate of one node (see :func:`node_power`, Notes), labelled by its run."""
    from spinevo.flexible import FlexibleSettings, dissipated_power
    omega_B = np.asarray(motion.omega_B(0.0), dtype=float)
    dt = min(0.05, period / 2000) if options.dt is None else float(options.dt)
    est = dissipated_power(reduced, omega_B, settings=FlexibleSettings(dt=dt, hinge=options.hinge), n_cycles=options.n_cycles,
                           transient=options.transient, steps_per_cycle_qs=options.steps_per_cycle,
                           discard=options.direct_discard, period=period, save_every=period / 50)
    run, marks = est.details["run"], est.details["marks"]
    E = run.E_diss + run.E_visc
    H, I_d = float(motion.H), float(motion.I_d)
    T_node = H**2 / (2.0 * I_d)
    window = slice(marks[0], marks[-1] + 1)
    label = float(np.mean(H**2 / (2.0 * (T_node - E[window]))))
    I_B = np.asarray(motion.I_B, dtype=float)
    w = run.omega_B[window]
    bus = float(np.mean(np.einsum("ni,i,ni->n", w, I_B**2, w) / np.einsum("ni,i,ni->n", w, I_B, w)))
    return NodePower(max(est.P_d, 0.0), est.sigma, ratio, options.transient, run.status == "ok", period,
                     label, bus, float(np.mean(np.linalg.norm(run.H_N[window], axis=1))),
                     float(np.mean(run.energy[window])))


def table_key(structure, H_grid, Id_grid, options: TableOptions | None = None) -> str:
    """Cache key: structure digest (joints and Bouc–Wen included) + grid + method/options."""
    options = TableOptions() if options is None else options
    H = np.asarray(H_grid, dtype=float).ravel()
    Id = np.asarray(Id_grid, dtype=float).ravel()
    return (f"{_KEY_VERSION}|{structure.digest()}|H={H.tolist()!r}|Id={Id.tolist()!r}|"
            f"options={options.key()}")


def check_energy_admissible(structure) -> None:
    """Refuse a structure with a hinge whose Bouc–Wen pair can dissipate negatively.

    A dissipation table is energy accounting: it needs beta >= |gamma| (a dissipation rate >= 0
    for every motion; :data:`spinevo.hysteresis.boucwen.ADMISSIBILITY_RULES`), stricter than the
    bounded-z condition the standalone law accepts.

    Raises
    ------
    spinevo.errors.ParameterError
        Naming ``appendages[k].joint.bouc_wen: <quantity>``, its value, the condition and why.
    """
    from spinevo.hysteresis.boucwen import admissibility_message
    for k, app in enumerate(getattr(structure, "appendages", ())):
        bw = getattr(getattr(app, "joint", None), "bouc_wen", None)
        if bw is None:
            continue
        refused = admissibility_message(bw.beta, bw.gamma, energy=True)
        if refused is not None:
            quantity, value, expected = refused
            check(False, f"appendages[{k}].joint.bouc_wen: {quantity}", value,
                  f"{expected} — needed by a dissipation table")


def _check_H_rows(H_grid: np.ndarray, varying_H: bool) -> None:
    check(not varying_H or H_grid.size >= 2, "H_grid", H_grid.tolist(),
          "at least 2 |H| rows with varying_H=True (|H| can change, e.g. under external torques): one "
          "row has no |H| dependence; give the run's |H| range, e.g. np.geomspace(H_lo, H_hi, 3)")


def _report(msg: str, stream) -> None:
    if stream is not None:
        print(msg, file=stream, flush=True)


def _node_path(node_dir, H: float, Id: float) -> Path:
    return Path(node_dir) / (hashlib.sha256(f"{H!r} {Id!r}".encode()).hexdigest()[:20] + ".json")


def _load_node(node_dir, H: float, Id: float) -> NodePower | None:
    """The node kept in ``node_dir`` (None if absent or unreadable: it is computed again)."""
    path = _node_path(node_dir, H, Id)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if data.pop("H") != H or data.pop("I_d") != Id:
            return None
        return NodePower(**data)
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _save_node(node_dir, H: float, Id: float, node: NodePower) -> None:
    from spinevo.files import atomic_write_text

    Path(node_dir).mkdir(parents=True, exist_ok=True)
    data = {"H": H, "I_d": Id, **{f.name: getattr(node, f.name) for f in dataclasses.fields(node)}}
    atomic_write_text(_node_path(node_dir, H, Id), json.dumps(data, default=float))


def _axis_distance(I_B, I_d: float) -> float:
    """Distance of I_d from the stable axis of its regime, in units of the regime's width (0 at the
    axis, 1 at the separatrix): (I_max - I_d)/(I_max - I_int) for SAM, (I_d - I_min)/(I_int - I_min)
    for LAM."""
    I = np.sort(np.asarray(I_B, dtype=float))
    if I_d >= I[1]:
        return float((I[2] - I_d) / max(I[2] - I[1], 1e-300))
    return float((I_d - I[0]) / max(I[1] - I[0], 1e-300))


def _longest_first(todo, I_B) -> list:
    """``todo`` ordered by expected node cost, longest first (nearest a principal axis first).

    Near an axis the wobble is small against the mean load, so z ratchets slowly and the shakedown
    doubles its transient more often (GOES-like table: 16 cycles within 1 % of the SAM width of
    I_max against 4 elsewhere, ~3x the median node's wall; the seed asymmetric model: 32 against
    4-8). Handing the long nodes out first leaves the short ones to fill the end, so no worker
    idles behind one long last node (list scheduling, longest processing time first). At equal
    distance SAM goes first (the slower of the two in both tables); then the grid order.
    """
    I_int = float(np.sort(np.asarray(I_B, dtype=float))[1])
    # distances equal to rounding (id_nodes puts both regimes' nodes at the same fractions) tie
    return sorted(todo, key=lambda g: (round(_axis_distance(I_B, g[3]), 9), 0 if g[3] >= I_int else 1))


def _guided_groups(order: list, n_workers: int) -> list[list]:
    """``order`` cut into consecutive groups for ``n_workers``: each group takes 1/(2 n_workers) of the
    nodes still left (at least one), so the groups shrink to single nodes at the end (guided
    self-scheduling, Polychronopoulos & Kuck 1987, with a factor 2 for the uneven node costs).

    One Dask task costs the client's process (scheduler and client share it on a local cluster)
    ~5-10 ms of CPU, which on a 2-core machine is taken from the workers: 32 single-node tasks of
    the GOES-like table cost it 0.3 s of CPU in a ~2-s build. Guided groups make 10 tasks of 32 nodes
    while the last ones stay single nodes, so no worker idles behind a long last task."""
    groups, k, n = [], 0, len(order)
    while k < n:
        size = max(1, math.ceil((n - k) / (2 * max(n_workers, 1))))
        groups.append(order[k:k + size])
        k += size
    return groups


def _node_group(items, reduced, options, node_dir=None) -> list:
    """Worker side of :func:`_nodes_on_dask`: ``node_power`` for each (i, j, H, I_d) of ``items``, each
    kept in ``node_dir`` as soon as it is computed when the worker can write there (a local cluster:
    an interrupt then loses no finished node; the client keeps them too as they arrive)."""
    out = []
    for i, j, H, Id in items:
        node = node_power(reduced, H, Id, options)
        if node_dir is not None:
            try:
                _save_node(node_dir, H, Id, node)
            except OSError:
                pass  # not this machine's folder (a remote worker): the client keeps the node on arrival
        out.append((i, j, H, Id, node))
    return out


def _nodes_on_dask(client, reduced, options, todo, place, node_dir=None, map_H=None):
    """Run ``node_power`` for each (i, j, H, I_d) of ``todo`` as Dask tasks; ``place`` each result
    as it arrives (a Ctrl-C cancels the rest; what was placed is kept). With ``map_H`` the
    rigid-equivalent map at those |H| (:func:`equivalent_rigid_map`) is a task too, the first to go
    out; returns it (None without ``map_H``).

    The reduced model goes to every worker once (``scatter``); the nodes, ordered longest first
    (:func:`_longest_first`), go out in :func:`_guided_groups`, submitted as one graph that the
    scheduler hands out in that order to whichever worker is free
    (:func:`spinevo.sweep.engine.submit_in_order`).
    """
    import uuid

    from dask.distributed import as_completed

    from spinevo.sweep.engine import submit_in_order

    # a key of its own (hash=False): a content-hashed key is the same for the same model, and a build
    # started while the previous one's release of it is in flight lost its data ("lost dependencies")
    # or waited forever (distributed 2026.11)
    red = client.scatter(reduced, broadcast=True, hash=False)
    map_fut = None if map_H is None else client.submit(equivalent_rigid_map, red, map_H, pure=False, priority=1,
                                                       key=f"spinevo-table-map-{uuid.uuid4().hex[:8]}")
    order = _longest_first(todo, np.asarray(reduced.structure.principal_inertia()[0], dtype=float))
    groups = _guided_groups(order, len(client.scheduler_info()["workers"]))
    futs = submit_in_order(client, _node_group, groups, name="spinevo-table-nodes", reduced=red, options=options,
                           node_dir=None if node_dir is None else str(node_dir))
    pending = set(futs) | ({map_fut} if map_fut is not None else set())
    emap = None
    try:
        for fut in as_completed(list(pending)):
            pending.discard(fut)
            if fut is map_fut:
                emap = fut.result()
                continue
            for item in fut.result():
                place(*item)
    finally:
        if pending:
            client.cancel(list(pending))
    return emap


def _one_blas_thread():
    """BLAS held to one thread in this process (a context manager, :mod:`threadpoolctl`) while the
    nodes are computed elsewhere. OpenBLAS's threads spin for a while after each call: the model
    reduction's and the result handling's spinning took 0.06 CPU s per GOES-like build from the two
    cores the workers compute on (0.14 s for this process in all, of a 0.77-s Dask build), and
    forked children inherit two-thread BLAS each. Dask's worker processes start with
    ``OPENBLAS_NUM_THREADS=1`` already (the nanny's environment)."""
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1, user_api="blas")


_POOL_MODEL = {}


def _pool_init(reduced) -> None:
    """Worker-process initialiser: keep the reduced model (inherited without pickling under fork)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's business (it stops the pool)
    _one_blas_thread()  # each process one core (forked ones inherit the parent's limit; spawned ones not)
    _POOL_MODEL["reduced"] = reduced


def _pool_node(H: float, Id: float, options) -> NodePower:
    return node_power(_POOL_MODEL["reduced"], H, Id, options)


def _pool_map(H_values):
    return equivalent_rigid_map(_POOL_MODEL["reduced"], H_values)


def _nodes_on_processes(workers: int, reduced, options, todo, place, map_H=None):
    """Run the nodes of ``todo`` on ``workers`` local processes, longest first; ``place`` each result
    as it arrives. With ``map_H`` the rigid-equivalent map at those |H| goes first; returns it (None
    without). Linux forks them from this process (they start in milliseconds with every module
    and the reduced model already loaded); elsewhere they are spawned (the model is sent once each)."""
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    method = "fork" if sys.platform.startswith("linux") else "spawn"
    order = _longest_first(todo, np.asarray(reduced.structure.principal_inertia()[0], dtype=float))
    pool = ProcessPoolExecutor(max_workers=min(workers, len(order)), mp_context=multiprocessing.get_context(method),
                               initializer=_pool_init, initargs=(reduced,))
    try:
        map_fut = None if map_H is None else pool.submit(_pool_map, map_H)
        futs = {pool.submit(_pool_node, H, Id, options): (i, j, H, Id) for i, j, H, Id in order}
        pending = set(futs) | ({map_fut} if map_fut is not None else set())
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                if fut is not map_fut:
                    place(*futs[fut], fut.result())
        return None if map_fut is None else map_fut.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def build_table(structure, H_grid, Id_grid=None, options: TableOptions | None = None, *,
                progress=sys.stderr, varying_H: bool = False, client=None, node_dir=None,
                workers: int | None = None) -> TableBuild:
    """Compute the dissipation table of ``structure`` (no cache; see :func:`bouc_wen_law`).

    Parameters
    ----------
    structure : SatelliteStructure
        Every Bouc–Wen hinge must have beta >= |gamma| (:func:`check_energy_admissible`).
    H_grid : array_like (nH,) increasing [kg m^2/s]
        One row (the run's |H|) where |H| is conserved; >= 2 rows spanning the run's |H| where it
        is not (``varying_H``).
    Id_grid : array_like (nI,) [kg m^2], optional; interior nodes (default :func:`id_nodes`)
    options : TableOptions
    progress : text stream or None
        One line per node (value, shakedown cycles, elapsed and remaining wall time).
    varying_H : bool
        True where the run's |H| can change (external torques): refuses a one-row ``H_grid``.
    client : dask.distributed.Client, optional
        Compute the nodes as tasks on this client's workers (nodes are independent; the reduced
        model is sent to the workers once; the nodes go out longest first in shrinking groups,
        :func:`_guided_groups`). Default: one after the other in this process.
    workers : int, optional
        Without ``client``: compute the nodes on this many local processes (forked from this one
        on Linux, so they start with everything loaded; nodes handed out longest first). None or
        1, or a daemonic calling process (a Dask worker running a sweep case, whose cores are the
        cluster's): one after the other in this process.
    node_dir : path, optional
        Keep each node's result in this folder as soon as it is computed, and reuse the ones
        found there: an interrupted build loses no finished node (:func:`bouc_wen_law` passes a
        folder keyed by :func:`table_key`).

    Returns
    -------
    TableBuild (law digest = :func:`table_key`). With ``options.label == "equivalent"`` the
    law's grid is the nodes' rigid-equivalent labels (one |H| row: exactly; several: the rows'
    mean labels, each row interpolated onto them) and ``rigid_map`` is the map used.
    """
    from spinevo.appendage.model import reduce_satellite
    check_energy_admissible(structure)
    check(workers is None or (isinstance(workers, int) and not isinstance(workers, bool) and workers >= 1),
          "workers", workers, "None or an integer >= 1 (local processes for the table nodes)")
    options = TableOptions() if options is None else options
    I_B = np.asarray(structure.principal_inertia()[0], dtype=float)
    H_grid = np.atleast_1d(np.asarray(H_grid, dtype=float))
    _check_H_rows(H_grid, varying_H)
    Id_grid = id_nodes(I_B) if Id_grid is None else np.atleast_1d(np.asarray(Id_grid, dtype=float))
    check(H_grid.ndim == 1 and bool(np.all(H_grid > 0)) and bool(np.all(np.diff(H_grid) > 0)), "H_grid", H_grid,
          "strictly increasing values > 0 kg m^2/s")
    check(bool(np.all(np.diff(Id_grid) > 0)) and bool(np.all((Id_grid > I_B[0]) & (Id_grid < I_B[2]))),
          "Id_grid", Id_grid, f"strictly increasing values inside ({I_B[0]}, {I_B[2]}) kg m^2")
    shape = (H_grid.size, Id_grid.size)
    P, sig, rat, ntr = (np.zeros(shape) for _ in range(4))
    conv = np.ones(shape, dtype=bool)
    n_all, wall0 = H_grid.size * Id_grid.size, time.perf_counter()
    # a daemonic process (a Dask worker, a sweep case) may not start children, and its cores are
    # the cluster's: it builds serially
    import multiprocessing

    pool = client is None and workers is not None and workers > 1 and not multiprocessing.current_process().daemon
    _report(f"dissipation table '{structure.name}': {n_all} nodes ({options.method}"
            + (f", {len(client.scheduler_info()['workers'])} Dask workers" if client is not None else
               f", {workers} local processes" if pool else "") + ")",
            progress)
    grid = [(i, j, float(H), float(Id)) for i, H in enumerate(H_grid) for j, Id in enumerate(Id_grid)]
    found = {}
    for i, j, H, Id in grid:
        cached = _load_node(node_dir, H, Id) if node_dir is not None else None
        if cached is not None:
            found[(i, j)] = cached
    if found:
        _report(f"  {len(found)} of {n_all} nodes from {node_dir}", progress)
    todo = [g for g in grid if (g[0], g[1]) not in found]

    def place(i, j, H, Id, node):
        found[(i, j)] = node
        if node_dir is not None:
            _save_node(node_dir, H, Id, node)
        done, el = len(found), time.perf_counter() - wall0
        left = el / max(done - (n_all - len(todo)), 1) * (n_all - done)
        _report(f"  [{done}/{n_all}] H={H:.4g} I_d={Id:.5g}: P_d={node.P_d:.3e} W "
                f"(shakedown {node.transient} cycles{'' if node.converged else ', NOT converged'}, "
                f"f/f_mode={node.frequency_ratio:.3f})  {el:.0f} s, ~{left:.0f} s left", progress)

    where = "dask" if client is not None and todo else "processes" if pool and len(todo) > 1 else "here"
    # the rigid-equivalent map is independent of the nodes: in parallel it is one more task (~0.1 s of a
    # GOES-like table, which would otherwise follow the parallel part on one core)
    map_H = H_grid if options.label == "equivalent" and where != "here" else None
    emap = None
    with _one_blas_thread() if where != "here" else contextlib.nullcontext():
        reduced = reduce_satellite(structure)  # once; every node runs on this one reduced model
        if where == "dask":
            emap = _nodes_on_dask(client, reduced, options, todo, place, node_dir, map_H)
        elif where == "processes":
            emap = _nodes_on_processes(workers, reduced, options, todo, place, map_H)
        else:
            for i, j, H, Id in todo:
                place(i, j, H, Id, node_power(reduced, H, Id, options))
    nodes = [found[(i, j)] for i, j, _, _ in grid]
    for (i, j, _, _), node in zip(grid, nodes):
        P[i, j], sig[i, j], rat[i, j], ntr[i, j], conv[i, j] = (node.P_d, node.sigma, node.frequency_ratio,
                                                                node.transient, node.converged)
    key = table_key(structure, H_grid, Id_grid, options)
    if options.label == "equivalent":
        emap = emap if emap is not None else equivalent_rigid_map(reduced, H_grid)
        law = _equivalent_law(nodes, P, emap, I_B, key)
    else:
        law = TabulatedLaw(H_grid, Id_grid, P, I_B, digest=key)
    return TableBuild(law=law, sigma=sig, frequency_ratio=rat, transient=ntr.astype(int), converged=conv,
                      wall_s=time.perf_counter() - wall0, nodes=tuple(nodes), rigid_map=emap)


def bouc_wen_law(structure, H_grid, Id_grid=None, options: TableOptions | None = None, *,
                 cache_dir=None, progress=sys.stderr, varying_H: bool = False, client=None,
                 workers: int | None = None) -> TabulatedLaw:
    """The structure's dissipation law P_d(|H|, I_d), from the disk cache or built.

    The cache file is keyed by :func:`table_key` (structure digest incl. joint/Bouc–Wen
    parameters, grid, method, options) through :meth:`TabulatedLaw.cached`; ``cache_dir``
    defaults to ``$SPINEVO_CACHE`` or ``~/.cache/spinevo``. ``varying_H`` and the hinge check as
    in :func:`build_table` (both also before a cached table is read). ``client``: build the nodes
    on Dask; ``workers``: on local processes (:func:`build_table`). Nodes are kept as they finish under
    ``<cache_dir>/dissipation/nodes/<key hash>/``, so an interrupted build resumes where it stopped.
    """
    check_energy_admissible(structure)
    options = TableOptions() if options is None else options
    I_B = np.asarray(structure.principal_inertia()[0], dtype=float)
    Id = id_nodes(I_B) if Id_grid is None else np.atleast_1d(np.asarray(Id_grid, dtype=float))
    H = np.atleast_1d(np.asarray(H_grid, dtype=float))
    _check_H_rows(H, varying_H)
    key = table_key(structure, H, Id, options)
    root = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    node_dir = root / "dissipation" / "nodes" / hashlib.sha256(key.encode()).hexdigest()[:24]
    return TabulatedLaw.cached(lambda: build_table(structure, H, Id, options, progress=progress,
                                                   varying_H=varying_H, client=client, node_dir=node_dir,
                                                   workers=workers).law,
                               key, cache_dir)

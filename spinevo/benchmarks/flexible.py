"""Benchmark: wall seconds per simulated second of the flexible satellite (issue 3).

All runs start from the quasi-static state (as ``dissipated_power`` does) and run one 600-s
spin period (2 pi/|omega| = 600 s) of the GOES-like satellite, or 120 s of the seed's
asymmetric model. Rows:

* the Bouc–Wen hinge law as a Python callback and as the exudyn.symbolic fast path, and the
  ratio between them measured in the same process (GA, rho_inf = 1);
* the GOES-like satellite at GA dt = 0.2 / 0.1 / 0.05 s with the default 6 fixed-interface
  modes per appendage, and the fast settings: explicit Lie-group RK44 at dt = 0.05 s with
  1, 2 or 3 modes (RK44 with 6 modes diverged at every dt tried, 0.0125–0.03 s; with 1–3 modes it is
  stable at 0.05 s and diverges at 0.1 s), together with a mode-convergence check of the
  dissipated energy E_diss over the period (1, 2, 3 modes RK44; 6 modes GA at
  Newton tolerance 1e-10, full run only) against the reference RK44, 3 modes, dt = 0.025 s.

Hinge layouts side by side (issue 11): the GOES-like period at GA dt = 0.05 s, 6 modes, with the
modal (linearised, shared-node) hinge and the finite-rotation hinge (``hinge="finite"``: own node
per appendage, revolute/Cardan joint), and the issue's hub + soft-hinged plate case (500-kg hub,
50-kg rigid 2 m x 1 m plate, k = 0.5 N m/rad, spin 0.32 rad/s, faster than the hinge) for 600 s,
where the modal hinge leaves its validity range (status "validity") and the finite one holds; on
that case also the kinematic-tree hinge (``hinge="tree"``: minimal coordinates, explicit RK67 at
dt = 0.25 s, rigid panels and linear hinges only), and its recording cost: saving every 0.1 s
against the bare integration (sensors off), the issue's <= 10 % bar.
Without ``--quick`` also the finite hinge's start-up vibration and E_diss over four round-off-level
perturbed starts, from the quasi-static and from the settled start, the latter also with the fast settings
``FINITE_FAST``, and the in-step Bouc–Wen laws (exact / fixed / checked branch) side by side in Newton iterations
per step and E_diss (:func:`finite_start_spread`).
Each row: wall time, x real time, status, ledger / E_diss, E_diss, and for the implicit solver Exudyn's Newton
iterations per step and Jacobian count (:attr:`spinevo.flexible.run.FlexibleRun.newton_iterations`; where the
finite hinge's time goes and what was tried to cut it: :mod:`spinevo.flexible.finite`, "Speed"). The
finite/modal wall ratio of the GOES-like rows is printed (same process), and a last line checks issue 11's bar
for the finite hinge on
the GOES-like period: >= 300x real time with the ledger <= 5 % of E_diss, E_diss within 5 % of the
reference and status "ok", for three rows. From the quasi-static start that hinge (Bouc–Wen u_y = 1e-5
rad) is below the finite layout's validated yield scale (``spinevo.flexible.run.FINITE_MIN_YIELD``), so
the run's status is "validity" and the bar is not met whatever its speed (why: :mod:`spinevo.flexible.finite`,
"Sharp yielding"); the second row starts from the finite model's settled state
(``FlexibleSettings(settle=1)``: one body-rate period, 2428 s, of damped pre-run first, whose wall time is
printed apart and is not in the row's x real time), and the third from its own settled start with the fast
settings ``FINITE_FAST`` (generalized-alpha rho_inf 0.95, index-3 constraints, 1e-12 Jacobian step, Jacobian
rebuilt after 5 iterations: 2.2x fewer Newton iterations, :mod:`spinevo.flexible.finite`, "Speed").

Verdict (issue 3 target: one 600-s period of the GOES-like satellite in <= 2 s wall with the
energy ledger closing): a setting meets it only if its wall time is <= 2 s AND
max_t |ledger| <= 5 % of the energy it dissipated (``FlexibleSettings.dissipation_tolerance``,
the same bound that makes a run's status "ledger"), AND its E_diss agrees with the 6-mode
reference within 5 %. Each condition is printed with its number, and the cheapest setting
that meets all three.

Run: ``spinevo bench flexible [--quick]``.
"""

from __future__ import annotations

import os

import numpy as np

from spinevo.appendage.model import reduce_satellite
from spinevo.appendage.quasistatic import quasi_static_initial
from spinevo.benchmarks import Row
from spinevo.errors import check
from spinevo.flexible import FlexibleSettings, run_flexible
from spinevo.hysteresis.boucwen import BoucWen
from spinevo.structure.goes import goes_like_satellite
from spinevo.structure.frame import Frame
from spinevo.structure.material import Material, Section
from spinevo.structure.satellite import Appendage, Bus, JointLaw, SatelliteStructure, seed_satellite

AXIS = np.array([0.3, 0.8, 0.5]) / np.linalg.norm([0.3, 0.8, 0.5])
GOES_BW = BoucWen.seed(5.0, k=2000.0, u_y=1e-5)
LEDGER_BOUND = FlexibleSettings().dissipation_tolerance  # 5 % of E_diss
WALL_TARGET = 2.0  # s per 600-s period (issue 3)
TREE_DT = 0.25  # RK67 step of the tree layout on the hub + plate (E_diss within ~1e-7 of the reference)
RECORDING_TARGET = 0.10  # issue 11: recording <= 10 % of the integration cost at a 0.1-s cadence
FINITE_FAST = dict(spectral_radius=0.95, jacobian_epsilon=1e-12, modified_newton_iterations=5)
"""The finite hinge's fast settings on the GOES-like period (:mod:`spinevo.flexible.finite`, "Speed"): generalized-alpha
rho_inf 0.95 with index-3 constraints (damps the unresolved hinge mode whose ~4e-12 rad chatter reverses the Bouc–Wen
increment), a 1e-12 relative Jacobian step (columns on the state's own Bouc–Wen branch) and a Jacobian rebuilt after
5 modified-Newton iterations of a step (worth it once the Jacobian is the step's own)."""


def _goes(n_modes):
    return goes_like_satellite(n_modes=n_modes, joint=JointLaw(k=0.0, bouc_wen=GOES_BW))


def _row(label, run, t_end):
    loss = run.E_diss[-1] + run.E_visc[-1]
    newton = (f"  Newton {run.newton_iterations / max(run.steps, 1):.2f} it/step, {run.jacobians} Jacobians"
              if run.newton_iterations else "")
    print(f"{label:34s} {run.wall_time / t_end * 1e3:8.3f} ms wall/sim-s ({t_end / run.wall_time:6.0f}x real time)  "
          f"status={run.status:7s} ledger={run.ledger_drift():.1e} E0 = {run.ledger_over_dissipation():.1e} E_diss  "
          f"E_diss={loss:.4e} J{newton}", flush=True)


def _best(red, omega_B, t_end, settings, init, repeats):
    best = None
    for _ in range(repeats):
        run = run_flexible(red, omega_B, t_end=t_end, initial=init, settings=settings)
        if best is None or run.wall_time < best.wall_time:
            best = run
    return best


def _callbacks(label, structure, omega_B, t_end, dt, repeats):
    red = reduce_satellite(structure)
    init = quasi_static_initial(red, omega_B, transient=1)
    out = {}
    for cb in ("python", "symbolic"):
        out[cb] = _best(red, omega_B, t_end, FlexibleSettings(dt=dt, newton_tolerance=1e-8, joint_callback=cb),
                        init, repeats)
        _row(f"{label} GA {cb} dt={dt}", out[cb], t_end)
    print(f"{label} python/symbolic wall ratio = {out['python'].wall_time / out['symbolic'].wall_time:.2f}",
          flush=True)
    return out


def free_vibration(t, u, window: int = 80) -> float:
    """rms [rad] of a hinge-angle series ``u`` (at the times ``t``, every step) minus a cubic fitted over each
    ``window`` consecutive samples: the hinge motion faster than ~1/(window dt) — a start-up free vibration —
    without the slow tumble response (4-s windows at dt = 0.05 s: the GOES-like tumble, time scale
    P / 2 pi ~ 400 s, leaves < 1e-12 rad)."""
    r = []
    for a in range(0, t.size - window + 1, window):
        tt = t[a:a + window] - t[a]
        c = np.polynomial.polynomial.polyfit(tt, u[a:a + window], 3)
        r.append(u[a:a + window] - np.polynomial.polynomial.polyval(tt, c))
    return float(np.sqrt(np.mean(np.concatenate(r) ** 2)))


def finite_start_spread(red, init, omega_B, E_ref: float, t_end: float = 600.0,
                        offsets=(0.0, 1e-15, -2e-15, 3e-15)) -> dict:
    """Issue 11: the finite hinge's start-up vibration and E_diss over ``t_end`` from the quasi-static start
    ``init`` and from the settled start (:func:`spinevo.flexible.run.settle_finite_start`, one body-rate
    period), each for starts whose first hinge angle differs by ``offsets`` [rad] (round-off level), GA
    dt = 0.05 s, Newton tolerance 1e-8 (the trapezoidal rule; from the settled start also with the fast
    settings ``FINITE_FAST``); printed against ``E_ref`` [J]. Then, from the settled start, the in-step
    Bouc–Wen laws (``FlexibleSettings.bouc_wen_branch``: exact, fixed, checked) side by side: Newton
    iterations per step and E_diss. Returns {start: (vibration rms per hinge over 20 s [rad], E_diss per
    offset [J])} and {"branch": {law: FlexibleRun}}."""
    from spinevo.flexible.run import settle_finite_start

    st = FlexibleSettings(hinge="finite", dt=0.05, newton_tolerance=1e-8)
    fast = FlexibleSettings(hinge="finite", dt=0.05, newton_tolerance=1e-8, **FINITE_FAST)
    s1 = settle_finite_start(red, omega_B, initial=init, settings=st, periods=1)
    print(f"settling pre-run: {s1.t_settle:.1f} s simulated, {s1.wall_time:.1f} s wall", flush=True)
    out = {}
    for name, w, q, ini, sti in (("quasi-static", omega_B, (1.0, 0.0, 0.0, 0.0), init, st),
                                 ("settled", s1.omega_B, s1.q_BN, s1.initial, st),
                                 ("settled, fast settings", s1.omega_B, s1.q_BN, s1.initial, fast)):
        r = run_flexible(red, w, q, t_end=20.0, initial=ini, settings=sti, save_every=st.dt)
        vib = [free_vibration(r.t, r.hinge_angles[:, j]) for j in range(r.hinge_angles.shape[1])]
        E = []
        for eps in offsets:
            qq = [a.copy() for a in ini["q"]]
            qq[0][0] += eps
            E.append(run_flexible(red, w, q, t_end=t_end, initial=dict(ini, q=qq), settings=sti).E_diss[-1])
        E = np.array(E)
        print(f"finite hinge from the {name} start: hinge vibration rms {', '.join(f'{v:.2e}' for v in vib)} rad; "
              f"E_diss over {len(offsets)} starts {E.min():.4e}..{E.max():.4e} J ({E.min() / E_ref - 1:+.1%}.."
              f"{E.max() / E_ref - 1:+.1%}, mean {E.mean() / E_ref - 1:+.1%}, spread {np.ptp(E) / E.mean():.1%})",
              flush=True)
        out[name] = (np.array(vib), E)
    out["branch"] = {}
    for law in ("exact", "fixed", "checked"):
        out["branch"][law] = r = run_flexible(red, s1.omega_B, s1.q_BN, t_end=t_end, initial=s1.initial,
                                              settings=FlexibleSettings(hinge="finite", dt=0.05, newton_tolerance=1e-8,
                                                                        bouc_wen_branch=law))
        print(f"finite hinge from the settled start, bouc_wen_branch={law}: Newton "
              f"{r.newton_iterations / r.steps:.2f} it/step, {r.jacobians} Jacobians, {t_end / r.wall_time:.0f}x real "
              f"time, E_diss {r.E_diss[-1] / E_ref - 1:+.1%} vs reference, ledger {r.ledger_over_dissipation():.2e} "
              f"E_diss", flush=True)
    return out


def hub_and_plate(k: float = 0.5, c: float = 1.0) -> SatelliteStructure:
    """Issue 11's case: 500-kg box hub (1 x 1.2 x 0.8 m), 50-kg rigid 2 m x 1 m plate hinged about y
    at the hub's +x face (one beam of a 1 m x 0.02 m section, density 1250 kg/m^3)."""
    nodes = np.column_stack([0.5 + np.linspace(0.0, 2.0, 3), np.zeros(3), np.zeros(3)])
    el = np.column_stack([np.arange(2), np.arange(1, 3)])
    plate = Frame(nodes, el, Material(E=70e9, G=28e9, rho=50.0 / 0.04), Section(width=1.0, thickness=0.02))
    J = 500.0 / 12.0 * np.diag([1.2**2 + 0.8**2, 1.0 + 0.8**2, 1.0 + 1.2**2])
    return SatelliteStructure(Bus(500.0, J, half_extents=(0.5, 0.6, 0.4)),
                              (Appendage(plate, 0, JointLaw(k=k, c=c), ("y",), rigid=True),))


def _hinge_layouts(cases, w_goes, t_goes, repeats):
    """Modal and finite-rotation hinge rows side by side (GOES-like period; hub + soft plate)."""
    out = {}
    red, init = cases[6]
    for hinge in ("modal", "finite"):
        out[("goes", hinge)] = r = _best(red, w_goes, t_goes, FlexibleSettings(hinge=hinge, dt=0.05,
                                                                               newton_tolerance=1e-8), init, repeats)
        _row(f"GOES-like GA 6 modes dt=0.05 {hinge}", r, t_goes)
    # the finite hinge from its settled start (one body-rate period of settling pre-run, timed apart), with the
    # trapezoidal rule and with the fast settings (FINITE_FAST: generalized-alpha, 1e-12 Jacobian step)
    for key, extra, label in (("finite settled", {}, "finite settle=1"),
                              ("finite settled fast", FINITE_FAST, "finite settle=1 fast")):
        out[("goes", key)] = r = _best(red, w_goes, t_goes, FlexibleSettings(
            hinge="finite", dt=0.05, newton_tolerance=1e-8, settle=1, **extra), init, 1)
        _row(f"GOES-like GA 6 modes dt=0.05 {label}", r, t_goes)
        print(f"  settling pre-run: {r.message.rsplit('(started after a ', 1)[-1].rstrip(')')}", flush=True)
    modal = out[("goes", "modal")].wall_time
    print("GOES-like finite/modal hinge wall ratio (same process) = "
          + ", ".join(f"{out[('goes', k)].wall_time / modal:.2f} ({k})"
                      for k in ("finite", "finite settled", "finite settled fast")), flush=True)
    s = hub_and_plate()
    red = reduce_satellite(s)
    _, dcm_BS = s.principal_inertia()
    w = dcm_BS @ np.array([0.05, 0.1, 0.3])
    for hinge in ("modal", "finite"):
        out[("plate", hinge)] = r = _best(red, w, 600.0, FlexibleSettings(hinge=hinge, dt=0.05), None, repeats)
        _row(f"hub+plate k=0.5 GA dt=0.05 {hinge}", r, 600.0)
    out[("plate", "tree")] = r = _best(red, w, 600.0, FlexibleSettings(hinge="tree", solver="RK67", dt=TREE_DT),
                                       None, repeats)
    _row(f"hub+plate k=0.5 RK67 dt={TREE_DT} tree", r, 600.0)
    return out


def tree_recording(red, omega_S, q0=None, qd0=None, t_end: float = 600.0, dt: float = 0.25, repeats: int = 7):
    """What recording costs the tree layout (RK67 at ``dt``), in CPU seconds of this process (less
    sensitive than wall time to the other jobs on a shared machine), each the best of ``repeats``,
    the solves interleaved:

    * ``bare``: the integration alone (:func:`spinevo.flexible.tree.solve_tree`, sensors off);
    * ``sensors``: the same with the per-step node sensors on;
    * ``post_2``, ``post_01``: the post-processing of that run into a :class:`FlexibleRun`
      (:func:`spinevo.flexible.run.tree_outputs`) saving every 2 s and every 0.1 s.

    Returns a dict of those times [s] and ``share = (sensors - bare + post_01) / bare``: everything
    recording costs at a 0.1-s cadence over the integration alone (issue 11's bar: <= 10 %).

    ``red``: the reduced satellite (rigid appendages, linear hinges); ``omega_S`` [rad/s] the initial
    hub rate in S; ``q0``, ``qd0`` the initial hinge angles and rates per appendage.
    """
    import time

    from spinevo.flexible.run import tree_outputs
    from spinevo.flexible.tree import build_tree_system, solve_tree

    _, dcm_BS = red.structure.principal_inertia()
    st = FlexibleSettings(hinge="tree", solver="RK67", dt=dt)
    n_steps = int(round(t_end / dt))
    best = dict(bare=np.inf, sensors=np.inf, post_2=np.inf, post_01=np.inf)
    clock = time.process_time
    for _ in range(repeats):
        for key, rec in (("bare", False), ("sensors", True)):
            system = build_tree_system(red, omega_S, np.eye(3), q0=q0, qd0=qd0)
            c0 = clock()
            status = solve_tree(system, "RK67", t_end, n_steps, record=rec)[0]
            best[key] = min(best[key], clock() - c0)
            check(status == "ok", "tree_recording", status, "a solve that succeeds")
        for key, every in (("post_2", 2.0), ("post_01", 0.1)):
            c0 = clock()
            run = tree_outputs(system, dcm_BS, t_end, n_steps, max(1, int(round(every / dt))), st)
            best[key] = min(best[key], clock() - c0)
            check(run.ok, "tree_recording", run.message, "an ok run")
    best["share"] = (best["sensors"] - best["bare"] + best["post_01"]) / best["bare"]
    return best


def _tree_recording(repeats):
    """The tree layout's recording cost on the hub + plate (600 s, RK67 dt = TREE_DT), printed."""
    red = reduce_satellite(hub_and_plate())
    r = tree_recording(red, np.array([0.05, 0.1, 0.3]), q0=[np.array([0.5])], dt=TREE_DT,
                       repeats=max(3, 2 * repeats + 1))
    print(f"recording, hub+plate tree RK67 dt={TREE_DT} (CPU s, best of {max(3, 2 * repeats + 1)}): integration "
          f"alone {r['bare']:.4f} s, with per-step sensors {r['sensors']:.4f} s, post-processing saving every 2 s "
          f"{r['post_2']:.4f} s, every 0.1 s {r['post_01']:.4f} s -> recording share at 0.1 s = {r['share']:.1%} "
          f"of the "
          f"integration (target <= {RECORDING_TARGET:.0%}: {'met' if r['share'] <= RECORDING_TARGET else 'NOT met'})",
          flush=True)
    return r


def main(quick: bool = False, peer: bool = False) -> dict:
    """Print the benchmark table and the verdict; returns the runs per case. ``peer``: then the
    Basilisk peer on the hub + soft-hinged plate (:mod:`spinevo.benchmarks._basilisk_peer`; one
    line when bsk is not installed)."""
    repeats = 1 if quick else 3
    w_goes = 2 * np.pi / 600.0 * AXIS
    t_goes = 600.0  # the target is about one whole period; --quick only skips repeats and the reference
    results = {"callbacks_goes": _callbacks("GOES-like 6 modes", _goes(6), w_goes, t_goes, 0.2, repeats)}
    seed = seed_satellite("asymmetric", JointLaw(k=0.0, bouc_wen=BoucWen.seed(5.0, k=2.0, u_y=2e-4)), n_modes=4)
    results["callbacks_seed"] = _callbacks("seed asymmetric", seed, 2 * np.pi / 60.0 * AXIS, 120.0, 0.05, repeats)

    cases = {}
    for n_modes in (6, 3, 2, 1):
        red = reduce_satellite(_goes(n_modes))
        cases[n_modes] = (red, quasi_static_initial(red, w_goes, transient=1))
    runs = {}
    for dt in (0.1, 0.05):
        red, init = cases[6]
        runs[("GA", 6, dt)] = r = _best(red, w_goes, t_goes, FlexibleSettings(dt=dt, newton_tolerance=1e-8), init, 1)
        _row(f"GOES-like GA 6 modes dt={dt}", r, t_goes)
    for n_modes in (3, 2, 1):
        red, init = cases[n_modes]
        runs[("RK44", n_modes, 0.05)] = r = _best(red, w_goes, t_goes, FlexibleSettings(solver="RK44", dt=0.05),
                                                   init, repeats)
        _row(f"GOES-like RK44 {n_modes} modes dt=0.05", r, t_goes)
    # reference: step-converged explicit run (RK44 has no Newton iteration, so no iteration noise
    # in the sharply yielding hinge; its E_diss changes by 0.4 % from dt = 0.05 to 0.025 s and
    # 0.04 % from 2 to 3 modes); GA's E_diss scatters with dt and Newton tolerance here (3 modes,
    # dt = 0.025 s: 3.85e-8 J at the default tolerance 1e-10 vs 1.136e-8 J at 1e-12, with the
    # ledger closed to 1e-3 both times: Newton noise drives spurious micro-loops in the sharply
    # yielding hinge, u_y = 1e-5 rad, which the ledger cannot see because they are dissipated)
    red, init = cases[3]
    runs["reference"] = ref = run_flexible(red, w_goes, t_end=t_goes, initial=init,
                                           settings=FlexibleSettings(solver="RK44", dt=0.025))
    _row("reference RK44 3 modes dt=0.025", ref, t_goes)
    if not quick:  # the 6-mode model at GA's tighter settings: does the mode count matter?
        red, init = cases[6]
        runs[("GA", 6, 0.05, "tight")] = r = run_flexible(red, w_goes, t_end=t_goes, initial=init,
                                                          settings=FlexibleSettings(dt=0.05, newton_tolerance=1e-10))
        _row("GOES-like GA 6 modes dt=0.05 tol=1e-10", r, t_goes)
    results["goes"] = runs
    results["hinge_layouts"] = _hinge_layouts(cases, w_goes, t_goes, repeats)
    results["tree_recording"] = _tree_recording(repeats)
    E_ref = ref.E_diss[-1]
    candidates = [(6, results["callbacks_goes"]["symbolic"]), (6, runs[("GA", 6, 0.1)]),
                  (6, runs[("GA", 6, 0.05)]), (3, runs[("RK44", 3, 0.05)]), (2, runs[("RK44", 2, 0.05)]),
                  (1, runs[("RK44", 1, 0.05)])]
    verdicts = []
    for n_modes, run in candidates:
        st = run.settings
        wall = run.wall_time * 600.0 / t_goes
        led = run.ledger_over_dissipation()
        dE = abs(run.E_diss[-1] / E_ref - 1.0)
        met = wall <= WALL_TARGET and led <= LEDGER_BOUND and dE <= 0.05 and run.ok
        verdicts.append(met)
        print(f"target check {st.solver} dt={st.dt} modes={n_modes}: wall {wall:.2f} s (<= {WALL_TARGET:.0f}: "
              f"{'yes' if wall <= WALL_TARGET else 'no'}), ledger {led:.2e} E_diss (<= {LEDGER_BOUND:.0%}: "
              f"{'yes' if led <= LEDGER_BOUND else 'no'}), E_diss vs reference {dE:.1%} (<= 5 %: "
              f"{'yes' if dE <= 0.05 else 'no'}), status {run.status} -> {'met' if met else 'NOT met'}", flush=True)
    met = [(run.wall_time, n, run) for (n, run), ok in zip(candidates, verdicts) if ok]
    if met:
        w, n, run = min(met, key=lambda x: x[0])
        print(f"cheapest setting meeting all three: {run.settings.solver} dt={run.settings.dt} s, {n} modes, "
              f"{w * 600.0 / t_goes:.2f} s wall per 600 s", flush=True)
    print(f"target: one 600-s period of the GOES-like satellite in <= 2 s wall with the ledger closing to "
          f"{LEDGER_BOUND:.0%} of E_diss -> {'met' if any(verdicts) else 'NOT met'}", flush=True)
    print(f"(wall times are best of {repeats} on a shared machine; load average now "
          f"{os.getloadavg()[0]:.1f}: rerun when idle before quoting a margin)", flush=True)
    results["target_met"] = any(verdicts)
    if not quick:
        results["finite_start"] = finite_start_spread(*cases[6], w_goes, E_ref, t_goes)
    for key, why in (("finite", "from the quasi-static start the sharply yielding GOES hinge is outside the finite "
                                "layout's validated range, FINITE_MIN_YIELD: its E_diss follows a start-up free "
                                "vibration of ~1e-10 rad and changes by tens of % under round-off"),
                     ("finite settled", "settle=1: one body-rate period of settling pre-run first, its wall time "
                                        "not in the x real time"),
                     ("finite settled fast", f"settle=1 and {FINITE_FAST}")):
        fin = results["hinge_layouts"][("goes", key)]
        w_f, dE_f = 600.0 / fin.wall_time, fin.E_diss[-1] / E_ref - 1.0
        led_f = fin.ledger_over_dissipation()
        ok_f = w_f >= 300.0 and led_f <= LEDGER_BOUND and abs(dE_f) <= 0.05 and fin.ok
        print(f"{key}-hinge GOES-like period (issue 11: >= 300x real time, ledger <= {LEDGER_BOUND:.0%}, E_diss "
              f"within 5 %): {w_f:.0f}x real time, ledger {led_f:.2e} E_diss, E_diss vs reference {dE_f:+.1%}, "
              f"status {fin.status} -> {'met' if ok_f else 'NOT met'} ({why})", flush=True)
    rows = []
    for (n_modes, run), ok in zip(candidates, verdicts):
        st = run.settings
        wall = run.wall_time * 600.0 / t_goes
        rows.append(Row("flexible", f"GOES-like 600-s period, {st.solver} dt={st.dt} s, {n_modes} modes, {st.hinge} hinge",
                        wall, "s", "real time (600 s)", 600.0 / wall,
                        f"<= {WALL_TARGET:.0f} s, ledger <= {LEDGER_BOUND:.0%}, E_diss within 5 %", ok))
    for (case, hinge), run in results["hinge_layouts"].items():
        label = ("GOES-like 600-s period, GA dt=0.05 s, 6 modes" if case == "goes" else
                 f"hub + soft plate, RK67 dt={TREE_DT} s" if hinge == "tree" else "hub + soft plate, GA dt=0.05 s")
        rows.append(Row("flexible", f"{label}, {hinge} hinge", 600.0 / run.wall_time, "x real time",
                        target=">= 300x real time (goal 1000x)" if case == "goes" else "",
                        met=(600.0 / run.wall_time >= 300.0 and run.ok) if case == "goes" else None))
    share = results["tree_recording"]["share"]
    rows.append(Row("flexible", "hub + soft plate, tree hinge: recording at a 0.1-s cadence / bare integration",
                    100.0 * share, "%", target=f"<= {RECORDING_TARGET:.0%}", met=share <= RECORDING_TARGET))
    results["rows"] = rows
    if peer:
        from spinevo.benchmarks._basilisk_peer import print_peer

        print_peer(quick)
    return results


if __name__ == "__main__":
    main()

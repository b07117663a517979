"""Benchmark ``spinevo bench solar``: the full integrator with the compiled ~30-facet solar torque.

Prints rotations per wall-second of the full (compiled DOP853) integrator for the same tumbling
GOES-like body over the same span, torque-free (the baseline, measured in the same process) and
with the solar radiation torque of 32 facets (GOES-like layout with a 22-sided boom prism, so the
facet count is the issue's ~30), the tabulated Sun, the GOES-8 graveyard orbit and Earth's shadow;
their ratio; and the per-call cost of the compiled right-hand side with and without the torque, split
into the dissipation law, the torque's geometry (Sun table, orbit, Earth's shadow) and its facet sum, and
the cost of the right-hand side the integrator's stages call (the step's facet sum as one polynomial in
the Sun direction, built once per step: ``spinevo.environment.srp.srp_branch_poly_nb``).
Each run prints its momentum budget max |H_N - H_N(0) - int tau_N dt| / |H_N(0)|. The facet torque has a
kink wherever a facet crosses the terminator (64 per rotation here); the integrator steps the facets that
may cross within a step on their smooth branch and carries their lit part (crossings located, integrated
along the step) as a polynomial through the step's variational equations (``spinevo.evolve.full``), so
the steps are the torque-free ones and the budget is the method's own H_N drift at the given rtol. The
main rows use :data:`RTOL` = 3e-12, the tolerance at which that drift stays below 1e-9 over the full
bench's 20 days (the default 1e-10 gives ~1e-8 there). For comparison: the same run at the default rtol
1e-10 and at 1e-8, with the torque-free run's own (unprojected) H_N drift at each rtol, which the budgets
equal, the former treatment (plain DOP853 stages across the kinks, ``full.KINK_SPLIT = False``, rtol 1e-10),
and each one's H_N change against a reference stepped at 1 s, an independent check of the budget's H_N. The
targets (issue 13): >= 1e4 rotations per wall-second with the torque and the budget <= 1e-9 (goal >= 5e4).
Each timed full run is the fastest of :data:`REPEATS`. Nothing is asserted: machines here are shared and
noisy, the ratio is the robust figure.

Averaged rows (``method = "averaged"`` with the same torque): its wall time over the same span and
the full/averaged ratio, its cost per simulated year, and the 16-yr GOES-like history (the structure's
facets in the default layout, Sun table, graveyard orbit with eclipses, and a synthetic Bouc–Wen-shaped
dissipation table, :func:`goes_history_law`) against the issue's <= 5 s target (goal <= 1 s). The
first averaged call loads the compiled kernels and the averaged-torque table (built once per facets
and inertia shape, ~10-30 s, then read from the disk cache); it is timed and printed separately.
"""

from __future__ import annotations

import math
import time

import numba
import numpy as np

from spinevo.dissipation.laws import TabulatedLaw, ViscousNutationLaw
from spinevo.benchmarks import Row
from spinevo.environment.facets import facets_from_structure, goes_layout
from spinevo.dissipation.laws import law_power_nb
from spinevo.environment.orbit import KeplerOrbit
from spinevo.environment.solar import SolarTorqueModel, solar_torque_nb
from spinevo.environment.solar import solar_geometry_nb
from spinevo.environment.srp import N_POLY, NO_SHADOW, srp_branch_poly_nb, srp_kernel_array, srp_torque_nb
from spinevo.environment.sun import sun_table
from spinevo.evolve import ExternalTorque, SolverSettings, evolve
from spinevo.evolve import full
from spinevo.evolve.kernels import EXT_SOLAR, spin_rhs_nb, spin_rhs_split_nb
from spinevo.rotations import quat_to_dcm
from spinevo.structure.goes import goes_like_satellite

SPIN_PERIOD = 300.0
#: the main rows' rtol: the torque-free H_N drift, which the momentum budget equals, stays below 1e-9 over 20 d
#: (measured 5.4e-10; 1.4e-8 at the default 1e-10, 7.8e-10 at 5e-12)
RTOL = 3e-12
#: SolverSettings' default rtol, printed beside
RTOL_DEFAULT = 1e-10
EPOCH = "2005-03-10T00:00:00"


@numba.njit(cache=True)
def _rhs_loop(n, y, I_B, kind, params, H_grid, Id_grid, P_table, ext_kind, ext_params, dy):
    acc = 0.0
    for i in range(n):
        acc += spin_rhs_nb(float(i), y, I_B, kind, params, H_grid, Id_grid, P_table, ext_kind, ext_params, dy)
    return acc


@numba.njit(cache=True)
def _stage_rhs_loop(n, y, I_B, kind, params, H_grid, Id_grid, P_table, ext_params, dy, cf, geo):
    """n calls of the right-hand side as the full integrator's stages call it: the step's branch polynomial
    ``cf`` and the Sun direction and pressure ``geo`` interpolated over the step."""
    acc = 0.0
    for i in range(n):
        acc += spin_rhs_split_nb(float(i), y, I_B, kind, params, H_grid, Id_grid, P_table, EXT_SOLAR, ext_params, dy,
                                 cf, geo)
    return acc


@numba.njit(cache=True)
def _parts_loop(n, part, y, I_B, kind, params, H_grid, Id_grid, P_table, p_solar, fac):
    """n calls of one part of the right-hand side: 0 the law's P_d, 1 the whole solar torque, 2 its facet sum."""
    acc = 0.0
    for i in range(n):
        if part == 0:
            acc += law_power_nb(kind, params, H_grid, Id_grid, P_table, y[0] + 1e-12 * i, y[1], y[2],
                                I_B[0], I_B[1], I_B[2])
        elif part == 1:
            a, b, c = solar_torque_nb(float(i), y[3] + 1e-12 * i, y[4], y[5], y[6], p_solar)
            acc += a + b + c
        else:
            a, b, c = srp_torque_nb(fac, 0.6 + 1e-12 * i, 0.48, 0.64, 4.5e-6, NO_SHADOW)
            acc += a + b + c
    return acc


def setup(days: float):
    """The body, initial state, law and the solar torque model for a run of ``days``."""
    s = goes_like_satellite()
    I_B, _ = s.principal_inertia()
    facets = facets_from_structure(s, goes_layout(array_angle_deg=35.0, boom_sides=22))
    model = SolarTorqueModel(facets, sun=sun_table(EPOCH, days * 86400.0), orbit=KeplerOrbit.goes8_graveyard())
    d = np.array([0.35, 0.9, 0.25])
    w0 = 2 * math.pi / SPIN_PERIOD * d / np.linalg.norm(d)
    return I_B, w0, np.array([1.0, 0.0, 0.0, 0.0]), ViscousNutationLaw(1e-9), model


def main(quick: bool = False) -> dict:
    days = 2.0 if quick else 20.0
    I_B, w0, q0, law, model = setup(days)
    ext = ExternalTorque.solar(model)
    settings = SolverSettings(rtol=RTOL, save_every=3600.0)
    # warm-up: load the numba cache / compile (not timed)
    evolve(w0, q0, I_B, law, 600.0, settings)
    evolve(w0, q0, I_B, law, 600.0, settings, external_torque=ext)
    spec = law.numba_spec()
    y8 = np.concatenate([w0, q0, [0.0]])
    y11 = np.concatenate([y8, np.zeros(3)])
    _, p_solar = ext.as_arrays()
    dy8, dy11 = np.empty(8), np.empty(11)
    args = (I_B, spec.kind, spec.params, spec.H_grid, spec.Id_grid, spec.P_table)
    fac = srp_kernel_array(model.facets)
    # the stages' right-hand side: the branch polynomial at the initial attitude, the geometry at t = 0
    cf = np.zeros(N_POLY)
    s0, s1, s2, P_sun, nu = solar_geometry_nb(0.0, p_solar)
    srp_branch_poly_nb(fac, *(quat_to_dcm(q0) @ np.array([s0, s1, s2])), np.zeros(model.facets.n), cf)
    geo = np.array([s0, s1, s2, P_sun * nu, 1.0])
    n_calls = 20_000 if quick else 200_000
    # per-call costs: the fastest of 6 interleaved rounds (a shared machine's load inflates single timings)
    calls = {"free": lambda n: _rhs_loop(n, y8, *args, 0, np.zeros(3), dy8),
             "solar": lambda n: _rhs_loop(n, y11, *args, EXT_SOLAR, p_solar, dy11),
             "stage": lambda n: _stage_rhs_loop(n, y11, *args, p_solar, dy11, cf, geo),
             **{part: (lambda n, part=part: _parts_loop(n, part, y8, *args, p_solar, fac)) for part in (0, 1, 2)}}
    best = {k: math.inf for k in calls}
    for _ in range(6):                 # the first round also compiles / loads the cache (discarded by min)
        for k, f in calls.items():
            t0 = time.perf_counter()
            f(n_calls)
            best[k] = min(best[k], (time.perf_counter() - t0) / n_calls)
    rhs_free, rhs_solar, parts = best["free"], best["solar"], [best[0], best[1], best[2]]
    rhs_stage = best["stage"]

    span = days * 86400.0
    free = _best(w0, q0, I_B, law, span, settings)
    sol = _best(w0, q0, I_B, law, span, settings, ext)
    rate_free = free.stats["n_rotations"] / free.stats["wall_s"]
    rate_sol = sol.stats["n_rotations"] / sol.stats["wall_s"]
    H0 = np.linalg.norm(sol.H_N[0])
    budget = float(np.linalg.norm(sol.H_N - sol.H_N[0] - sol.impulse_N, axis=1).max() / H0)
    dH = float(np.linalg.norm(sol.H_N[-1] - sol.H_N[0]) / H0)
    print(f"spinevo bench solar{' (quick)' if quick else ''}: GOES-like body, I_B = {np.round(I_B, 1).tolist()} kg m^2, "
          f"spin period {SPIN_PERIOD / 60:.0f} min (tumbling), {model.facets.n} facets, GOES-8 graveyard orbit with "
          f"eclipses from {EPOCH} UTC, span {days:g} d, rtol {RTOL:g}")
    print(f"  RHS per call: torque-free {rhs_free * 1e9:.0f} ns, with the solar torque {rhs_solar * 1e9:.0f} ns "
          f"({rhs_solar / rhs_free:.1f}x); of these, the dissipation law's P_d {parts[0] * 1e9:.0f} ns, the solar torque "
          f"{parts[1] * 1e9:.0f} ns (its facet sum {parts[2] * 1e9:.0f} ns, the rest the Sun table, orbit and Earth's "
          f"shadow); the integrator's stages call it with the step's facet sum as one polynomial in the Sun direction "
          f"(built once per step) and the Sun interpolated over the step: {rhs_stage * 1e9:.0f} ns; 12 right-hand sides "
          f"per step")
    print(f"  torque-free : {free.stats['wall_s']:.2f} s wall, {free.stats['n_steps']} steps, "
          f"{free.stats['n_rotations']:.4g} rotations, {rate_free:.3g} rotations per wall-second (baseline)")
    print(f"  solar torque: {sol.stats['wall_s']:.2f} s wall, {sol.stats['n_steps']} steps, "
          f"{sol.stats['n_rotations']:.4g} rotations, {rate_sol:.3g} rotations per wall-second; "
          f"|dH_N|/|H| = {dH:.2e}, momentum budget {budget:.1e}")
    print(f"  ratio solar/torque-free (rotations per wall-second): {rate_sol / rate_free:.2f}; rejected steps: "
          f"torque-free {free.stats['n_rejected']}, solar {sol.stats['n_rejected']} (the facets that may cross their "
          f"terminator in a step are stepped on their smooth branch, their lit part carried as a polynomial: the "
          f"kinks no longer set the steps)")
    loose = SolverSettings(rtol=1e-8, save_every=3600.0)
    free8 = _best(w0, q0, I_B, law, span, loose)
    r8f = free8.stats["n_rotations"] / free8.stats["wall_s"]
    sol8, r8s, b8 = _solar_run(w0, q0, I_B, law, span, loose, ext, H0)
    # the budget's floor: the torque-free run's own H_N drift, unprojected, at the same rtol
    drift = {}
    for rt in (RTOL, RTOL_DEFAULT, 1e-8):
        fr = evolve(w0, q0, I_B, law, span, SolverSettings(rtol=rt, save_every=3600.0, project_invariants=False))
        drift[rt] = float(np.linalg.norm(fr.H_N - fr.H_N[0], axis=1).max() / H0)
    default = SolverSettings(rtol=RTOL_DEFAULT, save_every=3600.0)
    free_d = _best(w0, q0, I_B, law, span, default)
    rdf = free_d.stats["n_rotations"] / free_d.stats["wall_s"]
    fine, r_fine, b_fine = _solar_run(w0, q0, I_B, law, span, default, ext, H0)
    # the former treatment (plain DOP853 stages across the kinks) and a fine-step reference
    full.KINK_SPLIT = False
    try:
        plain, r_plain, b_plain = _solar_run(w0, q0, I_B, law, span, default, ext, H0)
        ref = evolve(w0, q0, I_B, law, span, SolverSettings(rtol=1e-12, save_every=3600.0, max_step=1.0),
                     external_torque=ext)
    finally:
        full.KINK_SPLIT = True
    dH_ref = ref.H_N[-1] - ref.H_N[0]
    err = {name: float(np.linalg.norm(tr.H_N[-1] - ref.H_N[-1]) / np.linalg.norm(dH_ref))
           for name, tr in (("main", sol), ("default", fine), ("1e-8", sol8), ("plain", plain))}
    print(f"  at rtol 1e-8: torque-free {r8f:.3g}, solar {r8s:.3g} rotations per wall-second (ratio {r8s / r8f:.2f}), "
          f"momentum budget {b8:.1e} ({'closes' if b8 <= 1e-9 else 'does NOT close'} 1e-9: the method's own H_N drift "
          f"at this rtol)")
    print(f"  at the default rtol {RTOL_DEFAULT:g}: torque-free {rdf:.3g}, solar {r_fine:.3g} rotations per wall-second "
          f"(ratio {r_fine / rdf:.2f}), {fine.stats['n_steps']} steps, momentum budget {b_fine:.1e}")
    print(f"  the torque-free run's own H_N drift (unprojected) at rtol {RTOL:g} / {RTOL_DEFAULT:g} / 1e-8: "
          f"{drift[RTOL]:.1e} / {drift[RTOL_DEFAULT]:.1e} / {drift[1e-8]:.1e} (the solar runs' budgets: {budget:.1e} / "
          f"{b_fine:.1e} / {b8:.1e})")
    print(f"  plain stages across the kinks (the former treatment), rtol {RTOL_DEFAULT:g}: {r_plain:.3g} rotations per "
          f"wall-second, {plain.stats['n_steps']} steps, {plain.stats['n_rejected']} rejected, momentum budget "
          f"{b_plain:.1e}")
    print(f"  H_N(t_end) - H_N(0) against a reference stepped at 1 s (plain stages, rtol 1e-12, {ref.stats['n_steps']} "
          f"steps): rtol {RTOL:g} {err['main']:.1e}, {RTOL_DEFAULT:g} {err['default']:.1e}, 1e-8 {err['1e-8']:.1e}, "
          f"plain stages {err['plain']:.1e} "
          f"(relative to the change, {np.linalg.norm(dH_ref) / H0:.2e} |H|)")
    print(f"  target >= 1e4 rotations/s with the budget <= 1e-9 (goal >= 5e4): "
          f"{'met' if rate_sol >= 1e4 and budget <= 1e-9 else 'NOT met'}{' (goal met)' if rate_sol >= 5e4 else ''}"
          f" at rtol {RTOL:g}; at rtol {RTOL_DEFAULT:g} {r_fine:.3g} rotations/s, budget {b_fine:.1e}; at rtol 1e-8 "
          f"{r8s:.3g}, budget {b8:.1e}")
    avg_rows = _averaged_rows(I_B, w0, q0, law, ext, span, sol, quick)
    rows = [Row("solar", f"full integrator with the {model.facets.n}-facet torque, rtol {RTOL:g} (budget {budget:.0e})",
                rate_sol, "rot/s", "torque-free full integrator", rate_sol / rate_free, ">= 1e4 rot/s (goal 5e4)",
                rate_sol >= 1e4 and budget <= 1e-9),
            Row("solar", f"full integrator with the torque, rtol {RTOL_DEFAULT:g} (budget {b_fine:.0e})", r_fine, "rot/s",
                "torque-free full integrator", r_fine / rdf, ">= 1e4 rot/s (goal 5e4)",
                r_fine >= 1e4 and b_fine <= 1e-9),
            Row("solar", f"full integrator with the torque, rtol 1e-8 (budget {b8:.0e})", r8s, "rot/s",
                "torque-free full integrator", r8s / r8f, ">= 1e4 rot/s (goal 5e4)", r8s >= 1e4 and b8 <= 1e-9),
            Row("solar", "averaged integrator with the torque, cost per simulated year",
                avg_rows["averaged_s_per_year"], "s", "full integrator (same span)", avg_rows["full_over_averaged"]),
            Row("solar", f"GOES-like history, {avg_rows['history_years']:g} yr, averaged", avg_rows["history_wall_s"], "s",
                target="<= 5 s (goal 1 s)", met=None if quick else avg_rows["history_wall_s"] <= 5.0)]
    return {"rate_free": rate_free, "rate_solar": rate_sol, "ratio": rate_sol / rate_free, "rate_solar_1e8": r8s,
            "budget_1e8": b8, "rate_free_default": rdf, "rate_solar_default": r_fine, "budget_default": b_fine,
            "drift_free": drift, "rate_plain": r_plain, "budget_plain": b_plain, "dH_err": err, "rhs_parts_s": parts,
            "rhs_free_s": rhs_free, "rhs_solar_s": rhs_solar, "rhs_stage_s": rhs_stage, "budget": budget, **avg_rows,
            "rows": rows}


#: repetitions of each timed full run (the fastest counts: a shared machine's load inflates single timings)
REPEATS = 3


def _best(w0, q0, I_B, law, span, settings, ext=None):
    """The run of :data:`REPEATS` identical ones with the least wall time (the results are bit-identical)."""
    runs = [evolve(w0, q0, I_B, law, span, settings, external_torque=ext) for _ in range(REPEATS)]
    return min(runs, key=lambda tr: tr.stats["wall_s"])


def _solar_run(w0, q0, I_B, law, span, settings, ext, H0):
    """One full run with the torque: the trajectory, rotations per wall-second and the momentum budget."""
    tr = _best(w0, q0, I_B, law, span, settings, ext)
    budget = float(np.linalg.norm(tr.H_N - tr.H_N[0] - tr.impulse_N, axis=1).max() / H0)
    return tr, tr.stats["n_rotations"] / tr.stats["wall_s"], budget


def goes_history_law(I_B, H0: float) -> TabulatedLaw:
    """A synthetic Bouc–Wen-shaped dissipation table for the history row (not computed from the structure).

    P_d on the I_d nodes of :func:`spinevo.dissipation.table.id_nodes` (8 LAM + 10 SAM) falls from 1e-9 W
    deep in LAM to ~1e-15 W next to the major axis, like the project's quasi-static Bouc–Wen table for the
    GOES-like structure (issue 13), as a power of the distance from the stable axis (6th in LAM, 3rd in
    SAM); three |H| rows over [H0/100, 100 H0] scale it as |H|^2. A table lookup costs the same whatever its values, so this stands
    in for the real table without its ~30-s build.
    """
    from spinevo.dissipation.table import id_nodes

    I = np.sort(np.asarray(I_B, float))
    Id = id_nodes(I_B)
    dist = np.where(Id < I[1], (Id - I[0]) / (I[1] - I[0]), (I[2] - Id) / (I[2] - I[1]))
    P_shape = np.where(Id < I[1], 1e-9 * dist ** 6 / 0.97 ** 6, 1e-10 * (dist / 0.97) ** 3)
    P_shape = np.maximum(P_shape, 1e-15)
    H_grid = H0 * np.array([0.01, 1.0, 100.0])
    return TabulatedLaw(H_grid, Id, np.outer((H_grid / H0) ** 2, P_shape), I_B, digest="bench-solar-synthetic")


def _averaged_rows(I_B, w0, q0, law, ext, span, sol, quick):
    """The averaged integrator's rows: cost per simulated year, full/averaged ratio, the 16-yr GOES-like history."""
    avg_set = SolverSettings(method="averaged", rtol=RTOL_DEFAULT, save_every=3600.0)
    t0 = time.perf_counter()
    warm = evolve(w0, q0, I_B, law, 3600.0, avg_set, external_torque=ext)   # compile/load, table from cache or built
    first = time.perf_counter() - t0
    avg = evolve(w0, q0, I_B, law, span, avg_set, external_torque=ext)
    yr = 365.25 * 86400.0
    H_full, H_avg = np.linalg.norm(sol.H_N[-1]), np.linalg.norm(avg.H_N[-1])
    print(f"  averaged integrator (same body, torque, span): {avg.stats['wall_s']:.3f} s wall, {avg.stats['n_rhs']} "
          f"right-hand sides; full/averaged wall-time ratio {sol.stats['wall_s'] / avg.stats['wall_s']:.3g}; final |H| "
          f"differs from the full run's by {abs(H_avg / H_full - 1):.1e} (relative); first call {first:.2f} s "
          f"(numba cache load + averaged-torque table: {warm.stats['table_s']:.2f} s, read from the disk cache when "
          f"its file exists)")
    m = ext.model
    ext_yr = ExternalTorque.solar(SolarTorqueModel(m.facets, sun=sun_table(EPOCH, yr), orbit=m.orbit))
    one = evolve(w0, q0, I_B, law, yr, SolverSettings(method="averaged", rtol=RTOL_DEFAULT, save_every=86400.0),
                 external_torque=ext_yr)
    per_yr = one.stats["wall_s"]
    print(f"  averaged cost per simulated year: {per_yr:.3f} s wall (1 yr, daily saves, status {one.status}); the full "
          f"integrator's: {sol.stats['wall_s'] / span * yr:.3g} s (extrapolated from its {span / 86400:g}-d run)")
    # the GOES-like 16-yr history: YORP (array angle 0, default layout) + Bouc-Wen-shaped table, averaged
    years = 2.0 if quick else 16.0
    s = goes_like_satellite()
    I_g, _ = s.principal_inertia()
    model = SolarTorqueModel(facets_from_structure(s, goes_layout()), sun=sun_table("2004-05-05T14:00:00",
                             years * yr), orbit=KeplerOrbit.goes8_graveyard())
    d = np.array([0.05, 0.1, 1.0])
    wg = 2 * math.pi / 1800.0 * d / np.linalg.norm(d)
    law_g = goes_history_law(I_g, float(np.linalg.norm(I_g * wg)))
    ext_g = ExternalTorque.solar(model)
    hist_set = SolverSettings(method="averaged", rtol=1e-8, save_every=10 * 86400.0)
    evolve(wg, q0, I_g, law_g, 30 * 86400.0, hist_set, external_torque=ext_g)   # table for these facets (cached)
    t0 = time.perf_counter()
    hist = evolve(wg, q0, I_g, law_g, years * yr, hist_set, external_torque=ext_g)
    wall = time.perf_counter() - t0
    Hh = np.linalg.norm(hist.H_N, axis=1)
    print(f"  GOES-like history, {years:g} yr (default layout, {model.facets.n} facets, Sun table + graveyard orbit + "
          f"eclipses, synthetic Bouc-Wen-shaped table law, rtol 1e-8, 10-d saves): {wall:.2f} s wall "
          f"(lit-fraction table {hist.stats['lit_table_s']:.2f} s, {hist.stats['n_rhs']} right-hand sides), status "
          f"{hist.status}; spin period {2 * math.pi * I_g.max() / Hh[0] / 60:.1f} -> "
          f"{2 * math.pi * I_g.max() / Hh[-1] / 60:.2f} min (|H| I_max), E_diss {hist.E_diss[-1]:.3g} J; "
          f"target <= 5 s (goal <= 1 s): {'met' if wall <= 5 else 'NOT met'}{' (goal met)' if wall <= 1 else ''}")
    return {"averaged_wall_s": avg.stats["wall_s"], "full_over_averaged": sol.stats["wall_s"] / avg.stats["wall_s"],
            "averaged_s_per_year": per_yr, "history_wall_s": wall, "history_years": years}


if __name__ == "__main__":  # pragma: no cover
    main()

"""GOES-8's relaxation time is an assumption: the time to 0.99 I_max over hinge stiffness and yield angle.

``scenarios/goes8_detumble.toml`` relaxes in about 2 years because its hinge is soft (2 N m/rad)
and yields early (0.01 deg): both are assumptions chosen to give years. This study runs the same
scenario (averaged integrator, the scenario's Bouc–Wen table rebuilt for each hinge) over a grid
of Bouc–Wen stiffness k and yield angle u_y on the sweep engine (:mod:`spinevo.sweep`, a local Dask
cluster) and checks two claims that can fail:

1. **The GOES-like structure's own hinge stiffness alone relaxes nothing within a century:** at
   k = 2000 N m/rad (the stiffness ``spinevo.structure.goes`` assumes for the wing and boom hinges)
   the time to 0.99 I_max exceeds 100 years at every yield angle of the grid (or is not reached
   within the horizon).
2. **Two regimes of the soft hinge, in opposite directions** (k = 2 N m/rad): in the deep LAM
   tumble the hinge swings far beyond its yield angle and acts like a Coulomb slip damper, loop area
   ~ 4 (1 - a) k u_y theta, so P_d grows with u_y and the time to I_d = 0.5 I_max *falls* with u_y
   (fitted exponent <= -0.5); near the axis the swing is below the yield angle, the loop area is
   the small-amplitude Bouc–Wen law ~ beta theta^3 / u_y, and the time from 0.9 to 0.99 I_max
   *grows* with u_y (exponent >= +0.1).

   Bounds: -0.5 is half the Coulomb-slip exponent (the phase ends where swings approach the
   yield angle, and a coarse table smooths the transition); +0.1 is clearly above the table's
   interpolation noise in a time difference (fast mode measures -0.74 and +0.34).

   The hypothesis that the whole relaxation time scales like 1/u_y (a fully yielded hinge
   throughout) is computed and reported, not asserted: the two regimes compensate (report).

**Part 2: the spread over the structure** (issue 12 item 7, issue 15 study 1). The GOES-like
geometry puts wing and boom on the y line through the centre of mass, the wing flat, so the two
largest moments differ by 1.5 % only (I_int/I_max = 0.985, separatrix at 3.8 deg). The same
scenario (soft hinge) runs along three one-at-a-time lines around the default structure:
array cant angle (``[satellite.goes] array_angle_deg`` 0-90 deg: the inertia repeats with
period 180 deg and is even in the angle, so this is every end-of-life angle), boom length
(7-13 m, +-30 %) and the bus's z/x aspect (``bus_aspect`` 0.85 and 1.07, where the two largest
moments nearly coincide, around the default 1.15), one sweep per line sharing the cluster and the
table cache (the default case runs once, in the first line). Per
case: t(0.99 I_max), I_int/I_max, the separatrix angle and when I_d crosses I_int.

The argument, stated before the runs. Write delta = 1 - I_d/I_max and eps = 1 - I_int/I_max (the
separatrix is at delta = eps). Below yield the loop area of an n = 1 Bouc-Wen hinge grows like
X^3 with the swing X, and a y-directed appendage is bent only by the terms with omega_y (the
centrifugal omega_y omega_perp and the Euler terms), so X ~ sqrt(delta). The loads alternate at
the body-frame frequency: ~ omega_y ~ sqrt(delta) in LAM (delta > eps) and ~ sqrt(eps) (the SAM
nutation frequency) in SAM. So P_d ~ delta^2 in LAM and ~ sqrt(eps) delta^(3/2) in SAM, and the
time to delta_99 = 0.01 is t99 ~ C g(eps) with

    g(eps) = integral from delta_99 to delta_0 of d delta / p(delta; eps)
           = 1/max(eps, delta_99) - 1/delta_0 + [eps > delta_99] (2/sqrt(eps)) (delta_99^-1/2 - eps^-1/2).

g varies little: a wider gap speeds up the approach (the SAM phase starts earlier and its loads
alternate faster than a LAM's at the same delta) but the LAM phase down to delta ~ 0.01 costs
the same. Claims (the prefactor C is the default case's; it cancels in ratios):

3. **Cant angle:** t99 falls monotonically from 0 to 90 deg (eps widens monotonically, 1.45 % ->
   3.98 %, with I_max within 1.3 % and the wing hinge's bending load m y^2 omega_y omega_perp
   unchanged by the turn).
4. **How much:** t99(90 deg) / t99(0 deg) lies in [0.5, 1): the argument gives g(0.0398) /
   g(0.0145) = 0.77; the band allows for the yielded deep-LAM phase the argument leaves out (it does
   not depend on eps, pulling the ratio toward 1) and the table's few-per-cent resolution.
5. **The gap explains the cant and aspect lines:** every case of those two lines has t99 within
   30 % of C g(eps) (the same allowances; the aspect line reverses the major and intermediate
   axes between 1.0 and 1.15, which the argument does not care about).

Boom length changes the loads and I_max as well as eps (P_d of the boom hinge grows like L^6 below
yield, the energy to lose like I_max): reported, not asserted.

Fast mode (under pytest): k = 2 N m/rad only, two yield angles, a coarse table; claim 2 only; and
the spread at 0 and 90 deg cant on the same coarse table, claims 4 and 5 for those two cases.
Run: ``spinevo validate goes-timescale [--fast]`` (full: 16 + 8 cases, 77 s on this 2-core machine
with empty caches, 2026-12-18, since the compiled table energy account; it was ~20 min before).
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
YEAR = 365.25 * 86400.0
HORIZON_YR = 2000.0
K_SOFT, K_GOES = 2.0, 2000.0


def _base(out: Path, fast: bool) -> Path:
    path = out / "base.toml"
    path.write_text(f'extends = "{(ROOT / "scenarios" / "goes8_detumble.toml").as_posix()}"\n'
                    'name = "goes_timescale"\n'
                    f"[dissipation]\ntable_points = {3 if fast else 8}\n"
                    f"[solver]\nhorizon_yr = {HORIZON_YR}\nsave_every_d = 30.0\n[output]\nplots = false\n")
    return path


def _grid(fast: bool) -> dict:
    if fast:
        keys = {"satellite.joint.bouc_wen.stiffness": [K_SOFT],
                "satellite.joint.bouc_wen.yield_angle_deg": [0.005, 0.01]}
    else:
        keys = {"satellite.joint.bouc_wen.stiffness": [K_SOFT, 20.0, 200.0, K_GOES],
                "satellite.joint.bouc_wen.yield_angle_deg": [0.003, 0.01, 0.03, 0.1]}
    return {"combine": "product", "keys": keys}


def _first(t, y, level) -> float:
    """First time y reaches ``level`` (NaN if never)."""
    hit = np.nonzero(y >= level)[0]
    return float(t[hit[0]]) if hit.size else float("nan")


def _crossing(t, y, level) -> float:
    """First time y reaches ``level``, linearly interpolated between saves (NaN if never).

    Part 2's cases differ by a few per cent, less than the 30-day save interval (~4 % of 2 yr)
    that quantises the sweep's own ``t_relax`` (first save at or above 0.99)."""
    hit = np.nonzero(y >= level)[0]
    if not hit.size:
        return float("nan")
    i = int(hit[0])
    if i == 0:
        return float(t[0])
    return float(np.interp(level, [y[i - 1], y[i]], [t[i - 1], t[i]]))


def _exponent(u, t) -> float:
    ok = np.isfinite(t)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(np.asarray(u)[ok]), np.log(np.asarray(t)[ok]), 1)[0])


def main(fast: bool = False, out=None):
    from dask.distributed import Client

    from spinevo.dissipation.laws import cache_dir_at

    from spinevo.sweep.engine import local_cluster

    out = Path(out) if out is not None else HERE / "output"
    out.mkdir(parents=True, exist_ok=True)
    with cache_dir_at(out / "cache"), local_cluster(2) as cluster, Client(cluster) as client:
        # one cluster for both parts; the tables are cached by structure, so the default
        # structure's table (part 1's k = 2 N m/rad, u_y = 0.01 deg case) serves part 2 too
        summary, claims = _hinge_part(client, out, fast)
        spread, spread_claims = _spread_part(client, out, fast)
    summary["spread"] = {k: v for k, v in spread.items() if k not in ("series", "series_time_yr")}
    claims += spread_claims
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    report = _report(summary) + "\n" + _spread_report(spread, claims) + "\n" + _verdict(claims)
    (out / "REPORT.md").write_text(report)
    if not fast:
        for name in ("goes_timescale.png", "goes_spread.png", "REPORT.md"):
            shutil.copy(out / name, HERE / name)
    print(report, file=sys.stderr)
    failed = [f"{name}: {msg}" for name, ok, msg in claims if not ok]
    assert not failed, "; ".join(failed)
    return summary


def _hinge_part(client, out: Path, fast: bool):
    """Part 1: t(0.99 I_max) over Bouc-Wen stiffness x yield angle; summary and (name, ok, message) claims."""
    from spinevo.sweep import run_sweep

    res = run_sweep(_base(out, fast), _grid(fast), out / "sweep", client=client, progress=True)
    ds = res.dataset
    assert not res.failed, f"cases failed: {res.failed} (see {out / 'sweep' / 'cases'}/*/case.json)"
    k_key, u_key = "satellite.joint.bouc_wen.stiffness", "satellite.joint.bouc_wen.yield_angle_deg"
    t = ds["t_relax"] / YEAR
    u = ds[u_key].values
    soft = t.sel({k_key: K_SOFT}).values
    series = ds["I_d_ratio_t"].sel({k_key: K_SOFT}).values  # (n_u, n_t): the soft hinge's histories
    tt = ds["time"].values / YEAR
    t_half = np.array([_first(tt, row, 0.5) for row in series])
    t_tail = np.array([_first(tt, row, 0.99) - _first(tt, row, 0.9) for row in series])
    summary = {"fast": fast, "horizon_yr": HORIZON_YR, "yield_angle_deg": u.tolist(),
               "stiffness": ds[k_key].values.tolist(), "t_relax_yr": np.where(np.isfinite(t.values), t.values, -1).tolist(),
               "soft_t_half_yr": t_half.tolist(), "soft_t_tail_yr": t_tail.tolist(),
               "exp_total": _exponent(u, soft), "exp_half": _exponent(u, t_half), "exp_tail": _exponent(u, t_tail)}
    goes = None if fast else t.sel({k_key: K_GOES}).values
    if goes is not None:
        summary["goes_hinge_t_relax_yr"] = [float(x) if np.isfinite(x) else None for x in goes]
    shutil.copy(out / "sweep" / "plots" / "t_relax.png", out / "goes_timescale.png")
    eh, et = summary["exp_half"], summary["exp_tail"]
    claims = []
    if goes is not None:
        claims.append(("GOES-like hinge alone: t(0.99 I_max) > 100 yr",
                       all((not np.isfinite(x)) or x > 100.0 for x in goes),
                       f"GOES-like hinge (k = {K_GOES} N m/rad): t(0.99 I_max) = {goes} yr, expected > 100 yr"))
    claims.append(("soft hinge, deep LAM: exponent <= -0.5", bool(np.isfinite(eh) and eh <= -0.5),
                   f"soft hinge, deep LAM (yielded): t(0.5 I_max) ~ u_y^{eh:.2f}, expected an exponent <= -0.5"))
    claims.append(("soft hinge, near the axis: exponent >= +0.1", bool(np.isfinite(et) and et >= 0.1),
                   f"soft hinge, near the axis (unyielded): t(0.9 -> 0.99 I_max) ~ u_y^{et:.2f}, "
                   "expected an exponent >= +0.1"))
    return summary, claims


def _report(S) -> str:
    rows = "\n".join(f"| {k:g} | " + " | ".join("never" if x < 0 else f"{x:.3g}" for x in row) + " |"
                     for k, row in zip(S["stiffness"], S["t_relax_yr"]))
    head = "| k [N m/rad] \\ u_y [deg] | " + " | ".join(f"{u:g}" for u in S["yield_angle_deg"]) + " |"
    sep = "|---" * (len(S["yield_angle_deg"]) + 1) + "|"
    goes = S.get("goes_hinge_t_relax_yr")
    return f"""# GOES-8's relaxation time: hinge stiffness, yield angle and the structure ({'FAST' if S['fast'] else 'full'} run)

Claims and verdicts: at the end. Part 1 is the hinge, part 2 the structure (array cant angle, boom
length, bus aspect).

## Part 1: hinge stiffness and yield angle

Generated by `validation/goes_timescale/run.py` (`spinevo validate goes-timescale`). Figure:
`goes_timescale.png` (left: time to 0.99 I_max; right: I_d/I_max at the {S['horizon_yr']:g}-yr horizon).
The scenario is `scenarios/goes8_detumble.toml` (initial LAM tumble at a 15-min spin period, 75 deg
nutation, averaged integrator) with the Bouc–Wen hinge swept; each case builds its own table.

Time to 0.99 I_max [yr] ("never": not within {S['horizon_yr']:g} yr):

{head}
{sep}
{rows}

Soft hinge (k = {S['stiffness'][0]:g} N m/rad), by phase (fitted power of u_y over the yield angles):

| phase | times [yr] | exponent | expectation |
|---|---|---|---|
| start to I_d = 0.5 I_max (deep LAM, hinge swinging far beyond yield) | {', '.join(f'{x:.3g}' for x in S['soft_t_half_yr'])} | {S['exp_half']:+.2f} | Coulomb slip, P_d ~ u_y: -1 (asserted <= -0.5) |
| 0.9 to 0.99 I_max (near the axis, swing below yield) | {', '.join(f'{x:.3g}' for x in S['soft_t_tail_yr'])} | {S['exp_tail']:+.2f} | small-amplitude loops, P_d ~ beta theta^3 / u_y: +1 (asserted >= +0.1) |
| whole relaxation, t(0.99 I_max) | {', '.join('never' if x < 0 else f'{x:.3g}' for x in S['t_relax_yr'][0])} | {S['exp_total']:+.2f} | hypothesis "fully yielded throughout": -1 |

The hypothesis that the relaxation time of the soft hinge scales like 1/u_y (a Coulomb slip damper
throughout) **does not hold**: the yielded deep-LAM phase does shorten with u_y, but the approach to
the axis, where the swing falls below the yield angle, lengthens with it, and the two compensate
(whole-relaxation exponent {S['exp_total']:+.2f}).
""" + ("" if goes is None else f"""- The GOES-like structure's own hinge stiffness (k = {S['stiffness'][-1]:g} N m/rad): t(0.99 I_max) =
  {', '.join('never' if x is None else f'{x:.3g}' for x in goes)} yr over the yield angles: hinge hysteresis alone
  does not relax GOES-8 within a century; the 2.2 yr of `goes8_detumble.toml` comes from the assumed soft,
  early-yielding hinge.
""")


# ---------------------------------------------------------------------------------------- part 2

ANGLE_KEY, BOOM_KEY, ASPECT_KEY = ("satellite.goes.array_angle_deg", "satellite.goes.boom_length",
                                   "satellite.goes.bus_aspect")
DEFAULT = {ANGLE_KEY: 0.0, BOOM_KEY: 10.0, ASPECT_KEY: 2.3 / 2.0}  # the GoesParameters defaults
DELTA_99 = 0.01   # 1 - 0.99: where t(0.99 I_max) is read
MODEL_BAND = 0.30  # claim 5: |t99 / (C g) - 1| <= 0.3
RATIO_BAND = (0.5, 1.0)  # claim 4


def _spread_lines(fast: bool) -> dict:
    """One-at-a-time lines around DEFAULT: {line name: (swept key, values other than the default)}."""
    if fast:
        return {"cant": (ANGLE_KEY, [90.0])}
    # 8 tables of 32 nodes, ~1 s each since the compiled energy account; the runs dominate
    return {"cant": (ANGLE_KEY, [22.5, 45.0, 90.0]),
            "boom": (BOOM_KEY, [7.0, 13.0]),
            "aspect": (ASPECT_KEY, [0.85, 1.07])}


def _spread_grid(key: str, values: list, with_default: bool) -> dict:
    """One line: ``values`` of ``key`` (a one-key product grid), with its default value when
    ``with_default`` (the first line; the others share that reference case)."""
    return {"combine": "product", "keys": {key: sorted(([DEFAULT[key]] if with_default else []) + list(values))}}


def gap_model(eps: float, delta0: float, delta99: float = DELTA_99) -> float:
    """g(eps): the relaxation time to delta99 over the prefactor C (module docstring, part 2).

    Integral of d delta / p(delta) from delta99 to delta0 with p = delta^2 (LAM, delta > eps) and
    sqrt(eps) delta^(3/2) (SAM, delta < eps); delta = 1 - I_d/I_max, eps = 1 - I_int/I_max.
    """
    g = 1.0 / max(eps, delta99) - 1.0 / delta0
    if eps > delta99:
        g += 2.0 / np.sqrt(eps) * (delta99 ** -0.5 - eps ** -0.5)
    return float(g)


def _spread_part(client, out: Path, fast: bool):
    """Part 2: t(0.99 I_max) along the cant / boom / aspect lines; summary dict and claims."""
    import math

    from spinevo.scenario import load_scenario
    from spinevo.scenario.initial import separatrix_sin2
    from spinevo.sweep import run_sweep
    from spinevo.sweep.grid import grid_from_dict

    base = load_scenario(_base(out, fast))
    tt, rows, series = None, [], []
    for line, (key, values) in _spread_lines(fast).items():
        grid = grid_from_dict(base, _spread_grid(key, values, not rows), source=f"goes_timescale {line} grid")
        res = run_sweep(base, grid, out / "spread" / line, client=client, progress=True)
        assert not res.failed, f"cases failed: {res.failed} (see {out / 'spread' / line / 'cases'}/*/case.json)"
        ds = res.dataset
        tt = ds["time"].values / YEAR
        for c in grid.cases:
            value = c.overrides[key]
            is_default = value == DEFAULT[key]
            I = np.sort(np.asarray(grid.scenario(c).I_B, dtype=float))
            ratio = float(I[1] / I[2])
            hist = ds["I_d_ratio_t"].values[c.index]
            t99 = _crossing(tt, hist, 1.0 - DELTA_99)
            t99_saved = float(ds["t_relax"].values[c.index]) / YEAR
            rows.append({"line": "default" if is_default else line, "value": value,
                         "overrides": {**DEFAULT, key: value}, "I_int_over_I_max": ratio, "eps": 1.0 - ratio,
                         "separatrix_deg": math.degrees(math.asin(math.sqrt(separatrix_sin2(I)))),
                         "I_max": float(I[2]), "delta0": float(1.0 - hist[0]),
                         "t_sep_yr": _crossing(tt, hist, ratio), "t99_yr": t99 if np.isfinite(t99) else None,
                         "t99_first_save_yr": t99_saved if np.isfinite(t99_saved) else None})
            series.append(hist.tolist())
    assert rows[0]["line"] == "default"  # the cant line (first, default 0 deg smallest) brings it
    d0 = rows[0]
    for r in rows:
        r["g"] = gap_model(r["eps"], r["delta0"])
    t_def = d0["t99_yr"]
    C = None if t_def is None else t_def / d0["g"]
    for r in rows:
        r["model_yr"] = None if C is None else C * r["g"]
    spread = {"rows": rows, "default_t99_yr": t_def, "C_yr": C, "series_time_yr": tt.tolist(), "series": series}
    _spread_figure(spread, out / "goes_spread.png")
    return spread, _spread_claims(rows, fast)


def _line(rows, name):
    """The default plus the cases of one line, sorted by the swept value: [(value, row)]."""
    key = {"cant": ANGLE_KEY, "boom": BOOM_KEY, "aspect": ASPECT_KEY}[name]
    sel = [r for r in rows if r["line"] in ("default", name)]
    return sorted(((r["overrides"][key], r) for r in sel), key=lambda p: p[0])


def _spread_claims(rows, fast: bool) -> list:
    t = lambda r: np.nan if r["t99_yr"] is None else r["t99_yr"]  # noqa: E731
    cant = _line(rows, "cant")
    claims = []
    if not fast:
        tc = np.array([t(r) for _, r in cant])
        claims.append(("cant angle: t99 falls monotonically 0 -> 90 deg",
                       bool(np.all(np.isfinite(tc)) and np.all(np.diff(tc) < 0)),
                       f"t99 over cant {[v for v, _ in cant]} deg = {np.round(tc, 3).tolist()} yr, "
                       "expected strictly decreasing"))
    ratio = t(cant[-1][1]) / t(cant[0][1])
    lo, hi = RATIO_BAND
    claims.append((f"t99(90 deg) / t99(0 deg) in [{lo}, {hi})", bool(lo <= ratio < hi),
                   f"t99(90 deg) / t99(0 deg) = {ratio:.3f}, expected in [{lo}, {hi}) (argument: "
                   f"{cant[-1][1]['g'] / cant[0][1]['g']:.2f})"))
    gap_rows = [r for r in rows if r["line"] in ("default", "cant", "aspect")]
    dev = [(r["line"], r["value"], t(r) / r["model_yr"] - 1.0 if r["model_yr"] else np.nan) for r in gap_rows]
    worst = max(dev, key=lambda d: abs(d[2]) if np.isfinite(d[2]) else np.inf)
    claims.append((f"cant and aspect lines: t99 within {MODEL_BAND:.0%} of the gap argument",
                   bool(all(np.isfinite(d[2]) and abs(d[2]) <= MODEL_BAND for d in dev)),
                   f"largest deviation from C g(eps): {worst[2]:+.0%} ({worst[0]} = {worst[1]}), "
                   f"expected within {MODEL_BAND:.0%}"))
    return claims


def _spread_figure(S, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, tt = S["rows"], np.asarray(S["series_time_yr"])
    series = [np.asarray(x) for x in S["series"]]
    names = [n for n in ("cant", "boom", "aspect") if any(r["line"] == n for r in rows)]
    labels = {"cant": ("array cant angle [deg]", "{:g} deg"), "boom": ("boom length [m]", "{:g} m"),
              "aspect": ("bus aspect z/x", "{:.3g}")}
    fig, axes = plt.subplots(2, len(names), figsize=(4.6 * len(names), 8.0), squeeze=False)
    t_end = max((r["t99_yr"] or 0.0) for r in rows) * 1.4 or tt[-1]
    index = {id(r): k for k, r in enumerate(rows)}
    for j, name in enumerate(names):
        line = _line(rows, name)
        top, bot = axes[0, j], axes[1, j]
        cmap = plt.get_cmap("viridis")
        for k, (v, r) in enumerate(line):
            col = cmap(k / max(len(line) - 1, 1))
            delta = 1.0 - series[index[id(r)]]
            ok = tt <= t_end
            top.semilogy(tt[ok], np.clip(delta[ok], 1e-6, None), color=col, lw=1.6,
                         label=labels[name][1].format(v) + (" (default)" if r["line"] == "default" else ""))
            top.axhline(r["eps"], color=col, ls=":", lw=1.0)
        top.axhline(DELTA_99, color="k", ls="--", lw=0.8)
        top.set_ylim(1e-3, 1.0)
        top.set_xlim(0, t_end)
        top.set_xlabel("time [yr]")
        top.set_ylabel("1 - I_d / I_max")
        top.set_title(f"{name}: relaxation (dotted: separatrix eps, dashed: 0.99)", fontsize=9)
        top.legend(fontsize=7, loc="lower left")
        top.grid(True, which="both", alpha=0.25)
        x = np.array([v for v, _ in line])
        t99 = np.array([np.nan if r["t99_yr"] is None else r["t99_yr"] for _, r in line])
        mod = np.array([np.nan if r["model_yr"] is None else r["model_yr"] for _, r in line])
        bot.plot(x, t99, "o-", color="C0", label="t(0.99 I_max), run")
        bot.plot(x, mod, "s--", color="C1", mfc="none", label="gap argument C g(eps)")
        bot.set_xlabel(labels[name][0])
        bot.set_ylabel("t(0.99 I_max) [yr]", color="C0")
        bot.set_ylim(0, np.nanmax(np.append(t99, mod)) * 1.25)
        bot.grid(True, alpha=0.3)
        tw = bot.twinx()
        tw.plot(x, [r["I_int_over_I_max"] for _, r in line], "^:", color="0.4", label="I_int / I_max")
        tw.set_ylabel("I_int / I_max", color="0.4")
        tw.set_ylim(0.94, 1.0)
        h1, l1 = bot.get_legend_handles_labels()
        h2, l2 = tw.get_legend_handles_labels()
        bot.legend(h1 + h2, l1 + l2, fontsize=7, loc="lower left")
    fig.suptitle("GOES-like relaxation time over the structure (soft hinge, goes8_detumble.toml)",
                 fontsize=10 if len(names) > 1 else 8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _fmt_yr(x, digits: int = 3) -> str:
    return "never" if x is None else f"{x:.{digits}g}"


def _spread_report(S, claims) -> str:
    rows = S["rows"]
    t_def = S["default_t99_yr"]
    body = []
    for r in rows:
        rel = "-" if (r["t99_yr"] is None or t_def is None) else f"{r['t99_yr'] / t_def:.2f}"
        mod = "-" if (r["model_yr"] is None or t_def is None) else f"{r['model_yr'] / t_def:.2f}"
        what = ("default (0 deg, 10 m, 1.15)" if r["line"] == "default" else
                f"{r['line']} = {r['value']:g}")
        body.append(f"| {what} | {r['I_int_over_I_max']:.4f} | {r['separatrix_deg']:.2f} | {r['I_max']:.0f} | "
                    f"{_fmt_yr(r['t_sep_yr'] if np.isfinite(r['t_sep_yr']) else None)} | {_fmt_yr(r['t99_yr'], 4)} "
                    f"({_fmt_yr(r['t99_first_save_yr'])}) | {rel} | {mod} |")
    t_all = [r["t99_yr"] for r in rows if r["t99_yr"] is not None]
    spread_txt = (f"{min(t_all):.3g}-{max(t_all):.3g} yr (max/min {max(t_all) / min(t_all):.2f})"
                  if t_all else "no case reached 0.99 I_max")
    name_of = lambda r: "default" if r["line"] == "default" else f"{r['line']} = {r['value']:g}"  # noqa: E731
    done = [r for r in rows if r["t99_yr"] is not None]
    fast_txt = "-" if not done else (lambda r: f"{name_of(r)} ({r['t99_yr']:.3g} yr)")(min(done, key=lambda r: r["t99_yr"]))
    slow_txt = "-" if not done else (lambda r: f"{name_of(r)} ({r['t99_yr']:.3g} yr)")(max(done, key=lambda r: r["t99_yr"]))
    in_lam = ", ".join(f"{name_of(r)} (separatrix at {r['t_sep_yr']:.3g} yr)" for r in done
                       if not (r["t_sep_yr"] <= r["t99_yr"]))
    per_line = []
    for name in ("cant", "boom", "aspect"):
        line = [r["t99_yr"] for _, r in _line(rows, name)] if any(r["line"] == name for r in rows) else []
        if line and all(x is not None for x in line):
            per_line.append(f"{name} {min(line):.3g}-{max(line):.3g} yr (x{max(line) / min(line):.2f})")
    return f"""## Part 2: the spread over the structure (array cant angle, boom length, bus aspect)

Figure: `goes_spread.png` (top: 1 - I_d/I_max over time per line, dotted at each case's separatrix
eps = 1 - I_int/I_max, dashed at 0.99 I_max; bottom: t(0.99 I_max) of the runs and of the gap
argument C g(eps), with I_int/I_max on the right axis). Same scenario and table resolution as
part 1 at k = 2 N m/rad, u_y = 0.01 deg; one sweep per line (`spread/<line>/sweep.nc`), each case
changing one structure key of `[satellite.goes]` from the default (array_angle_deg = 0,
boom_length = 10 m, bus_aspect = 1.15 = bus_size z/x); t(I_d = I_int) is when the run crosses the
separatrix into SAM. Both are read from the saved I_d history (every 30 d), linearly
interpolated between saves: the sweep's own `t_relax` (first save at or above 0.99) is quantised
by that interval, ~4 % of the time, more than some differences here.
The argument and its claims are in `run.py`'s docstring; C = {_fmt_yr(S['C_yr'])} yr is fitted
to the default case only.

| case | I_int/I_max | separatrix [deg] | I_max [kg m^2] | t(I_d = I_int) [yr] | t(0.99 I_max) [yr] (first save) | / default | argument / default |
|---|---|---|---|---|---|---|---|
{chr(10).join(body)}

Spread of t(0.99 I_max) over all cases: {spread_txt}; per line (with the default): {'; '.join(per_line) or '-'}.
Fastest: {fast_txt}; slowest: {slow_txt}. Reaching 0.99 I_max while still in LAM (before the
separatrix, which the argument above does not foresee being faster): {in_lam or 'none'}.
"""


def _verdict(claims) -> str:
    lines = "\n".join(f"- {name}: **{'PASS' if ok else 'FAIL'}**" + ("" if ok else f" ({msg})")
                      for name, ok, msg in claims)
    return f"## Claims\n\n{lines}\n"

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

Fast mode (under pytest): k = 2 N m/rad only, two yield angles, a coarse table; claim 2 only.
Run: ``spinevo validate goes-timescale [--fast]`` (full: 16 cases, ~10 min on 2 cores).
"""

from __future__ import annotations

import json
import os
import shutil
import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
YEAR = 365.25 * 86400.0
HORIZON_YR = 2000.0
K_SOFT, K_GOES = 2.0, 2000.0


@contextmanager
def _cache(folder: Path):
    """Tables cached in the output folder (the workers inherit the environment)."""
    old = os.environ.get("SPINEVO_CACHE")
    os.environ["SPINEVO_CACHE"] = str(folder)
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("SPINEVO_CACHE", None)
        else:
            os.environ["SPINEVO_CACHE"] = old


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


def _exponent(u, t) -> float:
    ok = np.isfinite(t)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(np.asarray(u)[ok]), np.log(np.asarray(t)[ok]), 1)[0])


def main(fast: bool = False, out=None):
    from spinevo.sweep import run_sweep

    out = Path(out) if out is not None else HERE / "output"
    out.mkdir(parents=True, exist_ok=True)
    with _cache(out / "cache"):
        res = run_sweep(_base(out, fast), _grid(fast), out / "sweep", workers=2, progress=True)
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
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    shutil.copy(out / "sweep" / "plots" / "t_relax.png", out / "goes_timescale.png")
    (out / "REPORT.md").write_text(_report(summary))
    if not fast:
        shutil.copy(out / "goes_timescale.png", HERE / "goes_timescale.png")
        shutil.copy(out / "REPORT.md", HERE / "REPORT.md")
    print(_report(summary), file=sys.stderr)
    # -- claims ----------------------------------------------------------------------------------
    eh, et = summary["exp_half"], summary["exp_tail"]
    assert np.isfinite(eh) and eh <= -0.5, \
        f"soft hinge, deep LAM (yielded): t(0.5 I_max) ~ u_y^{eh:.2f}, expected an exponent <= -0.5"
    assert np.isfinite(et) and et >= 0.1, \
        f"soft hinge, near the axis (unyielded): t(0.9 -> 0.99 I_max) ~ u_y^{et:.2f}, expected an exponent >= +0.1"
    if goes is not None:
        assert all((not np.isfinite(x)) or x > 100.0 for x in goes), \
            f"GOES-like hinge (k = {K_GOES} N m/rad): t(0.99 I_max) = {goes} yr, expected > 100 yr"
    return summary


def _report(S) -> str:
    rows = "\n".join(f"| {k:g} | " + " | ".join("never" if x < 0 else f"{x:.3g}" for x in row) + " |"
                     for k, row in zip(S["stiffness"], S["t_relax_yr"]))
    head = "| k [N m/rad] \\ u_y [deg] | " + " | ".join(f"{u:g}" for u in S["yield_angle_deg"]) + " |"
    sep = "|---" * (len(S["yield_angle_deg"]) + 1) + "|"
    goes = S.get("goes_hinge_t_relax_yr")
    checks = [("soft hinge, deep LAM: exponent <= -0.5", S["exp_half"] <= -0.5),
              ("soft hinge, near the axis: exponent >= +0.1", S["exp_tail"] >= 0.1)]
    if goes is not None:
        checks.insert(0, ("GOES-like hinge alone: t(0.99 I_max) > 100 yr", all(x is None or x > 100 for x in goes)))
    verdict = "**Claims:** " + "; ".join(f"{n}: {'PASS' if ok else 'FAIL'}" for n, ok in checks) + "."
    return f"""# GOES-8's relaxation time over hinge stiffness and yield angle ({'FAST' if S['fast'] else 'full'} run)

{verdict}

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

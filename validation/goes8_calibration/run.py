"""GOES-8 calibration: which assumed initial spin, end-of-life array angle and dissipation scale
reproduce the observed spin history (issue 15, item 3)?

The observed history (``spinevo/data/goes8/timeline.csv``; Benson et al. 2020, Acta Astronaut.
167:212; Albuja et al. 2018, Adv. Space Res. 61): uniform spin with a drifting period until ~2014,
a rapid spin-down and the onset of tumbling in 2014, then switching between slow tumbling and fast
uniform rotation through 2018. No numeric periods are in hand, so the comparison is by regime.

The model: ``scenarios/goes8_history.toml`` (the GOES-like facets and inertia, YORP from the
facet model, the graveyard orbit, Earth's shadow) run with ``solver.method = "hybrid"``: averaged
where the averaging holds, every rotation resolved through slow rotation and near the separatrix
(:mod:`spinevo.evolve.hybrid`) — the passages where the literature's story turns.

Swept (a product grid on the sweep engine, :func:`spinevo.sweep.run_sweep`):

* the initial spin at passivation: period P0 and sense (``initial.spin_sense``). The GOES-like
  facet model's windmill torque about the major axis barely depends on the array angle, so the
  sense decides whether YORP spins the body up (positive here) or down through slow rotation
  (negative); with |tau| ~ 3e-5 N m on I_max ~ 3400 kg m^2 a spin-down from P0 ~ 2 s reaches slow
  rotation after ~10 years;
* the end-of-life array angle ``satellite.goes.array_angle_deg`` (Benson et al. 2020: the appendage
  angles decide the evolution);
* the dissipation scale: residual-propellant slosh ``dissipation.slosh.coupling`` (the slug model
  of :mod:`spinevo.dissipation.slosh`). The hinge Bouc-Wen table is switched off
  (``dissipation.law = "none"``): its |H| rows cannot span the range a spin-down through slow
  rotation visits (a factor > 10 in |H|; the soft hinge is statically unstable at the fast end,
  see the notes in goes8_history.toml), so the study's dissipation is the slosh sink alone.

Scored per case against the timeline (regimes by :func:`spinevo.view.history.simulated_regimes`:
"uniform" = principal or a SAM within 5 deg of the major axis, which every SAM of this body is;
"tumbling" = LAM or the separatrix):

1. uniform until 2014: >= 95 % of the saves before 2014-01-01 uniform;
2. onset in 2014: the first tumbling save after 2013-01-01 falls in 2014;
3. switching through 2018: >= 3 changes between uniform and tumbling in 2014-2018, i.e. tumbling
   again after a return to uniform rotation (the onset and one return are only 2: a single tumbling
   episode is feature 2, not the back-and-forth the observations show).

Claims (each can fail; a failure is the model's answer, reported as it came out):

* fast mode (under pytest; two cases over 12 years): the negative sense spins down and reaches slow
  rotation (the hybrid method runs full stretches) while the positive sense spins up throughout;
* full mode: some case reproduces each feature, and some case reproduces all three (the region).

Run: ``spinevo validate goes8-calibration [--fast]`` (full: 96 cases, 4 min 35 s on this 2-core machine
with empty caches, 2026-12-18).
Writes REPORT.md, calibration.png (the feature map over the grid and the best cases' histories
beside the timeline) and summary.json into the output folder; the full run copies REPORT.md and
calibration.png here.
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
SENSE, PERIOD, ANGLE, SLOSH = ("initial.spin_sense", "initial.spin_period", "satellite.goes.array_angle_deg",
                               "dissipation.slosh.coupling")
FEATURES = ("uniform until 2014", "tumbling onset in 2014", "switching 2014-2018")


def _base(out: Path, fast: bool) -> Path:
    path = out / "base.toml"
    horizon = "horizon_yr = 12.0\nsave_every_d = 5.0" if fast else "save_every_d = 2.0"
    path.write_text(f'extends = "{(ROOT / "scenarios" / "goes8_history.toml").as_posix()}"\n'
                    'name = "goes8_calibration"\n'
                    '[dissipation]\nlaw = "none"\n[dissipation.slosh]\ncoupling = 1e-4\nslug_inertia = 4.0\n'
                    f'[solver]\nmethod = "hybrid"\n{horizon}\n[output]\nplots = false\n')
    return path


def _grid(fast: bool) -> dict:
    if fast:
        keys = {SENSE: ["negative", "positive"], PERIOD: [2.1]}
        return {"combine": "product", "keys": keys}
    keys = {SENSE: ["negative", "positive"], PERIOD: [1.6, 1.9, 2.1, 2.4],
            ANGLE: [0.0, 45.0, 90.0], SLOSH: [1e-5, 1e-4, 1e-3, 1e-2]}
    return {"combine": "product", "keys": keys}


def _year(dates) -> np.ndarray:
    d = np.asarray(dates).astype("datetime64[s]").astype(float)
    return 1970.0 + d / YEAR


def score(ds) -> dict:
    """The three timeline features of one case's result dataset (see the module notes)."""
    from spinevo.view.history import _dates, simulated_regimes

    yr = _year(_dates(ds))
    reg = simulated_regimes(ds)
    tumbling = np.isin(reg, ("LAM", "separatrix"))
    before = yr < 2014.0
    uniform_frac = float(np.mean(~tumbling[before])) if before.any() else float("nan")
    late = np.nonzero((yr >= 2013.0) & tumbling)[0]
    onset = float(yr[late[0]]) if late.size else float("nan")
    window = (yr >= 2014.0) & (yr < 2019.0)
    switches = int(np.count_nonzero(np.diff(tumbling[window].astype(int)))) if window.sum() > 1 else 0
    w = np.linalg.norm(np.asarray(ds["omega_BN_B"].values, float), axis=1)
    P = 2 * np.pi / w
    return {"uniform_fraction_before_2014": uniform_frac, "onset_yr": onset, "switches_2014_2018": switches,
            "min_period_s": float(P.min()), "max_period_s": float(P.max()),
            "period_2013_s": float(np.interp(2013.0, yr, P)) if yr[-1] >= 2013.0 else float("nan"),
            "end_yr": float(yr[-1]),
            "features": [bool(uniform_frac >= 0.95), bool(2014.0 <= onset < 2015.0), bool(switches >= 3)]}


def main(fast: bool = False, out=None):
    from dask.distributed import Client

    from spinevo.dissipation.laws import cache_dir_at

    from spinevo.result import Result
    from spinevo.scenario import load_scenario
    from spinevo.sweep import run_sweep
    from spinevo.sweep.engine import case_folder, local_cluster
    from spinevo.sweep.grid import grid_from_dict

    out = Path(out) if out is not None else HERE / "output"
    out.mkdir(parents=True, exist_ok=True)
    grid = grid_from_dict(load_scenario(_base(out, fast)), _grid(fast), source="goes8_calibration grid")
    with cache_dir_at(out / "cache"), local_cluster(2) as cluster, Client(cluster) as client:
        res = run_sweep(_base(out, fast), grid, out / "sweep", client=client, progress=True, plots=False)
    assert not res.failed, f"cases failed: {res.failed} (see {out / 'sweep' / 'cases'}/*/case.json)"
    rows = []
    for c in grid.cases:
        r = Result.load(case_folder(out / "sweep", c) / "result.nc")
        s = score(r.to_dataset())
        s.update(c.overrides)
        s["run_status"], s["run_message"] = r.status, r.message
        s["hybrid_full_stretches"] = _full_stretches(r.message)
        rows.append(s)
    summary = {"fast": fast, "cases": rows}
    claims = _claims(rows, fast)
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=float))
    _figure(rows, grid, out / "calibration.png", out / "sweep", fast)
    report = _report(rows, claims, fast)
    (out / "REPORT.md").write_text(report)
    if not fast:
        for name in ("calibration.png", "REPORT.md"):
            shutil.copy(out / name, HERE / name)
    print(report, file=sys.stderr)
    failed = [f"{name}: {msg}" for name, ok, msg in claims if not ok]
    assert not failed, "; ".join(failed)
    return summary


def _full_stretches(message: str) -> int:
    """How many full-method stretches the hybrid run took (from the run's message)."""
    import re

    m = re.search(r"every rotation in (\d+) stretch", message)
    return int(m.group(1)) if m else 0


def _claims(rows, fast: bool):
    claims = []
    if fast:
        neg = [r for r in rows if r[SENSE] == "negative"]
        pos = [r for r in rows if r[SENSE] == "positive"]
        for r in neg:
            ok = r["max_period_s"] > 10 * r[PERIOD]
            claims.append(("negative sense spins down to slow rotation", bool(ok and r["hybrid_full_stretches"] >= 1),
                           f"negative sense: longest period {r['max_period_s']:.4g} s, "
                           f"{r['hybrid_full_stretches']} full stretch(es); expected a spin-down by > 10x and >= 1"))
        for r in pos:
            ok = r["min_period_s"] < 0.5 * r[PERIOD] and r["max_period_s"] <= r[PERIOD] * (1 + 1e-6)
            claims.append(("positive sense spins up throughout", bool(ok and r["hybrid_full_stretches"] == 0),
                           f"positive sense: period {r[PERIOD]:.4g} s -> shortest {r['min_period_s']:.4g} s (longest "
                           f"{r['max_period_s']:.4g} s), {r['hybrid_full_stretches']} full stretch(es); expected it to "
                           "halve, never to exceed P0, and the averaging to hold throughout"))
        return claims
    for k, name in enumerate(FEATURES):
        n = sum(r["features"][k] for r in rows)
        claims.append((f"some case: {name}", n > 0, f"{name}: {n} of {len(rows)} cases"))
    n_all = sum(all(r["features"]) for r in rows)
    claims.append(("some case reproduces all three features (the region)", n_all > 0,
                   f"all three features: {n_all} of {len(rows)} cases"))
    return claims


def _label(r) -> str:
    return (f"{r[SENSE][:3]} P0={r[PERIOD]:.3g} s"
            + (f", array {r[ANGLE]:g} deg" if ANGLE in r else "") + (f", slosh {r[SLOSH]:g}" if SLOSH in r else ""))


def _figure(rows, grid, path: Path, sweep_dir: Path, fast: bool) -> None:
    """Left: features met per case (grid of the swept values); right: the periods of the best cases over
    the calendar beside the observed regimes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from spinevo.result import Result
    from spinevo.sweep.engine import case_folder
    from spinevo.view.history import _OBSERVED, _dates, goes8_timeline, simulated_regimes

    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(14, 5.5), gridspec_kw={"width_ratios": [1, 1.4]})
    score_ = np.array([sum(r["features"]) for r in rows])
    labels = [_label(r) for r in rows]
    order = np.argsort(-score_, kind="stable")
    shown = order[: min(len(rows), 40)]
    ax0.barh(range(len(shown)), score_[shown], color=["tab:green" if score_[i] == 3 else "tab:orange"
                                                      if score_[i] == 2 else "tab:gray" for i in shown])
    ax0.set_yticks(range(len(shown)), [labels[i] for i in shown], fontsize=6)
    ax0.invert_yaxis()
    ax0.set_xlim(0, 3)
    ax0.set_xticks([0, 1, 2, 3])
    ax0.set_xlabel("timeline features reproduced (of 3)")
    ax0.set_title("cases ranked" + (" (top 40)" if len(rows) > 40 else ""), fontsize=9)
    best = [int(i) for i in order[:4]]
    for k, i in enumerate(best):
        ds = Result.load(case_folder(sweep_dir, grid.cases[i]) / "result.nc").to_dataset()
        d = _dates(ds)
        P = 2 * np.pi / np.linalg.norm(ds["omega_BN_B"].values, axis=1)
        line, = ax1.semilogy(d, P, lw=1, label=labels[i] + f" ({score_[i]}/3)")
        tumbling = np.isin(simulated_regimes(ds), ("LAM", "separatrix"))
        ax1.semilogy(d[tumbling], P[tumbling], ".", ms=2, color=line.get_color())
    shown_states = [e for e in goes8_timeline() if e.state in _OBSERVED and not e.state.startswith("decommissioned")]
    for k, e in enumerate(shown_states):
        ax1.axvspan(e.start, e.end, color=_OBSERVED[e.state][0], alpha=0.15, lw=0)
        ax1.text(e.start, 0.97 - 0.05 * k, " observed: " + _OBSERVED[e.state][1], transform=ax1.get_xaxis_transform(),
                 fontsize=6, va="top", ha="right" if e.start.astype("datetime64[Y]").astype(int) + 1970 > 2012 else "left",
                 color=_OBSERVED[e.state][0])
    ax1.set_ylabel("spin period 2 pi/|omega| [s] (dots: tumbling)")
    ax1.legend(fontsize=6, loc="lower left")
    ax1.set_title("best cases beside GOES-8's observed states (bands)", fontsize=9)
    fig.suptitle("GOES-8 calibration: initial spin x array angle x slosh, hybrid YORP + slosh runs"
                 + (" (FAST)" if fast else ""), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _report(rows, claims, fast: bool) -> str:
    head = ("| case | uniform before 2014 | first tumbling after 2013 | switches 2014-18 | period 2013 [s] | "
            "longest period [s] | full stretches | features |\n|---|---|---|---|---|---|---|---|\n")
    body = "\n".join(
        f"| {_label(r)} | {100 * r['uniform_fraction_before_2014']:.0f} % | "
        + ("never" if not np.isfinite(r["onset_yr"]) else f"{r['onset_yr']:.2f}")
        + f" | {r['switches_2014_2018']} | {r['period_2013_s']:.3g} | {r['max_period_s']:.3g} | "
        f"{r['hybrid_full_stretches']} | {sum(r['features'])}/3 |" for r in rows)
    region = [r for r in rows if all(r["features"])]
    verdict = "\n".join(f"- {'PASS' if ok else 'FAIL'} {name}: {msg}" for name, ok, msg in claims)
    return f"""# GOES-8 calibration ({'FAST' if fast else 'full'} run)

Regimes scored against the shipped GOES-8 timeline (features: {', '.join(FEATURES)}).
Region reproducing all three: {len(region)} of {len(rows)} cases{': ' + '; '.join(_label(r) for r in region) if region else ''}.

{head}{body}

## Claims

{verdict}
"""

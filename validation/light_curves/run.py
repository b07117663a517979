"""Synthetic light curves against closed forms and the synodic shift (see ``source.md``).

Claims (each a function in :data:`CLAIMS`, returning a dict with ``pass`` and its figures):

1. Lambert sphere: the inscribed lat-lon polyhedron's phase curve (diffuse only) converges to
   Russell's (1916) (2 rho R^2 / 3 pi)(sin a + (pi - a) cos a) at second order in the grid spacing
   (error ratio of the finest pair in [3, 5]; finest error below 2 (pi / n_lat)^2).
2. Flat plate, diffuse and specular: (a) at the mirror geometry (normal on the phase-angle
   bisector) F = E A cos^2(a/2) [rho_d/pi + rho_s (m+2)/(2 pi)] / d^2 to 1e-12 relative; (b) the
   plate turning about the normal of the scattering plane: the signal integrated over a turn equals
   the closed forms (rho_d / 2 pi)[(pi - a) cos a + sin a] (diffuse) and rho_s (m+2)/(2 pi) x
   (1/2)[cos a I_m + I_{m+1}], I_m = (sqrt(pi)/2) Gamma((m+1)/2)/Gamma(m/2+1) (the Phong lobe),
   per unit E A / d^2 and rotation rate, within 1e-6 (the trapezoid rule on 2e5 phases).
3. Synodic shift: a plate spinning slowly (sidereal period 1200 s) about the normal of an
   equatorial GEO orbit, seen from the geocenter near the March equinox (Sun in the plane of the
   spin) between phase angles 30 and 150 deg: the glints' mean spacing equals the apparent period
   of :func:`spinevo.observation.lightcurve.synodic_period` (the spin rate minus the bisector's
   rate) within 1e-5 relative (the Sun is 0.1 deg out of the spin plane; glint times from 0.5-s
   samples refined by a parabola through log F), while it differs from the sidereal period by more than 5e-3
   (the shift is resolved, ~0.7 %).

4. Round trip, uniform rotator (:func:`claim_round_trip_uniform`): a spinevo run -> an observation
   table holding the synodic period the photometry should show -> :func:`spinevo.observation.compare.compare`
   (the real photometry and period analysis) -> residual within 3 sigma of a 0.1 % error bar, regime
   agreed, the synodic shift large enough (> 0.3 %) that the sidereal period would fail.
5. Round trip, long-axis tumbler (:func:`claim_round_trip_tumbler`, full mode only): the scenario's
   own LAM start observed through a night from Anderson Mesa (:data:`TUMBLER_NIGHT`), the run's
   dynamical (P_phi, P_psi) in the table, 1 % error bars; both residuals within 3 sigma and the
   regime agreed. It FAILS: the GOES-like tumbler's light curve is a glint comb at one combination
   frequency and the analysis classifies it uniform (``spinevo validate light-curves`` reports it,
   with the lines and their identification). Its diagnosis (:func:`_tumbler_diagnosis`, figure
   ``round_trip_tumbler.png``) shows that the night's light curve does not carry the precession:
   even at the run's exact 1/P_phi the sidebands of the comb do not beat it, while the same attitude
   with the Sun-object-observer geometry held fixed does and is classified tumbling (source.md).
6. Round trip, the same tumbler with the geometry held fixed (:func:`claim_round_trip_tumbler_held`, fast
   mode too): the light curve simulated by ``compare`` (``simulate=`` with :class:`_HeldOrbit`, the
   geocentre as observer), the table holding the run's (P_phi, P_psi) with 1 % error bars, state LAM:
   classified tumbling, the fundamentals' basis f1 = 4/P_phi + 4/P_psi, f2 = 2/P_phi identified within
   3 sigma at the run's periods, and (P_phi, P_psi) solved from it within 3 sigma of the table
   (:func:`spinevo.observation.periods.basis_match`). Claims 5 and 6 together: the chain recovers a
   tumbler when the light curve carries it; the GEO night from Anderson Mesa does not.

The period-recovery claims of the period analysis (``validation/light_curves/periods_claims.py``,
synthetic light curves with known truth) run with these (:func:`_periods_claims`).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.special import gammaln  # noqa: E402

from spinevo.environment.bodies import plate, polyhedral_sphere  # noqa: E402
from spinevo.environment.optics import Optical  # noqa: E402
from spinevo.environment.orbit import KeplerOrbit  # noqa: E402
from spinevo.environment.sun import sun_table  # noqa: E402
from spinevo.observation.lightcurve import light_curve, phase_angle_bisector, synodic_period  # noqa: E402
from spinevo.observation.photometry import reflected_flux  # noqa: E402


def lambert_sphere(alpha, R=1.0, rho=1.0):
    """Russell (1916): flux of a Lambert sphere per unit E / d^2 at phase angle ``alpha`` [rad]."""
    return 2 * rho * R * R / (3 * math.pi) * (np.sin(alpha) + (math.pi - alpha) * np.cos(alpha))


def _in_plane(alpha):
    """Sun and observer directions at +/- alpha/2 from x in the x-y plane."""
    a = np.atleast_1d(alpha)
    s = np.stack([np.cos(a / 2), np.sin(a / 2), 0 * a], 1)
    o = np.stack([np.cos(a / 2), -np.sin(a / 2), 0 * a], 1)
    return s, o


# ------------------------------------------------------------------------------------------ claims
def claim_lambert_sphere(fast: bool, out: Path) -> dict:
    rho = 0.6
    alpha = np.linspace(0.0, 3.0, 61)
    s = np.tile([1.0, 0.0, 0.0], (alpha.size, 1))
    o = np.stack([np.cos(alpha), np.sin(alpha), 0 * alpha], 1)
    exact = lambert_sphere(alpha, 1.0, rho)
    grids = (8, 16, 32) if fast else (8, 16, 32, 64)
    err, curves = [], {}
    for n in grids:
        F = reflected_flux(polyhedral_sphere(1.0, Optical(0.0, rho, 0.8), n), s, o, 1.0, 1.0)
        curves[n] = F
        err.append(float(np.max(np.abs(F - exact)) / exact[0]))
    ratio = err[-2] / err[-1]
    ok = err[-1] < 2 * (math.pi / grids[-1]) ** 2 and 3.0 < ratio < 5.0
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    ax[0].plot(np.degrees(alpha), exact / exact[0], "k-", lw=2, label="Lambert sphere (Russell 1916)")
    ax[0].plot(np.degrees(alpha), curves[grids[0]] / exact[0], "--", label=f"polyhedron n_lat = {grids[0]}")
    ax[0].plot(np.degrees(alpha), curves[grids[-1]] / exact[0], ":", label=f"polyhedron n_lat = {grids[-1]}")
    ax[0].set(xlabel="phase angle [deg]", ylabel="flux / flux(0)", title="Lambert sphere phase curve")
    ax[0].legend(fontsize=7)
    ax[1].loglog(grids, err, "o-", label="max relative error")
    g = np.array([grids[0], grids[-1]], float)
    ax[1].loglog(g, 2 * (math.pi / g) ** 2, "k--", label="bound 2 (π/n)²")
    ax[1].set(xlabel="n_lat", ylabel="error / flux(0)", title="second-order convergence")
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "lambert_sphere.png", dpi=110)
    plt.close(fig)
    return {"pass": bool(ok), "n_lat": list(grids), "rel_err": err, "ratio_finest": ratio}


def _lobe_integral(m):
    """I_m = integral over |theta| < pi/4 of cos^m(2 theta) = (sqrt(pi)/2) Gamma((m+1)/2) / Gamma(m/2 + 1)."""
    return 0.5 * math.sqrt(math.pi) * math.exp(gammaln((m + 1) / 2) - gammaln(m / 2 + 1))


def claim_flat_plate(fast: bool, out: Path) -> dict:
    A, E, d, m = 2.0, 1361.0, 3.8e7, 100.0
    rs, rd = 0.3, 0.4
    alpha = np.linspace(0.05, 3.0, 40)
    s, o = _in_plane(alpha)
    F = reflected_flux(plate([1.0, 0, 0], A, Optical(rs, rd, 0.8)), s, o, E, d, exponent=m)
    ref = E * A * np.cos(alpha / 2) ** 2 * (rd / math.pi + rs * (m + 2) / (2 * math.pi)) / d ** 2
    mirror = float(np.max(np.abs(F / ref - 1)))
    # the plate turning by theta about z (normal (cos th, sin th, 0)); integrate over one turn
    n_phase = 200_000 if not fast else 100_000
    th = np.linspace(-math.pi, math.pi, n_phase + 1)
    turns, shown = {}, {}
    for a in (0.3, 1.0, 1.4):
        sa, oa = _in_plane(a)
        nrm = np.stack([np.cos(th), np.sin(th), 0 * th], 1)
        # rotate the geometry instead of the plate: directions in the plate's frame
        c, sn = np.cos(-th), np.sin(-th)
        rot = lambda v: np.stack([c * v[0, 0] - sn * v[0, 1], sn * v[0, 0] + c * v[0, 1], 0 * th], 1)  # noqa: E731
        out_d = {}
        for name, opt in (("diffuse", Optical(0.0, rd, 0.8)), ("specular", Optical(rs, 0.0, 0.8))):
            f = reflected_flux(plate([1.0, 0, 0], 1.0, opt), rot(sa), rot(oa), 1.0, 1.0, exponent=m)
            out_d[name] = float(np.trapezoid(f, th))
            if a == 1.0:
                shown[name] = f
        closed = {"diffuse": rd / (2 * math.pi) * ((math.pi - a) * math.cos(a) + math.sin(a)),
                  "specular": rs * (m + 2) / (2 * math.pi) * 0.5 * (math.cos(a) * _lobe_integral(m)
                                                                   + _lobe_integral(m + 1))}
        turns[f"{a:g}"] = {k: {"integral": out_d[k], "closed_form": closed[k],
                               "rel_err": abs(out_d[k] / closed[k] - 1)} for k in closed}
        del nrm
    worst = max(v["rel_err"] for t in turns.values() for v in t.values())
    ok = mirror < 1e-12 and worst < 1e-6
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    ax = axes[0]
    ax.semilogy(np.degrees(alpha), F / (E * A / d ** 2), "o", ms=3, label="facet sum")
    ax.semilogy(np.degrees(alpha), ref / (E * A / d ** 2), "k-", label="closed form, mirror geometry")
    ax.set(xlabel="phase angle [deg]", ylabel="F d² / (E A)", title="flat plate on the phase-angle bisector")
    ax.legend(fontsize=7)
    t1 = turns["1"]
    for name, f in shown.items():
        axes[1].plot(np.degrees(th), f, label=f"{name}: ∫ = {t1[name]['integral']:.10f} "
                                             f"(closed form {t1[name]['closed_form']:.10f})")
    axes[1].set(xlabel="plate rotation from the bisector θ [deg]", ylabel="F d² / (E A)", xlim=(-100, 100),
                title="plate turning, phase angle 1 rad")
    axes[1].legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(out / "flat_plate.png", dpi=110)
    plt.close(fig)
    return {"pass": bool(ok), "mirror_max_rel_err": mirror, "turn_integrals": turns, "worst_turn_rel_err": worst}


def _peak_times(t, f):
    """Times of the local maxima of ``f`` above 2 % of its maximum, refined by a parabola through log f."""
    lf = np.log(np.maximum(f, 1e-300))
    i = np.where((f[1:-1] > f[:-2]) & (f[1:-1] >= f[2:]) & (f[1:-1] > 0.02 * f.max()))[0] + 1
    y0, y1, y2 = lf[i - 1], lf[i], lf[i + 1]
    dt = t[1] - t[0]
    return t[i] + 0.5 * dt * (y0 - y2) / (y0 - 2 * y1 + y2)


def claim_synodic(fast: bool, out: Path) -> dict:
    epoch = "2026-03-20T12:00:00"
    P_sid = 1200.0
    hours = 8.0
    t = np.arange(0.0, hours * 3600.0 + 0.5, 0.5 if not fast else 1.0)
    r_sun0 = sun_table(epoch, 0.0).position(0.0)
    ra_sun = math.degrees(math.atan2(r_sun0[1], r_sun0[0]))
    orb = KeplerOrbit.geostationary(ra_sun - 150.0)          # phase angle 30 deg at t = 0, growing
    phi = 2 * math.pi * t / P_sid
    q = np.column_stack([np.cos(phi / 2), 0 * t, 0 * t, np.sin(phi / 2)])   # body turning +phi about N z
    f = plate([1.0, 0.0, 0.0], 4.0, Optical(0.5, 0.05, 0.8))
    ds = light_curve(t, q, facets=f, epoch_utc=epoch, orbit=orb, site="geocenter", exponent=400.0)
    flux = ds["flux"].values
    peaks = _peak_times(t, flux)
    P_meas = float((peaks[-1] - peaks[0]) / (peaks.size - 1))
    sel = (t >= peaks[0]) & (t <= peaks[-1])
    P_syn = synodic_period(P_sid, [0, 0, 1.0], t, ds["bisector_N"].values)
    w_mean = float(np.trapezoid(2 * math.pi / P_syn[sel], t[sel]) / (t[sel][-1] - t[sel][0]))
    P_pred = 2 * math.pi / w_mean
    rel = abs(P_meas / P_pred - 1)
    shift = P_meas / P_sid - 1
    ok = rel < 1e-5 and abs(shift) > 5e-3
    spacing = np.diff(peaks)
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    ax[0].plot(t / 3600, flux / np.nanmax(flux), lw=0.6)
    ax[0].set(xlabel="time [h]", ylabel="flux / max", title="plate glints (P_sid = 1200 s), geocenter, GEO")
    ax[1].plot(0.5 * (peaks[1:] + peaks[:-1]) / 3600, spacing, "o", ms=3, label="glint spacing")
    ax[1].plot(t / 3600, P_syn, "k-", label="synodic_period")
    ax[1].axhline(P_sid, color="gray", ls="--", label="sidereal")
    ax[1].set(xlabel="time [h]", ylabel="period [s]", title="synodic shift")
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "synodic_shift.png", dpi=110)
    plt.close(fig)
    return {"pass": bool(ok), "P_sidereal": P_sid, "P_measured": P_meas, "P_predicted": P_pred,
            "rel_err": rel, "shift": shift, "n_glints": int(peaks.size)}


def _round_trip_run(out: Path, nutation_deg: float, epoch_utc: str = "2010-06-21T00:00:00Z"):
    """A 4-h full-method run of the GOES-like viscous scenario at a solstice epoch (no eclipse at
    GEO), saved every minute: the result the round trips observe."""
    from spinevo.run.runner import run_scenario
    from spinevo.scenario import load_scenario

    root = Path(__file__).resolve().parents[2]
    scn = load_scenario(root / "scenarios" / "goes8_detumble_viscous.toml").with_overrides(
        {"epoch_utc": epoch_utc, "solver.method": "full", "solver.horizon": 4 * 3600.0,
         "solver.save_every": 60.0, "initial.nutation_deg": nutation_deg,
         "initial.regime": "SAM" if nutation_deg < 3.0 else "LAM"})
    return run_scenario(scn, out, progress=False, summary=False, plots=False, overwrite=True)


def claim_round_trip_uniform(fast: bool, out: Path) -> dict:
    """simulate -> observation table -> ``spinevo compare`` -> residual consistent with 0 (uniform).

    The run spins about its major axis; the "observed" period is the synodic period the photometry
    should show from the geocentre (:func:`synodic_period` along the light curve's own phase-angle
    bisector, averaged over the window), with a 0.1 % error bar: small enough that the sidereal
    period (0.6 % shorter here) would fail by ~5 sigma. ``compare`` then simulates the light
    curve from the result with the real photometry and extracts the period with
    :func:`spinevo.observation.periods.analyze_periods`. Claim: |residual| <= 3 sigma and the
    regime agrees. Threshold: 3 sigma of the stated error bar."""
    from spinevo.observation import compare as cmp
    from spinevo.observation.lightcurve import light_curve_at

    res = _round_trip_run(out / "round_trip_uniform", 0.0)
    ds = res.dataset
    P_sid = float(2 * np.pi / np.linalg.norm(ds.omega_BN_B.values[0]))
    axis = ds.H_N.values[0] / np.linalg.norm(ds.H_N.values[0])
    duration, cadence = 6.0 * P_sid, P_sid / 60.0
    lc = light_curve_at(res, "2010-06-21T01:00:00", site="geocenter", duration_s=duration, cadence_s=cadence)
    P_syn = float(np.mean(synodic_period(P_sid, axis, lc.time.values, lc.bisector_N.values)))
    tab = out / "round_trip_uniform.csv"
    tab.write_text("epoch,site,state,period1_s,period1_err_s,period_kind,duration_s,cadence_s,source\n"
                   f"2010-06-21T01:00:00Z,geocenter,uniform,{P_syn:.6f},{0.001 * P_syn:.6f},synodic_rotation,"
                   f"{duration:.3f},{cadence:.6f},round trip\n")
    row = next(r for r in cmp.compare(res, tab) if r.compared)
    ok = res.status == "ok" and row.agreement == "yes" and abs(row.residual1_sigma) <= 3.0
    return {"pass": bool(ok and abs(P_syn / P_sid - 1) > 3e-3), "P_sidereal": P_sid, "P_synodic_truth": P_syn,
            "P_recovered": row.sim_period1,
            "P_recovered_err": row.sim_period1_err, "residual_sigma": row.residual1_sigma,
            "sim_state": row.sim_state, "agreement": row.agreement}


#: the tumbler round trip's observation: a real site and night (see claim_round_trip_tumbler)
TUMBLER_NIGHT = {"run_epoch": "2010-12-21T00:00:00Z", "start": "2010-12-21T01:20:00Z", "site": "lowell_anderson_mesa",
                 "duration_s": 43200.0, "cadence_s": 10.0, "nutation_deg": 75.0}


def claim_round_trip_tumbler(fast: bool, out: Path) -> dict:
    """The round trip for a long-axis tumbler seen as an observer would: the scenario's own LAM start
    (nutation 75 deg), observed from Lowell's Anderson Mesa (MPC 688) through the night of
    2010-12-21 (01:20-13:20 UTC: the GOES-8 graveyard orbit at elevation 41-54 deg, the Sun below
    -12 deg, phase angle 17-113 deg, no eclipse), 10-s cadence. The table holds the run's dynamical
    (P_phi, P_psi) with 1 % error bars; the analysis divides out the night's phase-angle trend
    (``detrend=2``: 12 h hold ~37 turns). Claim: both residuals <= 3 sigma and the regime agrees
    (full mode only). It FAILS (see source.md): the GOES-like body's light curve is a glint comb at
    the harmonics of 1/P_phi + 1/P_psi (four glints per turn of the body rate), and the period
    analysis calls it uniform. The precession shows only in which glints appear (bursts), and the
    Sun-object-observer geometry turns through the night (the satellite-to-site direction by ~180 deg
    in inertial space), so that envelope is not periodic: the night's light curve holds no power at the
    precession sidebands beyond the comb, even at the run's exact frequencies (``diagnosis``). The
    same attitude seen with the geometry held fixed is classified tumbling, and its round trip through
    ``compare`` passes (:func:`claim_round_trip_tumbler_held`). This is the observation's
    limit, not the analysis's; the night, the body and the thresholds are not tuned to pass.

    The figures returned say why: the dominant and fundamental periods, the residual fraction of the
    single-period fit, ΔBIC, and each detected line with its (n_phi, n_psi) in the run's (P_phi,
    P_psi) (:meth:`PeriodAnalysis.relation`), the lowest-order near-resonances p/P_phi - q/P_psi
    with their beat periods, and ``diagnosis`` (:func:`_tumbler_diagnosis`: the held-geometry
    analysis, the sideband fits of both light curves, the glint epochs and phases)."""
    from spinevo.observation import compare as cmp

    night = TUMBLER_NIGHT
    res = _round_trip_run(out / "round_trip_tumbler", night["nutation_deg"], night["run_epoch"])
    ds = res.dataset
    i = int(np.argmin(np.abs(ds.time.values - 4800.0)))  # the saved state nearest the window's start
    P_phi, P_psi = float(ds.period_precession.values[i]), float(ds.period_omega.values[i])
    tab = out / "round_trip_tumbler.csv"
    tab.write_text("epoch,site,state,period1_s,period1_err_s,period2_s,period2_err_s,period_kind,duration_s,"
                   "cadence_s,source\n"
                   f"{night['start']},{night['site']},tumbling,{P_phi:.6f},{0.01 * P_phi:.6f},{P_psi:.6f},"
                   f"{0.01 * P_psi:.6f},P_phi,{night['duration_s']:g},{night['cadence_s']:g},round trip\n")
    # the night's phase-angle trend (phase 17-113 deg) divided out, as an observer reduces a night
    row = next(r for r in cmp.compare(res, tab, detrend=2) if r.compared)
    from spinevo.observation.lightcurve import light_curve_at

    lc = light_curve_at(res, night["start"].rstrip("Z"), site=night["site"], duration_s=night["duration_s"],
                        cadence_s=night["cadence_s"])
    diagnosis = _tumbler_diagnosis(res, night, P_phi, P_psi, lc, out)
    ok = (res.status == "ok" and row.agreement == "yes" and abs(row.residual1_sigma) <= 3.0
          and abs(row.residual2_sigma) <= 3.0)
    a = row.analysis
    rel = a.relation(P_phi, P_psi) if a is not None else {"lines": []}
    beats = sorted((abs(p / P_phi - q / P_psi), p, q) for p in range(1, 9) for q in range(1, 5))[:3]
    return {"pass": bool(ok), "P_phi": P_phi, "P_psi": P_psi, "recovered": [row.sim_period1, row.sim_period2],
            "residual_sigma": [row.residual1_sigma, row.residual2_sigma], "sim_state": row.sim_state,
            "agreement": row.agreement, "analysis_status": row.status, "observation": night,
            "basis": row.basis.label() if row.basis is not None else "",
            "dominant_period": getattr(a, "dominant_period", float("nan")),
            "fundamental_period": getattr(a, "fundamental_period", float("nan")),
            "residual_fraction_uniform": getattr(a, "residual_fraction_uniform", float("nan")),
            "delta_bic": getattr(a, "delta_bic", float("nan")),
            "lines": [{"period_s": 1 / f, "amplitude": ln.amplitude, "label": ln.label(), "n_phi_n_psi": c}
                      for (f, c), ln in zip(rel["lines"], a.lines)] if a is not None else [],
            "near_resonances": [{"p": p, "q": q, "beat_h": 1 / d / 3600 if d > 0 else float("inf")}
                                for d, p, q in beats], "diagnosis": diagnosis}


def _former_mapping(f1, f2, f_target):
    """compare's mapping before the basis (for the record in the claim's output): the combination
    |n1 f1 + n2 f2| / d (|n| <= 2, d = 1, 2) nearest to ``f_target``, as a period [s]."""
    return 1 / min((abs(n1 * f1 + n2 * f2) / d for d in (1, 2) for n1 in range(-2, 3) for n2 in range(-2, 3)
                    if n1 or n2), key=lambda f: abs(f - f_target))


def claim_round_trip_tumbler_held(fast: bool, out: Path) -> dict:
    """The tumbler round trip where the observation can carry the precession: the same run as
    :func:`claim_round_trip_tumbler` (the scenario's LAM start, nutation 75 deg), its light curve simulated
    by ``compare`` with the Sun-object-observer geometry held fixed (:class:`_HeldOrbit`: the satellite held
    at its position at the middle of the night claim's window, 07:20 UTC, and seen from the geocentre:
    phase angle 23 deg, no eclipse; the diagnosis's geometry), from 01:20 UTC for 12 h (fast mode: 6 h, the
    geometry held at the same instant), 10-s cadence, the flux as it is (no trend to divide out). The table holds
    the run's dynamical (P_phi, P_psi) with 1 % error bars, state LAM. ``compare`` analyses the light curve
    with :func:`analyze_periods`, identifies the integer basis of its two fundamentals at the run's
    (P_phi, P_psi) within 3 sigma of their errors (:func:`spinevo.observation.periods.basis_match`) and
    solves (P_phi, P_psi) from them. Claim: the light curve is classified tumbling (agreement with LAM)
    and both residuals are within 3 sigma. It fails if the analysis misses the tumbling, if its
    fundamentals are no order-4 basis of the run's frequencies within 3 sigma, or if the solved periods
    miss the run's; with compare's former mapping (|n1 f1 + n2 f2| / d, |n| <= 2, d <= 2) the P_psi
    residual is -18 sigma (``former_mapping``). Full mode adds ``geometry_scan``: the 12-h light curve
    with the geometry held at 0, 3, 6, 9 and 12 h into the window (phase 70, 28, 23, 65, 108 deg),
    analysed as compare does; it is reported, not part of the pass (source.md)."""
    from spinevo.observation import compare as cmp
    from spinevo.observation.lightcurve import _result_scenario, light_curve_at, observation_orbit

    night = TUMBLER_NIGHT
    res = _round_trip_run(out / "round_trip_tumbler_held", night["nutation_deg"], night["run_epoch"])
    ds = res.dataset
    t_start = 4800.0  # the window's start, s after the run's epoch (01:20 UTC)
    i = int(np.argmin(np.abs(ds.time.values - t_start)))
    P_phi, P_psi = float(ds.period_precession.values[i]), float(ds.period_omega.values[i])
    duration = 6 * 3600.0 if fast else night["duration_s"]
    orbit = _HeldOrbit(observation_orbit(_result_scenario(res)), t_start + 0.5 * night["duration_s"])

    def held(result, epoch_utc, **kw):
        return light_curve_at(result, epoch_utc, orbit=orbit, **kw)

    tab = out / "round_trip_tumbler_held.csv"
    tab.write_text("epoch,site,state,period1_s,period1_err_s,period2_s,period2_err_s,period_kind,duration_s,"
                   "cadence_s,source\n"
                   f"{night['start']},geocenter,LAM,{P_phi:.6f},{0.01 * P_phi:.6f},{P_psi:.6f},{0.01 * P_psi:.6f},"
                   f"P_phi,{duration:g},{night['cadence_s']:g},round trip (held geometry)\n")
    row = next(r for r in cmp.compare(res, tab, simulate=held) if r.compared)
    ok = (res.status == "ok" and row.agreement == "yes" and abs(row.residual1_sigma) <= 3.0
          and abs(row.residual2_sigma) <= 3.0)
    a, b = row.analysis, row.basis
    former = {}
    if a is not None and a.period_kind == "P1":
        f1, f2 = 1 / a.periods[0], 1 / a.periods[1]
        for name, P, P_obs in (("P_phi", _former_mapping(f1, f2, 1 / P_phi), P_phi),
                               ("P_psi", _former_mapping(f1, f2, 1 / P_psi), P_psi)):
            former[name] = {"period_s": P, "residual_sigma": (P - P_obs) / (0.01 * P_obs)}
    return {"pass": bool(ok), "P_phi": P_phi, "P_psi": P_psi, "duration_s": duration,
            "recovered": [row.sim_period1, row.sim_period2],
            "recovered_err": [row.sim_period1_err, row.sim_period2_err],
            "residual_sigma": [row.residual1_sigma, row.residual2_sigma], "sim_state": row.sim_state,
            "sim_regime": row.sim_regime, "agreement": row.agreement, "analysis_status": row.status,
            "delta_bic": getattr(a, "delta_bic", float("nan")),
            "periods": list(getattr(a, "periods", [])), "periods_err": list(getattr(a, "periods_err", [])),
            "basis": b.label() if b is not None else "", "basis_z": list(b.z) if b is not None else [],
            "basis_chance": b.chance if b is not None else float("nan"),
            "phase_angle_deg": _held_phase_deg(res, night, orbit), "former_mapping": former,
            **({} if fast else {"geometry_scan": _geometry_scan(res, night, t_start, P_phi, P_psi)})}


def _geometry_scan(res, night, t_start, P_phi, P_psi):
    """The 12-h light curve with the geometry held at 0, 3, 6, 9, 12 h into the window, analysed as
    ``compare`` does (the flux as it is, :meth:`PeriodAnalysis.dynamical_periods` at the run's periods)."""
    from spinevo.observation.lightcurve import _result_scenario, light_curve_at, observation_orbit
    from spinevo.observation.periods import analyze_periods

    scan = []
    for hours in (0.0, 3.0, 6.0, 9.0, 12.0):
        orbit = _HeldOrbit(observation_orbit(_result_scenario(res)), t_start + 3600.0 * hours)
        lc = light_curve_at(res, night["start"].rstrip("Z"), site="geocenter", duration_s=night["duration_s"],
                            cadence_s=night["cadence_s"], orbit=orbit)
        keep = np.isfinite(lc.flux.values) & lc.visible.values.astype(bool)
        a = analyze_periods(lc.time.values[keep], lc.flux.values[keep])
        d = a.dynamical_periods(P_phi, P_psi)
        scan.append({"hold_h": hours, "phase_angle_deg": float(np.degrees(np.nanmean(lc.phase_angle.values))),
                     "classification": a.classification, "delta_bic": a.delta_bic, "basis": d.label(),
                     "P_phi": d.P_phi, "P_phi_err": d.P_phi_err, "P_psi": d.P_psi, "P_psi_err": d.P_psi_err})
    return scan


def _held_phase_deg(res, night, orbit):
    """The held geometry's phase angle [deg] over the window's first minute (the Sun moves 0.5 deg in 12 h)."""
    from spinevo.observation.lightcurve import light_curve_at

    lc = light_curve_at(res, night["start"].rstrip("Z"), site="geocenter", duration_s=60.0, cadence_s=30.0,
                        orbit=orbit)
    return float(np.degrees(np.nanmean(lc.phase_angle.values)))


class _HeldOrbit:
    """An orbit whose satellite stays at its position at ``t_hold`` (the other attributes delegated): with
    the geocentre as observer and the Sun moving 0.5 deg in 12 h, the Sun-object-observer directions are
    held fixed while the attitude runs as in the night (the diagnosis of :func:`claim_round_trip_tumbler`)."""

    def __init__(self, orbit, t_hold: float):
        self._orbit, self._t_hold = orbit, float(t_hold)

    def __getattr__(self, name):
        return getattr(self._orbit, name)

    def position(self, t):
        r = np.asarray(self._orbit.position(np.atleast_1d(self._t_hold)), float).reshape(1, 3)
        return np.repeat(r, np.size(t), axis=0)


def _detrended(t, flux):
    """The light curve with its ln-flux quadratic divided out, as ``analyze_periods(detrend=2)`` does
    (:func:`spinevo.observation.periods._divide_trend`)."""
    from spinevo.observation.periods import _divide_trend

    t = np.asarray(t, float) - float(np.min(t))
    y = np.asarray(flux, float)
    return _divide_trend(t, y, np.ones_like(y), float(t.max()), 2)[0]


def _detrended_fits(t, y):
    """The tools to fit a detrended light curve ``y`` (:func:`_detrended`): returns (chi2(freqs): chi2 of a
    linear fit of a constant and sinusoids at ``freqs``, bic(chi2, p), chi2 of a constant, N, span)."""
    t = np.asarray(t, float) - float(np.min(t))
    span, n = float(t.max()), t.size

    def chi2(freqs):
        th = 2 * np.pi * np.outer(t, freqs)
        X = np.concatenate([np.ones((n, 1)), np.sin(th), np.cos(th)], axis=1)
        r = y - X @ np.linalg.lstsq(X, y, rcond=None)[0]
        return float(r @ r)

    def bic(c, p):
        return n * math.log(c / n) + p * math.log(n)

    c0 = float(np.sum((y - y.mean()) ** 2))
    return chi2, bic, c0, n, span


def _sidebands(t, flux, f_s0, f_phi, n_comb=44, m_max=3, n_grid=161):
    """Does the light curve carry power at the tumbler's sidebands j f_s + m f_phi (|m| <= m_max) beyond the
    single-period comb j f_s (j <= n_comb, up to the 10-s cadence's Nyquist frequency)? f_s (the body-rate
    combination 1/P_phi + 1/P_psi as seen) is the comb's best fundamental on a grid of ``n_grid`` points
    over +-0.4 % around ``f_s0`` (161 points: 0.005 % apart, a tenth of 1/(44 span), the resolution of the
    44th harmonic in f_s over the 12-h night), f_phi
    the run's precession frequency (the truth: an observer's guess could not do better).
    Returns the residual fractions (chi2 / chi2 of a constant) of both linear fits and
    Delta BIC = BIC_comb - BIC_lattice (> 10: the sidebands are detected)."""
    chi2, bic, c0, n, span = _detrended_fits(t, _detrended(t, flux))
    grid = f_s0 * np.linspace(0.996, 1.004, n_grid)
    combs = [chi2(f * np.arange(1, n_comb + 1)) for f in grid]
    i = int(np.argmin(combs))
    f_s, c_comb = float(grid[i]), combs[i]
    freqs = []
    for j in range(n_comb + 1):
        for m in range(-m_max, m_max + 1):
            f = j * f_s + m * f_phi
            if 0.5 / span < f < 0.5 / float(np.median(np.diff(np.sort(t)))) and all(abs(f - g) > 0.3 / span
                                                                                   for g in freqs):
                freqs.append(f)
    c_lat = chi2(np.array(freqs))
    return {"comb_period_s": 1 / f_s, "residual_fraction_comb": c_comb / c0, "residual_fraction_lattice": c_lat / c0,
            "n_lattice_lines": len(freqs),
            "delta_bic_comb_minus_lattice": bic(c_comb, 2 * n_comb + 1) - bic(c_lat, 2 * len(freqs) + 1)}


def _tumbler_diagnosis(res, night, P_phi, P_psi, lc_moving, out: Path) -> dict:
    """The tumbler night's light curve against the same attitude seen with the geometry held fixed.

    (1) Held geometry: the satellite held at its mid-window position and seen from the geocentre (the Sun
    moves 0.5 deg), so that the Sun and observer directions are fixed in inertial space while the attitude
    runs exactly as in the night: the light curve is then a stationary function of the two torque-free
    phases, and :func:`analyze_periods` (the same call as compare's) is run on it. (2) The sidebands
    j f_s + m f_phi of both light curves (:func:`_sidebands`). (3) The glints' timing: epochs of the maxima
    above 5x the median of the detrended flux, and their phase in the comb period (O - C)."""
    from spinevo.observation.lightcurve import light_curve_at, observation_orbit, _result_scenario
    from spinevo.observation.periods import analyze_periods

    t_mid = float(lc_moving.time.values[0] + 0.5 * night["duration_s"])
    orbit = _HeldOrbit(observation_orbit(_result_scenario(res)), t_mid)
    lc_held = light_curve_at(res, night["start"].rstrip("Z"), site="geocenter", duration_s=night["duration_s"],
                             cadence_s=night["cadence_s"], orbit=orbit)
    keep = np.isfinite(lc_moving.flux.values) & lc_moving.visible.values.astype(bool)
    t = lc_moving.time.values[keep]
    f_mov, f_held = lc_moving.flux.values[keep], lc_held.flux.values[keep]
    a = analyze_periods(t, f_held, detrend=2)
    rel = a.relation(P_phi, P_psi)
    f_s0 = 1 / P_phi + 1 / P_psi
    side = {"moving": _sidebands(t, f_mov, f_s0, 1 / P_phi), "held": _sidebands(t, f_held, f_s0, 1 / P_phi)}
    y_det, y_held = _detrended(t, f_mov), _detrended(t, f_held)
    # glint timing (moving night): maxima of the detrended flux and their phase in the comb period
    from scipy.signal import find_peaks

    pk, _ = find_peaks(y_det, height=5 * float(np.median(y_det)), distance=3)
    P_comb = side["moving"]["comb_period_s"]
    phase = ((t[pk] - t[0]) / P_comb) % 1.0
    fig, ax = plt.subplots(3, 1, figsize=(11, 9))
    ax[0].plot((t - t[0]) / 3600, y_det, lw=0.5, label="the night (phase 17-113 deg)")
    ax[0].plot((t - t[0]) / 3600, -y_held, lw=0.5, label="held geometry (negated)")
    ax[0].set(xlabel="time from 01:20 UTC [h]", ylabel="flux / ln-quadratic trend",
              title=f"LAM tumbler, P_phi = {P_phi:.1f} s, P_psi = {P_psi:.1f} s")
    ax[0].legend(fontsize=7)
    from astropy.timeseries import LombScargle

    span = float(t[-1] - t[0])
    fr = np.arange(3.5 * f_s0, 4.5 * f_s0, 0.05 / span)
    for y, lab in ((y_det, "the night"), (y_held, "held geometry")):
        ax[1].semilogy(fr * 1e3, LombScargle(t, y).power(fr), lw=0.6, label=lab)
    for m in range(-3, 4):
        ax[1].axvline((4 * f_s0 + m / P_phi) * 1e3, color="k" if m == 0 else "r", lw=0.5, ls=":")
    ax[1].set(xlabel="frequency [mHz]; dotted: 4 (1/P_phi + 1/P_psi) + m / P_phi, |m| <= 3", ylabel="LS power",
              title="around the strongest line: sidebands of the precession")
    ax[1].legend(fontsize=7)
    ax[2].scatter((t[pk] - t[0]) / 3600, phase, s=np.clip(y_det[pk], 5, 60))
    ax[2].set(xlabel="glint epoch [h]", ylabel=f"phase in {P_comb:.2f} s",
              title="glint timing (O - C against the comb period; marker size: glint height)")
    fig.tight_layout()
    fig.savefig(out / "round_trip_tumbler.png", dpi=100)
    plt.close(fig)
    return {"held_geometry": {"phase_angle_deg": float(np.degrees(np.nanmean(lc_held.phase_angle.values))),
                              "classification": a.classification, "status": a.status, "delta_bic": a.delta_bic,
                              "periods": list(a.periods), "f1_n_phi_n_psi": rel["f1"], "f2_n_phi_n_psi": rel["f2"],
                              "residual_fraction_uniform": a.residual_fraction_uniform},
            "sidebands": side, "n_glints": int(pk.size),
            "glint_phases": [float(x) for x in phase], "glint_epochs_s": [float(x) for x in t[pk] - t[0]]}


#: the claims run by :func:`main`, in order: name -> function(fast, out) -> dict with "pass"
CLAIMS = {
    "lambert_sphere": claim_lambert_sphere,
    "flat_plate": claim_flat_plate,
    "synodic": claim_synodic,
    "round_trip_uniform": claim_round_trip_uniform,
    "round_trip_tumbler_held": claim_round_trip_tumbler_held,
}
#: claims of the full run only (a 12-h tumbler light curve)
FULL_ONLY = {"round_trip_tumbler": claim_round_trip_tumbler}
# ---- period-recovery claims (validation/light_curves/periods_claims.py) ----------------------------


def _periods_claims(fast: bool) -> dict:
    """The period-recovery claims of ``periods_claims.py`` (``(name, check)`` pairs, ``check()``
    raising on failure) in this file's form: name -> function(fast, out) -> dict with "pass"."""
    import importlib.util
    import time

    spec = importlib.util.spec_from_file_location("spinevo_validation_periods_claims",
                                                  Path(__file__).resolve().parent / "periods_claims.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)

    def wrap(check):
        def run(_fast, _out):
            t0 = time.perf_counter()
            try:
                check()
            except AssertionError as exc:
                return {"pass": False, "error": str(exc)[:1000], "wall_s": time.perf_counter() - t0}
            return {"pass": True, "wall_s": time.perf_counter() - t0}
        return run

    return {f"periods: {name}": wrap(check) for name, check in mod.claims(fast)}


def main(fast: bool = False, out: Path | None = None) -> dict:
    """Run every claim of :data:`CLAIMS` and the period-recovery claims; write ``summary.json`` and
    the figures; raise on a failure."""
    out = Path(out) if out is not None else Path(__file__).parent / "output"
    out.mkdir(parents=True, exist_ok=True)
    claims = {**CLAIMS, **({} if fast else FULL_ONLY), **_periods_claims(fast)}
    summary = {name: fn(fast, out) for name, fn in claims.items()}
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=float))
    failed = [k for k, v in summary.items() if not v["pass"]]
    assert not failed, f"light_curves claims failed: {failed}: " + json.dumps(
        {k: summary[k] for k in failed}, default=float)[:2000]
    return summary


if __name__ == "__main__":  # pragma: no cover
    import sys

    print(json.dumps(main(fast="--fast" in sys.argv), indent=1, default=float))

"""Dissipated power at a spin state from a direct run of the free-floating Exudyn model.

``dissipated_power`` runs the free-floating Exudyn model from (omega_B, attitude) and
averages the hysteretic + viscous dissipation over whole body-rate cycles of the torque-free
motion. Start-up transient: a satellite released *undeformed* in its own centrifugal field
rings at its appendage frequencies forever (nothing but the joints damps it), and that
ringing would dominate the hysteresis. So the run starts from the quasi-static state at
t = 0 (deflections, rates and Bouc–Wen states on their steady loop, from the quasi-static
solve of :mod:`spinevo.appendage.quasistatic` run over ``transient`` cycles), and the first
``discard`` (default ``transient``) cycles of the direct run are still discarded before averaging.
The direct nodes of the dissipation table (:func:`spinevo.dissipation.table.node_power`) are this
estimate at the node's rigid state.
"""

from __future__ import annotations

import math

import numpy as np

from spinevo.appendage.model import ReducedSatellite
from spinevo.appendage.quasistatic import PowerEstimate, body_rate_period, quasi_static_initial
from spinevo.errors import check
from spinevo.flexible.run import run_flexible
from spinevo.flexible.settings import FlexibleSettings

__all__ = ["dissipated_power"]


def dissipated_power(reduced: ReducedSatellite, omega_B, q_BN=None, *, settings: FlexibleSettings | None = None,
                     n_cycles: int = 2, transient: int = 1, steps_per_cycle_qs: int = 2000,
                     discard: int | None = None, period: float | None = None,
                     save_every: float | None = None) -> PowerEstimate:
    """Mean dissipated power of the direct free-floating flexible model at a spin state.

    Parameters
    ----------
    reduced : ReducedSatellite
    omega_B : (3,) [rad/s]
    q_BN : (4,), optional (irrelevant for the torque-free internal dissipation)
    settings : FlexibleSettings (default GA, rho_inf = 1, dt = period/2000 capped at 0.05 s)
    n_cycles, transient : int
        Averaged body-rate cycles, and the quasi-static shakedown cycles of the start state
        (see module notes for the start-up).
    steps_per_cycle_qs : int
        Load samples per cycle of the quasi-static start solve.
    discard : int, optional
        Direct-run cycles discarded before the ``n_cycles`` averaged ones (default ``transient``).
    period : float, optional
        Body-rate period [s] (default :func:`~spinevo.appendage.quasistatic.body_rate_period`
        of ``omega_B``; a caller holding the torque-free motion passes its own).
    save_every : float, optional
        Save interval of the run [s] (default about every 50 steps, a whole number of saves
        per cycle); the cycle marks are the saves nearest the cycle boundaries.

    Returns
    -------
    PowerEstimate; its ``status``/``message`` are the run's (the ledger must close to
    ``settings.dissipation_tolerance`` of the run's dissipation, see
    :func:`spinevo.flexible.run.ledger_status`); details: period, frequency_ratio,
    E_cycle, run (FlexibleRun), marks (save indices of the cycle boundaries of the averaging
    window), status, message, ledger_over_dissipation. P_d is the slope of E_diss + E_visc over
    the window; sigma combines the cycle-to-cycle scatter and the ledger residual over it.
    """
    check(isinstance(n_cycles, int) and n_cycles >= 1, "n_cycles", n_cycles, "an integer >= 1")
    discard = transient if discard is None else discard
    check(isinstance(discard, int) and discard >= 0, "discard", discard, "an integer >= 0")
    if period is None:
        period = body_rate_period(reduced.structure, omega_B)
    if settings is None:
        settings = FlexibleSettings(dt=min(0.05, period / 2000))
    q_BN = (1.0, 0.0, 0.0, 0.0) if q_BN is None else q_BN
    init = quasi_static_initial(reduced, omega_B, transient, steps_per_cycle_qs)
    t_end = (discard + n_cycles) * period
    if save_every is None:
        save_every = period / max(1, int(round(period / settings.dt / 50)))
    run = run_flexible(reduced, omega_B, q_BN, t_end, settings, save_every=save_every, initial=init)
    E = run.E_diss + run.E_visc
    marks = [int(np.argmin(np.abs(run.t - (discard + k) * period))) for k in range(n_cycles + 1)]
    e_cycle = np.diff(E[marks])
    dt_win = run.t[marks[-1]] - run.t[marks[0]]
    P = float((E[marks[-1]] - E[marks[0]]) / dt_win)
    stat = float(np.std(e_cycle / period, ddof=1) / np.sqrt(n_cycles)) if n_cycles > 1 else 0.0
    led = float(np.max(np.abs(run.ledger[marks[0]:marks[-1] + 1] - run.ledger[marks[0]])) / dt_win)
    ratio = 2 * np.pi / period / reduced.first_appendage_frequency
    return PowerEstimate(P_d=P, sigma=math.hypot(stat, led), method="direct",
                         details={"period": period, "frequency_ratio": ratio, "E_cycle": e_cycle,
                                  "run": run, "marks": marks, "status": run.status, "message": run.message,
                                  "ledger_over_dissipation": run.ledger_over_dissipation()},
                         status=run.status, message=run.message)

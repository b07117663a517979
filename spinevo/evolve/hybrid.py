"""The hybrid method: averaged where the averaging holds, every rotation resolved where it does not.

Under the solar radiation torque the averaged integrator (:mod:`spinevo.evolve.averaged`) needs the
spin state to change little over its slowest fast period. A satellite that YORP spins *down* leaves
that range on its way through slow rotation — exactly where the literature's GOES-8 story turns
(uniform spin decays, the body passes through slow rotation and starts to tumble; Benson et al. 2020,
Acta Astronaut. 167:212): the torque then changes |H| by a large fraction within one rotation, and
the averaged state (T, H_N) has no meaning. The hybrid method steps through such stretches with the
full integrator (:mod:`spinevo.evolve.full`, the compiled facet torque and the sink) and returns to
the averaged one once the state is back well inside its validity.

Rules, in order:

* **Averaged stretches** run with a terminal event on the validity measure
  (:func:`spinevo.evolve.averaged.averaging_validity`) at :data:`HANDOVER_EPS`, below the averaged
  method's own limit :data:`~spinevo.evolve.averaged.VALIDITY_EPS`;
  the last save before the event is the hand-over state (a save of the averaged run is within
  validity by construction). A stretch that stalls (steps below a rotation, the averaged state held
  on the separatrix: :class:`spinevo.evolve.averaged._StallEvent`) hands over the same way.
* **Full stretches** start from that state. The averaged state is a representative point of the
  torque-free orbit (elliptic phase u = 0, the attitude mapping H_N onto it): the hand-over keeps
  H_N, T and the branch, not the rotation phase, which the averaged run never had. Each full
  stretch spans :data:`FULL_STRETCH_PERIODS` slowest fast periods of its starting state (at least
  one save interval, at most :data:`MAX_FULL_STRETCH`), with ``max_step`` a sixtieth of the
  rotation period at its start (the facet torque's terminator kinks, see
  :meth:`spinevo.evolve.ExternalTorque.solar`).
* **Return**: after each full stretch the validity measure is evaluated at its end state; below
  :data:`RETURN_EPS` (half the hand-over value: a hysteresis, so the method does not chatter) the
  next stretch is averaged.

The result is one :class:`~spinevo.evolve.types.Trajectory` on the requested save times, its
``stats["segments"]`` the list of (t_start, t_end, method) stretches. Without an external torque the
averaging never leaves its validity, and the hybrid method is the averaged one.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from spinevo.evolve.averaged import VALIDITY_EPS, averaging_validity, integrate_averaged
from spinevo.evolve.full import integrate_full
from spinevo.evolve.types import ExternalTorque, SolverSettings, Trajectory

__all__ = ["integrate_hybrid", "HANDOVER_EPS", "RETURN_EPS", "FULL_STRETCH_PERIODS", "MAX_FULL_STRETCH"]

#: an averaged stretch hands over to the full method at this validity measure (0.4 of the averaged
#: method's own limit: measured on a slow-rotation passage, the averaged |H| rate beyond it drifts
#: from the full one by several percent per day, tests/evolve/test_evolve_hybrid.py)
HANDOVER_EPS = 0.4 * VALIDITY_EPS
#: a full stretch hands back to the averaged method below this validity measure (half the hand-over
#: value: a hysteresis, so the method does not chatter)
RETURN_EPS = 0.5 * HANDOVER_EPS
#: a full stretch spans this many slowest fast periods of its starting state
FULL_STRETCH_PERIODS = 20.0
#: longest full stretch [s] (30 days)
MAX_FULL_STRETCH = 30 * 86400.0
#: full-method steps per rotation period at least (max_step = rotation period / this)
STEPS_PER_ROTATION = 60.0


def _stretch_end(ts: np.ndarray, i: int, span: float) -> int:
    """Index of the first save at or after ts[i] + span (at least i + 1, at most the last)."""
    j = int(np.searchsorted(ts, ts[i] + span, side="left"))
    return min(max(j, i + 1), ts.size - 1)


def integrate_hybrid(omega0_B, q0_BN, I_B, law, t_save, settings: SolverSettings,
                     external_torque: ExternalTorque | None = None, poll=None) -> Trajectory:
    """Hybrid evolution through the save times ``t_save`` (s); see :func:`spinevo.evolve.evolve` and the
    module notes. With the solar torque: averaged stretches while the averaging holds, full ones where
    it does not; without it, the averaged method."""
    ext = external_torque or ExternalTorque.none()
    avg_set = dataclasses.replace(settings, method="averaged")
    if ext.kind != 2:
        tr = integrate_averaged(omega0_B, q0_BN, I_B, law, t_save, avg_set, ext)
        tr.stats["segments"] = [(float(tr.t[0]), float(tr.t[-1]), "averaged")]
        return tr
    wall = time.perf_counter()
    ts = np.asarray(t_save, float)
    I_B = np.asarray(I_B, float)
    omega = np.asarray(omega0_B, float)
    q = np.asarray(q0_BN, float) / np.linalg.norm(q0_BN)
    pieces: list[Trajectory] = []
    segments: list[tuple[float, float, str]] = []
    i = 0
    eps, _, slow = averaging_validity(ts[0], omega, q, I_B, law, avg_set, ext.model)
    method = "averaged" if eps <= HANDOVER_EPS else "full"
    status, message = "ok", "reached t_end"
    while i < ts.size - 1:
        if method == "averaged":
            tr = integrate_averaged(omega, q, I_B, law, ts[i:], avg_set, ext, stop_at_limit=HANDOVER_EPS)
            stopped = tr.stats.get("limit_t") is not None
            if not stopped and tr.status not in ("ok", "outside_validity"):
                status, message = tr.status, tr.message
        else:
            rot = 2 * np.pi / float(np.linalg.norm(omega))
            j = _stretch_end(ts, i, min(FULL_STRETCH_PERIODS * max(slow, rot), MAX_FULL_STRETCH))
            full_set = dataclasses.replace(settings, method="full",
                                           max_step=min(float(settings.max_step), rot / STEPS_PER_ROTATION))
            tr = integrate_full(omega, q, I_B, law, ts[i:j + 1], full_set, ext, poll=poll)
            stopped = False
            if tr.status != "ok":
                status, message = tr.status, tr.message
        n = tr.t.size
        pieces.append(tr)
        segments.append((float(tr.t[0]), float(tr.t[-1]), method))
        if status != "ok":
            break
        omega, q = tr.omega_BN_B[-1], tr.q_BN[-1]
        i += n - 1
        if method == "averaged":
            if not stopped:
                # the averaged stretch ran to t_end: its post-run check may still have flagged a save
                status, message = tr.status, tr.message
                break
            method = "full"
            _, _, slow = averaging_validity(ts[i], omega, q, I_B, law, avg_set, ext.model)
        else:
            eps, _, slow = averaging_validity(ts[i], omega, q, I_B, law, avg_set, ext.model)
            if eps <= RETURN_EPS:
                method = "averaged"
    out = _join(pieces, I_B)
    n_full = sum(1 for s in segments if s[2] == "full")
    t_full = sum(s[1] - s[0] for s in segments if s[2] == "full")
    if n_full and status == "ok":
        message = (f"{message}; {n_full} full-method stretch(es) where the averaging left its validity, "
                   f"{t_full / 86400.0:.4g} d in all, first at t = {next(s[0] for s in segments if s[2] == 'full'):.6g} s")
    stats = {"method": "hybrid", "segments": segments, "wall_s": time.perf_counter() - wall,
             "n_steps": sum(int(p.stats.get("n_steps", 0)) for p in pieces),
             "n_rejected": -1, "n_rotations": sum(float(p.stats.get("n_rotations", 0.0)) for p in pieces),
             "full_time_s": t_full}
    return dataclasses.replace(out, status=status, message=message, stats=stats)


def _join(pieces: list[Trajectory], I_B) -> Trajectory:
    """One trajectory from consecutive stretches sharing their end/start save (dropped once);
    E_diss continued across stretches (each counts from its own start)."""
    t, w, q, P, E, H = [], [], [], [], [], []
    E_off = 0.0
    for k, p in enumerate(pieces):
        s = slice(0 if k == 0 else 1, None)
        t.append(p.t[s])
        w.append(p.omega_BN_B[s])
        q.append(p.q_BN[s])
        P.append(p.P_d[s])
        E.append(p.E_diss[s] + E_off)
        H.append(p.H_N[s])
        E_off += float(p.E_diss[-1])
    return Trajectory(t=np.concatenate(t), omega_BN_B=np.concatenate(w), q_BN=np.concatenate(q), P_d=np.concatenate(P),
                      E_diss=np.concatenate(E), H_N=np.concatenate(H), I_B=np.asarray(I_B, float))

"""The rigid-body state equivalent to a state of a flexible satellite.

The long-horizon model (:mod:`spinevo.evolve`) is a rigid body with the *undeformed* principal
inertia; the flexible Exudyn assembly (:mod:`spinevo.flexible`) is not: with the same body rates
its deflected, flapping appendages carry more |H| and energy, and even relaxed, its steady spin
about the deformed major axis has a different energy than |H|^2 / 2 I_max. Comparing the two
models, or placing a flexible measurement (a dissipation-table node) at a rigid state, needs a
map between their states; :class:`EquivalentRigidMap` is the one this package uses
(``TableOptions(label="equivalent")`` in :mod:`spinevo.dissipation.table`, the loop-closure
validation). The effect is of order (spin / first appendage mode)^2 times the appendages' share
of the inertia: up to 0.85 % of I_max for the loop-closure structure (ratio 0.2), 2.4e-4 of the
distance to I_max for the GOES-like structure of ``scenarios/goes8_detumble.toml`` (relaxed spin
|H|/I_max over the first mode: 0.04; the largest body rate of its initial tumble: 0.173).

numpy only: the flexible states are evaluated in closed form (:mod:`spinevo.appendage`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from spinevo.errors import check

__all__ = ["EquivalentRigidMap", "equivalent_rigid_map"]


def _loglog(x, xs, ys):
    """Power-law interpolation of ys(xs) at x, extrapolated with the end slopes (xs increasing, >= 2)."""
    lx, lxs, lys = np.log(np.asarray(x, dtype=float)), np.log(xs), np.log(ys)
    i = np.clip(np.searchsorted(lxs, lx) - 1, 0, lxs.size - 2)
    slope = (lys[i + 1] - lys[i]) / (lxs[i + 1] - lxs[i])
    return np.exp(lys[i] + slope * (lx - lxs[i]))


@dataclass(frozen=True, eq=False)
class EquivalentRigidMap:
    """The rigid-body state equivalent to a state of the flexible assembly.

    A flexible state has two invariants a rigid model can share: |H_N| (internal dissipation
    conserves it) and the total mechanical energy E (kinetic + elastic + joint; only dissipation
    lowers it). Its relaxed state at that |H| is the steady spin about the *deformed* major axis,
    of energy E_min(|H|) — not the rigid H^2 / 2 I_max, because the centrifugal deflection changes
    the inertia. The map sends (|H_N|, E) to the state (H_r, T_r) of the rigid body with the
    undeformed principal inertia I_B for which

        T_r = E,    H_r^2 / (2 I_max) = E_min(|H_N|),    so    I_d,r / I_max = E_min / E:

    the same total energy and the same excess over the relaxed state, reaching I_max exactly
    when the flexible assembly has relaxed; a dissipated power lowers T_r and E alike, so the
    two models share dI_d/dt whenever they share P_d. The flexible separatrix (steady spin about
    the deformed intermediate axis, energy E_sep(|H|)) maps to I_d,r = I_max E_min / E_sep.

    Attributes
    ----------
    I_B : (3,) undeformed principal inertia [kg m^2]
    H_major, E_major : (n,) |H_N| [kg m^2/s] and E [J] of solved steady major-axis spins
    H_int, E_int : (n,) the same for the steady intermediate-axis spins
        E_min(H), E_sep(H) are power-law interpolations between them (n >= 2, extrapolated
        with the end slopes; E ~ H^2 to O((spin / first mode)^2)).
    """

    I_B: np.ndarray
    H_major: np.ndarray
    E_major: np.ndarray
    H_int: np.ndarray
    E_int: np.ndarray

    def E_min(self, H) -> np.ndarray:
        """Energy [J] of the steady deformed major-axis spin with |H_N| = H (the relaxed state)."""
        return _loglog(H, self.H_major, self.E_major)

    def E_sep(self, H) -> np.ndarray:
        """Energy [J] of the steady deformed intermediate-axis spin with |H_N| = H (the separatrix)."""
        return _loglog(H, self.H_int, self.E_int)

    def rigid(self, H_flex, E_flex):
        """(H_r [kg m^2/s], I_d,r [kg m^2]) of the rigid-equivalent state (class docstring)."""
        E_min = self.E_min(H_flex)
        Imax = float(self.I_B[2])
        return np.sqrt(2.0 * Imax * E_min), Imax * E_min / np.asarray(E_flex, dtype=float)

    def separatrix(self, H_flex) -> np.ndarray:
        """Rigid-equivalent I_d [kg m^2] of the flexible separatrix at |H_N| = H_flex."""
        return float(self.I_B[2]) * self.E_min(H_flex) / self.E_sep(H_flex)


def equivalent_rigid_map(reduced, H_values) -> EquivalentRigidMap:
    """Solve the steady deformed major- and intermediate-axis spins of the reduced satellite
    ``reduced`` (:class:`spinevo.appendage.model.ReducedSatellite`) and return the
    :class:`EquivalentRigidMap`.

    Spins are solved at the rates H / I_max (H / I_int) for every value of ``H_values`` and at
    1.01 times the largest (so the power law has a slope); their |H_N| and E are evaluated by
    :func:`spinevo.appendage.invariants.initial_invariants`, in closed form with the accounting of
    any flexible run.
    The major-axis hinges are on the virgin curve (:func:`spinevo.appendage.steady.steady_spin_state`);
    a shaken-down hinge at the same load stores a slightly different energy — of the order of
    (1 - a) k u_y^2 per Bouc–Wen hinge, the uncertainty of the relaxed level.
    """
    from spinevo.appendage.steady import steady_spin_state
    from spinevo.appendage.invariants import initial_invariants
    I_B = np.asarray(reduced.structure.principal_inertia()[0], dtype=float)
    H = np.atleast_1d(np.asarray(H_values, dtype=float))
    check(H.ndim == 1 and H.size >= 1 and bool(np.all(np.isfinite(H) & (H > 0))), "H_values", H_values,
          "angular momenta > 0 kg m^2/s")
    H = np.unique(np.concatenate([H, [1.01 * H.max()]]))
    out = {}
    for axis, inertia in (("major", I_B[2]), ("intermediate", I_B[1])):
        hs, es = [], []
        for h in H:
            omega_B, initial, _ = steady_spin_state(reduced, float(h / inertia), axis=axis)
            h_flex, e_flex = initial_invariants(reduced, omega_B, initial)
            hs.append(h_flex)
            es.append(e_flex)
        order = np.argsort(hs)
        out[axis] = (np.asarray(hs)[order], np.asarray(es)[order])
    return EquivalentRigidMap(I_B, *out["major"], *out["intermediate"])

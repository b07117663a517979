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

__all__ = ["EquivalentRigidMap", "RigidStart", "equivalent_rigid_map", "rigid_equivalent_start"]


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


@dataclass(frozen=True)
class RigidStart:
    """Where the long-horizon model starts for a flexible satellite given by its body rates.

    Attributes
    ----------
    omega_B : (3,) rigid-equivalent body rates [rad/s]; q_BN : (4,) attitude keeping H_N's direction
    H_flex, E_flex : |H_N| [kg m^2/s] and E [J] of the flexible state (appendages on the quasi-static
        steady loop at phase 0 of the nominal body rates)
    H_r, I_d_r : the rigid-equivalent invariants [kg m^2/s], [kg m^2]
    I_d_nominal : I_d [kg m^2] of the nominal rigid state (for the record)
    """

    omega_B: np.ndarray
    q_BN: np.ndarray
    H_flex: float
    E_flex: float
    H_r: float
    I_d_r: float
    I_d_nominal: float


def _nearest_state(omega0, I_B, H, I_d, iterations: int = 30) -> np.ndarray:
    """Body rates with |I w| = H and w.I w = H^2/I_d nearest to ``omega0`` (Gauss-Newton on the two
    invariants with minimum-norm steps: the correction keeps the phase and signs of ``omega0``)."""
    w = np.asarray(omega0, dtype=float).copy()
    target = np.array([H * H, H * H / I_d])
    for _ in range(iterations):
        Iw = I_B * w
        c = np.array([Iw @ Iw, w @ Iw]) - target
        if np.all(np.abs(c) <= 1e-15 * target):
            break
        J = np.vstack([2.0 * I_B * Iw, 2.0 * Iw])
        w = w - J.T @ np.linalg.solve(J @ J.T, c)
    return w


def rigid_equivalent_start(reduced, omega_B, q_BN=(1.0, 0.0, 0.0, 0.0), *, transient: int = 8,
                           steps_per_cycle: int = 600) -> RigidStart:
    """The rigid-equivalent start of a flexible satellite spinning at the body rates ``omega_B``.

    The flexible satellite at those rates, with its appendages on the quasi-static steady loop
    (``transient`` shakedown cycles, :func:`spinevo.appendage.quasistatic.quasi_static_initial`),
    has invariants (|H_N|, E); :class:`EquivalentRigidMap` sends them to (H_r, I_d,r), and the start
    is the rigid state with those invariants nearest to ``omega_B`` (same phase and signs), with
    the attitude turned by the small rotation that keeps H_N's inertial direction. This is the
    start that goes with a table of ``label="equivalent"`` (the pairing the loop-closure
    validation asserts and :mod:`spinevo.run` uses for Bouc–Wen scenarios).
    """
    from spinevo.appendage.invariants import initial_invariants
    from spinevo.appendage.quasistatic import quasi_static_initial
    from spinevo.rotations import dcm_to_quat, quat_to_dcm

    I_B = np.asarray(reduced.structure.principal_inertia()[0], dtype=float)
    w0 = np.asarray(omega_B, dtype=float)
    init = quasi_static_initial(reduced, w0, transient, steps_per_cycle)
    H_f, E_f = initial_invariants(reduced, w0, init)
    H_r, Id_r = equivalent_rigid_map(reduced, [H_f]).rigid(H_f, E_f)
    H_r, Id_r = float(np.ravel(H_r)[0]), float(np.ravel(Id_r)[0])
    check(I_B[0] < Id_r <= I_B[2] * (1 + 1e-12), "rigid-equivalent I_d", Id_r,
          f"a value in ({I_B[0]:.6g}, {I_B[2]:.6g}] kg m^2 (the flexible state is outside the rigid body's range)")
    w_r = _nearest_state(w0, I_B, H_r, min(Id_r, float(I_B[2])))
    h0, h1 = I_B * w0 / np.linalg.norm(I_B * w0), I_B * w_r / np.linalg.norm(I_B * w_r)
    # Q takes h1 to h0 (Rodrigues, minimal rotation); R_NB' = R_NB Q keeps R_NB' h1 = R_NB h0
    v, c = np.cross(h1, h0), float(h1 @ h0)
    vx = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    Q = np.eye(3) + vx + vx @ vx / (1.0 + c)
    dcm_BN = quat_to_dcm(np.asarray(q_BN, dtype=float))
    q_r = dcm_to_quat(Q.T @ dcm_BN)
    Iw0 = I_B * w0
    return RigidStart(omega_B=w_r, q_BN=np.asarray(q_r, dtype=float), H_flex=float(H_f), E_flex=float(E_f),
                      H_r=H_r, I_d_r=Id_r, I_d_nominal=float(Iw0 @ Iw0 / (w0 @ Iw0)))

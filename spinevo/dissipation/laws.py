"""Dissipation laws: the power P_d >= 0 an internally dissipating body loses at a spin state.

A law maps a body-frame spin state (omega_BN_B, I_B) to the dissipated power P_d in W. Every law
here vanishes at principal-axis spin (the energy sink of :mod:`spinevo.evolve.sink` can do no work there).
Three laws are provided:

- :class:`ViscousNutationLaw`: P_d = kappa theta^2 (a linear-damper model);
- :class:`ConstantQLaw`: anelastic dissipation with a frequency-independent quality factor Q,
  giving the Burns & Safronov (1973) damping time tau ∝ omega^-3;
- :class:`TabulatedLaw`: a table P_d(|H|, I_d) of **cycle-averaged** powers (e.g. built from
  flexible-structure runs), with a disk cache keyed by the structure digest.

Each law also exposes :meth:`numba_spec`, a plain-array description evaluated by the compiled
kernel :func:`law_power_nb` inside the full integrator's right-hand side.
"""

from __future__ import annotations

import hashlib
import os
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, NamedTuple, Protocol, runtime_checkable

import numba
import numpy as np

from spinevo.errors import ParameterError, check
from spinevo.files import atomic_write

__all__ = [
    "cache_dir_at",
    "DissipationLaw",
    "ViscousNutationLaw",
    "ConstantQLaw",
    "TabulatedLaw",
    "LawSpec",
    "nutation_angle_nb",
    "law_power_nb",
    "default_cache_dir",
]

# Kind codes understood by the compiled kernel.
KIND_ZERO = 0
KIND_VISCOUS = 1
KIND_CONSTANT_Q = 2
KIND_TABLE = 3
KIND_SLOSH = 4
#: added to a base law's kind: that law plus the fuel-slosh sink, whose coupling c [N m s] is the
#: last entry of ``params`` (:class:`spinevo.dissipation.slosh.WithSlosh`)
KIND_PLUS_SLOSH = 16


class LawSpec(NamedTuple):
    """Plain-array description of a law for the compiled kernel :func:`law_power_nb`."""

    kind: int
    params: np.ndarray   # (m,) float64, meaning depends on kind
    H_grid: np.ndarray   # (nH,) float64, kg m^2/s (table laws; dummy otherwise)
    Id_grid: np.ndarray  # (nI,) float64, kg m^2
    P_table: np.ndarray  # (nH, nI) float64, W


_EMPTY1 = np.zeros(1)
_EMPTY2 = np.zeros((1, 1))


@runtime_checkable
class DissipationLaw(Protocol):
    """A dissipation law: ``power(omega_B, I_B)`` gives P_d in W, zero at principal-axis spin."""

    def power(self, omega_B, I_B) -> np.ndarray:  # pragma: no cover - protocol
        ...


def _check_inertia(I_B) -> np.ndarray:
    I_B = np.asarray(I_B, dtype=float)
    check(I_B.shape == (3,), "I_B", I_B, "three principal inertias, shape (3,)")
    check(bool(np.all(np.isfinite(I_B)) and np.all(I_B > 0)), "I_B", I_B, "finite positive inertias in kg m^2")
    s = np.sort(I_B)
    check(bool(s[0] + s[1] >= s[2] * (1 - 1e-12)), "I_B", I_B, "inertias satisfying the triangle inequality")
    return I_B


# ----------------------------------------------------------------------------------------------
# compiled kernels (scalar, allocation-free)
# ----------------------------------------------------------------------------------------------

@numba.njit(cache=True, inline="always")
def _angle_from_axis_group(h0, h1, h2, I0, I1, I2, Iref, tol):
    """Angle (rad) of H from the principal axis (or plane of equal axes) with inertia Iref."""
    par = 0.0
    perp = 0.0
    if abs(I0 - Iref) <= tol:
        par += h0 * h0
    else:
        perp += h0 * h0
    if abs(I1 - Iref) <= tol:
        par += h1 * h1
    else:
        perp += h1 * h1
    if abs(I2 - Iref) <= tol:
        par += h2 * h2
    else:
        perp += h2 * h2
    return np.arctan2(np.sqrt(perp), np.sqrt(par))


@numba.njit(cache=True, inline="always")
def nutation_angle_nb(w0, w1, w2, I0, I1, I2):
    """Nutation angle (rad) used by the analytic laws; zero at minor- and major-axis spin.

    SAM (I_d >= I_int): the angle between H and the major axis (the rigid module's
    ``nutation_angle``). LAM (I_d < I_int): the angle between H and the minor axis the orbit
    circulates around. For a prolate axisymmetric body (I_int = I_max), whose LAM orbits end at
    transverse (major-axis) spin, the LAM angle is the smaller of the angles from the minor axis
    and from the transverse plane, so the law vanishes there too. Equal moments are grouped.
    The angle jumps at the separatrix (the reference axis changes); the cycle average does not.
    """
    h0 = I0 * w0
    h1 = I1 * w1
    h2 = I2 * w2
    H2 = h0 * h0 + h1 * h1 + h2 * h2
    T2 = I0 * w0 * w0 + I1 * w1 * w1 + I2 * w2 * w2  # 2T
    if H2 <= 0.0 or T2 <= 0.0:
        return 0.0
    Imax = max(I0, max(I1, I2))
    Imin = min(I0, min(I1, I2))
    Iint = I0 + I1 + I2 - Imax - Imin
    tol = 1e-12 * Imax
    # I_d - I_int = sum I_i (I_i - I_int) w_i^2 / 2T, free of cancellation; only the angle the regime needs is
    # computed (each is an arctan2, most of this function's cost inside the full integrator's right-hand side)
    if I0 * (I0 - Iint) * w0 * w0 + I1 * (I1 - Iint) * w1 * w1 + I2 * (I2 - Iint) * w2 * w2 >= 0.0:
        return _angle_from_axis_group(h0, h1, h2, I0, I1, I2, Imax, tol)
    th_minor = _angle_from_axis_group(h0, h1, h2, I0, I1, I2, Imin, tol)
    if Imax - Iint <= tol:
        # prolate axisymmetric: LAM orbits end at transverse (major-axis) spin
        return min(th_minor, _angle_from_axis_group(h0, h1, h2, I0, I1, I2, Imax, tol))
    return th_minor


@numba.njit(cache=True, _nrt=False)
def _interp_index(grid, x):
    n = grid.shape[0]
    if x <= grid[0]:
        return 0
    if x >= grid[n - 1]:
        return n - 2
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if grid[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@numba.njit(cache=True)
def _lerp_pos(a, b, f):
    """Interpolate between two non-negative values: geometric if both > 0, else linear."""
    if a > 0.0 and b > 0.0:
        return np.exp((1.0 - f) * np.log(a) + f * np.log(b))
    return (1.0 - f) * a + f * b


@numba.njit(cache=True)
def _end_exponent(d1, d2, p1, p2):
    """Exponent p of P = p1 (d/d1)^p through the two nodes nearest an axis, at distances
    d1 < d2 from it with powers p1, p2; 0.0 when no decaying power law fits (a node <= 0, or
    p <= 0: the power does not fall toward the axis)."""
    if p1 <= 0.0 or p2 <= 0.0 or d1 <= 0.0 or d2 <= d1:
        return 0.0
    p = np.log(p2 / p1) / np.log(d2 / d1)
    return p if p > 0.0 else 0.0


@numba.njit(cache=True, _nrt=False)
def _row_power(P_table, i, Id_grid, j, Id):
    """P of table row i at I_d inside cell j (Id_grid[j] <= Id <= Id_grid[j + 1]).

    Interior cells: geometric between positive nodes, linear next to a zero node. End cells
    (j = 0 next to I_min, j = n - 2 next to I_max, whose axis node carries P = 0) with two
    interior nodes on that side: the power law P ∝ d^p through the two nodes nearest the axis
    (d = distance to the axis in I_d), linear to zero where no decaying power law fits.
    """
    n = Id_grid.shape[0]
    a = P_table[i, j]
    b = P_table[i, j + 1]
    fj = (Id - Id_grid[j]) / (Id_grid[j + 1] - Id_grid[j])
    if n >= 4 and j == 0 and a == 0.0:
        d1 = Id_grid[1] - Id_grid[0]
        p = _end_exponent(d1, Id_grid[2] - Id_grid[0], b, P_table[i, 2])
        if p > 0.0:
            return b * ((Id - Id_grid[0]) / d1) ** p
    elif n >= 4 and j == n - 2 and b == 0.0:
        d1 = Id_grid[n - 1] - Id_grid[n - 2]
        p = _end_exponent(d1, Id_grid[n - 1] - Id_grid[n - 3], a, P_table[i, n - 3])
        if p > 0.0:
            return a * ((Id_grid[n - 1] - Id) / d1) ** p
    return _lerp_pos(a, b, fj)


@numba.njit(cache=True, _nrt=False)
def table_power_nb(H, Id, H_grid, Id_grid, P_table):
    """P(H, I_d) from a table (the rules of :class:`TabulatedLaw`, Notes).

    I_d: geometric between positive nodes, linear next to a zero node, a power law in the
    distance to the axis in the two end cells. |H|: one row is the law at that |H|; several rows
    are interpolated log-log (a power law in |H| per cell, also beyond the outermost rows, fitted
    to the two outermost rows), linearly in ln|H| and clipped at 0 where one of the two row
    values is 0.
    """
    if Id <= Id_grid[0] or Id >= Id_grid[Id_grid.shape[0] - 1] or H <= 0.0:
        return 0.0
    j = _interp_index(Id_grid, Id)
    if H_grid.shape[0] == 1:
        return _row_power(P_table, 0, Id_grid, j, Id)
    i = _interp_index(H_grid, H)
    lh0 = np.log(H_grid[i])
    lh1 = np.log(H_grid[i + 1])
    fi = (np.log(H) - lh0) / (lh1 - lh0)
    p0 = _row_power(P_table, i, Id_grid, j, Id)
    p1 = _row_power(P_table, i + 1, Id_grid, j, Id)
    if p0 > 0.0 and p1 > 0.0:
        return np.exp((1.0 - fi) * np.log(p0) + fi * np.log(p1))
    p = (1.0 - fi) * p0 + fi * p1
    return p if p > 0.0 else 0.0


@numba.njit(cache=True)
def slosh_power_nb(c, w0, w1, w2, I0, I1, I2):
    """Weak-coupling fuel-slug power c |omega_perp|^2 (W): the body rate's part normal to H.

    |omega_perp|^2 = |omega|^2 - (omega . h)^2 with h = I omega / |I omega|; written as
    sum_i<j (omega_i h_j - omega_j h_i)^2 / |h|^2 (the squared cross product), which is exactly 0
    at principal-axis spin and never negative (no cancellation).
    """
    h0 = I0 * w0
    h1 = I1 * w1
    h2 = I2 * w2
    H2 = h0 * h0 + h1 * h1 + h2 * h2
    if H2 <= 0.0:
        return 0.0
    x0 = w1 * h2 - w2 * h1
    x1 = w2 * h0 - w0 * h2
    x2 = w0 * h1 - w1 * h0
    return c * (x0 * x0 + x1 * x1 + x2 * x2) / H2


# law_power_nb's own helpers (_base_power_nb, nutation_angle_nb, _angle_from_axis_group) are inlined into it:
# three call levels cost ~25 of its ~65 ns in the full integrator's right-hand side (spinevo bench solar)
@numba.njit(cache=True, _nrt=False)
def law_power_nb(kind, params, H_grid, Id_grid, P_table, w0, w1, w2, I0, I1, I2):
    """Compiled P_d (W) at body rate (w0, w1, w2) rad/s for a law given by its :class:`LawSpec`."""
    if kind >= KIND_PLUS_SLOSH:  # a base law plus the fuel-slosh sink (coupling: the last parameter)
        extra = slosh_power_nb(params[params.shape[0] - 1], w0, w1, w2, I0, I1, I2)
        return extra + _base_power_nb(kind - KIND_PLUS_SLOSH, params, H_grid, Id_grid, P_table,
                                      w0, w1, w2, I0, I1, I2)
    return _base_power_nb(kind, params, H_grid, Id_grid, P_table, w0, w1, w2, I0, I1, I2)


@numba.njit(cache=True, _nrt=False, inline="always")
def _base_power_nb(kind, params, H_grid, Id_grid, P_table, w0, w1, w2, I0, I1, I2):
    if kind == KIND_SLOSH:
        return slosh_power_nb(params[0], w0, w1, w2, I0, I1, I2)
    if kind == KIND_VISCOUS:
        th = nutation_angle_nb(w0, w1, w2, I0, I1, I2)
        return params[0] * th * th
    if kind == KIND_CONSTANT_Q:
        th = nutation_angle_nb(w0, w1, w2, I0, I1, I2)
        wn2 = w0 * w0 + w1 * w1 + w2 * w2
        s = np.sin(th)
        return params[0] * wn2 * wn2 * np.sqrt(wn2) * s * s
    if kind == KIND_TABLE:
        h0 = I0 * w0
        h1 = I1 * w1
        h2 = I2 * w2
        H2 = h0 * h0 + h1 * h1 + h2 * h2
        T2 = I0 * w0 * w0 + I1 * w1 * w1 + I2 * w2 * w2
        if T2 <= 0.0:
            return 0.0
        # distances of I_d from I_max and I_min without cancellation (exactly 0 on the axes)
        Imax = max(I0, max(I1, I2))
        Imin = min(I0, min(I1, I2))
        d_hi = (I0 * (Imax - I0) * w0 * w0 + I1 * (Imax - I1) * w1 * w1 + I2 * (Imax - I2) * w2 * w2) / T2
        d_lo = (I0 * (I0 - Imin) * w0 * w0 + I1 * (I1 - Imin) * w1 * w1 + I2 * (I2 - Imin) * w2 * w2) / T2
        if d_hi <= 0.0 or d_lo <= 0.0:
            return 0.0
        Id = Imax - d_hi if d_hi < d_lo else Imin + d_lo
        return table_power_nb(np.sqrt(H2), Id, H_grid, Id_grid, P_table)
    return 0.0


@numba.njit(cache=True)
def _power_many_nb(kind, params, H_grid, Id_grid, P_table, omega, I_B, out):
    for n in range(omega.shape[0]):
        out[n] = law_power_nb(kind, params, H_grid, Id_grid, P_table,
                              omega[n, 0], omega[n, 1], omega[n, 2], I_B[0], I_B[1], I_B[2])


def _power_from_spec(spec: LawSpec, omega_B, I_B) -> np.ndarray:
    I_B = _check_inertia(I_B)
    omega_B = np.asarray(omega_B, dtype=float)
    check(omega_B.shape[-1:] == (3,), "omega_B", omega_B.shape, "shape (..., 3) in rad/s")
    flat = np.ascontiguousarray(omega_B.reshape(-1, 3))
    out = np.empty(flat.shape[0])
    _power_many_nb(spec.kind, spec.params, spec.H_grid, spec.Id_grid, spec.P_table, flat, I_B, out)
    return out.reshape(omega_B.shape[:-1])


# ----------------------------------------------------------------------------------------------
# analytic laws
# ----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class ViscousNutationLaw:
    """Linear (viscous-like) law P_d = kappa theta^2.

    Parameters
    ----------
    kappa : float
        Damping coefficient in W/rad^2 (> 0).

    Notes
    -----
    theta is the nutation angle of :func:`nutation_angle_nb`: from the major axis in SAM (the
    rigid module's ``nutation_angle``), from the minor axis in LAM (prolate axisymmetric bodies:
    the nearer of minor axis and transverse plane), so P_d = 0 at minor- and major-axis spin. For an axisymmetric body (axial inertia
    I_a, transverse I_t) at small theta, T = H^2/2 (sin^2 theta / I_t + cos^2 theta / I_a) and
    dT/dt = -P_d give theta(t) = theta_0 exp(-t/tau) with

        tau = H^2 (I_a - I_t) / (kappa I_a I_t).
    """

    kappa: float
    is_cycle_average: bool = field(default=False, init=False)

    def __post_init__(self):
        check(np.isfinite(self.kappa) and self.kappa >= 0, "kappa", self.kappa, "a finite value >= 0 in W/rad^2")

    def power(self, omega_B, I_B) -> np.ndarray:
        """P_d in W at omega_B (..., 3) rad/s for principal inertias I_B (3,) kg m^2; shape (...)."""
        return _power_from_spec(self.numba_spec(), omega_B, I_B)

    def numba_spec(self) -> LawSpec:
        return LawSpec(KIND_VISCOUS, np.array([float(self.kappa)]), _EMPTY1, _EMPTY1, _EMPTY2)


@dataclass(frozen=True)
class ConstantQLaw:
    """Anelastic dissipation with a constant quality factor Q (Burns & Safronov 1973).

    Parameters
    ----------
    Q : float
        Quality factor (> 0): energy lost per wobble cycle is 2 pi E_strain / Q.
    rigidity : float
        Shear modulus mu in Pa.
    density : float
        Density rho in kg/m^3.
    radius : float
        Characteristic radius r in m.
    shape_factor : float, optional
        Dimensionless factor K of order 0.01-0.1 absorbing the geometry (Burns & Safronov's K_3^2).

    Notes
    -----
    The wobble part of the centrifugal stress is sigma ~ rho omega^2 r^2 sin(theta), so the
    strain energy stored in a body of volume ~r^3 is E_s ~ K rho^2 omega^4 r^7 sin^2(theta) / mu,
    and with Q = 2 pi E_s / (energy lost per cycle at the wobble frequency ~omega):

        P_d = K rho^2 r^7 |omega|^5 sin^2(theta) / (mu Q).

    For an axisymmetric body near principal spin this is a viscous law with
    kappa(omega) = K rho^2 r^7 omega^5 / (mu Q), so tau = H^2 (I_a - I_t)/(kappa I_a I_t) with
    H = I_a omega and I ~ rho r^5 gives tau ~ mu Q / (K rho r^2 omega^3): the Burns & Safronov
    damping time, scaling as omega^-3.

    References
    ----------
    Burns, J. A. & Safronov, V. S. (1973), Asteroid nutation angles, MNRAS 165, 403-411.
    Harris, A. W. (1994), Tumbling asteroids, Icarus 107, 209-211.
    """

    Q: float
    rigidity: float
    density: float
    radius: float
    shape_factor: float = 0.01
    is_cycle_average: bool = field(default=False, init=False)

    def __post_init__(self):
        for name in ("Q", "rigidity", "density", "radius", "shape_factor"):
            v = getattr(self, name)
            check(np.isfinite(v) and v > 0, name, v, "a finite positive value (SI units)")

    @property
    def coefficient(self) -> float:
        """K rho^2 r^7 / (mu Q), in W s^5 (P_d = coefficient |omega|^5 sin^2 theta)."""
        return self.shape_factor * self.density**2 * self.radius**7 / (self.rigidity * self.Q)

    def power(self, omega_B, I_B) -> np.ndarray:
        """P_d in W at omega_B (..., 3) rad/s for principal inertias I_B (3,) kg m^2; shape (...)."""
        return _power_from_spec(self.numba_spec(), omega_B, I_B)

    def numba_spec(self) -> LawSpec:
        return LawSpec(KIND_CONSTANT_Q, np.array([self.coefficient]), _EMPTY1, _EMPTY1, _EMPTY2)


# ----------------------------------------------------------------------------------------------
# tabulated law
# ----------------------------------------------------------------------------------------------

def default_cache_dir() -> Path:
    """``$SPINEVO_CACHE`` if set, else ``~/.cache/spinevo``."""
    env = os.environ.get("SPINEVO_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "spinevo"


@contextmanager
def cache_dir_at(folder):
    """Within the block, cache tables under ``folder`` (``$SPINEVO_CACHE``, so Dask workers started
    inside it inherit it); the previous setting is restored after."""
    old = os.environ.get("SPINEVO_CACHE")
    os.environ["SPINEVO_CACHE"] = str(folder)
    try:
        yield Path(folder)
    finally:
        if old is None:
            os.environ.pop("SPINEVO_CACHE", None)
        else:
            os.environ["SPINEVO_CACHE"] = old


@dataclass(frozen=True, eq=False)
class TabulatedLaw:
    """Cycle-averaged dissipated power tabulated over (|H|, I_d).

    Parameters
    ----------
    H_grid : array_like, shape (nH,)
        Increasing angular-momentum magnitudes in kg m^2/s (> 0).
    Id_grid : array_like, shape (nI,)
        Increasing dynamic inertias I_d = H^2/(2T) in kg m^2, inside [I_min, I_max].
    P_table : array_like, shape (nH, nI)
        Cycle-averaged dissipated power in W (>= 0) at each (H, I_d).
    I_B : array_like, shape (3,)
        Principal inertias the table belongs to, kg m^2.
    digest : str, optional
        Digest of the structure the table was computed from (provenance, cache key).

    Notes
    -----
    The table stores **averages over one torque-free cycle** <P_d>(H, I_d) (I_d < I_int is LAM,
    I_d > I_int SAM). Because H and I_d are constant along a torque-free orbit, the full
    integrator evaluates P_d(H, I_d) at the instantaneous state and the averaged integrator uses
    the table value directly (so the two integrators agree on a table law by construction). The
    principal-axis boundaries I_d = I_min and I_d = I_max are added with P = 0 when absent.

    In I_d: geometric between positive nodes, linear next to a zero node; in the two end cells,
    between an axis and the nearest interior node, the power law P = P_1 (d/d_1)^p with d the
    distance to that axis in I_d (I_d - I_min or I_max - I_d) and p fitted to the two interior
    nodes nearest the axis (:attr:`end_exponents`), because the Bouc–Wen power falls like a power
    of the wobble (measured p ~ 1.3-1.5 toward I_max); linear to zero where that fit has no
    decaying power law (a zero node, p <= 0, fewer than two interior nodes on that side).

    In |H|: **one row** holds P_d(I_d) at its own |H| and carries no |H| dependence; it is exact
    for a run that conserves |H| (internal dissipation only, no external torque: the run's |H|
    is the row's), and any state is evaluated at the row's |H|. Where |H| can change (external
    torques) a table needs **at least two rows** (:meth:`require_H_dependence`;
    ``spinevo.dissipation.table.build_table(..., varying_H=True)``). Between rows, and beyond the
    outermost ones, P is a power law in |H| (log-log), fitted to the two enclosing rows — to the
    two outermost rows beyond the grid, the documented extrapolation; where one of the two row
    values is 0 it is linear in ln|H| and clipped at 0.
    """

    H_grid: np.ndarray
    Id_grid: np.ndarray
    P_table: np.ndarray
    I_B: np.ndarray
    digest: str = ""
    is_cycle_average: bool = field(default=True, init=False)

    def __post_init__(self):
        I_B = _check_inertia(self.I_B)
        H = np.asarray(self.H_grid, dtype=float).ravel()
        Id = np.asarray(self.Id_grid, dtype=float).ravel()
        P = np.asarray(self.P_table, dtype=float)
        check(H.size >= 1 and bool(np.all(H > 0)) and bool(np.all(np.diff(H) > 0)), "H_grid", H,
              "strictly increasing positive values in kg m^2/s")
        check(Id.size >= 1 and bool(np.all(np.diff(Id) > 0)), "Id_grid", Id, "strictly increasing values in kg m^2")
        Imin, Imax = float(I_B.min()), float(I_B.max())
        tol = 1e-12 * Imax
        check(bool(Id[0] >= Imin - tol and Id[-1] <= Imax + tol), "Id_grid", (Id[0], Id[-1]),
              f"values inside [I_min, I_max] = [{Imin}, {Imax}] kg m^2")
        check(P.shape == (H.size, Id.size), "P_table", P.shape, f"shape (len(H_grid), len(Id_grid)) = {(H.size, Id.size)}")
        check(bool(np.all(np.isfinite(P)) and np.all(P >= 0)), "P_table", "min=%g" % np.nanmin(P),
              "finite values >= 0 in W")
        Id = np.clip(Id, Imin, Imax)
        if Id[0] > Imin + tol:
            Id = np.concatenate([[Imin], Id])
            P = np.concatenate([np.zeros((H.size, 1)), P], axis=1)
        else:
            P = P.copy()
            P[:, 0] = 0.0
        if Id[-1] < Imax - tol:
            Id = np.concatenate([Id, [Imax]])
            P = np.concatenate([P, np.zeros((H.size, 1))], axis=1)
        else:
            P[:, -1] = 0.0
        for name, val in (("H_grid", H), ("Id_grid", Id), ("P_table", P), ("I_B", I_B)):
            val = np.ascontiguousarray(val)
            val.setflags(write=False)
            object.__setattr__(self, name, val)

    # -- |H| and end-cell rules -------------------------------------------------------------------
    @property
    def depends_on_H(self) -> bool:
        """True with >= 2 |H| rows (a power law in |H|); a one-row table has no |H| dependence."""
        return self.H_grid.size >= 2

    def require_H_dependence(self, where: str = "law") -> None:
        """Refuse a one-row table for a run whose |H| can change (external torques).

        Raises
        ------
        spinevo.errors.ParameterError
            Naming ``<where>.H_grid``, its value and the remedy, when the table has one row.
        """
        check(self.depends_on_H, f"{where}.H_grid", self.H_grid.tolist(),
              "at least 2 |H| rows where |H| can change (external torques): a one-row table holds P_d "
              "at its own |H| only and has no |H| dependence to interpolate or extrapolate; build it "
              "over the run's |H| range (spinevo.dissipation.table.build_table(..., varying_H=True))")

    @property
    def end_exponents(self) -> np.ndarray:
        """Exponents p (nH, 2) of the end cells' power laws P ∝ d^p, [I_min side, I_max side].

        NaN where the end cell is linear to zero instead (see the class Notes).
        """
        out = np.full((self.H_grid.size, 2), np.nan)
        Id, P, n = self.Id_grid, self.P_table, self.Id_grid.size
        if n < 4:
            return out
        for i in range(self.H_grid.size):
            lo = _end_exponent(Id[1] - Id[0], Id[2] - Id[0], P[i, 1], P[i, 2])
            hi = _end_exponent(Id[-1] - Id[-2], Id[-1] - Id[-3], P[i, -2], P[i, -3])
            out[i] = [lo if lo > 0 else np.nan, hi if hi > 0 else np.nan]
        return out

    # -- evaluation --------------------------------------------------------------------------
    def numba_spec(self) -> LawSpec:
        return LawSpec(KIND_TABLE, _EMPTY1, self.H_grid, self.Id_grid, self.P_table)

    def power(self, omega_B, I_B=None) -> np.ndarray:
        """P_d in W at omega_B (..., 3) rad/s; I_B (3,) must be the table's inertias (or None)."""
        if I_B is not None:
            check(bool(np.allclose(np.asarray(I_B, float), self.I_B, rtol=1e-12)), "I_B", I_B,
                  f"the inertias the table was built for, {self.I_B.tolist()}")
        return _power_from_spec(self.numba_spec(), omega_B, self.I_B)

    def power_at(self, H, I_d) -> np.ndarray:
        """Cycle-averaged P_d (W) at angular momentum H (kg m^2/s) and dynamic inertia I_d (kg m^2)."""
        H, I_d = np.broadcast_arrays(np.asarray(H, float), np.asarray(I_d, float))
        out = np.empty(H.shape)
        for idx in np.ndindex(H.shape):
            out[idx] = table_power_nb(H[idx], I_d[idx], self.H_grid, self.Id_grid, self.P_table)
        return out

    # -- construction, persistence -------------------------------------------------------------
    @classmethod
    def from_callable(cls, fn: Callable[[float, float], float], H_grid, Id_grid, I_B, *, digest: str = "") -> "TabulatedLaw":
        """Tabulate ``fn(H, I_d) -> P_d`` (cycle-averaged W) on the grid's interior nodes."""
        I_B = _check_inertia(I_B)
        H_grid = np.asarray(H_grid, float)
        Id_grid = np.asarray(Id_grid, float)
        P = np.empty((H_grid.size, Id_grid.size))
        Imin, Imax = I_B.min(), I_B.max()
        for i, H in enumerate(H_grid):
            for j, Id in enumerate(Id_grid):
                on_boundary = Id <= Imin * (1 + 1e-12) or Id >= Imax * (1 - 1e-12)
                P[i, j] = 0.0 if on_boundary else float(fn(float(H), float(Id)))
        return cls(H_grid, Id_grid, P, I_B, digest=digest)

    def save(self, path) -> Path:
        """Write the table to ``path`` (.npz)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        return atomic_write(path, lambda tmp: np.savez(
            tmp, H_grid=self.H_grid, Id_grid=self.Id_grid, P_table=self.P_table, I_B=self.I_B,
            digest=np.array(self.digest)), tmp_suffix=".tmp.npz")

    @classmethod
    def load(cls, path) -> "TabulatedLaw":
        """Read a table written by :meth:`save`."""
        path = Path(path)
        if not path.is_file():
            raise ParameterError(f"path = {str(path)!r} is invalid: expected an existing .npz table file")
        with np.load(path, allow_pickle=False) as d:
            return cls(d["H_grid"], d["Id_grid"], d["P_table"], d["I_B"], digest=str(d["digest"]))

    @classmethod
    def cached(cls, build: Callable[[], "TabulatedLaw"], key: str, cache_dir=None) -> "TabulatedLaw":
        """Return the table cached under ``key`` (a structure digest), building and saving it if absent.

        The file is ``<cache_dir>/dissipation/<sha256(key)[:24]>.npz``; ``cache_dir`` defaults to
        :func:`default_cache_dir`. A cached file whose stored digest differs from ``key`` is rebuilt.
        """
        check(isinstance(key, str) and len(key) > 0, "key", key, "a non-empty structure digest string")
        root = Path(cache_dir) if cache_dir is not None else default_cache_dir()
        path = root / "dissipation" / (hashlib.sha256(key.encode()).hexdigest()[:24] + ".npz")
        if path.is_file():
            law = cls.load(path)
            if law.digest == key:
                return law
        law = build()
        check(isinstance(law, TabulatedLaw), "build()", type(law).__name__, "a callable returning a TabulatedLaw")
        if law.digest != key:
            law = cls(law.H_grid, law.Id_grid, law.P_table, law.I_B, digest=key)
        law.save(path)
        return law

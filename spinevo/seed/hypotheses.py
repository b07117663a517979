"""Which reading of the seed's FEM stage gives its K_system (0.01-0.1 N/m) and its mHz peaks?

Our FEM stage (free structure, inertia relief, ``f = M a``) gives K_system ~ 10-45 N/m and a
response at the spin frequency only, against the paper's 0.01-0.1 N/m and peaks at 1/60, 1/250,
1/480, 1/35, 1/120 and 1/350 Hz (sec. 5.4-5.6). This module *computes* the alternatives instead of
suggesting them: each :data:`VARIANTS` entry is a restraint and a load reading of
:func:`spinevo.seed.pipeline.fem_setup`, run through eqs. 17, 8-9, 18 and 20 exactly as our
reading. The structure is the linear FEM of eq. 3 (``a = 1``): with the seed's u_y = 1 the
elastic displacements (<= 1e-7 m) keep ``g = r`` to 1e-7, so eq. 17 at a = 0.5 gives the same
K_system and peaks for the restrained and relieved variants; for the drift variants eq. 17's
per-DOF Bouc-Wen would also act on the rigid-body drift (mm), a further artefact of that reading,
not evaluated here. In the linear FEM the drift decouples exactly: the response without relief
is the relieved (elastic) response plus the rigid-body motion ``Phi_r q`` with
``q'' + Phi_r^T C Phi_r q' = Phi_r^T f(t)``, ``q(0) = q'(0) = 0`` (:func:`rigid_drift`), which
``K Phi_r = 0`` leaves without restoring force. Integrating the sum directly instead puts
round-off ``|K| |r|`` ~ 1e-12 N of the mm drift into every force balance.

A computed K_system "matches" a printed one when it lies in the interval its one significant
figure allows (0.01 -> [0.005, 0.015), 0.03 -> [0.025, 0.035), 0.1 -> [0.05, 0.15)); a printed
peak is "found" when one of the computed peaks (amplitude >= 5 % of the largest) lies within
the record's frequency resolution (1/T, with T the record length) of it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from spinevo.errors import check

__all__ = [
    "PAPER_PEAKS_HZ",
    "VARIANTS",
    "VariantResult",
    "printed_interval",
    "rigid_drift",
    "run_variant",
]

VARIANTS = {
    "ours": ("relief", "force", "free structure, inertia relief, f = M a (our reading)"),
    "node1": ("node1", "force", "node 1 fixed (6 DOFs), f = M a"),
    "bus": ("bus", "force", "bus clamped (every bus node fixed), f = M a"),
    "drift": ("free", "force", "free structure, no inertia relief (rigid-body drift), f = M a"),
    "field": ("relief", "field", "inertia relief, the field read as a force (f = a)"),
    "drift+field": ("free", "field", "no inertia relief and the field read as a force"),
}
"""name -> (restraint, load, description) for :func:`spinevo.seed.pipeline.fem_setup`."""

PAPER_PEAKS_HZ = {
    ("asymmetric", 600.0): (1 / 600, 1 / 60),   # sec. 5.4.1, eq. 19
    ("asymmetric", 1800.0): (0.004,),           # sec. 5.4.2, eq. 21 (1/250 Hz)
    ("asymmetric", 3600.0): (1 / 480,),         # sec. 5.4.2, eq. 22 ("0.002 Hz = 1/480")
    ("symmetric", 600.0): (1 / 600, 1 / 35),    # eq. 23
    ("symmetric", 1800.0): (1 / 120,),          # eq. 24
    ("symmetric", 3600.0): (1 / 350,),          # eq. 25
}
"""The paper's spectral peaks (its fits' frequencies), Hz."""


def printed_interval(value):
    """Interval a one-significant-figure printed value stands for: ``[v - u/2, v + u/2)``.

    ``u`` is one unit of the printed digit (0.01 -> 0.01, 0.03 -> 0.01, 0.1 -> 0.1).
    """
    check(value > 0, "value", value, "a printed value > 0")
    unit = 10.0 ** np.floor(np.log10(value) + 1e-12)
    return value - 0.5 * unit, value + 0.5 * unit


@dataclass(frozen=True)
class VariantResult:
    """K_system and spectral peaks of one variant, model and spin period.

    Attributes
    ----------
    variant, model : str; period_s : float s.
    k_panel : float N/m -- eq. 20 (least-squares slope) on the panel sums (our totals).
    k_all : float N/m -- eq. 20 on the all-node sums (nan where that force vanishes identically).
    k_ratio_max : float N/m -- the paper's reading, max of the point-wise panel ratio.
    peaks_hz, peak_amplitudes : (m,) -- FFT peaks of the panel force, largest first.
    disp_amplitude : float m -- half the peak-to-peak summed panel displacement.
    f_lowest_hz : float -- lowest elastic mode of the variant.
    record_s : float -- record length (the resolution is 1/record_s).
    """

    variant: str
    model: str
    period_s: float
    k_panel: float
    k_all: float
    k_ratio_max: float
    peaks_hz: np.ndarray
    peak_amplitudes: np.ndarray
    disp_amplitude: float
    f_lowest_hz: float
    record_s: float

    def k_matches(self, printed):
        """Whether ``k_panel`` or ``k_all`` lies in the printed value's interval."""
        lo, hi = printed_interval(printed)
        return any(lo <= k < hi for k in (self.k_panel, self.k_all) if np.isfinite(k))

    def peaks_found(self, paper_peaks):
        """For each printed peak, whether a computed peak lies within 1/record_s of it."""
        res = 1.0 / self.record_s
        return [bool(np.any(np.abs(self.peaks_hz - f) <= res)) for f in paper_peaks]


def run_variant(variant, model, period_s, setup=None, n_periods=3.0, steps_per_period=400):
    """Run one variant through eqs. 17, 8-9, 18 and 20.

    Parameters
    ----------
    variant : str
        A key of :data:`VARIANTS`.
    model : str
        "asymmetric" or "symmetric".
    period_s : float, s
        Spin period.
    setup : FemSetup, optional
        Reuse an assembled setup of this variant.
    n_periods, steps_per_period : float, int
        Record length and resolution (see :func:`spinevo.seed.pipeline.run_fem`).
    Returns
    -------
    VariantResult
    """
    from spinevo.seed.fem_dynamics import inertia_relief_projector
    from spinevo.seed.pipeline import fem_setup, k_system, peak_frequencies, run_fem, spectrum

    check(variant in VARIANTS, "variant", variant, "one of " + ", ".join(VARIANTS))
    restraint, load, _ = VARIANTS[variant]
    if setup is None:
        setup = fem_setup(model, load=load, restraint=restraint)
    check(setup.restraint == restraint and setup.load == load, "setup",
          f"{setup.restraint}/{setup.load}", f"a setup of variant {variant} ({restraint}/{load})")
    elastic = setup
    if restraint == "free":  # the elastic part here, the rigid-body drift added below
        P = inertia_relief_projector(setup.M, setup.Phi[:, :6])
        elastic = dataclasses.replace(setup, load_basis=setup.load_basis @ P.T)
    run = run_fem(elastic, period_s, a=1.0, n_periods=n_periods, steps_per_period=steps_per_period)
    disp = run.trajectory.obs_disp
    if restraint == "free":
        disp = disp + rigid_drift(setup, run.t, period_s) @ (setup.observe @ setup.Phi[:, :6]).T
    total_disp = disp[:, 3 + run.axis]
    peaks, amps = peak_frequencies(spectrum(run.t, run.total_force), n_peaks=3)
    k_panel = k_system(run.total_force, total_disp)
    F_all = run.all_force[:, run.axis]
    # a free structure's all-node force is round-off (1^T K = 0), and two mirror panels cancel:
    # no stiffness to read from it
    if np.std(F_all) > 1e-6 * np.std(run.total_force):
        k_all = k_system(F_all, disp[:, 6 + run.axis])
    else:
        k_all = float("nan")
    F = run.total_force - run.total_force.mean()
    x = total_disp - total_disp.mean()
    ok = np.abs(x) > 0.2 * np.max(np.abs(x))
    return VariantResult(variant=variant, model=model, period_s=float(period_s), k_panel=k_panel,
                         k_all=k_all, k_ratio_max=float(np.max(F[ok] / x[ok])), peaks_hz=peaks,
                         peak_amplitudes=amps, disp_amplitude=float(0.5 * np.ptp(total_disp)),
                         f_lowest_hz=float(run.omega_min / (2 * np.pi)),
                         record_s=float(run.t[-1] - run.t[0]))


def rigid_drift(setup, t, period_s):
    """Rigid-body coordinates ``q(t)`` of a free seed structure under the unrelieved load.

    Parameters
    ----------
    setup : FemSetup
        A free setup (``n_rigid = 6``) whose ``load_basis`` is not relieved.
    t : (nt,) s, uniform -- the FEM run's step times.
    period_s : float, s -- spin period of the eq. 6 field.

    Returns
    -------
    numpy.ndarray, shape (nt, 6)
        Mass-normalised rigid-body coordinates, ``r_rigid = Phi_r q``, from rest.

    Notes
    -----
    ``q'' + C_q q' = p(t)`` with ``C_q = Phi_r^T C Phi_r``, ``p = Phi_r^T f``, stepped by the
    trapezoidal rule on the same steps as :func:`spinevo.seed.fem_dynamics.integrate` -- the
    rigid-body part of that scheme applied to the unrelieved structure, exactly.
    """
    from spinevo.seed.pipeline import load_coefficients

    check(setup.n_rigid == 6, "setup", setup.restraint, "a free structure (6 rigid-body modes)")
    t = np.asarray(t, float)
    h = t[1] - t[0]
    check(h > 0 and np.allclose(np.diff(t), h, rtol=1e-9), "t", "non-uniform", "uniform steps")
    Phi_r = setup.Phi[:, :6]
    p = load_coefficients(t, 2.0 * np.pi / period_s) @ (setup.load_basis @ Phi_r)  # (nt, 6)
    A = np.zeros((12, 12))
    A[:6, 6:] = np.eye(6)
    A[6:, 6:] = -(Phi_r.T @ setup.C @ Phi_r)
    lhs = np.linalg.inv(np.eye(12) - 0.5 * h * A)
    step = lhs @ (np.eye(12) + 0.5 * h * A)
    y = np.zeros((len(t), 12))
    for k in range(1, len(t)):
        y[k] = step @ y[k - 1] + lhs[:, 6:] @ (0.5 * h * (p[k - 1] + p[k]))
    return y[:, :6]

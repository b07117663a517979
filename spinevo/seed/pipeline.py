"""The seed paper's pipeline, end to end: FEM + Bouc-Wen run, totals, FFT, fit, K_system, SDOF, energy.

Sequence (seed Fig. 13):

1. :func:`run_fem` -- the seed model tumbled by the eq. 6 field, eq. 17 integrated
   (:mod:`spinevo.seed.fem_dynamics`); node-1 displacement (Figs 6-9) and the totals of eqs. 8-9.
2. :func:`spectrum` and :func:`peak_frequencies` -- FFT (eq. 18) of the total restoring force.
3. :func:`fit_sinusoids` -- least-squares sinusoid sum at the FFT peaks (our version of the
   paper's printed fits, eqs. 19, 21-25).
4. :func:`k_system` -- eq. 20, the ratio of total force to total displacement.
5. :func:`run_sdof` -- the single-DOF Bouc-Wen system of eq. 10 driven by the fit, its loops per
   period and absorbed energy per cycle (eq. 15).

Decisions (also in ``validation/seed_paper/REPORT.md``):

* **Load units.** ``f`` in eq. 3 is a force: ``f = M a`` (mass matrix times the nodal field, the
  consistent inertial load), because eq. 4 divides it by ``M`` -- the field then enters as an
  acceleration, as a tumbling-frame inertial load must.
* **C = 0.1** is ``C = 0.1 M`` (``C/M = 0.1 1/s``, eq. 4's ``-C/M`` entry). The SDOF of eq. 10
  uses the same rate: ``c = 0.1 m_system``.
* **Restraint.** The structure floats free; the load's rigid-body part (net force and torque,
  non-zero because eq. 6 is not the torque-free motion of our inertia) is removed by inertia
  relief, so the rigid-body coordinates stay at rest and the elastic response is in mean axes.
  The alternatives (no relief, node 1 or the bus clamped, the field read as a force) are
  ``fem_setup(restraint=..., load=...)``, run against the paper's numbers by
  :mod:`spinevo.seed.hypotheses`.
* **Totals (eqs. 8-9).** Summed over *all* nodes the restoring force of a free structure vanishes
  identically (``1^T K = 0``: internal forces cancel), so it cannot be what the paper plots. We
  sum over the nodes of one appendage (the first, +Y panel; the symmetric model's two panels
  cancel by mirror symmetry): the total is then the net internal force the bus exerts on that
  panel through its root -- the load that deforms the appendage -- and the summed panel node
  displacements. The scalar is the component with the largest oscillating part (the flap
  direction Z, for both models).
* **Start.** From the quasi-static equilibrium at t = 0 (``g`` on its virgin curve): the lowest
  mode is ~2 Hz, the forcing mHz, so the response is quasi-static; a start from rest only adds a
  transient at the structural frequencies, which decays as ``exp(-0.05 t)``.
* **Node 1** is the structure module's ``node1`` (bus corner at min x, y, z).
* **u_y = 1** (seed case): displacements are ~1e-9 m, so ``g ~ r`` and the dissipation is minute
  (it scales as ``beta X^3 / u_y``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from spinevo.errors import check
from spinevo.seed.acceleration import SEED_ALPHA, seed_omega
from spinevo.seed.fem_dynamics import (
    HystereticFEM,
    Trajectory,
    bouc_wen_increment_n1,
    inertia_relief_projector,
    integrate,
    mass_proportional_damping,
    rigid_body_modes,
)

SEED_BETAS = (1.0, 5.0, 10.0, 20.0)
"""Seed Table 3 beta values (gamma = 1 - beta)."""

SEED_DAMPING_RATE = 0.1
"""Seed Table 1/3 damping 'C = 0.1', read as C = 0.1 M (1/s)."""

# unit symmetric tensors E_ij for the six independent entries of the centrifugal matrix
_SYM = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


@dataclass(frozen=True)
class FemRun:
    """Result of :func:`run_fem` (one model, spin period, beta).

    Attributes
    ----------
    model, period_s, beta, u_y, a : run parameters.
    t : (nt,) s.
    node1 : (nt, 3) m -- displacement of node 1.
    panel_disp, panel_force : (nt, 3) m, N -- sums over the panel nodes (eqs. 8-9).
    all_force : (nt, 3) N -- the same sum over all nodes (identically ~0 for a free structure).
    axis : int -- component used for the scalar totals.
    total_disp, total_force : (nt,) -- scalar totals along ``axis``.
    elastic_force, hysteretic_force : (nt,) N -- the a K r and (1-a) K g parts of total_force.
    mass : float kg; omega_min : float rad/s -- lowest elastic mode.
    trajectory : Trajectory -- ledger and saved states.
    """

    model: str
    period_s: float
    beta: float
    u_y: float
    a: float
    t: np.ndarray
    node1: np.ndarray
    panel_disp: np.ndarray
    panel_force: np.ndarray
    all_force: np.ndarray
    axis: int
    total_disp: np.ndarray
    total_force: np.ndarray
    elastic_force: np.ndarray
    hysteretic_force: np.ndarray
    mass: float
    omega_min: float
    trajectory: Trajectory


@dataclass(frozen=True)
class FemSetup:
    """Matrices, loads and observation weights for a seed model (independent of beta and spin).

    ``n_rigid`` is the number of zero-frequency modes leading ``omega``/``Phi`` (6 free, 0
    restrained); ``restraint`` and ``load`` record the reading (see :func:`fem_setup`).
    """

    model: str
    K: np.ndarray
    M: np.ndarray
    C: np.ndarray
    omega: np.ndarray
    Phi: np.ndarray
    load_basis: np.ndarray   # (9, N): 6 centrifugal entries + 3 Euler components
    observe: np.ndarray      # (9, N): node1 xyz, panel sum xyz, all-node sum xyz
    mass: float
    n_rigid: int = 6
    restraint: str = "relief"
    load: str = "force"


RESTRAINTS = ("relief", "free", "node1", "bus")
"""Readings of the seed's (unstated) restraint: inertia relief (ours), free drift (no relief),
node 1 clamped (all 6 DOFs), the bus clamped (every bus node; the panels cantilevered)."""


def fem_setup(model_name, damping_rate=SEED_DAMPING_RATE, load="force", restraint="relief"):
    """Assemble a seed model with damping, loads and observation weights.

    Parameters
    ----------
    model_name : str
        "asymmetric" or "symmetric" (see :func:`spinevo.structure.seed_model`).
    damping_rate : float, 1/s
        ``C = damping_rate * M``.
    load : {"force", "field"}
        ``f = M a`` (our reading: a force) or ``f = a`` (the field used as if it were a force;
        kept to test which reading matches the paper's magnitudes).
    restraint : {"relief", "free", "node1", "bus"}
        "relief" (ours): free structure, the load's rigid-body part removed (``P f``,
        ``P = I - M Phi_r Phi_r^T``), so rigid-body coordinates stay at rest. "free": the same
        structure without relief -- the rigid-body modes drift under the load's net force and
        torque. "node1": node 1's six DOFs fixed. "bus": every bus node fixed. Fixed DOFs are
        removed from all matrices; sums (eqs. 8-9) run over the remaining DOFs. A "free" setup
        integrated directly by :func:`run_fem` carries the mm drift through every force balance
        (round-off ``|K| |r|``): fine for short records (half a 600-s period is tested), but at
        2pi/1800 Newton's acceptance test can fail and step halving then takes minutes; use
        :func:`spinevo.seed.hypotheses.run_variant`, which adds the drift exactly.

    Returns
    -------
    FemSetup
    """
    check(load in ("force", "field"), "load", load, "'force' or 'field'")
    check(restraint in RESTRAINTS, "restraint", restraint, "one of " + ", ".join(RESTRAINTS))
    from spinevo.structure import seed_model

    m = seed_model(model_name)
    K, M = m.frame.assemble()
    K, M = np.asarray(K, float), np.asarray(M, float)
    n = K.shape[0]
    nodes = np.asarray(m.frame.nodes, float)
    basis = []
    for i, j in _SYM:
        E = np.zeros((3, 3))
        E[i, j] = E[j, i] = 1.0
        basis.append(_dof_vector(nodes @ E.T, n))
    for k in range(3):
        e = np.zeros(3)
        e[k] = 1.0
        basis.append(_dof_vector(np.cross(nodes, e), n))  # -omega_dot x r = r x omega_dot
    basis = np.array(basis) @ M if load == "force" else np.array(basis)  # rows: (M b)^T, M = M^T
    panel = list(m.panel_nodes[0])  # the first (+Y) panel; both panels together cancel by symmetry
    W = np.zeros((9, n))
    for c in range(3):
        W[c, 6 * m.node1 + c] = 1.0
        W[3 + c, [6 * i + c for i in panel]] = 1.0
        W[6 + c, c::6] = 1.0
    fixed = {"node1": [m.node1], "bus": list(m.bus_nodes)}.get(restraint, [])
    free = np.setdiff1d(np.arange(n), [6 * i + c for i in fixed for c in range(6)])
    K, M, basis, W = K[np.ix_(free, free)], M[np.ix_(free, free)], basis[:, free], W[:, free]
    n_rigid = 6 if restraint in ("relief", "free") else 0
    omega, Phi = rigid_body_modes(K, M, n_rigid)
    if restraint == "relief":
        basis = basis @ inertia_relief_projector(M, Phi[:, :6]).T
    return FemSetup(model=model_name, K=K, M=M, C=mass_proportional_damping(M, damping_rate),
                    omega=omega, Phi=Phi, load_basis=basis, observe=W, mass=float(m.frame.mass()),
                    n_rigid=n_rigid, restraint=restraint, load=load)


def _dof_vector(field_nodes, n):
    v = np.zeros(n)
    v[0::6][: len(field_nodes)] = field_nodes[:, 0]
    v[1::6][: len(field_nodes)] = field_nodes[:, 1]
    v[2::6][: len(field_nodes)] = field_nodes[:, 2]
    return v


def load_coefficients(t, omega0, alpha=SEED_ALPHA, euler=False):
    """Coefficients of :attr:`FemSetup.load_basis` at times ``t`` (eq. 6, optional Euler term).

    Parameters
    ----------
    t : (nt,) s
    omega0 : float rad/s
    alpha : float
    euler : bool

    Returns
    -------
    numpy.ndarray, shape (nt, 9)
    """
    w, wd = seed_omega(np.asarray(t, float), omega0, alpha)
    w2 = np.einsum("ti,ti->t", w, w)
    Q = w2[:, None, None] * np.eye(3) - w[:, :, None] * w[:, None, :]
    c = np.empty((len(t), 9))
    for k, (i, j) in enumerate(_SYM):
        c[:, k] = Q[:, i, j]
    c[:, 6:] = wd if euler else 0.0
    return c


def run_fem(setup, period_s, beta=10.0, n_periods=3.0, steps_per_period=400, u_y=1.0, a=0.5,
            alpha=SEED_ALPHA, euler=False, start="equilibrium", h=None):
    """Tumble a seed model with the eq. 6 field and integrate eq. 17 (FEM + Bouc-Wen).

    Parameters
    ----------
    setup : FemSetup
    period_s : float, s
        Spin period, ``omega0 = 2 pi / period_s`` (seed: 600, 1800, 3600).
    beta : float
        Bouc-Wen beta (gamma = 1 - beta, A = 1, n = 1), seed 1, 5, 10, 20.
    n_periods : float
        Simulated duration in spin periods.
    steps_per_period : int
        Trapezoidal steps per spin period (ignored if ``h`` given).
    u_y : float, m (and rad)
        Yield scale of every DOF (seed: 1).
    a : float
        Elastic ratio (seed 0.5; 1 = linear FEM of eq. 3).
    alpha : float
        Tumbling ratio (seed 0.01).
    euler : bool
        Include the Euler term of the general field (the seed does not).
    start : {"equilibrium", "rest"}
        Quasi-static equilibrium at t = 0; or rest for the modes the step resolves
        (``omega h < 1``) with the unresolved ones at equilibrium (the trapezoidal rule does not
        damp them, so starting them off equilibrium only makes them ring at the Nyquist rate).
    h : float, optional, s
        Step size.

    Returns
    -------
    FemRun
    """
    from spinevo.hysteresis.boucwen import BoucWen

    check(period_s > 0, "period_s", period_s, "a spin period > 0 s")
    check(n_periods > 0, "n_periods", n_periods, "> 0")
    check(start in ("equilibrium", "rest"), "start", start, "'equilibrium' or 'rest'")
    bw = BoucWen.seed(beta, u_y=u_y) if a < 1.0 else None  # validates beta, gamma, u_y
    omega0 = 2.0 * np.pi / period_s
    if h is None:
        check(int(steps_per_period) >= 8, "steps_per_period", steps_per_period, ">= 8")
        h = period_s / int(steps_per_period)
    nt = int(round(n_periods * period_s / h)) + 1
    t = np.arange(nt) * h
    coeffs = load_coefficients(t, omega0, alpha, euler)
    sysm = HystereticFEM(M=setup.M, C=setup.C, K=setup.K, a=a, A=1.0, beta=beta,
                         gamma=1.0 - beta, u_y=u_y)
    n = setup.K.shape[0]
    r0 = np.zeros(n)
    g0 = np.zeros(n)
    f0 = coeffs[0] @ setup.load_basis
    Phi_e, om_e = setup.Phi[:, setup.n_rigid:], setup.omega[setup.n_rigid:]
    if start == "rest":
        keep = om_e * h > 1.0
        Phi_e, om_e = Phi_e[:, keep], om_e[keep]
    if om_e.size:
        r0 = Phi_e @ ((Phi_e.T @ f0) / om_e**2)
        if bw is not None:
            g0 = u_y * bouc_wen_increment_n1(np.zeros(n), r0 / u_y, 1.0, beta, 1.0 - beta)[0]
            # one correction so that a K r + (1-a) K g balances f0 (g ~ r to O(r/u_y))
            r0 = r0 + Phi_e @ ((Phi_e.T @ ((1.0 - a) * (setup.K @ (r0 - g0)))) / om_e**2)
    traj = integrate(sysm, setup.load_basis, coeffs, h, r0=r0, g0=g0, observe=setup.observe,
                     save_every=max(1, nt // 200))
    node1 = traj.obs_disp[:, 0:3]
    panel_d, panel_f = traj.obs_disp[:, 3:6], traj.obs_force[:, 3:6]
    all_f = traj.obs_force[:, 6:9]
    axis = int(np.argmax(np.std(panel_f, axis=0)))
    hysteretic = traj.obs_hyst[:, 3 + axis]
    elastic = panel_f[:, axis] - hysteretic
    return FemRun(model=setup.model, period_s=float(period_s), beta=float(beta), u_y=float(u_y),
                  a=float(a), t=traj.t_obs, node1=node1, panel_disp=panel_d, panel_force=panel_f,
                  all_force=all_f, axis=axis, total_disp=panel_d[:, axis],
                  total_force=panel_f[:, axis], elastic_force=elastic,
                  hysteretic_force=hysteretic, mass=setup.mass,
                  omega_min=float(setup.omega[setup.n_rigid]), trajectory=traj)


# ----------------------------------------------------------------------------- FFT (eq. 18)
@dataclass(frozen=True)
class Spectrum:
    """One-sided amplitude spectrum: ``freq`` (Hz), ``amplitude`` (units of the signal)."""

    freq: np.ndarray
    amplitude: np.ndarray

    def normalised(self):
        """Amplitude divided by its maximum (the paper's FFT axis)."""
        peak = np.max(self.amplitude)
        return self.amplitude / peak if peak > 0 else self.amplitude


def spectrum(t, x, pad=8, window="hann"):
    """Amplitude spectrum of a uniformly sampled record, mean removed (discrete eq. 18).

    Parameters
    ----------
    t : (nt,) s, uniform.
    x : (nt,) signal.
    pad : int
        Zero-padding factor (interpolates the spectrum between the 1/T bins).
    window : {"hann", "rect"}
        Taper; Hann keeps the side lobes of a few-period record from posing as peaks (-31 dB).

    Returns
    -------
    Spectrum
        A sinusoid of amplitude X reads X at its peak (``|F| 2/sum(w)``).

    Notes
    -----
    ``F(w) = int f(t) e^{-j w t} dt`` (seed eq. 18) sampled by the FFT; the DC part is removed so
    that the static centrifugal load does not mask the oscillating one.
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    check(t.ndim == 1 and t.shape == x.shape and len(t) >= 8, "x", x.shape,
          "a 1-D record of >= 8 samples matching t")
    dt = t[1] - t[0]
    check(dt > 0 and np.allclose(np.diff(t), dt, rtol=1e-6), "t", "non-uniform", "uniform sampling")
    check(int(pad) >= 1, "pad", pad, "an integer >= 1")
    check(window in ("hann", "rect"), "window", window, "'hann' or 'rect'")
    nfft = int(pad) * len(x)
    w = np.hanning(len(x)) if window == "hann" else np.ones(len(x))
    X = np.fft.rfft((x - x.mean()) * w, n=nfft)
    return Spectrum(freq=np.fft.rfftfreq(nfft, dt), amplitude=np.abs(X) * 2.0 / np.sum(w))


def peak_frequencies(spec, n_peaks=3, min_relative=0.05):
    """Frequencies of the largest local maxima of a spectrum, largest first.

    Parameters
    ----------
    spec : Spectrum
    n_peaks : int
    min_relative : float
        Discard maxima below this fraction of the largest.

    Returns
    -------
    freqs, amplitudes : numpy.ndarray, shape (<= n_peaks,)
        Peak locations refined by a parabola through the three highest samples.
    """
    a, f = spec.amplitude, spec.freq
    interior = (a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:])
    idx = np.nonzero(interior)[0] + 1
    if len(idx) == 0:
        return np.array([]), np.array([])
    idx = idx[np.argsort(a[idx])[::-1]]
    idx = idx[a[idx] >= min_relative * a[idx[0]]][: int(n_peaks)]
    df = f[1] - f[0]
    freqs, amps = [], []
    for i in idx:
        y0, y1, y2 = a[i - 1], a[i], a[i + 1]
        den = y0 - 2 * y1 + y2
        d = 0.5 * (y0 - y2) / den if den != 0 else 0.0
        freqs.append(f[i] + d * df)
        amps.append(y1 - 0.25 * (y0 - y2) * d)
    return np.array(freqs), np.array(amps)


# ------------------------------------------------------------------- fitted sinusoid sum
@dataclass(frozen=True)
class SinusoidFit:
    """``f(t) = sum_k A_k sin(2 pi nu_k t + phi_k)`` (+ ``offset``, not used to drive the SDOF).

    Attributes
    ----------
    freqs : (m,) Hz; amplitudes : (m,) >= 0; phases : (m,) rad; offset : float;
    rms_residual : float -- RMS of data minus fit (oscillating part).
    """

    freqs: np.ndarray
    amplitudes: np.ndarray
    phases: np.ndarray
    offset: float
    rms_residual: float

    def __call__(self, t, with_offset=False):
        t = np.asarray(t, float)
        y = np.sum(self.amplitudes[:, None]
                   * np.sin(2 * np.pi * self.freqs[:, None] * t[None, :] + self.phases[:, None]), axis=0)
        return y + self.offset if with_offset else y

    def derivative(self, t):
        """Time derivative of the oscillating part, units per s."""
        t = np.asarray(t, float)
        w = 2 * np.pi * self.freqs[:, None]
        return np.sum(self.amplitudes[:, None] * w * np.cos(w * t[None, :] + self.phases[:, None]), axis=0)

    def describe(self):
        """The fit written like the paper's eqs. 19, 21-25."""
        terms = [f"{A:.3g} sin(2 pi t/{1.0 / nu:.4g} s {ph:+.2f})"
                 for A, nu, ph in zip(self.amplitudes, self.freqs, self.phases)]
        return " + ".join(terms) if terms else "0"


def fit_sinusoids(t, x, freqs, refine=True):
    """Least-squares sinusoid sum at given (FFT-peak) frequencies, optionally refining them.

    Parameters
    ----------
    t : (nt,) s
    x : (nt,) signal
    freqs : (m,) Hz
        Starting frequencies (from :func:`peak_frequencies`).
    refine : bool
        Also adjust the frequencies (nonlinear least squares; amplitudes/phases stay linear).

    Returns
    -------
    SinusoidFit

    Notes
    -----
    The paper's fits (eqs. 19, 21-25) are pure sines without phase or offset, read by eye; ours
    carry a phase and an offset (the static load) so that they actually fit the record.
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    freqs = np.atleast_1d(np.asarray(freqs, float))
    check(bool(np.all(freqs > 0)), "freqs", freqs, "frequencies > 0 Hz")

    def linear(nu):
        cols = [np.ones_like(t)]
        for f in nu:
            cols += [np.sin(2 * np.pi * f * t), np.cos(2 * np.pi * f * t)]
        D = np.column_stack(cols)
        coef, *_ = np.linalg.lstsq(D, x, rcond=None)
        return coef, x - D @ coef

    if refine and len(freqs):
        from scipy.optimize import least_squares

        scale = np.std(x) or 1.0
        sol = least_squares(lambda nu: linear(nu)[1] / scale, freqs, x_scale=freqs, method="lm")
        if sol.success and np.all(sol.x > 0):
            freqs = sol.x
    coef, res = linear(freqs)
    s, c = coef[1::2], coef[2::2]
    return SinusoidFit(freqs=freqs, amplitudes=np.hypot(s, c), phases=np.arctan2(c, s),
                       offset=float(coef[0]), rms_residual=float(np.sqrt(np.mean(res**2))))


def k_system(total_force, total_disp):
    """Eq. 20, ``K_system = sum F / sum x``: least-squares slope of the oscillating parts.

    Parameters
    ----------
    total_force : (nt,) N
    total_disp : (nt,) m

    Returns
    -------
    float, N/m

    Notes
    -----
    The paper reads the maximum of the point-wise ratio history (its Fig. 17); that ratio blows up
    at the zeros of the displacement, so we use ``cov(F, x)/var(x)`` and also plot the history.
    """
    F = np.asarray(total_force, float) - np.mean(total_force)
    x = np.asarray(total_disp, float) - np.mean(total_disp)
    vx = float(x @ x)
    check(vx > 0, "total_disp", "constant", "a displacement record that varies")
    return float(F @ x) / vx


# ------------------------------------------------------------------- SDOF Bouc-Wen (eq. 10)
@dataclass(frozen=True)
class SdofRun:
    """The eq. 10 system ``m x'' + c x' + a k x + (1-a) k g = f_fit(t)`` and its energy.

    Attributes
    ----------
    t : (nt,) s; x : (nt,) m; g : (nt,) m; force : (nt,) N -- restoring force F(t) (eq. 13);
    absorbed : (nt,) J -- cumulative eps(t) = (1-a) k int g dx (eq. 15);
    cycle_period : float s -- period used to split loops;
    energy_per_period : (n_cycles,) J -- absorbed energy in each full period;
    energy_per_cycle : float J -- the last full period's (steady state);
    ledger_residual : float J -- max |work - (dT + dV + viscous + absorbed)|.
    """

    t: np.ndarray
    x: np.ndarray
    g: np.ndarray
    force: np.ndarray
    absorbed: np.ndarray
    cycle_period: float
    energy_per_period: np.ndarray
    energy_per_cycle: float
    ledger_residual: float


def run_sdof(fit, mass, k, beta, n_cycles=4, steps_per_cycle=400, u_y=1.0, a=0.5,
             damping_rate=SEED_DAMPING_RATE, scale=1.0):
    """Drive the single-DOF Bouc-Wen system of eq. 10 with the fitted force.

    Parameters
    ----------
    fit : SinusoidFit
        Driving force (oscillating part only, times ``scale``).
    mass : float, kg
        ``m_system`` = total mass of the model (the paper's choice).
    k : float, N/m
        ``K_system`` (eq. 20).
    beta : float
        Seed beta (gamma = 1 - beta, A = 1, n = 1).
    n_cycles : int
        Number of periods of the fit's lowest frequency to simulate.
    steps_per_cycle : int
    u_y : float, m
        Yield scale (seed: 1).
    a : float
        Elastic ratio (seed 0.5).
    damping_rate : float, 1/s
        ``c = damping_rate * m`` (seed ``c = 0.1``).
    scale : float
        Factor on the force (the paper scales its fit by 1e2 for its Fig. 18).

    Returns
    -------
    SdofRun
    """
    from spinevo.hysteresis.boucwen import BoucWen

    check(mass > 0, "mass", mass, "> 0 kg")
    check(k > 0, "k", k, "K_system > 0 N/m")
    check(len(fit.freqs) > 0, "fit", fit, "a fit with at least one frequency")
    BoucWen.seed(beta, k=k, u_y=u_y)  # validates the parameter set
    period = 1.0 / float(np.min(fit.freqs))
    h = period / int(steps_per_cycle)
    nt = int(n_cycles) * int(steps_per_cycle) + 1
    t = np.arange(nt) * h
    sysm = HystereticFEM(M=np.array([[mass]]), C=np.array([[damping_rate * mass]]),
                         K=np.array([[k]]), a=a, A=1.0, beta=beta, gamma=1.0 - beta, u_y=u_y)
    # quasi-static start on the virgin curve (k >> m w^2 for the seed cases)
    f = scale * fit(t)
    x0 = f[0] / k
    g0 = u_y * bouc_wen_increment_n1(np.zeros(1), np.array([x0 / u_y]), 1.0, beta, 1.0 - beta)[0]
    v0 = scale * fit.derivative(np.zeros(1)) / k
    traj = integrate(sysm, np.ones((1, 1)), f[:, None], h, r0=np.array([x0]), v0=v0, g0=g0,
                     observe=np.ones((1, 1)), save_every=1)
    x = traj.r[:, 0]
    g = traj.g[:, 0]
    eps = traj.hysteretic
    spc = int(steps_per_cycle)
    per = np.array([loop_energy(x[i * spc:(i + 1) * spc + 1], g[i * spc:(i + 1) * spc + 1], k, a)
                    for i in range(int(n_cycles))])
    return SdofRun(t=t, x=x, g=g, force=traj.obs_force[:, 0], absorbed=eps, cycle_period=period,
                   energy_per_period=per, energy_per_cycle=float(per[-1]),
                   ledger_residual=float(np.max(np.abs(traj.ledger_residual()))))


def loop_energy(x, g, k, a=0.5, A=1.0):
    """Absorbed energy over one cycle, ``(1-a) k oint (g - A x) dx`` (trapezoidal, as the integrator).

    Parameters
    ----------
    x, g : (m,) m -- displacement and hysteretic variable over one period.
    k : float N/m; a, A : float.

    Returns
    -------
    float, J

    Notes
    -----
    Over a closed cycle ``oint A x dx = 0``, so this equals the loop area ``(1-a) k oint g dx``
    (eq. 15); subtracting the exact differential makes it insensitive to the tiny non-closure of
    a simulated period, which would otherwise swamp a dissipation ~1e-7 of the stored energy
    when ``|x| << u_y``.
    """
    x = np.asarray(x, float)
    g = np.asarray(g, float)
    dx = np.diff(x)
    y = g - A * x
    return float((1.0 - a) * k * np.sum(0.5 * (y[1:] + y[:-1]) * dx))


def fem_energy_per_cycle(run, A=1.0):
    """Hysteretic energy absorbed by the FEM model over its last full spin period, J.

    Notes
    -----
    ``Delta E_h - (1-a) A Delta(r K r)/2`` over the period: the hysteretic work with the exact
    differential of its linear part removed (see :func:`loop_energy`).
    """
    tr = run.trajectory
    n_per = int(round(run.period_s / (tr.t_obs[1] - tr.t_obs[0])))
    check(len(tr.t_obs) > n_per, "run", "shorter than one period", "at least one full spin period")
    d_hyst = tr.hysteretic[-1] - tr.hysteretic[-1 - n_per]
    d_rkr = (tr.elastic[-1] - tr.elastic[-1 - n_per]) / run.a  # elastic = a r K r / 2
    return float(d_hyst - (1.0 - run.a) * A * d_rkr)


# ------------------------------------------------------------------- one case, end to end
@dataclass(frozen=True)
class SeedCase:
    """Everything the paper computes for one (model, spin period, beta).

    Attributes
    ----------
    run : FemRun; spectrum : Spectrum; peaks_hz, peak_amplitudes : (m,) FFT peaks, largest first;
    fit : SinusoidFit; k_system : float N/m (LSQ); k_ratio_max : float N/m -- the paper's reading
    (max of the point-wise ratio where |x| > 0.2 max|x|); sdof : SdofRun;
    energy_sdof : float J -- SDOF absorbed energy per cycle; energy_fem : float J -- FEM
    hysteretic energy per spin period; loop_opening : float N -- max |(1-a) k (g - x)| of the SDOF.
    """

    run: FemRun
    spectrum: Spectrum
    peaks_hz: np.ndarray
    peak_amplitudes: np.ndarray
    fit: SinusoidFit
    k_system: float
    k_ratio_max: float
    sdof: SdofRun
    energy_sdof: float
    energy_fem: float
    loop_opening: float


def analyse_case(setup, period_s, beta, n_periods=3.0, steps_per_period=400, sdof_cycles=4,
                 sdof_steps=400, u_y=1.0, a=0.5, max_components=3):
    """Run the whole seed sequence (Fig. 13) for one case.

    Parameters
    ----------
    setup : FemSetup
    period_s : float, s
    beta : float
    n_periods, steps_per_period : FEM run length and resolution (see :func:`run_fem`).
    sdof_cycles, sdof_steps : SDOF run length and resolution (see :func:`run_sdof`).
    u_y : float, m -- yield scale (seed 1).
    a : float -- elastic ratio (seed 0.5).
    max_components : int -- at most this many FFT peaks go into the fit.

    Returns
    -------
    SeedCase
    """
    run = run_fem(setup, period_s, beta=beta, n_periods=n_periods, steps_per_period=steps_per_period,
                  u_y=u_y, a=a)
    spec = spectrum(run.t, run.total_force)
    peaks, amps = peak_frequencies(spec, n_peaks=max_components)
    sfit = fit_sinusoids(run.t, run.total_force, peaks)
    ksys = k_system(run.total_force, run.total_disp)
    F = run.total_force - run.total_force.mean()
    x = run.total_disp - run.total_disp.mean()
    ok = np.abs(x) > 0.2 * np.max(np.abs(x))
    k_ratio_max = float(np.max(F[ok] / x[ok]))
    sd = run_sdof(sfit, run.mass, ksys, beta, n_cycles=sdof_cycles, steps_per_cycle=sdof_steps,
                  u_y=u_y, a=a)
    opening = float(np.max(np.abs((1.0 - a) * ksys * (sd.g - sd.x))))
    return SeedCase(run=run, spectrum=spec, peaks_hz=peaks, peak_amplitudes=amps, fit=sfit,
                    k_system=ksys, k_ratio_max=k_ratio_max, sdof=sd, energy_sdof=sd.energy_per_cycle,
                    energy_fem=fem_energy_per_cycle(run), loop_opening=opening)

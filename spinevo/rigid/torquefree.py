"""Analytic torque-free motion of a rigid body (Jacobi elliptic functions), periods, averages.

A :class:`TorqueFreeMotion` is the closed-form solution of Euler's equations without torque
for one spin state: body rates ``omega_B(t)`` in Jacobi elliptic functions, the two periods
of tumbling, a cycle average that stays accurate up to the separatrix, and the attitude.

Notation. Internally the axes are sorted so that ``I1 <= I2 <= I3`` (an axis is sign-flipped
when the sort is an odd permutation, to keep the frame right-handed). With ``H = |H|``,
``I_d = H²/(2T)``, ``d1 = I_d − I1``, ``d3 = I3 − I_d``:

* SAM (``I_d > I2``, circulation about the major axis 3), Landau & Lifshitz §37::

      ω1 = A1 cn(u),  ω2 = s B sn(u),  ω3 = s C3 dn(u),   u = λ t + u0,
      A1 = H √(d3 / (I_d I1 (I3−I1))),  B = H √(d3 / (I_d I2 (I3−I2))),
      C3 = H √(d1 / (I_d I3 (I3−I1))),  λ = H √((I3−I2) d1 / (I_d I1 I2 I3)),
      m = k² = (I2−I1) d3 / ((I3−I2) d1),  1 − m = (I3−I1)(I_d−I2) / ((I3−I2) d1).

* LAM (``I_d < I2``, circulation about the minor axis 1)::

      ω1 = s A1 dn(u),  ω2 = s B sn(u),  ω3 = C3 cn(u),
      B = H √(d1 / (I_d I2 (I2−I1))),  λ = H √((I2−I1) d3 / (I_d I1 I2 I3)),
      m = (I3−I2) d1 / ((I2−I1) d3),  1 − m = (I3−I1)(I2−I_d) / ((I2−I1) d3).

``s = ±1`` is the sign of ω (and of H) on the circulation axis: the two polhodes of a given
(H, T). ``omega_p`` is λ.

Periods (tumbling literature: Samarasinha & A'Hearn 1991; Kaasalainen 2001; Pravec et
al. 2005; Benson & Scheeres 2021):

* ``P_psi = period_omega = 4 K(m) / λ``: period of the body-frame motion of ω (and of H in
  the body), i.e. of the Euler angle ψ (rotation of the body about its circulation axis);
* ``P_phi = period_precession = 2π / <φ̇>``: mean period of the precession φ of the
  circulation axis about H. With ``Π`` the complete elliptic integral of the third kind::

      SAM: <φ̇> = H/I3 + H (I3−I1)/(I1 I3) · Π(n|m)/K(m),  n = −I3 (I2−I1) / (I1 (I3−I2))
      LAM: <φ̇> = H/I1 − H (I3−I1)/(I1 I3) · Π(n|m)/K(m),  n = −I1 (I3−I2) / (I3 (I2−I1))

  (both tend to H/I2 at the separatrix and to H/I_t for an axisymmetric body).

Limits are handled explicitly, not by dividing by tiny numbers: axisymmetric bodies give
m = 0 (sn, cn = sin, cos); principal-axis spin gives zero amplitudes with the finite
small-nutation λ; exactly on the separatrix (m = 1) ``period_omega`` is infinite, sn = tanh,
cn = dn = sech; a state with ω parallel to H and no neighbouring nutation frequency (a
sphere, a transverse axis of an axisymmetric body, the intermediate axis) is stationary.

Conditioning near the separatrix: K depends on ``1 − m ∝ I_d − I2``, so a relative change ε
of I_d (a rounding of ω) shifts the saddle passage by ≈ ε I_d / (2 |I_d − I2|) in u. The
Jacobi functions here are computed from ``1 − m`` itself (an AGM started from √(1 − m)) and
``I_d − I_k`` from cancellation-free sums, so this intrinsic limit, κ ε_mach with
κ = I2/|I_d − I2|, is the only loss; any trajectory (analytic or numerical) started from a
rounded state carries it.

References
----------
.. [1] L. D. Landau, E. M. Lifshitz, *Mechanics*, 3rd ed., §37 (elliptic solution, φ̇).
.. [2] N. H. Samarasinha, M. F. A'Hearn, Icarus 93, 194–225, 1991 (LAM/SAM, P_ψ, P_φ).
.. [3] M. Kaasalainen, "Interpretation of lightcurves of precessing asteroids",
   A&A 376, 302–309, 2001.
.. [4] C. J. Benson, D. J. Scheeres, "Averaged solar torque rotational dynamics for defunct
   satellites", J. Guid. Control Dyn. 44(4), 749–766, 2021.
.. [5] B. C. Carlson, "Numerical computation of real or complex elliptic integrals",
   Numer. Algorithms 10, 13–26, 1995 (R_F, R_J; ``scipy.special.elliprf/elliprj``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.special import ellipkm1, elliprf, elliprj

from spinevo.errors import check
from spinevo.rigid.elliptic import _ellipj_quarter, _gauss_legendre, _incomplete_Pi, _jacobi
from spinevo.rigid.euler import _inertia, _omega

__all__ = ["TorqueFreeMotion", "periods"]












# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TorqueFreeMotion:
    """Closed-form torque-free motion of a rigid body for one spin state.

    Build it with :meth:`from_state` or :meth:`from_invariants`; do not call the
    constructor directly.

    Attributes
    ----------
    I_B : tuple of 3 float
        Principal moments in the caller's axis order, kg m².
    H : float
        Angular-momentum magnitude, kg m²/s.
    T : float
        Kinetic energy, J.
    I_d : float
        Dynamic inertia H²/(2T), kg m².
    regime : str
        "SAM", "LAM", "principal" or "separatrix", classified as :func:`spinevo.rigid.euler.regime`
        with its default tol = 1e-9.
    k2 : float
        Elliptic parameter m = k² in [0, 1].
    omega_p : float
        The elliptic frequency λ (u = λ t + u0), rad/s.
    period_omega : float
        Body-frame period of ω, 4K/λ, s (``inf`` on the separatrix or when stationary).
    period_precession : float
        Mean precession period of the circulation axis about H, 2π/<φ̇>, s.
    sign : int
        Sign (+1/−1) of ω along the circulation axis (major for SAM, minor for LAM).
    k2c : float
        Complementary parameter 1 − k², computed without cancellation.
    """

    I_B: tuple
    H: float
    T: float
    I_d: float
    regime: str
    k2: float
    omega_p: float
    period_omega: float
    period_precession: float
    sign: int
    k2c: float
    # Internal description of the solution in the sorted frame S.
    _perm: tuple = field(repr=False)        # S axis i is B axis _perm[i]
    _flip: tuple = field(repr=False)        # sign applied to each S axis (right-handedness)
    _I_S: tuple = field(repr=False)         # sorted moments
    _branch: str = field(repr=False)        # "SAM" (dn on axis 3, also used on the separatrix) or "LAM"
    _amp: tuple = field(repr=False)         # (A1, B, C3)
    _s_c: float = field(repr=False)         # sign on the cn axis (+1 except on the separatrix)
    _u0: float = field(repr=False)          # elliptic argument of the reference state at t = 0
    _K: float = field(repr=False)           # K(m), inf on the separatrix
    _stationary: tuple | None = field(repr=False)  # constant omega_S if the state is an equilibrium

    # ---------------------------------------------------------------- aliases
    @property
    def P_psi(self) -> float:
        """P_ψ: body-frame (rotation) period, equal to :attr:`period_omega`, s."""
        return self.period_omega

    @property
    def P_phi(self) -> float:
        """P_φ: mean precession period about H, equal to :attr:`period_precession`, s."""
        return self.period_precession

    # ---------------------------------------------------------------- construction
    @classmethod
    def from_state(cls, omega_B, I_B) -> "TorqueFreeMotion":
        """Motion through the body rate ``omega_B`` (3,) rad/s at t = 0, for moments ``I_B`` (3,).

        ``omega_B(0)`` reproduces the given state. The invariant differences ``I_d − I_k``
        are computed as ``Σ I_i (I_i − I_k) ω_i² / (2T)`` (no cancellation near the axes).
        """
        I = _inertia(I_B)
        w = _omega(omega_B)
        check(I.shape == (3,) and w.shape == (3,), "omega_B, I_B shapes", (w.shape, I.shape), "(3,) each")
        perm, flip, I_S = _sorting(I)
        w_S = flip * w[list(perm)]
        two_T = float(np.sum(I_S * w_S**2))
        check(two_T > 0.0, "omega_B", w.tolist(), "a non-zero angular velocity")
        H = float(np.linalg.norm(I_S * w_S))
        Iw2 = I_S * w_S**2
        d = tuple(float(np.sum(Iw2 * (I_S - I_S[k])) / two_T) for k in range(3))
        I_d = H * H / two_T
        return cls._build(I, perm, flip, I_S, H, I_d, d[0], d[1], -d[2], w_S, +1)

    @classmethod
    def from_invariants(cls, H, I_d, I_B, *, sign=+1) -> "TorqueFreeMotion":
        """Motion with angular momentum ``H`` (kg m²/s) and dynamic inertia ``I_d`` (kg m²).

        ``sign`` is the sign of ω on the circulation axis. The phase origin (t = 0) is the
        state with ω on the intermediate axis equal to zero (sn u = 0) and ``s_c = +1``.
        """
        I = _inertia(I_B)
        check(I.shape == (3,), "I_B.shape", I.shape, "(3,)")
        check(np.isfinite(H) and H > 0.0, "H", H, "a positive angular-momentum magnitude (kg m^2/s)")
        check(sign in (1, -1), "sign", sign, "+1 or -1")
        perm, flip, I_S = _sorting(I)
        lo, hi = I_S[0], I_S[2]
        slack = 1e-12 * hi
        check(np.isfinite(I_d) and lo - slack <= I_d <= hi + slack, "I_d", I_d,
              f"a dynamic inertia in [I_min, I_max] = [{lo}, {hi}] kg m^2")
        I_d = float(min(max(I_d, lo), hi))
        return cls._build(I, perm, flip, I_S, float(H), I_d, I_d - lo, I_d - I_S[1], hi - I_d, None, sign)

    @classmethod
    def _build(cls, I, perm, flip, I_S, H, I_d, d1, d2, d3, w_S, sign):
        I1, I2, I3 = (float(x) for x in I_S)
        d1, d3 = max(d1, 0.0), max(d3, 0.0)
        T = H * H / (2.0 * I_d)
        s_c = 1.0
        stationary = None
        if I3 == I1:  # sphere: every axis is principal
            branch, k2, k2c, lam, amp = "SAM", 0.0, 1.0, 0.0, (0.0, 0.0, H / I3)
            stationary = tuple(w_S) if w_S is not None else (0.0, 0.0, sign * H / I3)
        elif I2 == I1 or (I2 != I3 and d2 > 0.0):
            branch = "SAM"
            A1 = H * np.sqrt(d3 / (I_d * I1 * (I3 - I1)))
            B = H * np.sqrt(d3 / (I_d * I2 * (I3 - I2)))
            C3 = H * np.sqrt(d1 / (I_d * I3 * (I3 - I1)))
            lam = H * np.sqrt((I3 - I2) * d1 / (I_d * I1 * I2 * I3))
            if I2 == I1 or d1 == 0.0:
                k2, k2c = 0.0, 1.0
            else:
                k2 = (I2 - I1) * d3 / ((I3 - I2) * d1)
                k2c = (I3 - I1) * d2 / ((I3 - I2) * d1)
            amp = (A1, B, C3)
        elif I2 == I3 or d2 < 0.0:
            branch = "LAM"
            A1 = H * np.sqrt(d3 / (I_d * I1 * (I3 - I1)))
            B = H * np.sqrt(d1 / (I_d * I2 * (I2 - I1)))
            C3 = H * np.sqrt(d1 / (I_d * I3 * (I3 - I1)))
            lam = H * np.sqrt((I2 - I1) * d3 / (I_d * I1 * I2 * I3))
            if I2 == I3 or d3 == 0.0:
                k2, k2c = 0.0, 1.0
            else:
                k2 = (I3 - I2) * d1 / ((I2 - I1) * d3)
                k2c = (I3 - I1) * (-d2) / ((I2 - I1) * d3)
            amp = (A1, B, C3)
        else:  # exactly on the separatrix, I1 < I2 = I_d < I3: heteroclinic orbit, m = 1
            branch, k2, k2c = "SAM", 1.0, 0.0
            A1 = H * np.sqrt(d3 / (I_d * I1 * (I3 - I1)))
            C3 = H * np.sqrt(d1 / (I_d * I3 * (I3 - I1)))
            amp = (A1, H / I2, C3)
            lam = H * np.sqrt((I3 - I2) * (I2 - I1) / (I1 * I3)) / I2
        k2 = float(min(max(k2, 0.0), 1.0))
        k2c = float(min(max(k2c, 0.0), 1.0))
        lam = float(lam)
        K = float(ellipkm1(k2c)) if k2c > 0.0 else np.inf

        # Sign on the circulation axis and phase of the reference state.
        u0 = 0.0
        if w_S is not None and stationary is None:
            w1, w2, w3 = (float(x) for x in w_S)
            A1, B, C3 = amp
            if branch == "SAM":
                sign = 1 if w3 >= 0.0 else -1
                wc, wd = w1, w3
            else:
                sign = 1 if w1 >= 0.0 else -1
                wc, wd = w3, w1
            if lam == 0.0:
                stationary = tuple(w_S)
            elif k2c == 0.0:
                if wc == 0.0 and wd == 0.0:  # the intermediate-axis equilibrium itself
                    stationary = tuple(w_S)
                else:
                    s_c = 1.0 if wc >= 0.0 else -1.0
                    u0 = float(np.arctanh(np.clip(w2 / (s_c * sign * B), -1.0 + 1e-16, 1.0 - 1e-16)))
            else:
                amp_c = A1 if branch == "SAM" else C3
                sn_ = w2 / (sign * B) if B > 0.0 else 0.0
                cn_ = wc / amp_c if amp_c > 0.0 else 1.0
                u0 = _argument(sn_, cn_, k2, k2c, K)
        elif w_S is None and lam == 0.0 and stationary is None:
            A1, B, C3 = amp
            stationary = (A1, 0.0, sign * C3) if branch == "SAM" else (sign * A1, 0.0, C3)

        if stationary is not None:
            P_omega = np.inf
            P_prec = 2.0 * np.pi * I_d / H
        else:
            P_omega = 4.0 * K / lam if np.isfinite(K) else np.inf
            P_prec = 2.0 * np.pi / _mean_phi_dot(branch, H, I1, I2, I3, k2, k2c)
        reg = _regime_from_differences(d1, d2, d3, I3)
        return cls(
            I_B=tuple(float(x) for x in I), H=H, T=T, I_d=I_d, regime=reg, k2=k2, omega_p=lam,
            period_omega=float(P_omega), period_precession=float(P_prec), sign=int(sign), k2c=k2c,
            _perm=tuple(int(p) for p in perm), _flip=tuple(float(f) for f in flip),
            _I_S=(I1, I2, I3), _branch=branch, _amp=tuple(float(a) for a in amp), _s_c=s_c,
            _u0=float(u0), _K=K, _stationary=None if stationary is None else tuple(float(x) for x in stationary),
        )

    # ---------------------------------------------------------------- evaluation
    def _to_B(self, w_S):
        w_S = np.asarray(w_S, dtype=float)
        out = np.empty_like(w_S)
        out[..., list(self._perm)] = w_S * np.asarray(self._flip)
        return out

    def _to_S(self, w_B):
        w_B = np.asarray(w_B, dtype=float)
        return w_B[..., list(self._perm)] * np.asarray(self._flip)

    def _omega_S_of_u(self, u):
        if self._stationary is not None:
            u = np.asarray(u, dtype=float)
            return np.broadcast_to(np.asarray(self._stationary), u.shape + (3,)).copy()
        sn, cn, dn = _jacobi(u, self.k2c, self._K)
        return _omega_S_formula(self._branch, self._amp, self.sign, self._s_c, sn, cn, dn)

    def omega_B(self, t) -> np.ndarray:
        """Analytic body rates at times ``t`` (s, any shape ``(...)``) → ``(..., 3)`` rad/s.

        ``omega_B(0)`` is the reference state (the one given to :meth:`from_state`).
        """
        t = np.asarray(t, dtype=float)
        return self._to_B(self._omega_S_of_u(self.omega_p * t + self._u0))

    def phase_of(self, omega_B) -> np.ndarray:
        """Time ``t0`` in [0, period_omega) with ``self.omega_B(t0) == omega_B``.

        Parameters
        ----------
        omega_B : array_like, shape (..., 3)
            Body rates on this motion's polhode (same H and T), rad/s.

        Returns
        -------
        ndarray, shape (...)
            s. On the separatrix (infinite period) the time is signed, relative to t = 0.
            0 for a stationary motion.
        """
        w_S = self._to_S(_omega(omega_B))
        if self._stationary is not None:
            return np.zeros(w_S.shape[:-1])
        A1, B, C3 = self._amp
        s, s_c = self.sign, self._s_c
        if not np.isfinite(self._K):
            u = np.arctanh(np.clip(w_S[..., 1] / (s_c * s * B), -1.0 + 1e-16, 1.0 - 1e-16))
            return (u - self._u0) / self.omega_p
        amp_c = A1 if self._branch == "SAM" else C3
        wc = w_S[..., 0] if self._branch == "SAM" else w_S[..., 2]
        sn_ = w_S[..., 1] / (s * B) if B > 0.0 else np.zeros_like(wc)
        cn_ = wc / amp_c if amp_c > 0.0 else np.ones_like(wc)
        u = _argument(sn_, cn_, self.k2, self.k2c, self._K)
        return np.mod(u - self._u0, 4.0 * self._K) / self.omega_p

    def cycle_average(self, f, n_nodes: int = 64):
        """Time average of ``f(omega_B(t))`` over one body-frame period.

        Parameters
        ----------
        f : callable
            ``f(omega_B)`` with ``omega_B`` of shape (N, 3) (rad/s) returning shape (N,) or
            (N, ...).
        n_nodes : int
            Gauss–Legendre nodes per quarter period (4·n_nodes evaluations of ``f``).

        Returns
        -------
        float or ndarray
            The average, shape ``f(...).shape[1:]``.

        Notes
        -----
        Since ``u = λ t + u0`` is linear in t, ``<f> = (1/4K) ∫_0^{4K} f(ω(u)) du``. The
        integral is split into the four quarter periods ``[jK, (j+1)K]`` (the Jacobi
        functions on each follow from those on [0, K] by symmetry) and each is done by
        Gauss–Legendre in the elliptic argument u. ω(u) is analytic in the strip
        ``|Im u| < K'(m) = K(1−m) >= π/2``, so the quadrature converges geometrically; as
        m → 1 the quarter length K grows only like ½ ln(16/(1−m)) while the strip width stays
        ≥ π/2, so the rule keeps its accuracy close to the separatrix (the slow passage near
        the intermediate axis is an exponential approach in u, which a polynomial rule in
        u resolves; a rule in time or in the amplitude would not). Exactly on the separatrix
        the cycle lasts forever and the average is the mean of f at the two saddle points
        ω = ±(H/I2) ê_int (the limit m → 1 of the above). For a stationary motion it is
        f(ω).
        """
        check(int(n_nodes) == n_nodes and n_nodes >= 2, "n_nodes", n_nodes, "an integer >= 2")
        if self._stationary is not None:
            return np.asarray(f(self._to_B(np.asarray(self._stationary)[None, :])))[0]
        if not np.isfinite(self._K):
            I2 = self._I_S[1]
            saddles = np.array([[0.0, self.H / I2, 0.0], [0.0, -self.H / I2, 0.0]])
            return np.mean(np.asarray(f(self._to_B(saddles))), axis=0)
        v, wts = _gauss_legendre(int(n_nodes), 0.0, self._K)
        sn, cn, dn = _ellipj_quarter(v, self.k2c)
        quarters = [(sn, cn), (sn, -cn), (-sn, -cn), (-sn, cn)]  # u = v, 2K−v, 2K+v, 4K−v
        sn4 = np.concatenate([q[0] for q in quarters])
        cn4 = np.concatenate([q[1] for q in quarters])
        dn4 = np.tile(dn, 4)
        w4 = np.tile(wts, 4)
        w_S = _omega_S_formula(self._branch, self._amp, self.sign, self._s_c, sn4, cn4, dn4)
        vals = np.asarray(f(self._to_B(w_S)), dtype=float)
        return np.tensordot(w4, vals, axes=(0, 0)) / (4.0 * self._K)

    def attitude(self, t, q0_BN) -> np.ndarray:
        """Analytic attitude ``q_BN(t)`` (``(..., 4)``, w >= 0) given ``q_BN(0) = q0_BN``.

        Notes
        -----
        With the inertial frame H (z along H_N) and 3-1-3 Euler angles (φ, θ, ψ) of the
        circulation frame E (z_E = axis 3 for SAM, axis 1 for LAM; E is a proper relabelling
        of S), ``dcm_EH = R3(ψ) R1(θ) R3(φ)`` with
        ``(sinθ sinψ, sinθ cosψ, cosθ) = J_E ω_E / H`` and, from Landau & Lifshitz §37,
        ``φ̇ = H/J_z + H (2T J_z − H²) / (J_z (H² − J_z² ω_z²))``, which integrates in closed
        form to an incomplete elliptic integral of the third kind (Carlson R_F, R_J):
        ``φ(t) = H t/J_z ± H (I3−I1)/(I1 I3 λ) [G(u) − G(u0)]``, ``G(u) = ∫_0^u du/(1 − n sn²)``.
        Then ``dcm_BN(t) = dcm_BE dcm_EH(t) dcm_EH(0)ᵀ dcm_EB dcm_BN(0)``.
        """
        from spinevo.rotations import dcm_to_quat, quat_multiply, quat_to_dcm

        t = np.asarray(t, dtype=float)
        q0 = np.asarray(q0_BN, dtype=float)
        check(q0.shape == (4,), "q0_BN.shape", q0.shape, "(4,)")
        if self._stationary is not None:
            w_B = self._to_B(np.asarray(self._stationary))
            wn = float(np.linalg.norm(w_B))
            ang = wn * t
            axis = w_B / wn
            dq = np.concatenate([np.cos(0.5 * ang)[..., None], np.sin(0.5 * ang)[..., None] * axis], axis=-1)
            q = quat_multiply(q0, dq)  # q̇ = ½ q ⊗ (0, ω) with constant ω
            return np.where(q[..., :1] < 0.0, -q, q)
        M_SB = np.zeros((3, 3))
        for i, (p, f) in enumerate(zip(self._perm, self._flip)):
            M_SB[i, p] = f
        P_ES = np.eye(3) if self._branch == "SAM" else np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
        M_EB = P_ES @ M_SB
        dcm_EH_t = self._dcm_EH(self.omega_p * t + self._u0, t)
        dcm_EH_0 = self._dcm_EH(np.asarray(self._u0), np.asarray(0.0))
        dcm_HN = dcm_EH_0.T @ M_EB @ quat_to_dcm(q0)
        dcm_BN = M_EB.T @ dcm_EH_t @ dcm_HN
        return dcm_to_quat(dcm_BN)

    def _dcm_EH(self, u, t):
        I1, I2, I3 = self._I_S
        sn, cn, dn = _jacobi(u, self.k2c, self._K)
        w_S = _omega_S_formula(self._branch, self._amp, self.sign, self._s_c, sn, cn, dn)
        H = self.H
        s, s_c = self.sign, self._s_c
        if self._branch == "SAM":
            hz = I3 * w_S[..., 2] / H
            hxy = np.hypot(I1 * w_S[..., 0], I2 * w_S[..., 1]) / H
            # ψ from amplitude ratios that stay defined at zero nutation.
            psi = np.arctan2(s_c * np.sqrt(I1 * (I3 - I2)) * cn, s_c * s * np.sqrt(I2 * (I3 - I1)) * sn)
            n = -I3 * (I2 - I1) / (I1 * (I3 - I2)) if I3 > I2 else 0.0
            coef = H * (I3 - I1) / (I1 * I3 * self.omega_p)
            phi = H * t / I3 + coef * (self._G(u, sn, cn, dn, n) - self._G0(n))
        else:
            hz = I1 * w_S[..., 0] / H
            hxy = np.hypot(I2 * w_S[..., 1], I3 * w_S[..., 2]) / H
            psi = np.arctan2(s_c * s * np.sqrt(I2 * (I3 - I1)) * sn, s_c * np.sqrt(I3 * (I2 - I1)) * cn)
            n = -I1 * (I3 - I2) / (I3 * (I2 - I1))
            coef = H * (I3 - I1) / (I1 * I3 * self.omega_p)
            phi = H * t / I1 - coef * (self._G(u, sn, cn, dn, n) - self._G0(n))
        theta = np.arctan2(hxy, hz)  # not arccos(hz): that loses θ near principal-axis spin
        return _R3(psi) @ _R1(theta) @ _R3(phi)

    def _G(self, u, sn, cn, dn, n):
        """G(u) = ∫_0^u du'/(1 − n sn²u'), unwrapped over half periods."""
        u = np.asarray(u, dtype=float)
        if not np.isfinite(self._K):
            return _incomplete_Pi(sn, cn, dn, n)
        K = self._K
        j = np.round(u / (2.0 * K))
        # On w = u − 2jK in [−K, K], cn(u) = (−1)^j cn(w) and sn(u) = (−1)^j sn(w).
        par = np.where(np.mod(j, 2) == 0, 1.0, -1.0)
        sw, cw = par * sn, par * cn
        Pi_c = float(_incomplete_Pi(np.float64(1.0), np.float64(0.0), np.sqrt(self.k2c), n))
        return 2.0 * j * Pi_c + _incomplete_Pi(sw, np.abs(cw), dn, n)

    def _G0(self, n):
        sn, cn, dn = _jacobi(self._u0, self.k2c, self._K)
        return self._G(np.asarray(self._u0), sn, cn, dn, n)


# --------------------------------------------------------------------------------------
def periods(omega_B, I_B):
    """Vectorised P_ψ (``period_omega``) and P_φ (``period_precession``) of many spin states.

    Parameters
    ----------
    omega_B : array_like, shape (..., 3)
        Body rates, rad/s (non-zero).
    I_B : array_like, shape (3,)
        Principal moments, kg m², any order.

    Returns
    -------
    P_psi, P_phi : ndarray, shape (...)
        s. Same values as ``TorqueFreeMotion.from_state(w, I_B).P_psi / .P_phi`` row by row
        (``inf`` for P_ψ on the separatrix and for stationary states, where P_φ = 2π I_d/H),
        without building one object per sample.

    Notes
    -----
    P_ψ = 4K(m)/λ with K from the complementary parameter (``scipy.special.ellipkm1``); P_φ
    from the closed form of <φ̇> given in the module notes.
    """
    I = _inertia(I_B)
    check(I.shape == (3,), "I_B.shape", I.shape, "(3,)")
    w = _omega(omega_B)
    perm, flip, I_S = _sorting(I)
    w_S = w[..., list(perm)] * flip
    I1, I2, I3 = (float(x) for x in I_S)
    Iw2 = I_S * w_S**2
    two_T = np.sum(Iw2, axis=-1)
    check(bool(np.all(two_T > 0.0)), "omega_B", "zero angular velocity", "non-zero spins")
    H2 = np.sum((I_S * w_S) ** 2, axis=-1)
    H = np.sqrt(H2)
    I_d = H2 / two_T
    d1 = np.maximum(np.sum(Iw2 * (I_S - I1), axis=-1) / two_T, 0.0)
    d2 = np.sum(Iw2 * (I_S - I2), axis=-1) / two_T
    d3 = np.maximum(-np.sum(Iw2 * (I_S - I3), axis=-1) / two_T, 0.0)
    P_psi = np.full(I_d.shape, np.inf)
    P_phi = 2.0 * np.pi * I_d / H  # stationary value, overwritten below where the motion is not
    if I3 == I1:
        return P_psi, P_phi
    sam = (I2 == I1) | ((I2 != I3) & (d2 > 0.0))
    lam_ = (~sam) & ((I2 == I3) | (d2 < 0.0))
    sep = ~(sam | lam_)
    with np.errstate(divide="ignore", invalid="ignore"):
        lam_sam = H * np.sqrt((I3 - I2) * d1 / (I_d * I1 * I2 * I3))
        lam_lam = H * np.sqrt((I2 - I1) * d3 / (I_d * I1 * I2 * I3))
        lam = np.where(sam, lam_sam, lam_lam)
        if I2 == I1:
            k2c_sam = np.ones_like(I_d)
        else:
            k2c_sam = np.where(d1 > 0.0, (I3 - I1) * d2 / ((I3 - I2) * d1), 1.0)
        if I2 == I3:
            k2c_lam = np.ones_like(I_d)
        else:
            k2c_lam = np.where(d3 > 0.0, (I3 - I1) * (-d2) / ((I2 - I1) * d3), 1.0)
        k2c = np.clip(np.where(sam, k2c_sam, k2c_lam), 0.0, 1.0)
        moving = (sam | lam_) & (lam > 0.0)
        K = ellipkm1(np.where(moving, k2c, 0.5))
        P_psi = np.where(moving & (k2c > 0.0), 4.0 * K / lam, P_psi)
        n_sam = -I3 * (I2 - I1) / (I1 * (I3 - I2)) if I3 > I2 else 0.0
        n_lam = -I1 * (I3 - I2) / (I3 * (I2 - I1)) if I2 > I1 else 0.0
        n = np.where(sam, n_sam, n_lam)
        kc = np.where(moving & (k2c > 0.0), k2c, 0.5)
        ratio = 1.0 + (n / 3.0) * elliprj(0.0, kc, 1.0, 1.0 - n) / elliprf(0.0, kc, 1.0)
        rate = np.where(sam, H / I3 + H * (I3 - I1) / (I1 * I3) * ratio, H / I1 - H * (I3 - I1) / (I1 * I3) * ratio)
        rate = np.where(k2c > 0.0, rate, H / I2)
    P_phi = np.where(moving, 2.0 * np.pi / rate, P_phi)
    P_phi = np.where(sep, 2.0 * np.pi * I2 / H, P_phi)
    return P_psi, P_phi


def _sorting(I):
    perm = tuple(int(p) for p in np.argsort(I, kind="stable"))
    parity = np.linalg.det(np.eye(3)[list(perm)])
    flip = np.array([1.0, 1.0 if parity > 0 else -1.0, 1.0])
    return perm, flip, np.asarray(I, dtype=float)[list(perm)]


def _regime_from_differences(d1, d2, d3, I3, tol=1e-9):
    """Same classification as :func:`spinevo.rigid.euler.regime` from I_d − I_k (k = min, int, max)."""
    scale = tol * I3
    if abs(d1) <= scale or abs(d3) <= scale:
        return "principal"
    if abs(d2) <= scale:
        return "separatrix"
    return "SAM" if d2 > 0.0 else "LAM"


def _omega_S_formula(branch, amp, sign, s_c, sn, cn, dn):
    A1, B, C3 = amp
    if branch == "SAM":
        return np.stack([s_c * A1 * cn, s_c * sign * B * sn, sign * C3 * dn], axis=-1)
    return np.stack([sign * A1 * dn, s_c * sign * B * sn, s_c * C3 * cn], axis=-1)


def _argument(sn, cn, k2, k2c, K):
    """Elliptic argument u in [0, 4K) with sn u = sn, cn u = cn (not normalised)."""
    sn = np.asarray(sn, dtype=float)
    cn = np.asarray(cn, dtype=float)
    amp = np.arctan2(sn, cn)  # am(u) in (−π, π]
    r = np.hypot(sn, cn)
    r = np.where(r > 0.0, r, 1.0)
    s, c = sn / r, cn / r
    # F(β) on the reduced amplitude β = am or ±π − am in [−π/2, π/2]: sin β = s, cos β = |c|
    # (s is used as given, never rebuilt from c, which would lose it near |c| = 1).
    c_abs = np.abs(c)
    dn2 = c_abs**2 + k2c * s**2
    F = s * elliprf(c_abs**2, dn2, 1.0)
    u = np.where(c >= 0.0, F, np.where(amp > 0.0, 2.0 * K - F, -2.0 * K - F))
    return np.mod(u, 4.0 * K)


def _mean_phi_dot(branch, H, I1, I2, I3, k2, k2c):
    """<φ̇> over a body period (closed form with Π(n|m)/K(m) through Carlson R_F, R_J)."""
    if k2c == 0.0:
        return H / I2
    if branch == "SAM":
        n = -I3 * (I2 - I1) / (I1 * (I3 - I2)) if I3 > I2 else 0.0
    else:
        n = -I1 * (I3 - I2) / (I3 * (I2 - I1))
    rf = elliprf(0.0, k2c, 1.0)
    ratio = 1.0 + (n / 3.0) * elliprj(0.0, k2c, 1.0, 1.0 - n) / rf
    if branch == "SAM":
        return H / I3 + H * (I3 - I1) / (I1 * I3) * ratio
    return H / I1 - H * (I3 - I1) / (I1 * I3) * ratio


def _R1(a):
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, s], -1), np.stack([z, -s, c], -1)], -2)


def _R3(a):
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, s, z], -1), np.stack([-s, c, z], -1), np.stack([z, z, o], -1)], -2)

"""The finite-rotation hinge layout (FlexibleSettings(hinge="finite")): kinematics, invariants,
conservation, the soft-hinge case of issue 11, agreement with the modal layout where both hold,
and the validity guards of both layouts."""

import exudyn as exu
import numpy as np
import pytest
from numpy.testing import assert_allclose

from spinevo.appendage.finite import cardan_angles, cardan_matrix, finite_layout
from spinevo.appendage.model import reduce_satellite
from spinevo.errors import ParameterError
from spinevo.flexible import FlexibleSettings, run_flexible
from spinevo.flexible.finite import FINITE_SPIN_RATIO_LIMIT, build_finite_system
from spinevo.flexible.run import (
    CARDAN_ANGLE_LIMIT,
    FINITE_MIN_YIELD,
    MODAL_ANGLE_LIMIT,
    MODAL_SPIN_RATIO_LIMIT,
    energy_floor_status,
    validity_status,
)
from spinevo.hysteresis.boucwen import BoucWen
from spinevo.structure import SEED_MATERIAL, SEED_SECTION, Frame, Material, Section
from spinevo.structure.satellite import Appendage, Bus, JointLaw, SatelliteStructure

HUB_J = np.diag(500.0 / 12.0 * np.array([1.2**2 + 0.8**2, 1.0 + 0.8**2, 1.0 + 1.2**2]))


def hub_and_plate(k=0.5, c=0.0, axes=("y",), bw=None):
    """Issue 11: 500-kg box hub (1 x 1.2 x 0.8 m) + 50-kg rigid 2 m x 1 m plate hinged at its +x face."""
    nodes = np.column_stack([0.5 + np.linspace(0.0, 2.0, 3), np.zeros(3), np.zeros(3)])
    el = np.column_stack([np.arange(2), np.arange(1, 3)])
    plate = Frame(nodes, el, Material(E=70e9, G=28e9, rho=50.0 / 0.04), Section(width=1.0, thickness=0.02))
    app = Appendage(plate, 0, JointLaw(k=k, c=c, bouc_wen=bw), axes, rigid=True)
    return SatelliteStructure(Bus(500.0, HUB_J, half_extents=(0.5, 0.6, 0.4)), (app,))


def hub_and_strip(k=2.0, c=0.0, axes=("y", "z"), n_modes=3):
    """Small hub + flexible aluminium strip (seed section, 1.05 m, first clamped mode 1.45 Hz)."""
    nodes = np.column_stack([0.2 + np.linspace(0.0, 1.05, 4), np.zeros(4), np.zeros(4)])
    el = np.column_stack([np.arange(3), np.arange(1, 4)])
    strip = Frame(nodes, el, SEED_MATERIAL, SEED_SECTION, node_masses=[0, 0, 0, 0.05])
    app = Appendage(strip, 0, JointLaw(k=k, c=c), axes, n_modes=n_modes)
    return SatelliteStructure(Bus(2.0, np.diag([0.05, 0.06, 0.07]), half_extents=(0.2, 0.2, 0.2)), (app,))


def B_rates(structure, w_S):
    _, dcm_BS = structure.principal_inertia()
    return dcm_BS @ np.asarray(w_S, dtype=float)


def test_cardan_angles_invert_the_sequence():
    rng = np.random.default_rng(3)
    for th in rng.uniform(-1.5, 1.5, size=(20, 2)):
        assert_allclose(cardan_angles(cardan_matrix(th), 2), th, atol=1e-14)
        assert_allclose(cardan_angles(cardan_matrix(th[:1]), 1), th[:1], atol=1e-14)


def test_joint_frame_and_bases():
    """P axes: first column the first hinge axis; the flexible basis keeps only the clamped modes."""
    fs = finite_layout(reduce_satellite(hub_and_strip(axes=("z", "y"))))
    fa = fs.appendages[0]
    assert_allclose(fa.C[:, 0], [0, 0, 1], atol=0)
    assert_allclose(fa.C[:, 1], [0, 1, 0], atol=0)
    assert fa.n_el == 3 and fa.n_hinge == 2
    assert_allclose(fa.M_el, np.eye(3), atol=1e-10)          # mass-normalised clamped modes
    # Phi^T K Phi against eigh's eigenvalues: the eigen-solver's residual (~5e-9 measured)
    assert_allclose(np.diag(fa.K_el), fa.omega2, rtol=1e-7)
    assert fs.first_elastic_frequency == pytest.approx(np.sqrt(fa.omega2[0]))


def test_finite_layout_refuses_what_it_cannot_represent():
    s = hub_and_plate(axes=((1.0, 0.0, 0.0), (1.0, 1.0, 0.0)))
    with pytest.raises(ParameterError, match="orthogonal"):
        finite_layout(reduce_satellite(s))
    with pytest.raises(ParameterError, match="1 axis"):
        finite_layout(reduce_satellite(hub_and_plate(axes=("x", "y", "z"))))
    with pytest.raises(ParameterError, match="constraints"):
        FlexibleSettings(hinge="finite", solver="RK44")
    with pytest.raises(ParameterError, match="jacobian_epsilon"):
        FlexibleSettings(hinge="finite", jacobian_epsilon=0.1)
    with pytest.raises(ParameterError, match="hinge"):
        FlexibleSettings(hinge="exact")


@pytest.mark.parametrize("make", [lambda: hub_and_plate(axes=("y", "z")), lambda: hub_and_strip()])
def test_state_invariants_match_exudyn_kinetic_energy(make):
    """T from the nodes' states (our point clouds) equals Exudyn's own KineticEnergy outputs of the
    bus and appendage bodies, at hinge angles of tens of degrees with hinge and modal rates."""
    s = make()
    red = reduce_satellite(s)
    fs = finite_layout(red)
    n_el = fs.appendages[0].n_el
    q0 = [np.concatenate([[0.6, -0.4], 0.01 * np.ones(n_el)])]
    qd0 = [np.concatenate([[0.05, 0.08], 0.02 * np.ones(n_el)])]
    sysm = build_finite_system(red, [0.05, -0.1, 0.3], np.eye(3), q0=q0, qd0=qd0, finite=fs)
    T, H, qs, qds, u, ud = sysm.invariants()
    OV = exu.OutputVariableType
    T_exu = sum(sysm.mbs.GetObjectOutputBody(o, OV.KineticEnergy, localPosition=[0, 0, 0])
                for o in (sysm.o_bus,) + sysm.o_app)
    assert T == pytest.approx(T_exu, rel=1e-12)  # same quantity, two codes: round-off only
    assert_allclose(u, [0.6, -0.4], atol=1e-12)   # the initial Cardan angles are read back exactly
    assert_allclose(ud, [0.05, 0.08], atol=1e-12)
    assert_allclose(qs[0][2:], q0[0][2:], atol=0)


@pytest.mark.parametrize("axes", [("y",), ("y", "z")])
def test_conservation_at_large_hinge_angles(axes):
    """c = 0: |H_N| and E conserved while the plate swings through tens of degrees.

    Trapezoidal (Newmark, index 2) error ~ (omega dt)^2: at dt = 1 ms over 20 s both drifts are
    ~1e-9 (measured 1e-9 .. 3e-9), so 1e-8 is the bound of the issue with a 3x margin."""
    s = hub_and_plate(k=0.5, axes=axes)
    q0 = [np.array([0.5, -0.3][:len(axes)])]
    qd0 = [np.array([0.05, 0.02][:len(axes)])]
    run = run_flexible(reduce_satellite(s), B_rates(s, [0.05, 0.1, 0.3]), t_end=20.0,
                       settings=FlexibleSettings(hinge="finite", dt=1e-3), initial={"q": q0, "qd": qd0})
    assert run.ok, run.message
    assert np.ptp(run.hinge_angles[:, 0]) > 0.2  # really swinging
    assert run.momentum_drift() <= 1e-8
    assert run.ledger_drift() <= 1e-8


def test_flexible_appendage_on_finite_hinge_converges_second_order():
    """FFRF strip (3 clamped modes) on a Cardan hinge swinging from (0.3, -0.2) rad on a light 2-kg hub:
    c = 0, so the energy ledger and H_N drift are integration error only, and the trapezoidal scheme
    is second order: halving dt divides both by ~4 (measured 3.5-4.4 from dt 4 ms down to 1 ms; the
    drifts themselves are large, ~1e-4, because the strip whips at ~1 rad/s with elastic modes to 14 Hz)."""
    s = hub_and_strip(k=0.5, axes=("y", "z"))
    red = reduce_satellite(s)
    init = {"q": [np.r_[0.3, -0.2, 1e-3, 0, 0]], "qd": [np.r_[0.02, 0.01, 0, 0.01, 0]]}
    drift = []
    for dt in (2e-3, 1e-3):
        run = run_flexible(red, B_rates(s, [0.05, 0.1, 0.3]), t_end=5.0, initial=init,
                           settings=FlexibleSettings(hinge="finite", dt=dt, ledger_tolerance=1.0, momentum_tolerance=1.0))
        assert run.status in ("ok", "validity"), run.message  # spin / elastic mode 0.28: flagged, as it should
        drift.append((run.ledger_drift(), run.momentum_drift()))
    (l1, h1), (l2, h2) = drift
    assert l1 / l2 >= 3.0 and h1 / h2 >= 3.0  # order 2 (ratio 4) with margin for the pre-asymptotic part


def test_bouc_wen_hinge_ledger_and_callbacks_agree():
    """Bouc–Wen on the finite hinge: E(0) - E(t) = E_diss + E_visc, symbolic = Python force."""
    bw = BoucWen(0.5, 0.8, 0.2, a=0.5, u_y=0.2)
    s = hub_and_plate(k=0.3, c=0.0, axes=("y", "z"), bw=bw)
    red = reduce_satellite(s)
    init = {"q": [np.array([0.5, 0.3])], "qd": [np.zeros(2)]}
    runs = [run_flexible(red, B_rates(s, [0.02, 0.05, 0.3]), t_end=100.0, initial=init,
                         settings=FlexibleSettings(hinge="finite", dt=0.02, joint_callback=cb)) for cb in
            ("symbolic", "python")]
    for run in runs:
        assert run.ok, run.message
        assert run.E_diss[-1] > 1e-2 * run.energy[0]  # the hysteresis is really at work
        # ledger bound of the run (5 % of E_diss, settings.dissipation_tolerance); measured ~1e-4
        assert run.ledger_over_dissipation() < 1e-2
    # the two force implementations are the same closed form: differences are round-off
    # amplified by the Newton tolerance (1e-10) over 5000 steps
    assert_allclose(runs[0].energy, runs[1].energy, rtol=1e-7)
    assert_allclose(runs[0].E_diss, runs[1].E_diss, rtol=1e-6, atol=1e-12)


def test_soft_hinge_issue_case():
    """Issue 11: 500-kg hub, 50-kg plate, k = 0.5 N m/rad (hinge frequency ~0.09 rad/s), spin 0.3 rad/s.

    The finite layout is stable (the flap is centrifugally stiffened, w^2 ~ k/J + w_z^2, so it
    stays bounded although the tumble drives it near resonance: measured max 0.27 rad), its
    energy never drops below |H|^2/2 I_max and it conserves H_N; the modal layout is flagged."""
    s = hub_and_plate(k=0.5, c=0.05)
    red = reduce_satellite(s)
    w = B_rates(s, [0.05, 0.1, 0.3])
    assert np.linalg.norm(w) > 3 * red.first_appendage_frequency  # faster than the hinge
    fin = run_flexible(red, w, t_end=300.0, settings=FlexibleSettings(hinge="finite", dt=0.05))
    assert fin.ok, fin.message
    assert np.max(np.abs(fin.hinge_angles)) < 0.5
    I_max = np.linalg.eigvalsh(red.inertia)[-1]
    floor = np.einsum("ij,ij->i", fin.H_N, fin.H_N) / (2 * I_max)
    # the run itself checks T >= |H|^2/2 I_max with the instantaneous I_max (status "energy" otherwise);
    # against the undeformed I_max the margin is also positive (measured min T / floor = 1.018)
    assert np.all(fin.kinetic >= floor)
    modal = run_flexible(red, w, t_end=300.0, settings=FlexibleSettings(hinge="modal", dt=0.05))
    assert modal.status != "ok"
    assert "hinge='finite'" in modal.message


def test_finite_and_modal_agree_at_small_angle_and_slow_spin():
    """Flexible strip, stiff hinge, spin 0.01 of the hinge frequency, angles < 1e-3 rad, five hinge
    periods: the two layouts differ by the linearisation, a frequency shift O((spin / w_h)^2) = 1e-4
    (phase error 2 pi 5 x 1e-4 ~ 3e-3 after five periods) and O(theta^2) ~ 1e-7."""
    s = hub_and_strip(k=20.0, axes=("y", "z"))
    red = reduce_satellite(s)
    w_h = red.first_appendage_frequency
    w = B_rates(s, 0.01 * w_h * np.array([0.3, 0.8, 0.5]) / np.linalg.norm([0.3, 0.8, 0.5]))
    init = {"q": [np.r_[2e-4, -1e-4, np.zeros(3)]], "qd": [np.zeros(5)]}
    runs = {h: run_flexible(red, w, t_end=5 * 2 * np.pi / w_h, settings=FlexibleSettings(hinge=h, dt=0.005),
                            initial=init, save_every=0.05) for h in ("modal", "finite")}
    for r in runs.values():
        assert r.ok, r.message
    a, b = runs["modal"].hinge_angles, runs["finite"].hinge_angles
    assert np.max(np.abs(a - b)) <= 2e-2 * np.max(np.abs(a))
    assert_allclose(runs["modal"].omega_B, runs["finite"].omega_B, atol=1e-3 * np.linalg.norm(w))
    assert_allclose(runs["modal"].energy, runs["finite"].energy, rtol=1e-6)


# ---------------------------------------------------------------------------- guards


def _omegas(w, n=5):
    return np.tile(np.asarray(w, dtype=float), (n, 1))


def test_modal_guard_hinge_angle():
    u = np.full((5, 1), 1.01 * MODAL_ANGLE_LIMIT)
    st = validity_status("modal", _omegas([0, 0, 0.01]), u, hinge_frequency=1.0)
    assert st is not None and st[0] == "validity" and "hinge='finite'" in st[1] and "angle" in st[1]
    assert validity_status("modal", _omegas([0, 0, 0.01]), 0.99 * u, hinge_frequency=1.0) is None


def test_modal_guard_spin_ratio():
    st = validity_status("modal", _omegas([0, 0, 1.01 * MODAL_SPIN_RATIO_LIMIT]), np.zeros((5, 1)), 1.0)
    assert st is not None and st[0] == "validity" and "hinge frequency" in st[1] and "hinge='finite'" in st[1]
    assert validity_status("modal", _omegas([0, 0, 0.99 * MODAL_SPIN_RATIO_LIMIT]), np.zeros((5, 1)), 1.0) is None


def test_finite_guards():
    w = _omegas([0, 0, 1.01 * FINITE_SPIN_RATIO_LIMIT])
    st = validity_status("finite", w, np.zeros((5, 1)), 0.01, first_elastic=1.0, n_hinge=[1])
    assert st is not None and st[0] == "validity" and "first elastic mode" in st[1]
    assert validity_status("finite", 0.98 * w, np.zeros((5, 1)), 0.01, first_elastic=1.0, n_hinge=[1]) is None
    # a soft hinge, however fast the spin, is no limit of the finite layout (rigid panel: no elastic mode)
    assert validity_status("finite", 100 * w, np.full((5, 1), 2.0), 0.01, first_elastic=np.inf, n_hinge=[1]) is None
    u = np.zeros((5, 2))
    u[2, 1] = CARDAN_ANGLE_LIMIT * 1.01
    st = validity_status("finite", w * 0, u, 0.01, first_elastic=np.inf, n_hinge=[2])
    assert st is not None and "gimbal" in st[1]
    st = validity_status("finite", w * 0, np.zeros((5, 1)), 0.01, first_elastic=np.inf, n_hinge=[1],
                         min_yield=0.5 * FINITE_MIN_YIELD)
    assert st is not None and st[0] == "validity" and "yield" in st[1] and "hinge='modal'" in st[1]
    assert validity_status("finite", w * 0, np.zeros((5, 1)), 0.01, first_elastic=np.inf, n_hinge=[1],
                           min_yield=FINITE_MIN_YIELD) is None


def test_energy_floor_guard():
    H = np.array([[0.0, 0.0, 10.0]] * 3)
    I_max = np.array([100.0, 100.0, 100.0])
    T_ok = np.array([0.5, 0.5001, 0.6])
    assert energy_floor_status(T_ok, H, I_max) is None
    st = energy_floor_status(np.array([0.5, 0.49, 0.6]), H, I_max)
    assert st is not None and st[0] == "energy" and "I_max" in st[1]


@pytest.mark.parametrize("axes", [("y",), ("y", "z")])
def test_hinge_state_equals_the_connector_outputs(axes):
    """The compiled per-step hinge read (:func:`spinevo.flexible.finite.hinge_state`, from the ODE2
    vectors) against the hinge connector's own Rotation / AngularVelocityLocal outputs (Exudyn's
    marker kinematics), at a tumbling attitude far from identity and hinge angles of tens of degrees,
    before and after a solve has moved every coordinate. Round-off of two rotation-matrix products
    (|q| ~ 1 rad): 1e-13 rad, 1e-13 rad/s."""
    from scipy.spatial.transform import Rotation

    from spinevo.flexible.finite import hinge_state

    s = hub_and_strip(k=0.5, axes=axes)
    red = reduce_satellite(s)
    nh = len(axes)
    q0 = [np.r_[[0.6, -0.4][:nh], 2e-3, -1e-3, 5e-4]]
    qd0 = [np.r_[[0.05, -0.03][:nh], 0.01, 0.0, -0.02]]
    R_NS = Rotation.from_rotvec([1.1, -0.7, 2.0]).as_matrix()
    sysobj = build_finite_system(red, np.array([0.2, -0.1, 0.3]), R_NS, q0=q0, qd0=qd0)
    mbs, sd, OV = sysobj.mbs, sysobj.mbs.systemData, exu.OutputVariableType
    read = hinge_state(sysobj)

    def compare():
        u, ud = np.zeros(nh), np.zeros(nh)
        read(sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t(), u, ud)
        rot = np.asarray(mbs.GetObjectOutput(sysobj.o_conn[0], OV.Rotation))
        w = np.asarray(mbs.GetObjectOutput(sysobj.o_conn[0], OV.AngularVelocityLocal))
        rates = [w[0], w[1] * np.cos(rot[0]) + w[2] * np.sin(rot[0])][:nh]
        assert_allclose(u, rot[:nh], rtol=0, atol=1e-13)
        assert_allclose(ud, rates, rtol=0, atol=1e-13)
        return u

    assert_allclose(compare(), q0[0][:nh], atol=1e-12)
    ss = exu.SimulationSettings()
    ss.timeIntegration.endTime = 0.5
    ss.timeIntegration.numberOfSteps = 250
    ss.timeIntegration.generalizedAlpha.useNewmark = True
    ss.timeIntegration.generalizedAlpha.useIndex2Constraints = True
    ss.timeIntegration.verboseMode = 0
    ss.solution.file.write = False
    mbs.SolveDynamic(ss)
    assert np.all(np.abs(compare() - q0[0][:nh]) > 1e-3)  # the hinge really moved


def test_generalized_alpha_damps_only_the_unresolved_hinge_mode():
    """spectral_radius < 1 on the finite layout (generalized-alpha, index-3 constraints): a stiff hinge vibration the
    step does not resolve (omega dt = 5) is damped away and exactly its energy leaves the ledger, while the slow spin
    keeps its energy; the trapezoidal rule (rho_inf = 1) keeps the vibration. Rigid plate, hinge omega = 100 rad/s
    (k = J omega^2 about the hinge), spin 0.01 rad/s, 1e-4 rad initial hinge angle, dt = 0.05 s, 100 steps."""
    J = 50.0 * 2.0**2 / 3.0  # the plate's moment about its hinge line [kg m^2]
    k, th0 = J * 100.0**2, 1e-4
    s = hub_and_plate(k=k)
    red = reduce_satellite(s)
    V0 = 0.5 * k * th0**2  # the vibration's energy (its centrifugal part, J w^2 th0^2 / 2, is 1e-8 of it)
    out = {}
    for rho in (1.0, 0.8):
        r = run_flexible(red, B_rates(s, [0.0, 0.0, 0.01]), t_end=5.0, initial={"q": [np.array([th0])],
                         "qd": [np.array([0.0])]}, save_every=0.05,
                         settings=FlexibleSettings(hinge="finite", dt=0.05, spectral_radius=rho, newton_tolerance=1e-8))
        assert r.t[-1] == pytest.approx(5.0), r.message
        out[rho] = (np.max(np.abs(r.hinge_angles[-20:, 0])) / th0, r.ledger[-1] / V0)
    amp1, lost1 = out[1.0]
    amp08, lost08 = out[0.8]
    assert amp1 > 0.9 and abs(lost1) < 1e-3  # undamped (measured 0.9999, ledger -9e-5 V0: its energy error)
    # rho_inf 0.8 at omega dt = 5: amplitude x ~0.95 per step, measured 0.007 of it after 100 steps
    assert amp08 < 0.02
    assert lost08 == pytest.approx(1.0, abs=2e-3)  # what left is the vibration's energy (measured 0.99999)


def test_newton_settings_change_the_cost_not_the_solution():
    """jacobian_epsilon and modified_newton_iterations reach Exudyn (more Jacobians with a rebuild after 2 iterations)
    and leave the converged motion as it was: the plate swinging 0.5 rad on its soft hinge, 400 steps."""
    s = hub_and_plate(k=0.5)
    red = reduce_satellite(s)
    runs = [run_flexible(red, B_rates(s, [0.05, 0.1, 0.3]), t_end=20.0, initial={"q": [np.array([0.5])]},
                         settings=FlexibleSettings(hinge="finite", dt=0.05, newton_tolerance=1e-10, **kw))
            for kw in ({}, dict(jacobian_epsilon=1e-10, modified_newton_iterations=2))]
    assert all(r.ok for r in runs), [r.message for r in runs]
    assert runs[1].jacobians > 2 * runs[0].jacobians
    # both converge each step to the relative Newton tolerance 1e-10 from different iterates: the two motions differ
    # by Newton residue carried over 400 steps (measured 9e-10 rad, 2.4e-9 of E), far below the scheme's own
    # energy error (7e-6 E(0)); 10x margins
    assert_allclose(runs[1].hinge_angles, runs[0].hinge_angles, rtol=0, atol=1e-8)
    assert_allclose(runs[1].energy, runs[0].energy, rtol=3e-8)

"""The finite-rotation hinge layout against the independent reference (hinged_reference.py: a scipy
DOP853 Lagrangian of a rigid hub + rigid hinged panels sharing no code with spinevo).

Issue 11's case: 500-kg box hub, one 50-kg 2 m x 1 m rigid plate on a spring–damper hinge, free
rotation from a tumbling start with the plate at tens of degrees; spin faster and slower than the
hinge frequency. Compared: the energy history, the times to 50 % and 90 % of the relaxation, the
hinge angles; |H_N| conserved.
"""

import hinged_reference as href
import numpy as np
import pytest

from spinevo.appendage.finite import finite_layout
from spinevo.appendage.model import reduce_satellite
from spinevo.flexible import FlexibleSettings, run_flexible
from spinevo.structure import Frame, Material, Section
from spinevo.structure.satellite import Appendage, Bus, JointLaw, SatelliteStructure

HUB_SIZE = (1.0, 1.2, 0.8)
W_TUMBLE = np.array([0.05, 0.1, 0.3])  # hub frame [rad/s]; |w| = 0.32 rad/s


def spinevo_case(k, c, axes):
    """The reference's issue_case as a spinevo structure (plate = one beam of a 1 m x 0.02 m section)."""
    nodes = np.column_stack([0.5 + np.linspace(0.0, 2.0, 3), np.zeros(3), np.zeros(3)])
    el = np.column_stack([np.arange(2), np.arange(1, 3)])
    plate = Frame(nodes, el, Material(E=70e9, G=28e9, rho=50.0 / 0.04), Section(width=1.0, thickness=0.02))
    app = Appendage(plate, 0, JointLaw(k=k, c=c), axes, rigid=True)
    bus = Bus(500.0, np.diag(href.box_inertia(500.0, *HUB_SIZE)), half_extents=np.array(HUB_SIZE) / 2)
    return SatelliteStructure(bus, (app,))


def both(k, c, axes, scale, theta0, t_end, dt, n_save, **settings):
    s = spinevo_case(k, c, axes)
    red = reduce_satellite(s)
    fa = finite_layout(red).appendages[0]
    # the two models describe the same bodies (the point cloud's quadrature is exact for a box)
    assert fa.mass == pytest.approx(50.0, rel=1e-13)
    ref_sys = href.issue_case(k=k, c=c, axes=axes)
    np.testing.assert_allclose(fa.C @ fa.inertia_about_com() @ fa.C.T, ref_sys.panels[0].inertia,
                               atol=1e-12)
    w = scale * W_TUMBLE
    _, dcm_BS = s.principal_inertia()
    th0 = np.asarray(theta0, dtype=float)
    run = run_flexible(red, dcm_BS @ w, t_end=t_end, settings=FlexibleSettings(hinge="finite", dt=dt, **settings),
                       initial={"q": [th0], "qd": [np.zeros(th0.size)]}, save_every=t_end / n_save)
    ref = href.simulate(ref_sys, run.t, w, th0, np.zeros(th0.size))
    assert run.ok, run.message
    assert ref.ok, ref.message
    return red, run, ref


def relaxation_times(t, E, E0, E_end, fractions=(0.5, 0.9)):
    """Times at which (E0 - E) reaches the given fractions of (E0 - E_end) (linear interpolation)."""
    f = (E0 - E) / (E0 - E_end)
    out = []
    for x in fractions:
        i = int(np.argmax(f >= x))
        out.append(t[i - 1] + (x - f[i - 1]) * (t[i] - t[i - 1]) / (f[i] - f[i - 1]))
    return np.array(out)


def compare(run, ref, tol):
    """Energy history and relaxation times of the Exudyn run against the reference, within ``tol``."""
    E0, E_end = ref.E[0], ref.E[-1]
    assert run.energy[0] == pytest.approx(E0, rel=1e-12)  # same initial state
    loss = E0 - E_end
    assert loss > 1e-2 * E0  # a real relaxation
    # the energy history, relative to the energy relaxed
    assert np.max(np.abs(run.energy - ref.E)) <= tol * loss
    t_run = relaxation_times(run.t, run.energy, E0, E_end)
    t_ref = relaxation_times(ref.t, ref.E, E0, E_end)
    np.testing.assert_allclose(t_run, t_ref, rtol=tol)
    return t_run, t_ref


@pytest.mark.parametrize("scale", [1.0, 0.2], ids=["spin-faster-than-hinge", "spin-slower-than-hinge"])
def test_relaxation_matches_reference_short(scale):
    """300 s of the relaxation, plate at 0.5 rad (29 deg) at start, c = 1 N m s/rad, GA dt = 0.05 s.

    Tolerance 1 % (the issue's bar); measured ~1e-4 of the relaxed energy (trapezoidal phase error
    (w dt)^2 / 12 ~ 2e-5 per radian of hinge swing)."""
    red, run, ref = both(k=0.5, c=1.0, axes=("y",), scale=scale, theta0=[0.5], t_end=300.0, dt=0.05, n_save=600)
    w_h = red.first_appendage_frequency
    assert (np.linalg.norm(scale * W_TUMBLE) > w_h) == (scale == 1.0)  # the two regimes really differ
    compare(run, ref, tol=1e-2)
    assert np.max(np.abs(run.hinge_angles[:, 0] - ref.theta[:, 0])) <= 1e-2 * np.max(np.abs(ref.theta))
    # GA/trapezoidal H_N drift ~ (w dt)^2 per radian turned: ~1e-5 here, within the run's 1e-4 bound
    assert run.momentum_drift() <= 1e-4


def test_cardan_hinge_matches_reference_with_momentum_conserved():
    """Two-axis (Cardan) hinge, both angles tens of degrees, spin faster than the hinge, 20 s at
    dt = 1 ms: energy history within 1e-4 of E(0) and |H_N| conserved to 1e-8 (trapezoidal error
    ~ (w dt)^2: measured ~2e-9)."""
    _, run, ref = both(k=0.5, c=1.0, axes=("y", "z"), scale=1.0, theta0=[0.5, -0.4], t_end=20.0, dt=1e-3, n_save=200)
    assert np.max(np.abs(run.energy - ref.E)) <= 1e-4 * ref.E[0]
    assert np.max(np.abs(run.hinge_angles - ref.theta)) <= 1e-4
    assert run.momentum_drift() <= 1e-8
    assert np.max(np.abs(run.E_visc - ref.E_visc)) <= 1e-4 * ref.E_visc[-1]


@pytest.mark.slow
@pytest.mark.parametrize("axes,theta0", [(("y",), [0.5]), (("y", "z"), [0.5, -0.4])], ids=["revolute", "cardan"])
@pytest.mark.parametrize("scale", [1.0, 0.2], ids=["spin-faster-than-hinge", "spin-slower-than-hinge"])
def test_long_relaxation_matches_reference(axes, theta0, scale):
    """3000-s relaxations: energy history and times to 50 % / 90 % of the relaxation within 1 %.

    ledger_tolerance 1e-4 E(0): over 3000 s at dt = 0.05 s the trapezoidal energy error reaches
    1.5e-5 E(0) (Cardan, fast spin), 3e-4 of the energy dissipated; the run's bound relative to
    the dissipation (5 %, the one that polices E_visc) stays in force."""
    _, run, ref = both(k=0.5, c=1.0, axes=axes, scale=scale, theta0=theta0, t_end=3000.0, dt=0.05, n_save=3000,
                       ledger_tolerance=1e-4)
    compare(run, ref, tol=1e-2)
    assert run.momentum_drift() <= 1e-4


@pytest.mark.slow
@pytest.mark.parametrize("name", ["fast_spin", "slow_spin"])
def test_agreed_comparison_cases(name):
    """The reference's own comparison regimes (hinged_reference.comparison_cases: Cardan hinge,
    k = 0.5, c = 0.05; tumble at ~2x and ~0.4x the hinge frequencies, angles of tens of degrees),
    relaxed to E_end = |H|^2 / 2 I_max of the rigid system: the times to 50 % and 90 % of the
    relaxation within 1 % (the issue's bar), the energy history within 1 % of the energy relaxed."""
    case = href.comparison_cases()[name]
    s = spinevo_case(0.5, 0.05, ("y", "z"))
    red = reduce_satellite(s)
    _, dcm_BS = s.principal_inertia()
    n_save = int(case.t_end / 2.0)
    run = run_flexible(red, dcm_BS @ case.omega0_B, t_end=case.t_end,
                       settings=FlexibleSettings(hinge="finite", dt=0.05, ledger_tolerance=1e-4),
                       initial={"q": [case.theta0], "qd": [np.zeros(2)]}, save_every=case.t_end / n_save)
    assert run.ok, run.message
    ref = href.simulate(case.system, run.t, case.omega0_B, case.theta0, np.zeros(2))
    E_end = href.rigid_minimum_energy(case.system, ref.H_N[0])
    t_ref_dense = np.array([href.relaxation_time(ref, f, E_end) for f in (0.5, 0.9)])
    t_ref = relaxation_times(ref.t, ref.E, ref.E[0], E_end)
    # interpolating the 2-s saves instead of the dense output: error << 1 % of t50 ~ 400-1300 s
    np.testing.assert_allclose(t_ref, t_ref_dense, rtol=1e-3)
    t_run = relaxation_times(run.t, run.energy, ref.E[0], E_end)
    np.testing.assert_allclose(t_run, t_ref, rtol=1e-2)
    assert np.max(np.abs(run.energy - ref.E)) <= 1e-2 * (ref.E[0] - E_end)
    assert run.momentum_drift() <= 1e-4

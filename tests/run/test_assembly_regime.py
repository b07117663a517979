"""The quasi-static regime check of a scenario's Bouc–Wen table (issue 12 item 4).

The quasi-static table's error grows like (body rate / first appendage mode)^2, so the rate that
matters is the largest body rate over the initial torque-free orbit, max_t |omega_B(t)|, not the
relaxed spin |H|/I_max (smaller for a tumble). The tests compute it independently by integrating
the torque-free Euler equations numerically (scipy DOP853) and read |omega| along the orbit.
"""

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from spinevo.run.assembly import QUASI_STATIC_LIMIT, orbit_max_rate, quasi_static_ratio
from spinevo.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
SHIPPED_BOUC_WEN = sorted(p.name for p in (ROOT / "scenarios").glob("*.toml")
                          if load_scenario(p).dissipation.law == "bouc_wen")


def _numerical_max_rate(omega0, I, t_span):
    """max |omega| along a DOP853 solution of I omega' = (I omega) x omega, read at 40 000 points."""
    I = np.asarray(I, float)

    def rhs(_, w):
        return np.cross(I * w, w) / I

    sol = solve_ivp(rhs, (0.0, t_span), np.asarray(omega0, float), method="DOP853", rtol=1e-12,
                    atol=1e-15 * np.linalg.norm(omega0), dense_output=True)
    assert sol.success
    w = sol.sol(np.linspace(0.0, t_span, 40001)).T
    return float(np.max(np.linalg.norm(w, axis=1))), w


@pytest.mark.parametrize("omega0", [[0.3, 1.0, 0.2], [1.0, 0.15, 0.1], [0.05, 0.4, 1.0], [0.9, 0.05, 0.6]])
def test_orbit_max_rate_equals_the_numerical_maximum(omega0):
    """SAM and LAM states of I = (1, 2, 3) at arbitrary phases: the closed form equals the maximum of
    a numerical integration over 30 time units (several body-rate periods), and it is the same
    from any state of the orbit. Tolerance: sampling 40 000 points misses a smooth maximum by
    ~(pi |omega_dot| dt / |omega|)^2 ~ 1e-7."""
    I = [1.0, 2.0, 3.0]
    ref, w = _numerical_max_rate(omega0, I, 30.0)
    assert_allclose(orbit_max_rate(omega0, I), ref, rtol=1e-6)
    slowest = w[np.argmin(np.linalg.norm(w, axis=1))]  # the orbit's state farthest from its maximum
    assert np.linalg.norm(slowest) < (1 - 1e-3) * ref  # precondition: |omega| varies along the orbit (>> rtol)
    assert_allclose(orbit_max_rate(slowest, I), ref, rtol=1e-6)


@pytest.mark.parametrize("name", SHIPPED_BOUC_WEN)
def test_shipped_scenarios_warn_exactly_where_the_tumble_is_too_fast(name, recwarn):
    """Every shipped Bouc–Wen scenario: the ratio (max |omega| over the initial orbit, numerically)
    / first appendage mode decides the warning. goes8_detumble is the case the old rate (H0/I_max,
    0.041) missed."""
    import warnings

    from spinevo.appendage.quasistatic import first_appendage_frequency
    from spinevo.rigid.torquefree import TorqueFreeMotion
    from spinevo.run.assembly import warn_outside_quasi_static_regime
    scn = load_scenario(ROOT / "scenarios" / name)
    st = scn.structure()
    I = st.principal_inertia()[0]
    w0, _ = scn.initial_state()
    period = TorqueFreeMotion.from_state(w0, I).period_omega  # only sets the span: 1.2 periods
    span = 1.2 * period if np.isfinite(period) else 1.2 * 2 * np.pi / np.linalg.norm(w0)
    rate, _ = _numerical_max_rate(w0, I, span)
    ratio = rate / first_appendage_frequency(st)
    assert_allclose(quasi_static_ratio(scn, st), ratio, rtol=1e-6)
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        warn_outside_quasi_static_regime(scn, st)
    assert [("largest body rate" in str(w.message)) for w in got] == ([True] if ratio > QUASI_STATIC_LIMIT else [])
    if name == "goes8_detumble.toml":
        H0 = np.linalg.norm(I * w0)
        assert H0 / I[2] / first_appendage_frequency(st) < QUASI_STATIC_LIMIT < ratio  # old rate: no warning
        # the README quotes this measurement
        assert f"{ratio:.3f} of the first appendage mode" in (ROOT / "README.md").read_text()


def test_check_command_prints_the_regime_warning(capsys):
    """`spinevo check` gives the warning `spinevo run` gives, for goes8_detumble only."""
    from spinevo.cli import main
    assert main(["check", str(ROOT / "scenarios" / "goes8_detumble.toml"),
                 str(ROOT / "scenarios" / "seed_asymmetric_600s.toml")]) == 0
    err = capsys.readouterr().err
    assert err.count("spinevo: warning:") == 1
    assert "goes8_detumble.toml: largest body rate of the initial tumble / first appendage mode = 0.173" in err

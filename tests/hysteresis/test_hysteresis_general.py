"""Bouc–Wen with general n: every sample of a monotone run is the integrated state, even when the
run crosses z = 0 and its split point rounds (a sample left at its initial value corrupted the
next cycle)."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from spinevo.hysteresis import BoucWen
from spinevo.hysteresis.general import _run_general


@given(y0=st.floats(-0.99, -0.01), v_end=st.floats(0.3, 6.0), n=st.sampled_from([1.5, 2.0, 3.0]),
       m=st.integers(2, 12))
def test_last_sample_of_a_run_through_zero_is_its_end_state(y0, v_end, n, m):
    """y at the last requested v equals y0 + A v_end + (integrated deviation) — the same dense-output
    polynomial evaluated at its own end point, so they agree to round-off (|y| <= 1; bound 1e-10).
    Before the fix ~2 % of such runs (y0 < 0, so the run is split at y = 0) returned y0 there."""
    v = np.linspace(0.0, v_end, m)
    run = _run_general(y0, v, 1.0, 0.75, 0.25, n)
    assert_allclose(run.y[-1], y0 + v_end + run.dev, rtol=0, atol=1e-10)
    assert np.all(np.diff(run.y) >= -1e-12)  # dy/dv = g(y) > 0 below the bound: y never decreases


def test_steady_loop_closes_for_n_1_5():
    """The issue's case (n = 1.5, X = 1, 401 points): the loop returns to its lower tip state -Z
    (it came back as +Z when the last sample of the unloading run was skipped)."""
    bw = BoucWen(k=1.0, a=0.5, A=1.0, beta=0.75, gamma=0.25, n=1.5)
    u, z = bw.steady_loop(1.0, 401)
    Z = bw.steady_amplitude(1.0)
    assert_allclose(z[0], -Z, rtol=1e-12)
    assert_allclose(z[-1], -Z, rtol=1e-8)  # the steady solve's tolerance (brentq xtol ~1e-12 on Z)
    assert_allclose(z[200], Z, rtol=1e-8)


def test_first_cycle_energy_of_a_sine_for_n_2_matches_a_fine_reference():
    """u = 3 sin(2 pi t / 10), n = 2, beta = 0.75, gamma = 0.25 (the issue's case, 26 % off before):
    the absorbed energy over the first cycle from 400 samples equals the one from 4000 samples
    within 1e-6 relative (the path is exact at the samples; only the loop-area quadrature differs,
    ~1/N^2 ~ 1e-6 at most)."""
    bw = BoucWen(k=1.0, a=0.5, A=1.0, beta=0.75, gamma=0.25, n=2.0)

    def energy(N):
        t = np.linspace(0.0, 10.0, N + 1)
        u = 3.0 * np.sin(2 * np.pi * t / 10.0)
        z = bw.response(u)
        return bw.absorbed_energy(u, z)[-1]

    assert_allclose(energy(400), energy(4000), rtol=1e-6)


def test_a_vanishing_increment_returns_at_once():
    """A path step of 1e-120 (found by a property test) made the solver's tolerances underflow to
    zero and BoucWen.response never returned. It now returns the first-order state, exact to
    round-off at that size, within seconds (run in a child process so a regression fails instead
    of hanging the suite)."""
    import subprocess
    import sys

    code = ("from spinevo.hysteresis import BoucWen\n"
            "bw = BoucWen(22.5, 29.0, -2.346, a=0.255, A=0.216, n=2.0, u_y=1.0)\n"
            "z = bw.response([0.0, 1e-120], 8.9e-127)\n"
            "assert abs(z[-1] - (8.9e-127 + 0.216e-120)) <= 1e-3 * 0.216e-120, z\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr

"""Ctrl-C is never lost, and slicing the compiled integrator for it changes nothing.

In-process checks of the mechanism; the end-to-end behaviour (signals to a real ``spinevo run``
process group) is in ``test_cli_robust.py``.
"""

from __future__ import annotations

import gc
import os
import signal
import sys

import numpy as np
import pytest

import spinevo.evolve.full as full
from spinevo.dissipation.laws import ViscousNutationLaw
from spinevo.evolve import SolverSettings, evolve
from spinevo.run.interrupt import cleanup_phase, interrupt_guard, interrupted, raise_if_interrupted

I_B = np.array([100.0, 150.0, 200.0])
OMEGA0 = np.array([0.08, 0.02, 0.05])


class _SignalsInFinaliser:
    """An object whose finaliser receives the SIGINT, as numpy/xarray objects do when collected."""

    def __del__(self):
        os.kill(os.getpid(), signal.SIGINT)


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")  # the swallowed one, on purpose
def test_interrupt_swallowed_in_a_finaliser_is_raised_at_the_next_safe_point():
    """A KeyboardInterrupt raised inside __del__ is discarded by Python; the guard still has it."""
    with interrupt_guard():
        obj = _SignalsInFinaliser()
        del obj  # Python prints "Exception ignored in ... KeyboardInterrupt" and goes on
        gc.collect()
        assert interrupted()  # precondition: the signal did arrive, and was swallowed
        with pytest.raises(KeyboardInterrupt):
            raise_if_interrupted()
    raise_if_interrupted()  # outside the guard the record is gone: nothing raised


def test_a_second_interrupt_during_cleanup_is_recorded_not_raised():
    """While the partial result is written, Ctrl-C must not abort the write."""
    with interrupt_guard():
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(10_000_000):  # the handler raises at the next bytecode
                pass
        with cleanup_phase():
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(1000):
                pass
            raise_if_interrupted()  # no raise inside the cleanup phase
        assert interrupted()


def _run(slice_steps, monkeypatch, poll=None, **kw):
    monkeypatch.setattr(full, "SLICE_STEPS", slice_steps)
    law = ViscousNutationLaw(kappa=1e-3) if "law" not in kw else kw.pop("law")
    settings = SolverSettings(method="full", rtol=1e-10)
    return evolve(OMEGA0, [1.0, 0.0, 0.0, 0.0], I_B, law, 4000.0, settings,
                  t_save=np.linspace(0.0, 4000.0, 41), poll=poll)


def test_sliced_integration_is_bit_identical_to_one_call(monkeypatch):
    """The compiled loop resumed every 7 steps gives exactly the same states as one call.

    Exact equality holds because every piece of integrator state (y, t, h, counters, the
    rejected-step flag) is carried between calls and K[0] is a pure function of (t, y).
    """
    times = []
    one = _run(10**9, monkeypatch)
    sliced = _run(7, monkeypatch, poll=times.append)
    assert one.status == sliced.status == "ok"
    np.testing.assert_array_equal(sliced.omega_BN_B, one.omega_BN_B)
    np.testing.assert_array_equal(sliced.q_BN, one.q_BN)
    np.testing.assert_array_equal(sliced.E_diss, one.E_diss)
    assert sliced.stats["n_steps"] == one.stats["n_steps"]
    assert len(times) == (one.stats["n_steps"] - 1) // 7  # polled after every full slice
    assert np.all(np.diff(times) > 0) and 0 < times[0] < times[-1] < 4000.0


def test_poll_raising_abandons_the_integration(monkeypatch):
    def poll(t):
        if t > 1000.0:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        _run(50, monkeypatch, poll=poll)


def test_slicing_is_bit_identical_without_dissipation_too(monkeypatch):
    """The torque-free case (kappa = 0, the sink's 0/0 limit taken every step) resumes exactly as well."""
    law = ViscousNutationLaw(kappa=0.0)
    np.testing.assert_array_equal(_run(10**9, monkeypatch, law=law).q_BN, _run(11, monkeypatch, law=law).q_BN)


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_nested_guards_keep_an_interrupt_recorded_by_the_outer_one():
    """The CLI guards the whole command and the runner its run: an interrupt swallowed while the
    outer guard alone was active (e.g. inside a JIT compiler's ctypes callback) is still raised
    at the inner guard's safe points."""
    with interrupt_guard():
        obj = _SignalsInFinaliser()
        del obj
        gc.collect()
        with interrupt_guard():
            with pytest.raises(KeyboardInterrupt):
                raise_if_interrupted()


def test_an_interrupt_inside_an_import_is_delivered_once_the_import_is_over(tmp_path):
    """A Ctrl-C while a module is being imported is not raised inside the import (a C extension
    importing its own parts turns it into an ImportError: numba's ``_dispatcher`` did, and the
    run ended with exit 1), yet it still stops the run promptly once the import is complete.

    In a fresh interpreter (as the CLI is), so no other test's signal handling is in the way."""
    import subprocess

    (tmp_path / "_spinevo_signalled_module.py").write_text(
        "import os, signal, time\n"
        "os.kill(os.getpid(), signal.SIGINT)\n"
        "t = time.perf_counter()\n"
        "while time.perf_counter() - t < 0.3:  # bytecodes: a raising handler would raise here\n"
        "    pass\n"
        "DONE = time.perf_counter()\n")
    script = (
        "import importlib, sys, time\n"
        f"sys.path.insert(0, {str(tmp_path)!r})\n"
        "from spinevo.run.interrupt import interrupt_guard, interrupted\n"
        "with interrupt_guard():\n"
        "    try:\n"
        "        importlib.import_module('_spinevo_signalled_module')\n"
        "        time.sleep(5.0)  # the deferred interrupt must cut this short\n"
        "        print('NOT RAISED')\n"
        "    except KeyboardInterrupt:\n"
        "        raised = time.perf_counter()\n"
        "        mod = sys.modules['_spinevo_signalled_module']  # the import completed, whole\n"
        "        print('RAISED', raised - mod.DONE, interrupted())\n")
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr[-2000:]
    word, delay, flag = r.stdout.split()
    assert word == "RAISED" and flag == "True", r.stdout
    # the watcher polls every IMPORT_POLL_S; 0.5 s leaves room for a loaded machine's scheduling
    assert 0.0 <= float(delay) < 0.5, r.stdout


def test_an_interrupt_while_numba_compiles_is_delivered_once_the_compile_is_over(tmp_path):
    """A Ctrl-C inside numba's compiler used to be raised in llvmlite, leaving half-built objects
    whose finalisers then printed "Exception ignored ... Traceback" (a CI failure of the random
    Ctrl-C test). It is deferred until the compile is over and then stops the run.

    A watcher thread sends the SIGINT only once it sees the main thread inside numba's own code,
    so the interrupt lands inside the compile on every run, not by luck of timing."""
    import subprocess

    script = (
        "import os, signal, sys, threading, time\n"
        "from spinevo.run.interrupt import interrupt_guard, interrupted\n"
        "import numba\n"
        "def kernel(x):\n"
        "    s = 0.0\n"
        "    for i in range(x.shape[0]):\n"
        "        s += x[i] * x[i]\n"
        "    return s\n"
        "main = threading.main_thread().ident\n"
        "sent = []\n"
        "def shoot():\n"
        "    while True:\n"
        "        f = sys._current_frames().get(main)\n"
        "        while f is not None:\n"
        "            if os.sep + 'numba' + os.sep in f.f_code.co_filename:\n"
        "                sent.append(time.perf_counter())\n"
        "                signal.pthread_kill(main, signal.SIGINT)\n"
        "                return\n"
        "            f = f.f_back\n"
        "        time.sleep(0.001)\n"
        "import numpy as np\n"
        "jitted = numba.njit(cache=False)(kernel)\n"
        "with interrupt_guard():\n"
        "    threading.Thread(target=shoot, daemon=True).start()\n"
        "    try:\n"
        "        jitted(np.ones(3))\n"
        "        done = time.perf_counter()\n"
        "        time.sleep(5.0)  # the deferred interrupt must cut this short\n"
        "        print('NOT RAISED')\n"
        "    except KeyboardInterrupt:\n"
        "        raised = time.perf_counter()\n"
        "        ok = bool(sent) and len(jitted.signatures) == 1  # the compile completed, whole\n"
        "        print('RAISED', raised - done, interrupted() and ok)\n")
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "Traceback" not in r.stderr and "Exception ignored" not in r.stderr, r.stderr[-2000:]
    word, delay, flag = r.stdout.split()
    assert word == "RAISED" and flag == "True", r.stdout
    # the watcher polls every IMPORT_POLL_S; 0.5 s leaves room for a loaded machine's scheduling
    assert 0.0 <= float(delay) < 0.5, r.stdout

"""Ctrl-C that is never lost: a SIGINT handler that raises *and* remembers.

Python's default SIGINT handler raises :class:`KeyboardInterrupt` wherever the main thread
happens to be. When that is inside a finaliser or a weak-reference callback (numpy, xarray and
netCDF objects are collected all the time), the interpreter prints ``Exception ignored in: ...``
and the interrupt is gone: the run goes on to the end and exits 0. Inside a compiled kernel (the
full integrator's numba loop) it is not delivered at all until the kernel returns.

:func:`interrupt_guard` installs a handler that records the interrupt and then raises as usual,
so the common case is as immediate as before, and :func:`raise_if_interrupted` re-raises a
recorded interrupt at safe points the long loops pass through often (between integrator slices
of at most ~0.1–0.5 s, between chunks): an interrupt that was swallowed once surfaces there.
Python's "Exception ignored" report of such a swallowed interrupt is silenced (it is not lost).
A second Ctrl-C while the partial result is being written is recorded, not raised, so the
write completes; a third one exits at once (exit status 130) for a user who really means it.

An interrupt that lands while the main thread is importing a module is not raised there either:
a C extension importing its own parts (numba's ``_dispatcher`` importing ``_devicearray``)
turns the KeyboardInterrupt into an ``ImportError`` and prints a traceback, so a Ctrl-C during
a lazy import used to end the run with exit 1. It is recorded and delivered again (a SIGINT
to the main thread, not counted twice) as soon as the import is over. The same holds while
numba compiles a kernel or loads one from its cache: a KeyboardInterrupt inside llvmlite leaves
half-built objects whose finalisers then fail ("Exception ignored in ... PipelineTuningOptions"),
and an interrupted cache write would leave a broken index behind. A compile lasts seconds at
most, the kernel loads from cache in milliseconds, and a second Ctrl-C is still counted.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from contextlib import contextmanager

_state = {"count": 0, "cleanup": False, "depth": 0, "redelivery": False, "watching": False, "watcher": None,
          "guard": 0}

#: how often the re-delivery watcher looks whether the main thread's import is over [s]
IMPORT_POLL_S = 0.02
#: how long the watcher waits for the handler to take a re-delivered interrupt before it sends it again [s]
REDELIVERY_RETRY_S = 0.05
_BOOTSTRAP = "<frozen importlib._bootstrap"
#: path parts of the packages inside which an interrupt is deferred (the JIT compiler and its cache)
_JIT_PARTS = tuple(f"{os.sep}{name}{os.sep}" for name in ("numba", "llvmlite"))


def interrupted() -> bool:
    """True when a SIGINT arrived since the innermost :func:`interrupt_guard` was entered."""
    return _state["count"] > 0


def raise_if_interrupted() -> None:
    """Raise :class:`KeyboardInterrupt` if a SIGINT was recorded (outside the cleanup phase).

    Called at safe points of long loops; cheap (a dict lookup) when nothing happened. Raising
    again after the handler's own raise is harmless: a run that saw the first one is already in
    its cleanup phase, where this does nothing.
    """
    if _state["count"] and not _state["cleanup"]:
        raise KeyboardInterrupt


def _deferring(frame) -> bool:
    """True when ``frame`` or one of its callers is importlib's import machinery or numba's JIT
    compiler (including its cache loader): places where a raised KeyboardInterrupt does damage."""
    while frame is not None:
        name = frame.f_code.co_filename
        if name.startswith(_BOOTSTRAP) or any(part in name for part in _JIT_PARTS):
            return True
        frame = frame.f_back
    return False


def _redeliver_after_import(guard: int) -> None:
    """Watcher thread: once the main thread is out of its import, deliver the deferred interrupt."""
    main = threading.main_thread().ident
    while _state["guard"] == guard:
        time.sleep(IMPORT_POLL_S)
        frame = sys._current_frames().get(main)
        if frame is None or not _deferring(frame):
            break
    _state["watching"] = False  # before the delivery: the handler may need a new watcher at once
    if _state["guard"] == guard:  # still the same run: the handler decides what to do with it
        _state["redelivery"] = True
        signal.pthread_kill(main, signal.SIGINT)  # a real signal: it also wakes a sleeping main thread
    # A signal that lands after the main thread's last check for signals and before it enters a
    # blocking call (it released the GIL for ``time.sleep`` or a lock wait, and that is when this
    # thread got it) is run only when that call returns, seconds later (seen 1 in 4 times on a loaded
    # machine). Until the handler has taken it, send it again: the main thread is in the call now, and
    # signals not yet handled coalesce into one handler call, so it is not counted twice.
    while _state["guard"] == guard and _state["redelivery"]:
        time.sleep(REDELIVERY_RETRY_S)
        if _state["guard"] == guard and _state["redelivery"]:
            signal.pthread_kill(main, signal.SIGINT)


def _handler(signum, frame):
    if _state["redelivery"]:  # the watcher re-delivers one that was deferred: already counted
        _state["redelivery"] = False
    else:
        _state["count"] += 1
        if _state["count"] >= 3:  # the user insists: no more cleanup
            print("\nspinevo: interrupted three times; exiting without cleanup", file=sys.stderr, flush=True)
            os._exit(130)
    if _state["cleanup"]:
        return  # the partial result is being written: finish that first
    if _deferring(frame):  # raising here can become an ImportError or a broken JIT object: deliver it afterwards
        watcher = _state.get("watcher")
        if watcher is None or not watcher.is_alive() or not _state["watching"]:
            _state["watching"] = True
            watcher = threading.Thread(target=_redeliver_after_import, args=(_state["guard"],), daemon=True,
                                       name="spinevo-interrupt-redelivery")
            _state["watcher"] = watcher
            watcher.start()
        return
    raise KeyboardInterrupt


@contextmanager
def interrupt_guard():
    """Install the recording SIGINT handler for the duration of a run (main thread only).

    In another thread (where signal handlers cannot be installed) or when SIGINT is ignored by
    the parent, this is a no-op and :func:`raise_if_interrupted` never raises. Guards nest: an
    inner one keeps what the outer one recorded.
    """
    if threading.current_thread() is not threading.main_thread() \
            or signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        yield
        return
    if _state["depth"]:  # nested (the CLI guards the whole command, the runner its loop): keep the record
        _state["depth"] += 1
        try:
            yield
        finally:
            _state["depth"] -= 1
        return
    saved = dict(_state)
    _state.update(count=0, cleanup=False, depth=1, redelivery=False, watching=False, watcher=None,
                  guard=_state["guard"] + 1)
    previous = signal.signal(signal.SIGINT, _handler)
    previous_hook = sys.unraisablehook

    def hook(unraisable):
        # the swallowed interrupt is on record and will be raised at the next safe point: don't
        # print Python's "Exception ignored ... Traceback" for it
        if issubclass(unraisable.exc_type, KeyboardInterrupt):
            return
        if _state["count"]:  # a finaliser failing after the interrupt cut its object's construction short
            print(f"spinevo: after the interrupt, ignored {unraisable.exc_type.__name__} in a finaliser"
                  f" ({unraisable.exc_value})", file=sys.stderr, flush=True)
            return
        previous_hook(unraisable)

    sys.unraisablehook = hook
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        sys.unraisablehook = previous_hook
        _state.update(saved, guard=_state["guard"] + 1)  # a watcher of this guard stops


@contextmanager
def cleanup_phase():
    """While files are written (a chunk, the checkpoint, the partial or final result), Ctrl-C is
    recorded instead of raised: an interrupt inside a netCDF write would leave an open file whose
    finaliser fails later. The record is raised at the next safe point."""
    was = _state["cleanup"]
    _state["cleanup"] = True
    try:
        yield
    finally:
        _state["cleanup"] = was


__all__ = ["interrupt_guard", "raise_if_interrupted", "interrupted", "cleanup_phase"]

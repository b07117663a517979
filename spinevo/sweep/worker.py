"""Dask worker preload of a local sweep cluster: Ctrl-C is the client's business.

A terminal's Ctrl-C reaches every process of the job, including the worker processes of a local
cluster. A worker that dies of it prints asyncio tracebacks and loses the case it was running
(the case resumes from its checkpoint, but nothing gains from the noise). The client records the
interrupt, stops submitting and closes the cluster, which ends the workers; so the workers ignore
SIGINT. Loaded through ``LocalCluster(preload=["spinevo.sweep.worker"])``.
"""

from __future__ import annotations

import signal
import threading


def dask_setup(worker) -> None:  # noqa: ARG001 - Dask's preload hook signature
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)

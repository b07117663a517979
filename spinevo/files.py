"""Writing a file atomically: to a temporary sibling, then renamed over the target.

A crash during the write leaves either the previous file or none, never a truncated one
(``os.replace`` is atomic on POSIX within one file system).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path


def atomic_write(path, write: Callable[[Path], object], *, tmp_suffix: str = ".tmp") -> Path:
    """Call ``write(tmp)`` for the sibling ``<name><tmp_suffix>``, then rename it to ``path``.

    ``tmp_suffix`` lets a writer that insists on an extension keep it (``np.savez`` appends
    ``.npz`` unless the name ends with it). Returns ``path``.
    """
    path = Path(path)
    tmp = path.with_name(path.name + tmp_suffix)
    write(tmp)
    os.replace(tmp, path)
    return path


def atomic_write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_write`)."""
    return atomic_write(path, lambda tmp: tmp.write_text(text))

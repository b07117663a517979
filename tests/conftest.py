"""Shared pytest configuration: headless plotting, deterministic hypothesis profile."""

import os

import matplotlib

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")

from hypothesis import settings  # noqa: E402

# Physics properties are checked over many parameter sets; keep CI time bounded and reproducible.
settings.register_profile("spinevo", max_examples=60, deadline=None, derandomize=True)
settings.load_profile("spinevo")

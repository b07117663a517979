"""Time units for display: the largest unit in which a span reads as a number >= 2 (no plotting here)."""

from __future__ import annotations

_SECONDS = (("yr", 365.25 * 86400.0), ("d", 86400.0), ("h", 3600.0), ("min", 60.0), ("s", 1.0))


def time_unit(span_s: float) -> tuple[str, float]:
    """The largest unit (yr, d, h, min, s) in which ``span_s`` is at least 2; (name, seconds)."""
    for name, scale in _SECONDS:
        if span_s >= 2.0 * scale:
            return name, scale
    return "s", 1.0


def format_duration(seconds: float) -> str:
    """``seconds`` in :func:`time_unit` of itself, e.g. "2.198 yr", "16 min"."""
    unit, f = time_unit(seconds)
    return f"{seconds / f:.4g} {unit}"


__all__ = ["time_unit", "format_duration"]

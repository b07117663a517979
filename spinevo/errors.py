"""Exception types shown to users as one-paragraph messages (no traceback)."""


class SpinevoError(Exception):
    """Base class for errors a user can fix (bad input, unknown names, missing files)."""


class ParameterError(SpinevoError, ValueError):
    """A physical or numerical parameter is outside its admissible range.

    The message names the parameter, the value received and what was expected.
    """


def check(condition: bool, name: str, value, expected: str) -> None:
    """Raise :class:`ParameterError` naming ``name``, ``value`` and ``expected`` unless ``condition``."""
    if not condition:
        raise ParameterError(f"{name} = {value!r} is invalid: expected {expected}")

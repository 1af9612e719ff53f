"""Exceptions and warnings raised by spinbeam.

Every input error is a :class:`ConfigError` whose message names the offending key or
argument and says what is expected, in one line, so that the command line can print it as
it is.
"""

from __future__ import annotations

__all__ = [
    "ConfigError",
    "SimulationError",
    "SmallDeflectionWarning",
    "SpinbeamError",
]


class SpinbeamError(Exception):
    """Base class of the errors spinbeam raises on purpose."""


class ConfigError(SpinbeamError, ValueError):
    """An input (config key, argument, file) is missing, malformed or out of range.

    Parameters
    ----------
    key
        The dotted config key or argument name at fault, e.g. ``"beam.length"``.
    expected
        What would be accepted, e.g. ``"a positive number (m)"``.
    got
        The offending value; omitted from the message when ``None``.
    """

    def __init__(self, key: str, expected: str, got: object = None) -> None:
        self.key = key
        self.expected = expected
        self.got = got
        message = f"{key}: expected {expected}"
        if got is not None:
            message += f", got {got!r}"
        super().__init__(message)


class SimulationError(SpinbeamError, RuntimeError):
    """The time integration could not produce a trustworthy answer."""


class SmallDeflectionWarning(UserWarning):
    """The response left the range where small-deflection beam theory applies."""

"""Exceptions and warnings raised by spinbeam (the bottom layer: imports nothing of spinbeam).

Every input error is a :class:`ConfigError` whose message names the offending key or
argument and says what is expected, in one line, so that the command line can print it as
it is. Keys and values are printed with control characters escaped, so a key that contains a
newline or a terminal escape sequence still gives one readable line.

Warnings all derive from :class:`SpinbeamWarning`, so ``warnings.simplefilter("error",
spinbeam.SpinbeamWarning)`` turns every one of them into an exception.
"""

from __future__ import annotations

__all__ = [
    "AccuracyWarning",
    "ConfigError",
    "Note",
    "SimulationError",
    "SimulationWarning",
    "SmallDeflectionWarning",
    "SpinbeamError",
    "SpinbeamWarning",
    "printable",
]

_LIMIT = 200  # characters of an offending value shown in a message


def printable(text: object, limit: int = _LIMIT) -> str:
    """``text`` as one printable line: control characters escaped, long text shortened."""
    out = []
    for ch in str(text):
        if ch.isprintable() and ch not in "\x1b\x7f":
            out.append(ch)
        else:
            code = ord(ch)
            out.append(f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}")
    line = "".join(out)
    return line if len(line) <= limit else line[: limit - 1] + "…"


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

    Examples
    --------
    >>> str(ConfigError("beam.length", "a finite number > 0 (m)", -1.0))
    'beam.length: expected a finite number > 0 (m), got -1.0'
    >>> str(ConfigError("beam.len\\ngth", "a key of [beam]"))
    'beam.len\\\\x0agth: expected a key of [beam]'
    """

    def __init__(self, key: str, expected: str, got: object = None) -> None:
        self.key = printable(key)
        self.expected = expected
        self.got = got
        message = f"{self.key}: expected {printable(expected, 4 * _LIMIT)}"
        if got is not None:
            message += f", got {printable(repr(got))}"
        super().__init__(message)


class SimulationError(SpinbeamError, RuntimeError):
    """A run could not produce a trustworthy answer (raised by ``run(..., strict=True)``)."""


class SpinbeamWarning(UserWarning):
    """Base class of spinbeam's warnings."""


class SimulationWarning(SpinbeamWarning):
    """A run finished but its result is suspect or incomplete (diverged, failed, unresolved)."""


class SmallDeflectionWarning(SimulationWarning):
    """The response left the range where small-deflection beam theory applies."""


class AccuracyWarning(SpinbeamWarning):
    """Rounding or discretisation limits the accuracy of a result beyond the stated bound."""


class Note(str):
    """A message about a result (``result.warnings``), with the warning category that
    :func:`spinbeam.run` issues it as.

    Examples
    --------
    >>> note = Note("beyond small-deflection theory", SmallDeflectionWarning)
    >>> note, note.category.__name__
    ('beyond small-deflection theory', 'SmallDeflectionWarning')
    """

    category: type[SpinbeamWarning]

    def __new__(cls, text: str, category: type[SpinbeamWarning] = SimulationWarning) -> Note:
        note = super().__new__(cls, text)
        note.category = category
        return note

    def __reduce__(self) -> tuple[object, tuple[str, type[SpinbeamWarning]]]:
        return (Note, (str(self), self.category))

"""Input checks and the field metadata that make the dataclasses the one source of truth.

Every configurable field of an input dataclass is declared with :func:`param`, which stores a
:class:`Param` in the field's metadata: its kind, unit, limits, allowed choices and help text.
From that one declaration come

* the validation in the dataclass constructor (:func:`validate_fields`),
* the TOML/dict keys, defaults and error messages of :mod:`spinbeam.inputs.config`,
* the key reference in ``docs/config.md`` (``python docs/config_reference.py``).

Every failed check raises :class:`~spinbeam.core.errors.ConfigError` naming the dotted key.

Examples
--------
>>> from dataclasses import dataclass
>>> from spinbeam.core.checks import param, validate_fields
>>> @dataclass(frozen=True)
... class Spring:
...     stiffness: float = param(1.0, unit="N/m", help="k")
...     def __post_init__(self):
...         validate_fields(self, "spring")
>>> Spring(2).stiffness
2.0
>>> Spring(-1.0)
Traceback (most recent call last):
...
spinbeam.core.errors.ConfigError: spring.stiffness: expected a finite number > 0 (N/m), got -1.0
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from spinbeam.core.errors import ConfigError

__all__ = [
    "MAX_MAGNITUDE",
    "PARAM",
    "Param",
    "check_bool",
    "check_choice",
    "check_finite",
    "check_int",
    "check_mapping",
    "check_number",
    "check_numbers",
    "check_ratios",
    "documented",
    "param",
    "params",
    "validate_fields",
]

#: Metadata key under which :func:`param` stores its :class:`Param`.
PARAM = "spinbeam.param"

#: Largest magnitude accepted for a physical input. Products and powers of up to ten inputs
#: (E I, ρ A L⁴, μ θ̇², ...) must stay finite and normal in double precision, so inputs are kept
#: within 1e-30 to 1e30 (zero is allowed where the field allows it).
MAX_MAGNITUDE = 1e30


def _number_text(minimum: float, strict: bool, unit: str) -> str:
    relation = ">" if strict else ">="
    return f"a finite number {relation} {minimum:g}" + (f" ({unit})" if unit else "")


def check_number(
    key: str,
    value: Any,
    *,
    minimum: float = 0.0,
    strict: bool = True,
    unit: str = "",
    maximum: float | None = None,
) -> float:
    """``value`` as a float, or a ConfigError naming ``key``.

    ``strict`` selects ``value > minimum`` (else ``value >= minimum``); ``maximum`` is an
    upper bound (inclusive). NaN, infinities, booleans, strings and magnitudes outside
    ``1/MAX_MAGNITUDE`` to ``MAX_MAGNITUDE`` are refused (beyond them the derived quantities
    would overflow or underflow).
    """

    def what() -> str:  # the expectation, worded only for an error
        text = _number_text(minimum, strict, unit)
        if maximum is not None:
            text = text.replace("a finite number", "a number", 1).replace(
                f" {minimum:g}", f" {minimum:g} and <= {maximum:g}", 1
            )
        return text

    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(key, what(), value)
    try:
        number = float(value)
    except OverflowError:  # an int too large for a float
        raise ConfigError(key, what() + f" of magnitude at most {MAX_MAGNITUDE:g}", value) from None
    if not math.isfinite(number):
        raise ConfigError(key, what(), value)
    if (strict and not number > minimum) or (not strict and not number >= minimum):
        raise ConfigError(key, what(), value)
    if maximum is not None and number > maximum:
        raise ConfigError(key, what(), value)
    if abs(number) > MAX_MAGNITUDE or (number != 0.0 and abs(number) < 1.0 / MAX_MAGNITUDE):
        raise ConfigError(
            key, what() + f" of magnitude from {1 / MAX_MAGNITUDE:g} to {MAX_MAGNITUDE:g}", value
        )
    return number


def check_finite(key: str, value: Any, *, unit: str = "", maximum: float = MAX_MAGNITUDE) -> float:
    """``value`` as a float if it is a finite number of any sign (``|value|`` ≤ ``maximum``)."""
    what = "a finite number" + (f" ({unit})" if unit else "")
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(key, what, value)
    try:
        number = float(value)
    except OverflowError:
        raise ConfigError(key, what + f" of magnitude at most {maximum:g}", value) from None
    if not math.isfinite(number) or abs(number) > maximum:
        raise ConfigError(key, what + f" of magnitude at most {maximum:g}", value)
    return number


def check_choice(
    key: str, value: Any, choices: Sequence[str], aliases: Mapping[str, str] | None = None
) -> str:
    """``value`` if it is one of ``choices``, else a ConfigError with a hint: the choice that
    ``aliases`` maps the word to (another name for it, such as the paper's "nonlinear" for
    ``paper``), or else the closest spelling."""
    if not isinstance(value, str) or value not in choices:
        import difflib  # start-up

        hint = ""
        if isinstance(value, str):
            target = (aliases or {}).get(value.strip().lower())
            close = difflib.get_close_matches(value, list(choices), n=1)
            if target is not None:
                hint = f" (for '{value}' use '{target}')"
            elif close:
                hint = f" (did you mean '{close[0]}'?)"
        raise ConfigError(key, "one of " + ", ".join(repr(c) for c in choices) + hint, value)
    return value


def check_bool(key: str, value: Any) -> bool:
    """``value`` if it is a bool, else a ConfigError."""
    if not isinstance(value, bool):
        raise ConfigError(key, "true or false", value)
    return value


def check_int(key: str, value: Any, *, minimum: int, maximum: int) -> int:
    """``value`` if it is an int in ``[minimum, maximum]``, else a ConfigError."""
    if isinstance(value, bool) or not isinstance(value, int) or not minimum <= value <= maximum:
        raise ConfigError(key, f"a whole number from {minimum} to {maximum}", value)
    return int(value)


def check_numbers(
    key: str, value: Any, *, unit: str = "", maximum_length: int = 10_000_000
) -> tuple[float, ...]:
    """A list of finite numbers as a tuple of floats."""
    what = "a list of finite numbers" + (f" ({unit})" if unit else "")
    if isinstance(value, str | bytes | dict) or not hasattr(value, "__len__"):
        raise ConfigError(key, what, value)
    if len(value) > maximum_length:
        raise ConfigError(key, f"{what} of at most {maximum_length} entries", f"{len(value)}")
    out = []
    for item in value:
        out.append(check_finite(key, item, unit=unit))
    return tuple(out)


def check_ratios(key: str, value: Any, *, maximum_length: int = 1000) -> tuple[float, ...]:
    """A ratio from 0 to below 1, or a list of them, as a tuple of floats."""
    what = "a ratio from 0 to below 1, or a list of them"
    items = [value] if isinstance(value, int | float) and not isinstance(value, bool) else value
    if isinstance(items, str | bytes | dict) or not hasattr(items, "__len__") or not len(items):
        raise ConfigError(key, what, value)
    if len(items) > maximum_length:
        raise ConfigError(key, f"{what} (at most {maximum_length})", f"{len(items)} entries")
    out = []
    for item in items:
        number = check_finite(key, item)
        if not 0.0 <= number < 1.0:
            raise ConfigError(key, what, item)
        out.append(number)
    return tuple(out)


def check_mapping(
    key: str, value: Any, names: Sequence[str], *, unit: str = ""
) -> dict[str, float]:
    """A table of non-negative finite numbers whose keys are among ``names``."""
    what = "a table {" + ", ".join(f"{n} = …" for n in names) + "} of numbers >= 0"
    if not isinstance(value, dict):
        raise ConfigError(key, what, value)
    out = {}
    for name, item in value.items():
        if name not in names:
            raise ConfigError(f"{key}.{name}", "one of the keys " + ", ".join(names))
        out[name] = check_number(f"{key}.{name}", item, strict=False, unit=unit)
    return out


@dataclass(frozen=True)
class Param:
    """What a configurable field accepts, and how the docs describe it.

    ``kind`` is one of ``number`` (finite, ``> minimum``, or ``>=`` if not ``strict``),
    ``finite`` (any sign), ``int`` (``minimum``..``maximum``), ``bool``, ``choice``
    (``choices``: a tuple, or a callable returning the names of a registry), ``str``,
    ``path`` (a non-empty string), ``numbers`` (a list of finite numbers), ``ratios`` (a
    ratio from 0 to below 1 or a list of them), ``mapping`` (a table of numbers ``>= 0`` keyed
    by ``choices``), ``callable`` and ``custom`` (checked by ``parser(key, value)``, described
    by ``what``: e.g. the functions of time of :mod:`spinbeam.core.timefunctions`).
    ``optional`` fields also accept ``None``. A choice's ``aliases`` map other words for a
    choice (lower case) to it, for the hint of the error: they are not accepted.
    """

    kind: str = "number"
    unit: str = ""
    help: str | Callable[[], str] = ""
    minimum: float = 0.0
    strict: bool = True
    maximum: float | None = None
    choices: tuple[str, ...] | Callable[[], Sequence[str]] | None = None
    aliases: Mapping[str, str] | Callable[[], Mapping[str, str]] | None = None
    optional: bool = False
    shown_default: str | None = None
    config: bool = True
    parser: Callable[[str, Any], Any] | None = None
    what: str = ""

    def help_text(self) -> str:
        """The help text (one that lists a registry's entries is made when asked)."""
        return self.help() if callable(self.help) else self.help

    def choice_list(self) -> tuple[str, ...]:
        """The allowed choices (a registry's names are read when asked)."""
        if self.choices is None:
            return ()
        names = self.choices() if callable(self.choices) else self.choices
        return tuple(names)

    def expected(self) -> str:
        """What the field accepts, as the end of "expected ..." in an error."""
        if self.kind == "number":
            return _number_text(self.minimum, self.strict, self.unit)
        if self.kind == "finite":
            return "a finite number" + (f" ({self.unit})" if self.unit else "")
        if self.kind == "int":
            return f"a whole number from {int(self.minimum)} to {int(self.maximum or 0)}"
        if self.kind == "bool":
            return "true or false"
        if self.kind == "choice":
            return "one of " + ", ".join(repr(c) for c in self.choice_list())
        if self.kind == "numbers":
            return "a list of finite numbers" + (f" ({self.unit})" if self.unit else "")
        if self.kind == "callable":
            return "a Python callable"
        if self.kind == "ratios":
            return "a ratio from 0 to below 1, or a list of them"
        if self.kind == "mapping":
            return "a table {" + ", ".join(f"{n} = …" for n in self.choice_list()) + "}"
        if self.kind == "custom":
            return self.what
        return "a file path" if self.kind == "path" else "a string"

    def check(self, key: str, value: Any) -> Any:
        """The normalised ``value``, or a ConfigError naming ``key``."""
        if value is None and self.optional:
            return None
        kind = self.kind
        if kind == "number":
            return check_number(
                key,
                value,
                minimum=self.minimum,
                strict=self.strict,
                unit=self.unit,
                maximum=self.maximum,
            )
        if kind == "finite":
            return check_finite(key, value, unit=self.unit, maximum=self.maximum or MAX_MAGNITUDE)
        if kind == "int":
            return check_int(key, value, minimum=int(self.minimum), maximum=int(self.maximum or 0))
        if kind == "bool":
            return check_bool(key, value)
        if kind == "choice":
            aliases = self.aliases() if callable(self.aliases) else self.aliases
            return check_choice(key, value, self.choice_list(), aliases)
        if kind == "numbers":
            return check_numbers(key, value, unit=self.unit)
        if kind == "ratios":
            return check_ratios(key, value)
        if kind == "mapping":
            return check_mapping(key, value, self.choice_list(), unit=self.unit)
        if kind == "custom":
            assert self.parser is not None, "a custom Param needs a parser"
            return self.parser(key, value)
        if kind == "callable":
            if not callable(value):
                raise ConfigError(key, "a Python callable", value)
            return value
        if kind in ("str", "path"):
            if not isinstance(value, str) or (kind == "path" and not value):
                raise ConfigError(key, self.expected(), value)
            return value
        raise AssertionError(kind)  # pragma: no cover - a programming error


def param(
    default: Any = dataclasses.MISSING,
    *,
    kind: str = "number",
    unit: str = "",
    help: str | Callable[[], str] = "",
    **options: Any,
) -> Any:
    """A dataclass field declared with its :class:`Param` (see the module docstring)."""
    metadata = {PARAM: Param(kind=kind, unit=unit, help=help, **options)}
    return dataclasses.field(default=default, metadata=metadata)


def documented(cls: type) -> type:
    """Class decorator (above ``@dataclass``): append to the class docstring a numpydoc
    ``Parameters`` section made from its :func:`param` fields (help, unit, default), so that
    the declaration that checks a field also documents it. Fields without a ``Param`` and a
    docstring that already has a Parameters section are left as they are."""
    doc = inspect.cleandoc(cls.__doc__ or "")
    if "\nParameters\n----------" in doc:
        return cls
    lines = ["", "Parameters", "----------"]
    for f in dataclasses.fields(cls):
        p = f.metadata.get(PARAM)
        if p is None or not f.init:
            continue
        text = p.help_text().strip().replace("|", "\\|") or "See the config reference."
        if p.unit:
            text += f" Unit: {p.unit}."
        if f.default is not dataclasses.MISSING:
            text += f" Default: {f.default!r}."
        elif f.default_factory is not dataclasses.MISSING:
            text += f" Default: {f.default_factory()!r}."
        lines += [f.name, "    " + text]
    if len(lines) > 3:
        cls.__doc__ = doc + "\n" + "\n".join(lines) + "\n"
    return cls


def params(cls: Any) -> dict[str, tuple[dataclasses.Field[Any], Param]]:
    """The configurable fields of dataclass ``cls``: name → (field, Param), in order."""
    return dict(_params(cls))


@functools.cache
def _params(cls: type) -> tuple[tuple[str, tuple[dataclasses.Field[Any], Param]], ...]:
    """:func:`params`, made once per class (a dataclass's fields do not change)."""
    out = []
    for f in dataclasses.fields(cls):
        p = f.metadata.get(PARAM)
        if p is not None and p.config:
            out.append((f.name, (f, p)))
    return tuple(out)


def validate_fields(obj: Any, section: str) -> None:
    """Check every :func:`param` field of the frozen dataclass ``obj`` in place.

    Values are normalised (ints to floats for numbers, lists to tuples); a failing field
    raises a ConfigError named ``section.field``.
    """
    cls: type = obj.__class__
    for f, p in _checked_fields(cls):
        value = p.check(f"{section}.{f.name}" if section else f.name, getattr(obj, f.name))
        object.__setattr__(obj, f.name, value)


@functools.cache
def _checked_fields(cls: type) -> tuple[tuple[dataclasses.Field[Any], Param], ...]:
    """The fields of dataclass ``cls`` that carry a :class:`Param`, made once per class."""
    return tuple((f, f.metadata[PARAM]) for f in dataclasses.fields(cls) if PARAM in f.metadata)

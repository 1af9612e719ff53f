"""Named registries of the things a user chooses by name in a config file.

================  =========================  =========================================
registry          config key                 filled by
================  =========================  =========================================
:data:`FAMILIES`  ``model.trial_functions``  :mod:`spinbeam.discretisation.basis`
:data:`VARIANTS`  ``model.variant``          :mod:`spinbeam.physics.variants`
:data:`PROFILES`  ``maneuver.profile``       :mod:`spinbeam.inputs.maneuvers`
================  =========================  =========================================

The registries live in this bottom-layer module so that the input dataclasses can check a
name against them without importing the modules that fill them (which would be an import
cycle). ``import spinbeam`` registers every built-in entry before any input is built.

A plug-in adds an entry by registering it, e.g. ``FAMILIES.register("chebyshev", builder)``;
everything that offers choices (dataclass checks, TOML keys, CLI options, the config
reference, saved results) reads the registry, so nothing else needs to change. Plug-ins
published as packages are loaded by the ``spinbeam`` command through the entry-point group
``spinbeam.plugins``.

Examples
--------
>>> from spinbeam.core.registry import Registry
>>> colours = Registry("paint", "colour")
>>> colours.register("red", 1)
1
>>> colours.names(), colours.get("red")
(('red',), 1)
>>> colours.get("rde")
Traceback (most recent call last):
...
spinbeam.core.errors.ConfigError: paint: expected one of 'red' (did you mean 'red'?), got 'rde'
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any, Generic, TypeVar, overload

from spinbeam.core.checks import check_choice

__all__ = ["FAMILIES", "LOAD_TYPES", "PROFILES", "VARIANTS", "Registry"]

T = TypeVar("T")


class Registry(Generic[T]):
    """Names → entries, in registration order; unknown names give a ConfigError on ``key``."""

    def __init__(self, key: str, what: str) -> None:
        self.key = key
        self.what = what
        self._entries: dict[str, T] = {}

    @overload
    def register(self, name: str) -> Callable[[T], T]: ...

    @overload
    def register(self, name: str, entry: T) -> T: ...

    def register(self, name: str, entry: Any = None) -> Any:
        """Add ``entry`` under ``name`` (or use as a decorator: ``@REG.register("name")``).

        Registering a name again replaces the entry (so a module can be reloaded).
        """
        if not isinstance(name, str) or not name or not name.isprintable():
            raise ValueError(f"a {self.what} needs a non-empty printable name, got {name!r}")
        if entry is None:

            def decorator(obj: T) -> T:
                self._entries[name] = obj
                return obj

            return decorator
        self._entries[name] = entry
        return entry

    def unregister(self, name: str) -> None:
        """Remove ``name`` (tests use this to clean up after a plug-in)."""
        self._entries.pop(name, None)

    def names(self) -> tuple[str, ...]:
        """The registered names, in registration order."""
        return tuple(self._entries)

    def get(self, name: Any) -> T:
        """The entry of ``name``; a ConfigError on :attr:`key` if there is none."""
        return self._entries[check_choice(self.key, name, self.names(), self.aliases())]

    def aliases(self) -> dict[str, str]:
        """Other words for the entries (an entry's ``also_called``, lower case) → the name:
        the error for such a word points to the entry, e.g. "nonlinear" to ``paper``."""
        return {
            word.lower(): name
            for name, entry in self._entries.items()
            for word in getattr(entry, "also_called", ())
        }

    def items(self) -> Iterator[tuple[str, T]]:
        return iter(self._entries.items())

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __len__(self) -> int:
        return len(self._entries)


#: Trial-function families: name → ``builder(n, problem) -> TrialFunctions``.
FAMILIES: Registry[Any] = Registry("model.trial_functions", "trial-function family")
#: Model variants: name → :class:`spinbeam.physics.variants.Variant` instance.
VARIANTS: Registry[Any] = Registry("model.variant", "model variant")
#: Timed loads: name → :class:`spinbeam.physics.loads.LoadType` (a ``[loads]`` key each).
LOAD_TYPES: Registry[Any] = Registry("loads", "load type")
#: Maneuver profiles: name → :class:`spinbeam.inputs.maneuvers.Maneuver` subclass.
PROFILES: Registry[Any] = Registry("maneuver.profile", "maneuver profile")

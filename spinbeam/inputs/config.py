"""TOML files and dicts → validated :class:`~spinbeam.inputs.case.Case`.

There is no separate schema: the keys of each ``[section]`` are the :func:`~spinbeam.checks.
param` fields of its input dataclass (plus the dataclass's ``config_extras``), with their
units, defaults, limits and help text; the ``[maneuver]`` keys are those of the profile's
class, and the choices of ``model.variant``, ``model.trial_functions`` and
``maneuver.profile`` come from their registries. The same declarations generate the key
reference in ``docs/config.md`` (``python docs/config_reference.py``; a test keeps the two in
step).

Layers, later winning: a preset (``preset = "paper-hL0.10"`` at the top level), the file or
dict, then overrides (the command line's ``--drive``, ``--dt``, …). Keys that are
alternatives of each other (``beam.height``/``beam.area_moment``, ``tip.mass``/
``tip.mass_ratio``, …) replace each other across layers, and a new ``maneuver.profile``
discards the earlier layer's maneuver keys.

Every error is a :class:`~spinbeam.core.errors.ConfigError` naming the key and what it expects.

Examples
--------
>>> from spinbeam.inputs.config import load_config
>>> case = load_config({"preset": "paper-hL0.10", "beam": {"height": 0.00725},
...                     "model": {"drive": "torque", "variant": "linear"}})
>>> round(case.beam.height / case.beam.length, 3), case.model.drive, case.model.variant
(0.01, 'torque', 'linear')
>>> load_config({"beam": {"lenght": 1.0}})
Traceback (most recent call last):
...
spinbeam.core.errors.ConfigError: beam.lenght: expected a key of [beam] (did you mean 'length'?)
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import json
import os
import stat
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from spinbeam.core.checks import Param, params
from spinbeam.core.errors import ConfigError
from spinbeam.core.registry import PROFILES
from spinbeam.inputs.accuracy import settings_for
from spinbeam.inputs.case import Case, Section
from spinbeam.inputs.control import Control
from spinbeam.inputs.damping import Damping
from spinbeam.inputs.initial import Initial
from spinbeam.inputs.loads import Loads
from spinbeam.inputs.presets import preset as named_preset
from spinbeam.inputs.presets import preset_names as named_preset_names

__all__ = [
    "MAX_CONFIG_BYTES",
    "case_to_dict",
    "case_to_toml",
    "config_reference",
    "dotted_keys",
    "input_files",
    "load_config",
    "nest",
    "params_table",
    "path_keys",
    "read_toml",
]

#: Largest config file read (bytes).
MAX_CONFIG_BYTES = 10_000_000
_TOP = ("preset", "name")


#: The sections that are absent unless given (``Case.OPTIONAL``), by name.
OPTIONAL_SECTIONS: dict[str, type[Section]] = {
    cls.section: cls for cls in (Initial, Loads, Damping, Control)
}
assert tuple(OPTIONAL_SECTIONS) == Case.OPTIONAL


def _sections() -> dict[str, type[Section]]:
    return {cls.section: cls for cls in Case.SECTIONS} | OPTIONAL_SECTIONS


def _section_order() -> list[str]:
    """Sections in the order a config file shows them."""
    return ["beam", "hub", "tip", "model", "maneuver", *OPTIONAL_SECTIONS, "simulation"]


def _keys(cls: type[Section]) -> dict[str, Param]:
    out = {name: p for name, (_f, p) in params(cls).items()}
    out.update(cls.config_extras)
    return out


def _maneuver_keys() -> dict[str, Param]:
    out: dict[str, Param] = {}
    for _name, cls in PROFILES.items():
        for key, p in cls.config_keys().items():
            out.setdefault(key, p)
    return out


def _unknown(section: str, name: str, known: list[str]) -> ConfigError:
    close = difflib.get_close_matches(name, known, n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else " (" + ", ".join(known) + ")"
    where = f"[{section}]" if section else "the top level"
    dotted = f"{section}.{name}" if section else name
    return ConfigError(dotted, f"a key of {where}{hint}")


def _check_structure(data: Mapping[Any, Any]) -> None:
    sections = _section_order()
    for name, value in data.items():
        if not isinstance(name, str):
            raise ConfigError(repr(name), "string keys (found a key that is not a string)")
        if name in sections:
            if not isinstance(value, Mapping):
                raise ConfigError(name, f"a table [{name}] of keys", value)
            known = (
                ["profile", *_maneuver_keys()]
                if name == "maneuver"
                else list(_keys(_sections()[name]))
            )
            for key in value:
                if not isinstance(key, str):
                    raise ConfigError(f"{name}.{key!r}", "string keys")
                if key not in known:
                    raise _unknown(name, key, known)
        elif name not in _TOP:
            close = difflib.get_close_matches(name, [*sections, *_TOP], n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError(
                name,
                "one of the sections " + ", ".join(sections) + " or the keys preset, name" + hint,
            )


def _merge(base: dict[str, Any], top: Mapping[str, Any]) -> dict[str, Any]:
    out = copy.copy(base)
    sections = _sections()
    for name, value in top.items():
        if name not in sections and name != "maneuver":
            out[name] = value
            continue
        section = dict(out.get(name, {}))
        groups = sections[name].config_alternatives if name in sections else ()
        for group in groups:
            if any(k in value for k in group):
                for k in group:
                    section.pop(k, None)
        if name == "maneuver" and "profile" in value and value["profile"] != section.get("profile"):
            section = {}
        if name == "maneuver" and ("file" in value or "times" in value):
            for k in ("file", "times", "values"):
                section.pop(k, None)
        section.update(value)
        out[name] = section
    return out


def _values(raw: Mapping[str, Any], keys: dict[str, Param], section: str) -> dict[str, Any]:
    """The given keys of ``raw``, each checked (defaults are left to the dataclass)."""
    return {name: keys[name].check(f"{section}.{name}", raw[name]) for name in raw}


def _required(cls: type[Section], values: dict[str, Any]) -> None:
    section = cls.section
    groups = {k: g for g in cls.config_alternatives for k in g}
    for name, (f, p) in params(cls).items():
        group = groups.get(name, (name,))
        given = [k for k in group if values.get(k) is not None]
        if len(given) > 1:
            a, b = given[:2]
            raise ConfigError(f"{section}.{a}", f"either {section}.{a} or {section}.{b}, not both")
        no_default = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        if no_default and not p.optional and not given:
            if len(group) > 1:
                keys = _keys(cls)
                what = " or ".join(
                    f"{section}.{k}" + (f" ({keys[k].unit})" if keys[k].unit else "") for k in group
                )
                raise ConfigError(f"{section}.{group[0]}", f"{what} (both are missing)")
            unit = f" ({p.unit})" if p.unit else ""
            raise ConfigError(f"{section}.{name}", f"a value{unit} (the key is missing)")


def _maneuver(raw: Mapping[str, Any], context: dict[str, Any]) -> Any:
    if not raw:
        return None
    if "profile" not in raw:
        raise ConfigError(
            "maneuver.profile",
            "one of " + ", ".join(map(repr, PROFILES.names())) + " (the key is missing)",
        )
    cls = PROFILES.get(raw["profile"])
    keys = cls.config_keys()
    for name in raw:
        if name != "profile" and name not in keys:
            raise ConfigError(
                f"maneuver.{name}",
                f"a key of profile '{raw['profile']}' (it takes " + ", ".join(keys) + ")",
            )
    values = _values({k: v for k, v in raw.items() if k != "profile"}, keys, "maneuver")
    for name, (f, p) in params(cls).items():
        no_default = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        if no_default and not p.optional and name not in values:
            unit = f" ({p.unit})" if p.unit else ""
            raise ConfigError(f"maneuver.{name}", f"a value{unit} (the key is missing)")
    return cls.from_config(values, context)


def read_toml(source: str | Path, key: str = "config") -> tuple[dict[str, Any], Path]:
    """The data of a TOML file and its folder; a file that cannot be read is a ConfigError on
    ``key`` (the option or argument that named it), one that is not TOML on its path."""
    path = Path(source)
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise ConfigError(key, "an existing TOML file", str(path)) from None
    except OSError as exc:
        raise ConfigError(key, "a readable TOML file", f"{path}: {exc.strerror}") from None
    if not stat.S_ISREG(info.st_mode):
        raise ConfigError(key, "a regular file (not a folder, pipe or device)", str(path))
    if info.st_size > MAX_CONFIG_BYTES:
        raise ConfigError(
            key, f"a TOML file of at most {MAX_CONFIG_BYTES} bytes", f"{info.st_size} bytes"
        )
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ConfigError(key, "a readable TOML file", f"{path}: {exc.strerror}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(
            str(path), "a UTF-8 text file", f"undecodable byte at {exc.start}"
        ) from None
    try:
        return tomllib.loads(text), path.resolve().parent
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(str(path), "valid TOML", str(exc)) from None
    except RecursionError:
        raise ConfigError(str(path), "valid TOML of reasonable nesting depth") from None


#: What :func:`load_config` accepts as a case, in the words of its errors.
SOURCES = "a spinbeam.Case, a preset name, a path to a TOML file or a config dict"


def load_config(
    source: str | Path | Mapping[str, Any] | Case,
    overrides: Mapping[str, Any] | None = None,
    *,
    key: str = "config",
) -> Case:
    """A :class:`Case` from a preset name, a TOML file (path) or a dict, with ``overrides``
    (a dict of the same structure) applied; a Case is returned as it is (with ``overrides``
    applied to its config).

    Parameters
    ----------
    source
        A preset name (``"paper-hL0.10"``; see :func:`spinbeam.preset_names`), a path to a
        TOML file (an existing file of that name wins over a preset), a dict, or a Case.
    overrides
        Keys that replace those of ``source`` (``{"model": {"terms": 8}}``).
    key
        The argument named when ``source`` cannot be read (the command line passes
        ``--config``).

    Returns
    -------
    Case
        The validated case.

    Raises
    ------
    ConfigError
        For any unknown key, wrong type, missing or out-of-range value; the message names
        the key and what is expected.

    Examples
    --------
    >>> from spinbeam import load_config
    >>> load_config("paper-hL0.10").beam.height
    0.0725
    >>> load_config("paper-hL0.10", {"model": {"terms": 8}}).model.terms
    8
    """
    base: Path | None = None
    given: Mapping[str, Any] | None = None  # the case a Case source brings (a base layer)
    if isinstance(source, Case):
        if not overrides:
            return source
        given = case_to_dict(source)
        source = {}
    if isinstance(source, str) and source in named_preset_names() and not Path(source).exists():
        source = {"preset": source}
    if isinstance(source, str | Path):
        if not Path(source).exists() and not str(source).lower().endswith(".toml"):
            raise ConfigError(
                key,
                "a preset name ("
                + ", ".join(repr(n) for n in named_preset_names())
                + ") or an existing TOML file",
                str(source),
            )
        data, base = read_toml(source, key=key)
    elif isinstance(source, Mapping):
        data = dict(source)
    else:
        raise ConfigError(key, SOURCES, type(source).__name__)
    _check_structure(data)
    if overrides:
        _check_structure(overrides)
    layers: dict[str, Any] = {}
    name = (overrides or {}).get("preset", data.get("preset"))
    if name is not None:
        if not isinstance(name, str):
            raise ConfigError("preset", "a preset name (a string)", name)
        layers = case_to_dict(named_preset(name))
    if given is not None:
        layers = _merge(layers, dict(given))
    user = {k: v for k, v in data.items() if k != "preset"}
    if overrides:
        user = _merge(user, {k: v for k, v in overrides.items() if k != "preset"})
    merged = _merge(layers, user)
    built: dict[str, Any] = {}
    for cls in Case.SECTIONS:
        raw = merged.get(cls.section, {})
        values = _values(raw, _keys(cls), cls.section)
        _required(cls, values)
        if cls.section == "beam" and built["model"].shear and values.get("shear_modulus") is None:
            raise ConfigError(
                "beam.shear_modulus",
                "a value (Pa) when model.shear = true (or set model.shear = false for "
                "Euler-Bernoulli)",
            )
        built[cls.section] = cls.from_config(values, built)
    _apply_accuracy(built, user)
    context = {"drive": built["model"].drive, "base": base}
    maneuver = _maneuver(merged.get("maneuver", {}), context)
    optional: dict[str, Any] = {}
    for section, cls in OPTIONAL_SECTIONS.items():
        raw = merged.get(section)
        if raw:
            values = _values(raw, _keys(cls), section)
            _required(cls, values)
            optional[section] = cls.from_config(values, built | context)
    label = merged.get("name", "")
    if not isinstance(label, str):
        raise ConfigError("name", "a string", label)
    return Case(maneuver=maneuver, name=label, **built, **optional)


def _apply_accuracy(built: dict[str, Any], user: Mapping[str, Any]) -> None:
    """``simulation.accuracy``: ``model.terms`` and ``simulation.rtol`` from the measured table
    (:func:`spinbeam.inputs.accuracy.settings_for`) where the user's layers leave them out."""
    sim, model = built["simulation"], built["model"]
    if sim.accuracy is None:
        return
    terms, rtol = settings_for(model.variant, model.drive, sim.accuracy)
    if "terms" not in (user.get("model") or {}):
        built["model"] = dataclasses.replace(model, terms=terms)
    if "rtol" not in (user.get("simulation") or {}):
        built["simulation"] = dataclasses.replace(sim, rtol=rtol)


def path_keys(data: Mapping[str, Any]) -> list[str]:
    """The keys of a config dict that name files (a ``path`` key that is set)."""
    keys = dotted_keys()
    found = []
    for section, table in data.items():
        if not isinstance(table, Mapping):
            continue
        for name, value in table.items():
            param = keys.get(f"{section}.{name}")
            if param is not None and param.kind == "path" and value:
                found.append(f"{section}.{name}")
    return found


def input_files(case: Case) -> list[tuple[str, Path]]:
    """The files ``case`` was read from besides its config file: every set key declared a
    ``path`` (``maneuver.file``, a plug-in's table), as (key, path); a relative path is
    resolved from the current folder, as it was read."""
    found = []
    sections: list[tuple[str, Any]] = [(cls.section, getattr(case, cls.section)) for cls in
                                       Case.SECTIONS]  # fmt: skip
    sections += [(name, getattr(case, name)) for name in (*Case.OPTIONAL, "maneuver")]
    for section, value in sections:
        if value is None or not dataclasses.is_dataclass(value):
            continue
        for name, (_field, p) in params(type(value)).items():
            path = getattr(value, name, None)
            if p.kind == "path" and isinstance(path, str) and path:
                found.append((f"{section}.{name}", Path(path)))
    return found


def case_to_dict(case: Case, *, inline: bool = False) -> dict[str, Any]:
    """The config dict of ``case``; :func:`load_config` turns it back into an equal case
    (a callable maneuver is kept as the callable).

    Parameters
    ----------
    case
        The case.
    inline
        Give a table read from a file by its data (``times`` and ``values``), not by the
        file's path (for a result file, which must carry data only).

    Returns
    -------
    dict
        Sections of keys, as in a TOML config file."""
    out: dict[str, Any] = {"name": case.name}
    for cls in Case.SECTIONS:
        out[cls.section] = getattr(case, cls.section).to_config()
    if case.maneuver is not None:
        out["maneuver"] = case.maneuver.to_config()
        times = getattr(case.maneuver, "times", None)
        values = getattr(case.maneuver, "values", None)
        if inline and "file" in out["maneuver"] and times is not None and values is not None:
            del out["maneuver"]["file"]
            out["maneuver"]["times"], out["maneuver"]["values"] = list(times), list(values)
    for section in OPTIONAL_SECTIONS:
        value = getattr(case, section)
        if value is not None:
            out[section] = value.to_config()
    return out


def _toml_value(key: str, value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)  # all the digits; inf and nan are TOML too
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(key, v) for v in value) + "]"
    if isinstance(value, Mapping):
        items = ", ".join(f"{k} = {_toml_value(f'{key}.{k}', v)}" for k, v in value.items())
        return "{ " + items + " }"
    if callable(value):
        raise ConfigError(
            key, "a value TOML can hold (a Python callable cannot be written to a config file)"
        )
    raise ConfigError(key, "a number, string, boolean, list or table", value)


def case_to_toml(case: Case) -> str:
    """The fully resolved configuration of ``case`` as TOML text: every key, defaults
    included; :func:`load_config` reads it back into an equal case (floats are written with
    all their digits). A ConfigError names a key that holds a Python callable."""
    data = case_to_dict(case)
    lines = ["# the resolved configuration (spinbeam simulate --config-out); every key given"]
    if data.get("name"):
        lines.append(f"name = {_toml_value('name', data['name'])}")
    for section in _section_order():
        values = data.get(section)
        if not values:
            continue
        lines += ["", f"[{section}]"]
        for key, value in values.items():
            if value is not None:
                lines.append(f"{key} = {_toml_value(f'{section}.{key}', value)}")
    return "\n".join(lines) + "\n"


def nest(dotted: Mapping[str, Any]) -> dict[str, Any]:
    """``{"beam.height": 0.01}`` → ``{"beam": {"height": 0.01}}`` (keys are checked)."""
    out: dict[str, Any] = {}
    for key, value in dotted.items():
        if not isinstance(key, str):
            raise ConfigError(repr(key), "a dotted config key such as 'beam.height'")
        if key in _TOP:
            out[key] = value
            continue
        section, _, name = key.partition(".")
        if not name:
            raise ConfigError(key, "a dotted config key such as 'beam.height'")
        known = dotted_keys()
        if key not in known:
            close = difflib.get_close_matches(key, list(known), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError(key, "a config key" + hint)
        out.setdefault(section, {})[name] = value
    return out


def dotted_keys() -> dict[str, Param]:
    """Every config key as ``section.name`` → its :class:`~spinbeam.core.checks.Param`."""
    out: dict[str, Param] = {
        "preset": Param(kind="str", help="a preset"),
        "name": Param(kind="str", help="a label"),
    }
    sections = _sections()
    for section in _section_order():
        if section == "maneuver":
            out["maneuver.profile"] = Param(kind="choice", choices=PROFILES.names)
            keys = _maneuver_keys()
        else:
            keys = _keys(sections[section])
        for name, p in keys.items():
            out[f"{section}.{name}"] = p
    return out


def _default_text(f: dataclasses.Field[Any] | None, p: Param, required: bool) -> str:
    if p.shown_default is not None:
        return p.shown_default
    if required:
        return "required"
    if f is None or f.default is dataclasses.MISSING or f.default is None:
        return "—"
    value = f.default
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, str):
        return f'"{value}"' if value else '""'
    if isinstance(value, tuple):
        return "[]" if not value else str(list(value))
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def _row(name: str, f: dataclasses.Field[Any] | None, p: Param, required: bool) -> str:
    meaning = p.help_text()
    if p.kind == "choice":
        meaning += " Allowed: " + ", ".join(f'"{c}"' for c in p.choice_list()) + "."
    if p.kind == "int":
        meaning += f" From {int(p.minimum)} to {int(p.maximum or 0)}."
    return f"| `{name}` | {p.unit or '—'} | {_default_text(f, p, required)} | {meaning} |"


def params_table(cls: type) -> list[str]:
    """The Markdown table (key, unit, default, meaning) of the :func:`~spinbeam.core.checks.param`
    fields of dataclass ``cls``."""
    lines = ["| key | unit | default | meaning |", "|---|---|---|---|"]
    for name, (f, p) in params(cls).items():
        required = (
            f.default is dataclasses.MISSING
            and f.default_factory is dataclasses.MISSING
            and not p.optional
        )
        lines.append(_row(name, f, p, required))
    return lines


def config_reference() -> str:
    """The key-by-key reference of every section and maneuver profile, as Markdown."""
    lines = [
        "<!-- generated by `python docs/config_reference.py`; edit the input dataclasses -->",
        "",
    ]
    lines += [
        "### Top level",
        "",
        "| key | unit | default | meaning |",
        "|---|---|---|---|",
        "| `preset` | — | — | Start from a named case (`spinbeam presets` lists them); later "
        "keys override it. |",
        '| `name` | — | "" | A label for the case (used in captions). |',
        "",
    ]
    sections = _sections()
    for section in _section_order():
        if section == "maneuver":
            lines += [
                "### `[maneuver]`",
                "",
                "`profile` picks the profile: "
                + ", ".join(f"`{n}` ({c.summary})" for n, c in PROFILES.items())
                + ". Each takes its own keys:",
                "",
            ]
            for name, cls in PROFILES.items():
                lines += [
                    f'#### `profile = "{name}"`',
                    "",
                    "| key | unit | default | meaning |",
                    "|---|---|---|---|",
                ]
                fields = {f.name: f for f in dataclasses.fields(cls)}
                for key, p in cls.config_keys().items():
                    f = fields.get(key)
                    required = (
                        f is not None
                        and f.default is dataclasses.MISSING
                        and f.default_factory is dataclasses.MISSING
                        and not p.optional
                    )
                    lines.append(_row(key, f, p, required))
                lines.append("")
            continue
        cls = sections[section]
        lines += [
            f"### `[{section}]`",
            "",
            "| key | unit | default | meaning |",
            "|---|---|---|---|",
        ]
        fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
        groups = {k for g in cls.config_alternatives for k in g}
        for key, p in _keys(cls).items():
            f = fields.get(key)
            required = (
                f is not None
                and f.default is dataclasses.MISSING
                and f.default_factory is dataclasses.MISSING
                and not p.optional
            )
            text = _row(key, f, p, required)
            if key in groups and required:
                text = text.replace("| required |", "| required* |")
            lines.append(text)
        if groups:
            alt = "; ".join(" or ".join(f"`{k}`" for k in g) for g in cls.config_alternatives)
            lines += ["", f"Alternatives (give one of each group): {alt}. *required: one of them."]
        lines.append("")
    return "\n".join(lines)

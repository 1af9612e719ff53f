"""Study files: a base case, fixed overrides, and the axes whose product is the study.

```toml
base = "paper-hL0.10"            # a preset, or a config file (relative to the study file)
[set]                            # fixed overrides, the same dotted keys as a config
"model.drive" = "torque"
[axes]                           # the cartesian product of these is the study
"maneuver.duration" = { start = 0.02, stop = 0.5, num = 25, scale = "log" }
"beam.height" = [0.0725, 0.03625, 0.0145]
"model.variant" = ["linear", "paper"]
[simulation]                     # applies to every case
t_end = 0.3
[output]
histories = ["tip_deflection"]   # signals stored on the common output grid
```

A ``[design]`` section (the keys of :class:`~spinbeam.analyses.design.DesignSettings`,
e.g. ``method = "zvd"``) makes every case's maneuver a designed one, made for that case's
beam (in the worker, from the case's own maneuver angle and time unless ``angle`` or
``duration`` are set); its keys can be axes as ``"design.method"``, ``"design.duration"``.
A design that is infeasible for a case records that case as invalid, with the reason.

Any config key can be an axis: numbers as ``{start, stop, num, scale}`` (``scale`` is
``"linear"`` or ``"log"``) or an explicit list, strings as a list. Cases are numbered in C
order over the axes as the file lists them (the last axis varies fastest). Every error is a
:class:`~spinbeam.core.errors.ConfigError` naming the key.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import hashlib
import itertools
import json
import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from spinbeam.analyses.design import DesignSettings, design_keys
from spinbeam.core.checks import Param
from spinbeam.core.errors import ConfigError
from spinbeam.core.signals import check_signal_names
from spinbeam.core.version import MODEL_VERSION
from spinbeam.inputs.case import Case
from spinbeam.inputs.config import (
    case_to_dict,
    dotted_keys,
    input_files,
    load_config,
    nest,
    read_toml,
)
from spinbeam.inputs.presets import preset_names

__all__ = ["MAX_CASES", "Study", "describe_changes", "flatten", "load_study"]

#: Largest study accepted (cases); raise it with ``Study(..., max_cases=...)`` / ``--max-cases``.
MAX_CASES = 1_000_000
#: How many cases, in C order, are tried for a valid one before a study whose first cases
#: are all invalid combinations is refused (at about 0.3 ms a case, a few seconds at most).
SCAN_CASES = 10_000
#: The prefix of the design keys (a study of designed maneuvers, docs/maneuver-design.md).
DESIGN = "design."
_TOP = ("base", "set", "axes", "simulation", "output", "design")
#: Config keys that cannot be axes, and what to do instead.
_FIXED_KEYS = {
    "preset": "a key other than preset (the study's base names the preset)",
    "name": "a key other than name (every case of a study shares its base's name)",
    "maneuver.profile": "a key other than maneuver.profile (the maneuver's keys depend on "
    "its profile: run one study per profile)",
}


def _axis_key(name: str) -> str:
    return f'axes."{name}"'


#: Kinds whose keys take a number among other things (a damping ratio or a list of them; a
#: load's time function): on an axis they take numbers, stored as the axis coordinate.
SCALAR_KINDS = ("ratios", "custom")


def _check_axis_values(name: str, param: Param, values: list[Any]) -> list[Any]:
    key = _axis_key(name)
    numeric = param.kind in ("number", "finite", "int", *SCALAR_KINDS)
    out = []
    for value in values:
        if param.kind in SCALAR_KINDS:
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ConfigError(key, f"numbers (on an axis {name} takes numbers)", value)
            param.check(f"{key} value", value)  # checked, kept as the number given
            out.append(float(value))
            continue
        if numeric and (isinstance(value, str | bool) or not isinstance(value, int | float)):
            raise ConfigError(key, f"numbers ({name} takes {param.expected()})", value)
        if not numeric and param.kind in ("choice", "str", "path", "bool"):
            if param.kind == "bool" and not isinstance(value, bool):
                raise ConfigError(
                    key, f"true/false values ({name} takes {param.expected()})", value
                )
            if param.kind != "bool" and not isinstance(value, str):
                raise ConfigError(key, f"strings ({name} takes {param.expected()})", value)
        out.append(param.check(f"{key} value", value))
    if len(set(map(repr, out))) != len(out):
        raise ConfigError(key, "distinct values (an axis lists each value once)", values)
    return out


def _axis(name: str, spec: Any, param: Param) -> list[Any]:
    key = _axis_key(name)
    if isinstance(spec, Mapping):
        unknown = set(spec) - {"start", "stop", "num", "scale"}
        if unknown:
            raise ConfigError(f"{key}.{sorted(unknown)[0]}", "one of start, stop, num, scale")
        for part in ("start", "stop", "num"):
            if part not in spec:
                raise ConfigError(f"{key}.{part}", "a value (the key is missing)")
        if param.kind not in ("number", "finite", "int", *SCALAR_KINDS):
            raise ConfigError(key, f"a list of values ({name} takes {param.expected()})")
        start, stop, num = spec["start"], spec["stop"], spec["num"]
        scale = spec.get("scale", "linear")
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise ConfigError(f"{key}.num", "a whole number of at least 1", num)
        if num > MAX_CASES:
            raise ConfigError(f"{key}.num", f"at most {MAX_CASES} values", num)
        for part, value in (("start", start), ("stop", stop)):
            if (
                isinstance(value, bool)
                or not isinstance(value, int | float)
                or not math.isfinite(value)
            ):
                raise ConfigError(f"{key}.{part}", "a finite number", value)
        if scale not in ("linear", "log"):
            raise ConfigError(f"{key}.scale", "'linear' or 'log'", scale)
        if scale == "log" and (start <= 0 or stop <= 0):
            raise ConfigError(
                f"{key}.{'start' if start <= 0 else 'stop'}",
                "a positive number (a log scale needs start and stop > 0)",
                start if start <= 0 else stop,
            )
        if num > 1 and start == stop:
            raise ConfigError(f"{key}.stop", "a value different from start when num > 1", stop)
        grid = np.geomspace(start, stop, num) if scale == "log" else np.linspace(start, stop, num)
        values: list[Any] = [float(v) for v in grid]
        if param.kind == "int":
            values = sorted({round(v) for v in values})
        return _check_axis_values(name, param, values)
    if isinstance(spec, str | bytes) or not isinstance(spec, Sequence):
        raise ConfigError(key, "a list of values or {start, stop, num, scale}", spec)
    if len(spec) == 0:
        raise ConfigError(key, "at least one value (the axis is empty)")
    if len(spec) > MAX_CASES:
        raise ConfigError(key, f"at most {MAX_CASES} values", f"{len(spec)} values")
    return _check_axis_values(name, param, list(spec))


@dataclass
class Study:
    """A parsed, validated study (see the module docstring)."""

    base: str | dict[str, Any]
    fixed: dict[str, Any]
    axes: dict[str, list[Any]]
    histories: tuple[str, ...] = ()
    folder: str | None = None
    text: str = ""
    max_cases: int = MAX_CASES
    base_is_file: bool = False
    _keys: dict[str, Param] = field(default_factory=dict, repr=False)
    _first_valid: Case | None = field(default=None, repr=False, compare=False)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.axes.values())

    @property
    def size(self) -> int:
        return int(np.prod(self.shape)) if self.axes else 1

    @property
    def fingerprint(self) -> str:
        """What identifies the study's cases: a hash of :meth:`content` (not of paths, so a
        study moved with its files keeps it)."""
        payload = json.dumps(self.content(), sort_keys=True, default=str)
        return hashlib.sha256(payload.encode()).hexdigest()[:20]

    def content(self) -> dict[str, Any]:
        """Everything that decides the study's cases, by value: the first valid case's whole
        configuration (the base with its defaults), the fixed keys, the axes and the stored
        histories, with every file a key names replaced by a hash of its bytes, and the
        model's version (:data:`spinbeam.core.version.MODEL_VERSION`)."""
        cached = self.__dict__.get("_content")
        if cached is not None:
            return dict(cached)
        keys = self._keys or dotted_keys()

        def by_value(key: str, value: Any) -> Any:
            param = keys.get(key)
            if param is not None and param.kind == "path" and isinstance(value, str) and value:
                path = Path(value).expanduser()
                if not path.is_absolute() and self.folder is not None and self.base_is_file:
                    path = Path(self._source()).parent / path  # type: ignore[arg-type]
                return {"file sha256": _file_hash(path)}
            return value

        base = flatten(case_to_dict(self.base_case()))
        content = {
            "source": {k: by_value(k, v) for k, v in flatten(self._source_data()).items()},
            "base": {k: by_value(k, v) for k, v in base.items()},
            "set": {k: by_value(k, v) for k, v in self.fixed.items()},
            "axes": {k: [by_value(k, v) for v in values] for k, values in self.axes.items()},
            "histories": list(self.histories),
            "model_version": MODEL_VERSION,
        }
        self.__dict__["_content"] = content
        return dict(content)

    def payload(self) -> dict[str, Any]:
        """A plain-data form that :meth:`from_payload` turns back into this study."""
        return {
            "base": self.base,
            "fixed": self.fixed,
            "axes": self.axes,
            "histories": list(self.histories),
            "folder": self.folder,
            "text": self.text,
            "base_is_file": self.base_is_file,
        }

    @classmethod
    def from_payload(cls, data: Mapping[str, Any]) -> Study:
        return cls(
            base=data["base"],
            fixed=dict(data["fixed"]),
            axes={k: list(v) for k, v in data["axes"].items()},
            histories=tuple(data["histories"]),
            folder=data["folder"],
            text=data["text"],
            base_is_file=data["base_is_file"],
        )

    def _source(self) -> str | Path | dict[str, Any]:
        if isinstance(self.base, dict):
            return copy.deepcopy(self.base)
        if self.base_is_file:
            path = Path(self.base)
            return path if path.is_absolute() or self.folder is None else Path(self.folder) / path
        return {"preset": self.base}

    def _source_data(self) -> dict[str, Any]:
        """The base as given: a preset's name, a config dict, or a config file's data."""
        source = self._source()
        if isinstance(source, dict):
            return source
        data, _folder = read_toml(source, key="base")
        return data

    def case(self, index: tuple[int, ...]) -> Case:
        """The case at multi-index ``index`` (a ConfigError if the combination is invalid)."""
        values = dict(self.fixed)
        for (name, axis), k in zip(self.axes.items(), index, strict=True):
            values[name] = axis[k]
        wanted = {k[len(DESIGN) :]: v for k, v in values.items() if k.startswith(DESIGN)}
        config = {k: v for k, v in values.items() if not k.startswith(DESIGN)}
        case = load_config(self._source(), overrides=nest(config))
        if not self.designs:
            return case
        # a designed study: each case's maneuver is designed for it (in the worker)
        made = DesignSettings.from_mapping(wanted).design(case)
        return dataclasses.replace(case, maneuver=made.maneuver)

    @property
    def designs(self) -> bool:
        """Whether each case's maneuver is designed (a ``[design]`` section or axis)."""
        return any(k.startswith(DESIGN) for k in (*self.fixed, *self.axes))

    def indices(self) -> Iterator[tuple[int, ...]]:
        """Every multi-index, in C order."""
        return itertools.product(*(range(n) for n in self.shape)) if self.axes else iter([()])

    def input_files(self) -> list[tuple[str, Path]]:
        """Every file the study's cases read: its base config file, the files that base
        reads (a maneuver table), and the files named by fixed keys and axis values that are
        paths, as (what, path)."""
        found: list[tuple[str, Path]] = []
        folder = None
        if self.base_is_file:
            source = Path(self._source())  # type: ignore[arg-type]
            found.append(("the study's base file", source))
            folder = source.parent
        for key, path in input_files(self.base_case()):
            found.append((f"{key} of the study's base", path))
        named = [(k, v) for k, v in self.fixed.items()] + [
            (k, v) for k, values in self.axes.items() for v in values
        ]
        for key, value in named:
            if self._keys.get(key) is not None and self._keys[key].kind == "path" and value:
                path = Path(str(value)).expanduser()
                if not path.is_absolute() and folder is not None:
                    path = folder / path
                found.append((f"{key} of the study", path))
        return list(dict.fromkeys(found))

    def base_case(self) -> Case:
        """The first valid case in C order: the base and the fixed keys with a value of every
        axis (so that an axis may carry a key the base needs, e.g. ``control.kp`` of a PD
        law). Cases before it are invalid combinations, recorded as such when the study runs;
        if none of the first :data:`SCAN_CASES` is valid, the first case's ConfigError."""
        if self._first_valid is not None:
            return self._first_valid
        first: ConfigError | None = None
        for index in itertools.islice(self.indices(), SCAN_CASES):
            try:
                found = self.case(index)
            except ConfigError as exc:
                first = first or exc
                continue
            self._first_valid = found
            return found
        assert first is not None  # a study has at least one case
        raise first


def _file_hash(path: Path) -> str:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return "unreadable"


def flatten(data: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"beam": {"height": 0.01}}`` → ``{"beam.height": 0.01}`` (tables one level deep)."""
    out: dict[str, Any] = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping) and not prefix:
            out.update(flatten(value, f"{name}."))
        else:
            out[name] = value
    return out


def describe_changes(before: Mapping[str, Any], after: Mapping[str, Any]) -> str:
    """What differs between two :meth:`Study.content` records, in words (the first three)."""
    changes = []
    if before.get("model_version") != after.get("model_version"):
        changes.append(
            f"spinbeam's model version changed from {before.get('model_version')} to "
            f"{after.get('model_version')}"
        )
    given = before.get("source") != after.get("source")
    parts = [("source", "the base's"), ("set", "the fixed"), ("axes", "the axis")]
    if not given:  # the base as given is the same: a default or a preset changed
        parts.insert(1, ("base", "the base case's"))
    for part, what in parts:
        old, new = dict(before.get(part, {})), dict(after.get(part, {}))
        for key in sorted(set(old) | set(new)):
            a, b = old.get(key, _UNSET), new.get(key, _UNSET)
            if a != b:
                if isinstance(a, dict) or isinstance(b, dict):
                    changes.append(f"{what} {key} names a file whose content changed")
                elif part == "axes":
                    changes.append(f"{what} {key} has other values")
                else:
                    changes.append(f"{what} {key} changed from {_short(a)} to {_short(b)}")
    if before.get("histories") != after.get("histories"):
        changes.append("the stored histories changed")
    if not changes:
        return "it holds another study"
    more = f" and {len(changes) - 3} more" if len(changes) > 3 else ""
    return "; ".join(changes[:3]) + more


_UNSET = object()


def _short(value: Any) -> str:
    if value is _UNSET:
        return "(not set)"
    text = repr(value)
    return text if len(text) <= 40 else text[:39] + "…"


def load_study(source: str | Path | Mapping[str, Any], *, max_cases: int = MAX_CASES) -> Study:
    """Read and validate a study file (path) or dict of the same structure.

    Parameters
    ----------
    source
        A study file (path) or a dict of the same structure.
    max_cases
        The largest study accepted.
    """
    folder: Path | None = None
    text = ""
    if isinstance(source, str | Path):
        path = Path(source)
        data, folder = read_toml(path, key="study")
        text = path.read_text(encoding="utf-8")
    elif isinstance(source, Mapping):
        data = dict(source)
        text = json.dumps(data, sort_keys=True, default=str)
    else:
        raise ConfigError("study", "a path to a TOML study file or a dict", type(source).__name__)
    for name in data:
        if name not in _TOP:
            close = difflib.get_close_matches(str(name), _TOP, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError(
                str(name), "one of base, [set], [axes], [simulation], [output], [design]" + hint
            )
    if "base" not in data:
        raise ConfigError("base", "a preset name or a config file (the key is missing)")
    base = data["base"]
    base_is_file = False
    if isinstance(base, str):
        if base not in preset_names():
            candidate = Path(base) if folder is None or Path(base).is_absolute() else folder / base
            if not candidate.is_file():
                raise ConfigError(
                    "base",
                    "a preset (" + ", ".join(preset_names()) + ") or an existing config file",
                    base,
                )
            base_is_file = True
    elif not isinstance(base, Mapping):
        raise ConfigError("base", "a preset name, a config file or a config dict", base)
    keys = {**dotted_keys(), **design_keys()}
    fixed: dict[str, Any] = {}
    for section in ("set", "simulation", "design"):
        table = data.get(section, {})
        if not isinstance(table, Mapping):
            raise ConfigError(section, f"a table [{section}] of keys", table)
        for name, value in table.items():
            dotted = name if section == "set" else f"{section}.{name}"
            if dotted not in keys:
                close = difflib.get_close_matches(dotted, list(keys), n=1)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                what = "a design key" if section == "design" else "a config key"
                raise ConfigError(f'{section}."{name}"', what + hint)
            fixed[dotted] = value
    raw_axes = data.get("axes", {})
    if not isinstance(raw_axes, Mapping):
        raise ConfigError("axes", "a table [axes] of key = values", raw_axes)
    axes: dict[str, list[Any]] = {}
    for name, spec in raw_axes.items():
        if name in _FIXED_KEYS:
            raise ConfigError(_axis_key(str(name)), _FIXED_KEYS[name])
        if name not in keys:
            close = difflib.get_close_matches(str(name), list(keys), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError(_axis_key(str(name)), "a config key" + hint)
        if name in fixed:
            raise ConfigError(_axis_key(name), "a key that is not also fixed in [set]")
        axes[name] = _axis(name, spec, keys[name])
    output = data.get("output", {})
    if not isinstance(output, Mapping):
        raise ConfigError("output", "a table [output]", output)
    for name in output:
        if name != "histories":
            raise ConfigError(f"output.{name}", "the key histories")
    histories = check_signal_names(output.get("histories", []), "output.histories")
    if histories and any(k in axes for k in ("simulation.t_end", "simulation.dt")):
        raise ConfigError(
            "output.histories",
            "a common output grid (simulation.t_end and simulation.dt cannot be axes when "
            "histories are stored)",
        )
    study = Study(
        base=dict(base) if isinstance(base, Mapping) else base,
        fixed=fixed,
        axes=axes,
        histories=tuple(histories),
        folder=str(folder) if folder is not None else None,
        text=text,
        max_cases=max_cases,
        base_is_file=base_is_file,
        _keys=keys,
    )
    if study.size > max_cases:
        raise ConfigError(
            "axes",
            f"a study of at most {max_cases} cases (raise the limit with --max-cases)",
            f"{study.size} cases",
        )
    study.base_case()  # the base and the fixed keys make a valid case with some axis values
    if histories:
        steps = study.base_case().simulation.output_times().size
        if study.size * steps > 5e9:
            raise ConfigError(
                "output.histories",
                "at most 5e9 stored samples (fewer cases, a coarser simulation.dt or no histories)",
                f"{study.size * steps:.3g}",
            )
    return study

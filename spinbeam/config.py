"""TOML files and dicts → validated :class:`~spinbeam.inputs.Case`.

The accepted keys are defined once, in :data:`SCHEMA`; it drives the validation, the error
messages and the key-by-key reference in ``docs/config.md`` (regenerate it with
``python -m spinbeam.config > docs/config.md``; a test keeps the two in step).

Layers, later winning: a preset (``preset = "paper-hL0.10"`` at the top level), the file or
dict, then overrides (the command line's ``--drive``, ``--dt``, …). Keys that are
alternatives of each other (``beam.height``/``beam.area_moment``, ``tip.mass``/
``tip.mass_ratio``, …) replace each other across layers, and a new ``maneuver.profile``
discards the earlier layer's maneuver keys.

Every error is a :class:`~spinbeam.errors.ConfigError` naming the key and what it expects.

Examples
--------
>>> from spinbeam.config import load_config
>>> case = load_config({"preset": "paper-hL0.10", "beam": {"height": 0.00725},
...                     "model": {"drive": "torque", "variant": "linear"}})
>>> round(case.beam.height / case.beam.length, 3), case.model.drive, case.model.variant
(0.01, 'torque', 'linear')
>>> load_config({"beam": {"lenght": 1.0}})
Traceback (most recent call last):
...
spinbeam.errors.ConfigError: beam.lenght: expected a key of [beam] (did you mean 'length'?)
"""

from __future__ import annotations

import copy
import difflib
import math
import sys
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from spinbeam.errors import ConfigError
from spinbeam.inputs import (
    BENDING,
    DRIVES,
    MAX_TERMS,
    METHODS,
    VARIANTS,
    Beam,
    Case,
    Hub,
    ModelOptions,
    SimulationOptions,
    Tip,
    check_bool,
    check_choice,
    check_finite,
    check_int,
    check_number,
)
from spinbeam.maneuvers import ConstantRate, FunctionManeuver, Maneuver, Quintic, SpinUp, Table

__all__ = ["SCHEMA", "case_to_dict", "config_reference", "load_config"]


@dataclass(frozen=True)
class Key:
    """One config key: its type, unit, default and meaning."""

    name: str
    kind: str  # number, nonneg, int, bool, choice, str, path, list, callable
    unit: str = ""
    default: Any = None
    help: str = ""
    choices: tuple[str, ...] = ()
    required: bool = False
    profiles: tuple[str, ...] = ()  # maneuver keys: which profiles use them


PROFILES = ("quintic", "constant", "spin-up", "table", "callable")

SCHEMA: dict[str, tuple[Key, ...]] = {
    "": (
        Key(
            "preset",
            "str",
            default=None,
            help="Start from a named case (`spinbeam presets` lists them); later keys override it.",
        ),
        Key("name", "str", default="", help="A label for the case (used in captions)."),
    ),
    "beam": (
        Key("length", "number", "m", required=True, help="Beam length L."),
        Key("youngs_modulus", "number", "Pa", required=True, help="Young's modulus E."),
        Key(
            "shear_modulus",
            "number",
            "Pa",
            help="Shear modulus G; required unless `model.shear = false`.",
        ),
        Key("shear_coefficient", "number", "", 5.0 / 6.0, "Timoshenko shear coefficient κ."),
        Key("density", "number", "kg/m^3", required=True, help="Density ρ."),
        Key("area", "number", "m^2", required=True, help="Cross-section area A."),
        Key(
            "height",
            "number",
            "m",
            help="Section height h in the bending plane; sets I = A h²/12. Give this or "
            "`area_moment`.",
        ),
        Key(
            "area_moment",
            "number",
            "m^4",
            help="Second moment of area I about the bending axis. Give this or `height`.",
        ),
    ),
    "hub": (
        Key("inertia", "nonneg", "kg m^2", 0.0, "Hub inertia I_h about the spin axis."),
        Key("radius", "nonneg", "m", 0.0, "Hub radius R: the beam root sits at x = R."),
    ),
    "tip": (
        Key("mass", "nonneg", "kg", 0.0, "Tip body mass m_t (centre at the tip)."),
        Key("mass_ratio", "nonneg", "", None, help="Alternative to `mass`: m_t / (ρ A L)."),
        Key(
            "rotary_inertia",
            "nonneg",
            "kg m^2",
            0.0,
            help="Tip body rotary inertia J_t about its centre.",
        ),
        Key(
            "rotary_inertia_ratio",
            "nonneg",
            "",
            None,
            help="Alternative to `rotary_inertia`: J_t / (ρ A L³).",
        ),
    ),
    "model": (
        Key(
            "variant",
            "choice",
            "",
            "paper",
            help="`linear`: no θ̇² terms; `softening`: spin softening only; `paper`: "
            "softening + geometric stiffening (the paper's eqs. 29/30); `full`: `paper` + "
            "deformation-dependent hub inertia.",
            choices=VARIANTS,
        ),
        Key(
            "drive",
            "choice",
            "",
            "velocity",
            help="`torque`: hub torque prescribed; `velocity`: hub angle prescribed.",
            choices=DRIVES,
        ),
        Key("terms", "int", "", 12, f"Ritz terms n per field (1 to {MAX_TERMS})."),
        Key(
            "trial_functions",
            "choice",
            "",
            "legendre",
            help="Trial-function family: `legendre`, `modes` (exact non-rotating modes, the "
            "paper's basis) or `monomial`.",
            choices=("legendre", "modes", "monomial"),
        ),
        Key(
            "bending",
            "choice",
            "",
            "in-plane",
            help="Bending in the plane of rotation (the paper) or out of it (flapwise).",
            choices=BENDING,
        ),
        Key(
            "shear",
            "bool",
            "",
            True,
            help="Timoshenko shear deformation; `false`: Euler-Bernoulli (ψ = w').",
        ),
        Key("rotary_inertia", "bool", "", True, "Rotary inertia ρI of the beam sections."),
        Key(
            "quadrature_points",
            "int",
            "",
            None,
            "Gauss points for the integrals (default 2n + 24).",
        ),
    ),
    "maneuver": (
        Key(
            "profile",
            "choice",
            "",
            None,
            help="`quintic`: rest-to-rest (paper eq. 31); `constant`: constant rate; "
            "`spin-up`: Kane et al. 1987; `table`: CSV time series; `callable`: a "
            "Python function (dict configs only).",
            choices=PROFILES,
        ),
        Key(
            "angle",
            "number*",
            "rad",
            math.pi / 2,
            "Quintic: total angle θ_f.",
            profiles=("quintic",),
        ),
        Key(
            "duration",
            "number",
            "s",
            None,
            help="Quintic: maneuver time t_c (default 0.1); spin-up: T_s (required).",
            profiles=("quintic", "spin-up"),
        ),
        Key(
            "rate",
            "number*",
            "rad/s",
            None,
            help="Constant: the rate; spin-up: the final rate Ω_s (both required).",
            profiles=("constant", "spin-up"),
        ),
        Key(
            "file",
            "path",
            "",
            None,
            help="Table: CSV with a header row `t,theta` (velocity drive) or `t,torque` "
            "(torque drive); a relative path is taken from the config file's folder.",
            profiles=("table",),
        ),
        Key(
            "quantity",
            "choice",
            "",
            None,
            help="Table/callable: `theta` or `torque` (default: what the drive needs).",
            choices=("theta", "torque"),
            profiles=("table", "callable"),
        ),
        Key(
            "times",
            "list",
            "s",
            None,
            "Table given inline (dict configs): sample times.",
            profiles=("table",),
        ),
        Key("values", "list", "", None, "Table given inline: the samples.", profiles=("table",)),
        Key(
            "function",
            "callable",
            "",
            None,
            help="Callable (dict configs): f(t) -> (θ, θ̇, θ̈) or M.",
            profiles=("callable",),
        ),
        Key(
            "initial_rate",
            "number*",
            "rad/s",
            0.0,
            "Callable, torque drive: θ̇(0).",
            profiles=("callable",),
        ),
        Key(
            "breakpoints",
            "list",
            "s",
            None,
            "Callable: times where it is not smooth.",
            profiles=("callable",),
        ),
    ),
    "simulation": (
        Key("t_end", "number", "s", 0.5, "End of the simulated span (starts at 0)."),
        Key("dt", "number", "s", 1e-4, "Output step."),
        Key(
            "method",
            "choice",
            "",
            "etd",
            help="`etd`: exponential integrator, exact for the linear part (fast); `radau`: "
            "SciPy Radau on the full system (slow; for checks).",
            choices=METHODS,
        ),
        Key(
            "rtol",
            "number",
            "",
            1e-6,
            "Step-control tolerance relative to the largest response so far.",
        ),
        Key(
            "small_deflection_limit",
            "number",
            "",
            0.1,
            help="Warn when max |w(L)| exceeds this fraction of L.",
        ),
        Key(
            "divergence_limit",
            "number",
            "",
            100.0,
            help="Stop and report divergence when |w(L)| exceeds this multiple of L.",
        ),
        Key("max_steps", "int", "", 2_000_000, "Integrator step budget."),
    ),
}

_ALTERNATIVES = {
    "beam": (("height", "area_moment"),),
    "tip": (("mass", "mass_ratio"), ("rotary_inertia", "rotary_inertia_ratio")),
}


def _keys(section: str) -> dict[str, Key]:
    return {k.name: k for k in SCHEMA[section]}


def _unknown(section: str, name: str) -> ConfigError:
    known = list(_keys(section))
    close = difflib.get_close_matches(name, known, n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else " (" + ", ".join(known) + ")"
    where = f"[{section}]" if section else "the top level"
    dotted = f"{section}.{name}" if section else name
    return ConfigError(dotted, f"a key of {where}{hint}")


def _check_structure(data: Mapping[str, Any]) -> None:
    for name, value in data.items():
        if name in SCHEMA and name:
            if not isinstance(value, Mapping):
                raise ConfigError(name, f"a table [{name}] of keys", value)
            known = _keys(name)
            for key in value:
                if key not in known:
                    raise _unknown(name, key)
        elif name not in _keys(""):
            sections = [s for s in SCHEMA if s]
            close = difflib.get_close_matches(name, [*sections, "preset", "name"], n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError(
                name,
                "one of the sections " + ", ".join(sections) + " or the keys preset, name" + hint,
            )


def _merge(base: dict[str, Any], top: Mapping[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(base)
    for name, value in top.items():
        if not (name in SCHEMA and name):
            out[name] = value
            continue
        section = dict(out.get(name, {}))
        for group in _ALTERNATIVES.get(name, ()):
            if any(k in value for k in group):
                for k in group:
                    section.pop(k, None)
        if name == "maneuver" and "profile" in value and value["profile"] != section.get("profile"):
            section = {}
        section.update(value)
        out[name] = section
    return out


def _number(section: dict[str, Any], dotted: str, key: Key) -> Any:
    name = key.name
    if name not in section:
        return key.default
    value = section[name]
    if key.kind == "number":
        return check_number(dotted, value, unit=key.unit)
    if key.kind == "nonneg":
        return check_number(dotted, value, strict=False, unit=key.unit)
    if key.kind == "number*":  # any finite number
        return check_finite(dotted, value, unit=key.unit)
    if key.kind == "int":
        return (
            check_int(dotted, value, minimum=1, maximum=10**9)
            if name != "terms"
            else check_int(dotted, value, minimum=1, maximum=MAX_TERMS)
        )
    if key.kind == "bool":
        return check_bool(dotted, value)
    if key.kind == "choice":
        return check_choice(dotted, value, key.choices)
    if key.kind in ("str", "path"):
        if not isinstance(value, str) or (key.kind == "path" and not value):
            raise ConfigError(dotted, "a string" if key.kind == "str" else "a file path", value)
        return value
    if key.kind == "list":
        if isinstance(value, str | bytes) or not hasattr(value, "__len__"):
            raise ConfigError(dotted, "a list of numbers", value)
        try:
            numbers = [float(x) for x in value]
        except (TypeError, ValueError):
            raise ConfigError(dotted, "a list of numbers", value) from None
        if not all(math.isfinite(x) for x in numbers):
            raise ConfigError(dotted, "finite numbers (found NaN or infinity)")
        return numbers
    if key.kind == "callable":
        if not callable(value):
            raise ConfigError(dotted, "a Python callable", value)
        return value
    raise AssertionError(key.kind)  # pragma: no cover


def _section(data: Mapping[str, Any], name: str) -> dict[str, Any]:
    raw = data.get(name, {})
    return {
        key.name: _number(dict(raw), f"{name}.{key.name}", key)
        for key in SCHEMA[name]
        if key.name in raw or key.default is not None
    }


def _required(values: dict[str, Any], section: str, names: tuple[str, ...]) -> None:
    for name in names:
        if values.get(name) is None:
            unit = _keys(section)[name].unit
            raise ConfigError(
                f"{section}.{name}",
                "a value" + (f" ({unit})" if unit else "") + " (the key is missing)",
            )


def _beam(data: Mapping[str, Any], shear: bool) -> Beam:
    v = _section(data, "beam")
    _required(v, "beam", ("length", "youngs_modulus", "density", "area"))
    if "height" in v and "area_moment" in v:
        raise ConfigError("beam.height", "either beam.height or beam.area_moment, not both")
    if "height" not in v and "area_moment" not in v:
        raise ConfigError(
            "beam.height", "beam.height (m) or beam.area_moment (m^4) (both are missing)"
        )
    if shear and v.get("shear_modulus") is None:
        raise ConfigError(
            "beam.shear_modulus",
            "a value (Pa) when model.shear = true (or set model.shear = false for Euler-Bernoulli)",
        )
    area_moment = v["area_moment"] if "area_moment" in v else v["area"] * v["height"] ** 2 / 12.0
    return Beam(
        length=v["length"],
        youngs_modulus=v["youngs_modulus"],
        shear_modulus=v.get("shear_modulus"),
        density=v["density"],
        area=v["area"],
        area_moment=area_moment,
        shear_coefficient=v["shear_coefficient"],
    )


def _tip(data: Mapping[str, Any], beam: Beam) -> Tip:
    v = _section(data, "tip")
    raw = data.get("tip", {})
    for a, b in _ALTERNATIVES["tip"]:
        if a in raw and b in raw:
            raise ConfigError(f"tip.{a}", f"either tip.{a} or tip.{b}, not both")
    mass = v["mass_ratio"] * beam.mass if "mass_ratio" in raw else v["mass"]
    inertia = (
        v["rotary_inertia_ratio"] * beam.mass * beam.length**2
        if "rotary_inertia_ratio" in raw
        else v["rotary_inertia"]
    )
    return Tip(mass=mass, rotary_inertia=inertia)


def _maneuver(data: Mapping[str, Any], drive: str, base: Path | None) -> Maneuver | None:
    raw = dict(data.get("maneuver", {}))
    if not raw:
        return None
    if "profile" not in raw:
        raise ConfigError(
            "maneuver.profile", "one of " + ", ".join(map(repr, PROFILES)) + " (the key is missing)"
        )
    profile = check_choice("maneuver.profile", raw["profile"], PROFILES)
    keys = _keys("maneuver")
    for name in raw:
        if name != "profile" and profile not in keys[name].profiles:
            takes = [k.name for k in SCHEMA["maneuver"] if profile in k.profiles]
            raise ConfigError(
                f"maneuver.{name}",
                f"a key of profile '{profile}' (it takes " + ", ".join(takes) + ")",
            )
    v = {k: _number(raw, f"maneuver.{k}", keys[k]) for k in raw if k != "profile"}
    wanted = "theta" if drive == "velocity" else "torque"
    if profile == "quintic":
        return Quintic(angle=v.get("angle", math.pi / 2), duration=v.get("duration", 0.1))
    if profile == "constant":
        _required(v, "maneuver", ("rate",))
        return ConstantRate(rate=v["rate"])
    if profile == "spin-up":
        _required(v, "maneuver", ("rate", "duration"))
        return SpinUp(rate=v["rate"], duration=v["duration"])
    quantity = v.get("quantity") or wanted
    if quantity != wanted:
        raise ConfigError("maneuver.quantity", f"'{wanted}' for model.drive = '{drive}'", quantity)
    if profile == "table":
        if "file" in v:
            if "times" in v or "values" in v:
                raise ConfigError("maneuver.file", "either a file or times/values, not both")
            path = Path(v["file"]).expanduser()
            if not path.is_absolute() and base is not None:
                path = base / path
            table = Table.from_csv(path, quantity=quantity)
            return table
        _required(v, "maneuver", ("times", "values"))
        return Table(times=tuple(v["times"]), values=tuple(v["values"]), quantity=quantity)
    _required(v, "maneuver", ("function",))
    return FunctionManeuver(
        function=v["function"],
        quantity=quantity,
        initial_rate_value=v.get("initial_rate", 0.0),
        breakpoint_times=tuple(v.get("breakpoints") or ()),
    )


def _read(source: str | Path) -> tuple[dict[str, Any], Path]:
    path = Path(source)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError("--config", "an existing TOML file", str(path)) from None
    except OSError as exc:
        raise ConfigError("--config", "a readable TOML file", f"{path}: {exc}") from None
    try:
        return tomllib.loads(text), path.resolve().parent
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(str(path), "valid TOML", str(exc)) from None


def load_config(
    source: str | Path | Mapping[str, Any], overrides: Mapping[str, Any] | None = None
) -> Case:
    """Validate a TOML file (path) or dict, apply ``overrides``, return a :class:`Case`.

    Raises
    ------
    ConfigError
        For any unknown key, wrong type, missing or out-of-range value; the message names
        the key and what is expected.
    """
    from spinbeam.presets import preset as named_preset

    base: Path | None = None
    if isinstance(source, str | Path):
        data, base = _read(source)
    elif isinstance(source, Mapping):
        data = dict(source)
    else:
        raise ConfigError("config", "a path to a TOML file or a dict", type(source).__name__)
    _check_structure(data)
    if overrides:
        _check_structure(overrides)
    layers: dict[str, Any] = {}
    name = data.get("preset", (overrides or {}).get("preset"))
    if name is not None:
        if not isinstance(name, str):
            raise ConfigError("preset", "a preset name (a string)", name)
        layers = case_to_dict(named_preset(name))
    merged = _merge(layers, {k: v for k, v in data.items() if k != "preset"})
    if overrides:
        merged = _merge(merged, overrides)
    model = ModelOptions(**_section(merged, "model"))
    beam = _beam(merged, model.shear)
    tip = _tip(merged, beam)
    hub = Hub(**_section(merged, "hub"))
    maneuver = _maneuver(merged, model.drive, base)
    if maneuver is not None and not maneuver.supports(model.drive):
        raise ConfigError(
            "maneuver", f"a profile for model.drive = '{model.drive}'", maneuver.describe()
        )
    simulation = SimulationOptions(**_section(merged, "simulation"))
    label = merged.get("name", "")
    if not isinstance(label, str):
        raise ConfigError("name", "a string", label)
    return Case(
        beam=beam,
        hub=hub,
        tip=tip,
        model=model,
        maneuver=maneuver,
        simulation=simulation,
        name=label,
    )


def case_to_dict(case: Case) -> dict[str, Any]:
    """The config dict of ``case``; :func:`load_config` turns it back into an equal case
    (a callable maneuver is kept as the callable)."""
    b, m, s = case.beam, case.model, case.simulation
    beam = {
        "length": b.length,
        "youngs_modulus": b.youngs_modulus,
        "shear_coefficient": b.shear_coefficient,
        "density": b.density,
        "area": b.area,
        "area_moment": b.area_moment,
    }
    if b.shear_modulus is not None:
        beam["shear_modulus"] = b.shear_modulus
    model: dict[str, Any] = {
        "variant": m.variant,
        "drive": m.drive,
        "terms": m.terms,
        "trial_functions": m.trial_functions,
        "bending": m.bending,
        "shear": m.shear,
        "rotary_inertia": m.rotary_inertia,
    }
    if m.quadrature_points is not None:
        model["quadrature_points"] = m.quadrature_points
    out: dict[str, Any] = {
        "name": case.name,
        "beam": beam,
        "hub": {"inertia": case.hub.inertia, "radius": case.hub.radius},
        "tip": {"mass": case.tip.mass, "rotary_inertia": case.tip.rotary_inertia},
        "model": model,
        "simulation": {
            "t_end": s.t_end,
            "dt": s.dt,
            "method": s.method,
            "rtol": s.rtol,
            "small_deflection_limit": s.small_deflection_limit,
            "divergence_limit": s.divergence_limit,
            "max_steps": s.max_steps,
        },
    }
    man = case.maneuver
    if isinstance(man, Quintic):
        out["maneuver"] = {"profile": "quintic", "angle": man.angle, "duration": man.duration}
    elif isinstance(man, ConstantRate):
        out["maneuver"] = {"profile": "constant", "rate": man.rate}
    elif isinstance(man, SpinUp):
        out["maneuver"] = {"profile": "spin-up", "rate": man.rate, "duration": man.duration}
    elif isinstance(man, Table):
        out["maneuver"] = (
            {"profile": "table", "file": man.source, "quantity": man.quantity}
            if man.source
            else {
                "profile": "table",
                "times": list(man.times),
                "values": list(man.values),
                "quantity": man.quantity,
            }
        )
    elif isinstance(man, FunctionManeuver):
        out["maneuver"] = {
            "profile": "callable",
            "function": man.function,
            "quantity": man.quantity,
            "initial_rate": man.initial_rate_value,
            "breakpoints": list(man.breakpoint_times),
        }
    return out


def config_reference() -> str:
    """The key-by-key reference of :data:`SCHEMA` as Markdown."""
    lines = ["<!-- generated by `python -m spinbeam.config`; edit spinbeam/config.py -->", ""]
    for section, keys in SCHEMA.items():
        title = f"`[{section}]`" if section else "Top level"
        lines += [f"### {title}", "", "| key | unit | default | meaning |", "|---|---|---|---|"]
        for k in keys:
            if k.required:
                default = "required"
            elif k.default is None:
                default = "—"
            elif isinstance(k.default, bool):
                default = str(k.default).lower()
            elif isinstance(k.default, float) and k.default == 5.0 / 6.0:
                default = "5/6"
            elif isinstance(k.default, float) and k.default == math.pi / 2:
                default = "π/2"
            elif isinstance(k.default, str):
                default = f'"{k.default}"' if k.default else '""'
            else:
                default = f"{k.default:g}" if isinstance(k.default, float) else str(k.default)
            meaning = k.help
            if k.choices:
                meaning += " Allowed: " + ", ".join(f'"{c}"' for c in k.choices) + "."
            lines.append(f"| `{k.name}` | {k.unit or '—'} | {default} | {meaning} |")
        lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover
    sys.stdout.write(config_reference())

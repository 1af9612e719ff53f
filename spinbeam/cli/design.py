"""``spinbeam design``: a maneuver that leaves the beam still (docs/maneuver-design.md)."""

from __future__ import annotations

import argparse
import json
import math

from spinbeam.checks import Param, params
from spinbeam.cli.base import (
    COMMANDS,
    Command,
    RunFiles,
    add_case_options,
    load_case,
    param_type,
)
from spinbeam.maneuver_design import (
    BASES_OF_FREQUENCY,
    DEFAULT_VERIFY,
    METHODS,
    DesignSettings,
)
from spinbeam.profiles import BASES
from spinbeam.registry import VARIANTS

#: The design keys' declarations (the same checks as a study's ``[design]`` section).
KEYS = {name: p for name, (_f, p) in params(DesignSettings).items()}


def _choice(name: str, choices: tuple[str, ...]) -> Param:
    return Param(kind="choice", choices=choices, help=name)


def _variants(text: str) -> tuple[str, ...]:
    names = tuple(v.strip() for v in text.split(",") if v.strip())
    for n in names or ("",):
        param_type(Param(kind="choice", choices=VARIANTS.names, aliases=VARIANTS.aliases),
                   "--verify")(n)  # fmt: skip
    return names


def arguments(sub: argparse.ArgumentParser) -> None:
    add_case_options(sub)
    sub.add_argument("--out", required=True, metavar="DIR", help="output folder")
    sub.add_argument(
        "--method",
        type=param_type(KEYS["method"], "--method"),
        default="optimal",
        metavar="{" + ",".join(METHODS) + "}",
        help="optimal (default: least vibration in the design variant) or an input shaper",
    )
    sub.add_argument(
        "--design-variant",
        type=param_type(KEYS["variant"], "--design-variant"),
        default=None,
        metavar="VARIANT",
        help="the model it is designed on (default: the case's variant)",
    )
    sub.add_argument("--angle", type=param_type(KEYS["angle"], "--angle"), metavar="RAD",
                     help="θ_f (default: the case's maneuver angle)")  # fmt: skip
    sub.add_argument("--duration", type=param_type(KEYS["duration"], "--duration"), metavar="S",
                     help="maneuver time t_c (default: the case's)")  # fmt: skip
    sub.add_argument("--min-time", action="store_true",
                     help="the shortest maneuver whose residual is at most --residual")  # fmt: skip
    sub.add_argument("--residual", type=param_type(KEYS["residual"], "--residual"), metavar="M",
                     help="the residual |w(L)| to reach (m)")  # fmt: skip
    for flag, unit in (("--max-torque", "N m"), ("--max-rate", "rad/s"),
                       ("--max-acceleration", "rad/s²")):  # fmt: skip
        key = flag[2:].replace("-", "_")
        sub.add_argument(flag, type=param_type(KEYS[key], flag), metavar="X",
                         help=f"limit of the designed maneuver ({unit})")  # fmt: skip
    sub.add_argument(
        "--base",
        type=param_type(KEYS["base"], "--base"),
        default="quintic",
        metavar="{" + ",".join(BASES) + "}",
        help="shapers: the base command (default quintic)",
    )
    sub.add_argument(
        "--basis",
        type=param_type(KEYS["basis"], "--basis"),
        default=None,
        metavar="{" + ",".join(BASES_OF_FREQUENCY) + "}",
        help="shapers: the frequencies designed at (default: clamped for the velocity drive, "
        "free for the torque drive)",
    )
    sub.add_argument("--modes", type=param_type(KEYS["modes"], "--modes"), default=1, metavar="K",
                     help="shapers: the number of modes shaped (default 1)")  # fmt: skip
    sub.add_argument("--tolerance", type=param_type(KEYS["tolerance"], "--tolerance"), default=0.05,
                     metavar="V", help="ei: the vibration allowed at the design frequency "
                     "(default 0.05)")  # fmt: skip
    sub.add_argument("--robust", type=param_type(KEYS["robust"], "--robust"), default=0.0,
                     metavar="DELTA", help="optimal: insensitive to a frequency error of ±DELTA "
                     "(e.g. 0.1)")  # fmt: skip
    sub.add_argument("--coefficients", type=param_type(KEYS["coefficients"], "--coefficients"),
                     default=None, metavar="N",
                     help="optimal: the correction's coefficients (12; 20 --robust)")  # fmt: skip
    sub.add_argument(
        "--verify",
        type=_variants,
        default=DEFAULT_VERIFY,
        metavar="V,V,...",
        help="the variants the design is verified in (default " + ",".join(DEFAULT_VERIFY) + ")",
    )
    sub.add_argument(
        "--sensitivity",
        type=param_type(_choice("sensitivity", ("frequency", "tip_mass")), "--sensitivity"),
        default="frequency",
        metavar="{frequency,tip_mass}",
        help="the parameter of sensitivity.png (default frequency: ±30 %%)",
    )
    sub.add_argument("--force", action="store_true", help="replace a folder that holds other files")
    sub.add_argument("--quiet", action="store_true", help="print nothing on success")


def run(args: argparse.Namespace) -> int:
    files = RunFiles()
    out = files.folder("--out", args.out, force=args.force)
    case = load_case(args)
    files.case(args, case)
    files.check()
    d = DesignSettings(
        method=args.method,
        variant=args.design_variant,
        angle=args.angle,
        duration=args.duration,
        min_time=args.min_time,
        residual=args.residual,
        max_torque=args.max_torque,
        max_rate=args.max_rate,
        max_acceleration=args.max_acceleration,
        base=args.base,
        basis=args.basis,
        modes=args.modes,
        tolerance=args.tolerance,
        robust=args.robust,
        coefficients=args.coefficients,
    ).design(case)
    written = d.save(out, variants=args.verify, force=args.force, sensitivity=args.sensitivity)
    if not args.quiet:
        summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
        print(repr(d))
        print(f"{'maneuver':<22}" + "".join(f" {v + ' (mm)':>14}" for v in args.verify))
        for name, entry in summary["maneuvers"].items():
            cells = []
            for v in args.verify:
                r = entry["verified"][v]
                value = r["residual_after"]
                ok = r["status"] == "ok" and value is not None and math.isfinite(value)
                cells.append(f" {1e3 * value:>14.4g}" if ok else f" {r['status']:>14}")
            print(f"{name:<22}" + "".join(cells))
        print("residual |w(L)| over the 10 first periods after the maneuver; wrote "
              + ", ".join(str(p) for p in written))  # fmt: skip
    return 0


COMMAND = COMMANDS.register(
    "design",
    Command(
        "design", "a maneuver that leaves the beam still (docs/maneuver-design.md)", arguments, run
    ),
)

"""``spinbeam design``: a maneuver that leaves the beam still (docs/maneuver-design.md)."""

from __future__ import annotations

import argparse
import json
import math

from spinbeam.analyses.design import DEFAULT_VERIFY, DesignSettings
from spinbeam.cli.base import (
    COMMANDS,
    Command,
    RunFiles,
    add_case_options,
    load_case,
    param_type,
)
from spinbeam.core.checks import Param, params
from spinbeam.core.registry import VARIANTS


def _choice(name: str, choices: tuple[str, ...]) -> Param:
    return Param(kind="choice", choices=choices, help=name)


def _variants(text: str) -> tuple[str, ...]:
    names = tuple(v.strip() for v in text.split(",") if v.strip())
    for n in names or ("",):
        param_type(Param(kind="choice", choices=VARIANTS.names, aliases=VARIANTS.aliases),
                   "--verify")(n)  # fmt: skip
    return names


#: Command-line flags whose name is not the key's (``--name-with-dashes``).
FLAGS = {"variant": "--design-variant"}
#: Metavars of the value options (a choice shows its choices).
METAVARS = {"angle": "RAD", "duration": "S", "residual": "M", "modes": "K",
            "tolerance": "V", "robust": "DELTA", "coefficients": "N"}  # fmt: skip


def _flag(name: str) -> str:
    return FLAGS.get(name, "--" + name.replace("_", "-"))


def arguments(sub: argparse.ArgumentParser) -> None:
    add_case_options(sub)
    sub.add_argument("--out", required=True, metavar="DIR", help="output folder")
    # the design keys, one option each, from their declarations (DesignSettings)
    for name, (f, p) in params(DesignSettings).items():
        flag = _flag(name)
        help_text = p.help_text().replace("%", "%%") + (f" ({p.unit})" if p.unit else "")
        if p.kind == "bool":
            sub.add_argument(flag, dest=name, action="store_true", help=help_text)
            continue
        if f.default is not None:
            help_text += f" Default: {f.default}."
        if p.kind == "choice":
            metavar = "{" + ",".join(p.choice_list()) + "}"
        else:
            metavar = METAVARS.get(name, "X")
        sub.add_argument(flag, dest=name, type=param_type(p, flag), default=f.default,
                         metavar=metavar, help=help_text)  # fmt: skip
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
    settings = DesignSettings(**{name: getattr(args, name) for name in params(DesignSettings)})
    d = settings.design(case)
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

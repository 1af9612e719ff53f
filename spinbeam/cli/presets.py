"""``spinbeam presets``: the named cases."""

from __future__ import annotations

import argparse

from spinbeam.cli.base import COMMANDS, Command
from spinbeam.inputs.presets import describe_preset, preset_names


def arguments(sub: argparse.ArgumentParser) -> None:
    """No arguments."""


def run(args: argparse.Namespace) -> int:
    for name in preset_names():
        print(f"{name:<14} {describe_preset(name)}")
    return 0


COMMAND = COMMANDS.register("presets", Command("presets", "list the named cases", arguments, run))

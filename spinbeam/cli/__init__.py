"""The ``spinbeam`` command line: one module per command.

Each command module (``simulate``, ``paper``, ``modes``, ``report``, ``animate``,
``linearize``, ``converge``, ``sweep``, ``stiffening``, ``presets``) declares its arguments
and its run function and registers a :class:`~spinbeam.cli.base.Command` in
:data:`~spinbeam.cli.base.COMMANDS`; :mod:`spinbeam.cli.app` builds the parser from that
table. A plug-in (entry-point group ``spinbeam.plugins``) adds a command by registering one.

Flags have one meaning each: ``--terms`` is the number of Ritz terms, ``--count`` the number of
modes reported, ``--truncate`` the modes a linearised model keeps, ``--spin-rate`` the spin
rate Ω, ``--variant`` the model variant. Renamed flags (``--model``, ``--modes``, ``--omega``)
are refused with a one-line pointer to their new name.
"""

from spinbeam.cli.app import build_parser, load_plugins, main
from spinbeam.cli.base import COMMANDS, Command

__all__ = ["COMMANDS", "Command", "build_parser", "load_plugins", "main"]

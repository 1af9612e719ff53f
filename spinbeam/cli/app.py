"""The ``spinbeam`` command: the parser built from :data:`~spinbeam.cli.base.COMMANDS`, the
plug-ins loaded, and the exit codes set from what a command raises."""

from __future__ import annotations

import signal
import sys
import threading
import warnings
from collections.abc import Sequence
from importlib.metadata import entry_points
from typing import Any

from spinbeam.cli import (  # noqa: F401  (each module registers its command)
    animate,
    converge,
    design,
    linearize,
    modes,
    paper,
    presets,
    report,
    simulate,
    stiffening,
    sweep,
)
from spinbeam.cli.base import (
    COMMANDS,
    EXIT_FAILED,
    EXIT_INPUT,
    EXIT_OUTPUT,
    EXIT_TERMINATED,
    Parser,
)
from spinbeam.core.errors import ConfigError, SpinbeamError, printable
from spinbeam.core.version import __version__

__all__ = ["ORDER", "build_parser", "load_plugins", "main"]

#: How ``spinbeam --help`` lists the built-in commands (a plug-in's come after them).
ORDER = (
    "simulate",
    "paper",
    "modes",
    "report",
    "animate",
    "linearize",
    "converge",
    "sweep",
    "stiffening-map",
    "design",
    "presets",
)


def build_parser() -> Parser:
    """The argument parser of the ``spinbeam`` command, one sub-parser per command."""
    parser = Parser(
        prog="spinbeam",
        description="Dynamics of a flexible beam on a rotating "
        "hub (Timoshenko beam, tip body, centrifugal stiffening).",
    )
    parser.add_argument("--version", action="version", version=f"spinbeam {__version__}")
    subs = parser.add_subparsers(
        dest="command", required=True, parser_class=Parser, metavar="COMMAND"
    )
    names = [*(n for n in ORDER if n in COMMANDS), *(n for n in COMMANDS.names() if n not in ORDER)]
    for name in names:
        command = COMMANDS.get(name)
        sub = subs.add_parser(name, help=command.help, description=command.help)
        command.arguments(sub)
        sub.set_defaults(handler=command.run)
    return parser


def load_plugins() -> list[str]:
    """Import the modules of the entry-point group ``spinbeam.plugins``; their names."""
    loaded = []
    for point in entry_points(group="spinbeam.plugins"):
        try:
            point.load()
        except Exception as exc:  # a broken plug-in must not break the command
            print(f"spinbeam: warning: plug-in {point.name} failed to load: {exc}", file=sys.stderr)
        else:
            loaded.append(point.name)
    return loaded


def _escaping_streams() -> None:
    """A console that cannot encode a character (``PYTHONIOENCODING=ascii``) gets it
    escaped instead of an error after the work is done."""
    for stream in (sys.stdout, sys.stderr):
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is not None:
            try:
                reconfigure(errors="backslashreplace")
            except (ValueError, OSError):  # a closed or detached stream
                pass


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    _escaping_streams()
    load_plugins()
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version and usage errors
        return int(exc.code or 0)
    previous = _on_sigterm()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("default")
            warnings.showwarning = _show_warning
            return int(args.handler(args))
    except ConfigError as exc:
        print(f"spinbeam {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except SpinbeamError as exc:
        print(f"spinbeam {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except OSError as exc:  # writing an output failed (disk full, removed folder, ...)
        where = f" {exc.filename}" if getattr(exc, "filename", None) else ""
        print(
            f"spinbeam {args.command}: error: could not write{where}: {exc.strerror or exc}",
            file=sys.stderr,
        )
        return EXIT_OUTPUT
    except KeyboardInterrupt:
        print("spinbeam: interrupted", file=sys.stderr)
        return 130
    except _Terminated:
        print("spinbeam: terminated", file=sys.stderr)
        return EXIT_TERMINATED
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _show_warning(message: Warning | str, category: type[Warning], *args: Any, **kw: Any) -> None:
    """Warnings as one line each on stderr (no file and line of spinbeam's source)."""
    print(f"spinbeam: warning: {printable(message, 1000)}", file=sys.stderr)


class _Terminated(BaseException):
    """SIGTERM, raised where the process is so that temporary files are removed."""


def _on_sigterm() -> Any:
    """Turn SIGTERM into an exception (in the main thread); the previous handler."""
    if threading.current_thread() is not threading.main_thread():
        return None

    def handler(signum: int, frame: Any) -> None:
        raise _Terminated()

    return signal.signal(signal.SIGTERM, handler)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

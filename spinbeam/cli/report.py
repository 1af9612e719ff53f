"""``spinbeam report``: one case simulated and checked, as one self-contained HTML file."""

from __future__ import annotations

import argparse

from spinbeam.analyses.report import report_html
from spinbeam.cli.base import COMMANDS, Command, RunFiles, add_case_options, load_case
from spinbeam.outputs.io import write_text


def arguments(sub: argparse.ArgumentParser) -> None:
    add_case_options(sub)
    sub.add_argument("--out", required=True, metavar="FILE.html", help="the report")
    sub.add_argument("--quiet", action="store_true", help="print nothing on success")


def run(args: argparse.Namespace) -> int:
    files = RunFiles()
    out = files.file("--out", args.out, (".html",))
    case = load_case(args)
    files.case(args, case)
    files.check()
    assert out is not None
    write_text(out, report_html(case))
    if not args.quiet:
        print(f"wrote {out} (self-contained: open it in any browser)")
    return 0


COMMAND = COMMANDS.register(
    "report", Command("report", "a self-contained HTML report of one case", arguments, run)
)

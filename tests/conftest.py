"""Shared helpers for the spinbeam tests.

``cli`` runs the command in-process (``spinbeam.cli.main``), which is fast; ``run_cli`` runs a
real subprocess, for the few tests that need one (exit codes of the installed entry point,
signals, environment).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@dataclass
class Completed:
    returncode: int
    stdout: str
    stderr: str


def run_cli(*args: str, cwd: Path | None = None, timeout: float = 600) -> Completed:
    """Run ``python -m spinbeam ARGS`` in a subprocess and capture its output."""
    r = subprocess.run(
        [sys.executable, "-m", "spinbeam", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=timeout,
    )
    return Completed(r.returncode, r.stdout, r.stderr)


@pytest.fixture
def cli(capsys, monkeypatch):
    """Run ``spinbeam ARGS`` in this process; returns code, stdout and stderr."""
    from spinbeam.cli import main

    def run(*args: str, cwd: Path | None = None) -> Completed:
        if cwd is not None:
            monkeypatch.chdir(cwd)
        code = main([str(a) for a in args])
        captured = capsys.readouterr()
        return Completed(code, captured.out, captured.err)

    return run


@pytest.fixture(autouse=True)
def _agg_backend():
    """Plots in tests never need a display."""
    os.environ.setdefault("MPLBACKEND", "Agg")
    yield


# ------------------------------------------------------------------ stored text
#: a number as a page or a table prints it (sign, digits, optional decimals and exponent)
_NUMBER = re.compile(r"(?<![\w.])[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")

_INTEGER = re.compile(r"[-+]?\d+")


def last_digit(text: str) -> float:
    """The value of one unit in the last printed digit of the number ``text``
    (``"-7.1e-05"`` → 1e-06, ``"3.516"`` → 0.001, ``"12"`` → 1)."""
    mantissa, _, exponent = text.lower().lstrip("+-").partition("e")
    decimals = len(mantissa.split(".", 1)[1]) if "." in mantissa else 0
    return 10.0 ** ((int(exponent) if exponent else 0) - decimals)


def printed_numbers(text: str) -> list[str]:
    """The numbers printed in ``text``, as printed."""
    return _NUMBER.findall(text)


def assert_printed_equal(
    stored: str, fresh: str, *, relative: float = 0.0, absolute: float = 0.0
) -> None:
    """``fresh`` says what the committed ``stored`` says, at the precision it is printed.

    The words must be identical; each number may differ by one unit in its last printed digit
    (the larger of the two lines' units: a value on a rounding boundary prints either way
    when a new library build moves it by 1e-15), or by ``relative`` of its size where a
    number is known to carry more rounding than its digits show. Whole numbers (counts,
    mode numbers) must be equal. Never compares the last digits of a rounding-sensitive
    result exactly.
    """
    words = (_NUMBER.sub("#", stored), _NUMBER.sub("#", fresh))
    assert words[0] == words[1], (stored, fresh)
    for a, b in zip(printed_numbers(stored), printed_numbers(fresh), strict=True):
        x, y = float(a), float(b)
        if _INTEGER.fullmatch(a) and _INTEGER.fullmatch(b):  # a count or a label: exact
            assert x == y, (a, b, stored, fresh)
            continue
        unit = max(last_digit(a), last_digit(b))
        allowed = unit * (1.0 + 1e-9) + relative * max(abs(x), abs(y)) + absolute
        assert abs(x - y) <= allowed, (a, b, stored, fresh)

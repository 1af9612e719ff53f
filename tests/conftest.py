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


def _untracked() -> set[str] | None:
    """The repository's untracked, unignored paths (``None`` outside a git checkout)."""
    try:
        r = subprocess.run(
            ["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=all"],
            capture_output=True, text=True, timeout=60, check=True,
        )  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return None
    return {line[3:] for line in r.stdout.splitlines() if line.startswith("?? ")}


def pytest_sessionstart(session: pytest.Session) -> None:
    session.config.stash[_BEFORE] = _untracked()


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    """A test writes into tmp_path, never into the repository: files it left there (a
    test once wrote a local ``file:/…`` folder that was then committed) fail the run."""
    if hasattr(session.config, "workerinput"):
        return  # the controller checks once for all pytest-xdist workers
    before = session.config.stash.get(_BEFORE, None)
    after = _untracked()
    if before is None or after is None:
        return
    left = sorted(after - before)
    if left:
        shown = ", ".join(left[:5]) + (" …" if len(left) > 5 else "")
        print(f"\nthe tests left {len(left)} untracked file(s) in the repository: {shown}")
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


_BEFORE = pytest.StashKey[set[str] | None]()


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

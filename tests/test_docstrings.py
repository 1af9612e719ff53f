"""The public API's docstrings against its signatures (numpydoc's validation, as
python-control's docstring test does): every public function, class and method of
``spinbeam.__all__`` and of the documented submodules has a docstring, its Parameters section
names exactly the signature's parameters, and nothing documented is missing from it.

Gaps that predate this test are listed in ``tests/data/docstring_gaps.txt`` (one
``code name`` a line): the list may only shrink. A new gap fails, and so does a listed one
that has been fixed (remove its line). Regenerate the list with
``python tests/test_docstrings.py``.
"""

from __future__ import annotations

import inspect
import sys
from pathlib import Path

import pytest

numpydoc_validate = pytest.importorskip("numpydoc.validate")

GAPS = Path(__file__).with_name("data") / "docstring_gaps.txt"
#: numpydoc's checks this test enforces: no docstring; a parameter undocumented, documented
#: but absent, or documented out of order; a parameter without a type or description
CHECKS = ("GL08", "PR01", "PR02", "PR03", "PR07", "PR10")
MODULES = (
    "spinbeam",
    "spinbeam.results",
    "spinbeam.modal",
    "spinbeam.linearize",
    "spinbeam.studies",
    "spinbeam.maneuver_design",
)


def public_names() -> list[str]:
    """Every public function, class and method of :data:`MODULES`, once each."""
    import importlib

    names: list[str] = []
    seen: set[int] = set()
    for module_name in MODULES:
        module = importlib.import_module(module_name)
        for name in getattr(module, "__all__", []):
            obj = getattr(module, name)
            if id(obj) in seen or not (inspect.isclass(obj) or inspect.isfunction(obj)):
                continue
            seen.add(id(obj))
            full = f"{module_name}.{name}"
            names.append(full)
            if inspect.isclass(obj) and not issubclass(obj, BaseException):
                for attr, value in vars(obj).items():
                    if attr.startswith("_"):
                        continue
                    if inspect.isfunction(value) or isinstance(
                        value, property | classmethod | staticmethod
                    ):
                        names.append(f"{full}.{attr}")
    return names


def problems() -> set[str]:
    """``code name`` of every enforced check that fails."""
    found = set()
    for name in public_names():
        for code, _message in numpydoc_validate.validate(name)["errors"]:
            if code in CHECKS:
                found.add(f"{code} {name}")
    return found


def _listed() -> set[str]:
    lines = GAPS.read_text(encoding="utf-8").splitlines()
    return {line.strip() for line in lines if line.strip() and not line.startswith("#")}


def test_no_new_docstring_gaps():
    new = sorted(problems() - _listed())
    assert not new, "document these (numpydoc codes: GL08 no docstring, PR01 undocumented "
    "parameter, PR02 documented but absent, ...):\n" + "\n".join(new)


def test_the_list_of_known_gaps_only_shrinks():
    fixed = sorted(_listed() - problems())
    assert not fixed, "fixed, remove from tests/data/docstring_gaps.txt:\n" + "\n".join(fixed)


if __name__ == "__main__":
    gaps = sorted(problems())
    GAPS.write_text(
        "# public docstrings that do not yet meet tests/test_docstrings.py (may only shrink)\n"
        + "".join(f"{g}\n" for g in gaps),
        encoding="utf-8",
    )
    print(f"wrote {GAPS}: {len(gaps)} gaps", file=sys.stderr)

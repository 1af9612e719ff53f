"""The public API's docstrings against its signatures (numpydoc's validation, as
python-control's docstring test does): every public function, class and method of
``spinbeam.__all__`` and of the documented submodules has a docstring, its Parameters section
names exactly the signature's parameters, and nothing documented is missing from it.

The 145 gaps this test found when it was written have all been closed; any new one fails.
"""

from __future__ import annotations

import inspect

import pytest

numpydoc_validate = pytest.importorskip("numpydoc.validate")

#: numpydoc's checks this test enforces: no docstring; a parameter undocumented, documented
#: but absent, or documented out of order; a parameter without a type or description
CHECKS = ("GL08", "PR01", "PR02", "PR03", "PR07", "PR10")
MODULES = (
    "spinbeam",
    "spinbeam.outputs.results",
    "spinbeam.analyses.modal",
    "spinbeam.analyses.linearize",
    "spinbeam.studies",
    "spinbeam.analyses.design",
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


def test_every_public_docstring_matches_its_signature():
    found = sorted(problems())
    assert not found, "document these (numpydoc codes: GL08 no docstring, PR01 undocumented "
    "parameter, PR02 documented but absent, PR03 out of order, PR07/PR10 no description or "
    "type):\n" + "\n".join(found)

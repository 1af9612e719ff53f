"""Every number the docs quote comes from a generated table or is checked here.

* The generated pages are regenerated and compared with the committed ones at the precision
  they are printed (docs/paper-results.md here; the validation gallery, the stiffening and
  large-deflection pages and the config reference in their own tests).
* The README's measured line is the rendering of benchmarks/results.json.
* In the hand-written pages every number in the prose is marked with a check
  (``<!-- check: NAME -->``, computed in ``tests/docs_claims.py``) or listed there as
  needing none, with the reason.
"""

from __future__ import annotations

import importlib.util
import json
import math
import re
import sys
from pathlib import Path

import pytest
from conftest import ROOT, assert_printed_equal, last_digit

sys.path.insert(0, str(Path(__file__).parent))
import docs_claims

#: Pages written by a script (their numbers are that script's output, checked elsewhere).
GENERATED = {
    "docs/validation.md",
    "docs/stiffening.md",
    "docs/large-deflection.md",
    "docs/paper-results.md",
    "docs/maneuver-design.md",
    "benchmarks/results.md",
}
HAND_WRITTEN = [
    p
    for p in [
        ROOT / "README.md",
        *sorted((ROOT / "docs").glob("*.md")),
        *sorted((ROOT / "docs" / "tutorials").glob("*.md")),
        ROOT / "benchmarks" / "README.md",
    ]
    if str(p.relative_to(ROOT)) not in GENERATED
]
#: A number that states a measurement: decimals, a power of ten, a percentage, a time or a
#: ratio (plain whole numbers are counts, labels, years and figure numbers)
NUMBER = re.compile(
    r"(?<![\w.\-/^])[-−]?(?:\d+(?:\.\d+)?\s?%|\d+\.\d+(?:e[-+−]?\d+)?|\d+e[-+−]?\d+"
    r"|\d+(?:\.\d+)?(?=\s?(?:ms|s|min|minutes|seconds|×)\b))"
)
MARK = re.compile(r"\s*<!--\s*check:\s*([\w-]+)\s*-->")


def prose(text: str) -> str:
    """The page without its code, inline code, link targets and generated blocks."""
    text = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    text = re.sub(r"<!-- (measured|begin reference): ?begin -->.*?<!-- \1: ?end -->", "", text,
                  flags=re.S)  # fmt: skip
    text = re.sub(r"<!-- begin reference -->.*?<!-- end reference -->", "", text, flags=re.S)
    text = re.sub(r"\]\([^)]*\)", "]", text)
    text = re.sub(r"doi:\S+", "", text)  # citations
    return re.sub(r"`[^`]*`", "", text)


def quoted(page: Path) -> list[tuple[str, str | None]]:
    """(number as printed, check name or None) for every number of the page's prose."""
    text = prose(page.read_text(encoding="utf-8"))
    out = []
    for match in NUMBER.finditer(text):
        mark = MARK.match(text, match.end())
        out.append((match.group(0), mark.group(1) if mark else None))
    return out


def value(printed: str) -> float:
    text = printed.replace("−", "-").replace(" ", "")
    if text.endswith("%"):
        return float(text[:-1]) / 100.0
    return float(text)


@pytest.mark.parametrize("page", HAND_WRITTEN, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_number_of_a_hand_written_page_is_checked_or_defined(page):
    name = str(page.relative_to(ROOT))
    defined = docs_claims.DEFINED.get(name, {})
    loose = [p for p, mark in quoted(page) if mark is None and p not in defined]
    assert not loose, f"{name}: mark these with <!-- check: NAME --> or define them: {loose}"
    unknown = [mark for _p, mark in quoted(page) if mark and mark not in docs_claims.CLAIMS]
    assert not unknown, f"{name}: no such check: {unknown}"


CHECKED = sorted(
    {
        (str(p.relative_to(ROOT)), printed, mark)
        for p in HAND_WRITTEN
        for printed, mark in quoted(p)
        if mark
    }
)


@pytest.mark.slow
@pytest.mark.parametrize("page, printed, name", CHECKED, ids=lambda x: str(x))
def test_a_checked_number_is_what_spinbeam_computes(page, printed, name):
    claim = docs_claims.CLAIMS[name]
    computed = float(claim.compute())
    number = value(printed)
    digits = printed.replace("%", "").strip()
    unit = last_digit(digits) * (0.01 if printed.strip().endswith("%") else 1.0)
    if claim.relation == "printed":
        assert abs(computed - number) <= unit * (1 + 1e-9), (page, printed, computed)
    elif claim.relation == "bound":
        assert computed <= number * (1 + 1e-12), (page, printed, computed)
    elif claim.relation == "floor":
        assert computed >= number * (1 - 1e-12), (page, printed, computed)
    else:
        assert math.isclose(computed, number, rel_tol=1e-12), (page, printed, computed)


def test_the_readmes_measured_line_is_the_benchmark_table():
    spec = importlib.util.spec_from_file_location("measure", ROOT / "benchmarks" / "measure.py")
    measure = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(measure)
    data = json.loads((ROOT / "benchmarks" / "results.json").read_text(encoding="utf-8"))
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    block = text.split(measure.BEGIN, 1)[1].split(measure.END, 1)[0].strip()
    assert block == measure.readme_block(data)
    assert (ROOT / "benchmarks" / "results.md").read_text(encoding="utf-8") == measure.table(data)


@pytest.mark.slow
def test_the_paper_results_page_is_what_a_reproduction_gives():
    # regenerated with `python docs/paper_results.py`
    results = docs_claims._docs_module("paper_results")
    committed = (ROOT / "docs" / "paper-results.md").read_text(encoding="utf-8").splitlines()
    fresh = results.page().splitlines()
    assert len(committed) == len(fresh)
    for old, new in zip(committed, fresh, strict=True):
        assert_printed_equal(old, new)

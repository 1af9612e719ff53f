"""The validation gallery (``docs/validation.py``): every row within the tolerance its source
supports.

Sources (full citations in ``spinbeam.core.references.SOURCES``): W. T. Thomson, *Theory of
Vibration with Applications*, App. D; Mathematical Problems in Engineering 2017, article
1568019, Table 1; Hamza-Cherif & Houmat, ICAS 2004, Table 2; the exact rotating table of
Wright et al. (1982) and Hodges & Rutkowski (1981); exact perturbation Southwell
coefficients; the inextensible in-plane identity; the exact Timoshenko tip-body table; the
exact frequencies of the paper's Table 1 beams; Kane, Ryan & Banerjee (1987).
"""

import importlib.util
import re
import sys

import pytest
from conftest import ROOT, assert_printed_equal

_spec = importlib.util.spec_from_file_location("validation", ROOT / "docs" / "validation.py")
validation = importlib.util.module_from_spec(_spec)
sys.modules["validation"] = validation  # dataclasses look their module up while defining
_spec.loader.exec_module(validation)


@pytest.fixture(scope="module", params=validation.CASES, ids=lambda f: f.__name__)
def section(request):
    return request.param()


def test_every_row_is_within_its_sources_tolerance(section):
    assert section.rows
    bad = [r for r in section.rows if not r.ok]
    assert not bad, "\n".join(f"{r.label}: {r.ours} vs {r.reference} ({r.source})" for r in bad)


def test_rows_cite_their_source_and_exact_tables_are_tight():
    rows = [r for case in validation.CASES for r in case().rows]
    assert len(rows) >= 100 and all(r.source for r in rows)
    exact = [
        r
        for r in rows
        if "exact" in r.source and "perturbation" not in r.source and "decimals" not in r.source
    ]
    # exact tables are met to at most 5e-8 absolute or 5e-9 relative (6e-6 for the
    # six-digit Timoshenko table) ...
    assert all(
        r.tolerance
        <= max(5e-8, 6e-6 if "frequency equation" in r.source else 0.0, 5e-9 * abs(r.reference))
        for r in exact
    )
    # ... and the collocation cross-checks to 1e-8 relative
    assert all(
        r.tolerance <= 1e-8 * abs(r.reference) for r in rows if r.source.startswith("collocation")
    )


#: A section's last line: how many rows, and the largest |difference| / tolerance among them.
_SUMMARY = re.compile(
    r"All (\d+) rows within tolerance \(largest difference (\d+\.\d+) of its tolerance\)\."
)


def _row_value(line: str) -> float:
    """The larger of a comparison row's reference and spinbeam value (1 for other lines)."""
    cells = [c.strip() for c in line.split("|")]
    try:
        return max(abs(float(cells[2])), abs(float(cells[3])), 1.0)
    except (IndexError, ValueError):
        return 1.0


@pytest.mark.slow
def test_committed_gallery_is_current(tmp_path):
    # docs/validation.md is generated, not typed: regenerate with
    # `python docs/validation.py` and commit the result. Its numbers are compared at the
    # precision they are printed (one unit in the last digit: a new LAPACK or OpenBLAS build
    # moves a value by 1e-9 and a printed -7.05e-05 turns from -7.1e-05 into -7.0e-05)
    committed = (ROOT / "docs" / "validation.md").read_text(encoding="utf-8")
    fresh = validation.build_gallery(tmp_path, figures=False)
    strip = lambda s: [x for x in s.splitlines() if x.strip() and not x.startswith("![")]  # noqa: E731
    a, b = strip(committed), strip(fresh)
    assert len(a) == len(b)
    loose = False
    for old, new in zip(a, b, strict=True):
        # the large-deflection section's implicit Newton iteration makes step decisions that
        # rounding can tip: its numbers are compared to 1e-5 (its peaks are converged to 1e-4)
        loose = loose or (old.startswith("## ") and "Large deflection" in old)
        summary = _SUMMARY.fullmatch(new)
        if summary and old != new:  # a ratio of two table cells: it moves with their digits
            former = _SUMMARY.fullmatch(old)
            assert former and former[1] == summary[1], (old, new)
            assert float(former[2]) <= 1.0 and float(summary[2]) <= 1.0, (old, new)
            continue
        # a difference column carries the rounding of the value it is taken from: 1e-8 of
        # the row's value (the exact tables' tolerance is 5e-8; a free hub of 1e9 kg m²
        # moves a frequency of 1443 rad/s by 4e-8 between OpenBLAS kernels) on top of the
        # last printed digit
        scale = _row_value(old)
        assert_printed_equal(old, new, relative=1e-5 if loose else 0.0, absolute=1e-8 * scale)

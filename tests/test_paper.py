"""The paper's cases with the default settings against the converged reference.

Reference: tests/data/paper_reference.csv (24 integrated-Legendre terms, rtol = 1e-10,
confirmed by an independent 20-exact-mode discretisation to 1e-7 of the peak). Regenerate
with ``python tests/data/make_paper_reference.py``.
"""

from pathlib import Path

import numpy as np
import pytest

import spinbeam

DATA = Path(__file__).with_name("data") / "paper_reference.csv"
_HEADER = DATA.read_text().splitlines()[0].split(",")
REFERENCE = dict(zip(_HEADER, np.loadtxt(DATA, delimiter=",", skiprows=1).T, strict=True))
CASES = [name for name in _HEADER if name != "t"]


@pytest.mark.parametrize("column", CASES)
def test_default_settings_reproduce_the_converged_reference(column):
    # issue #2 item 6: default settings within 1e-4 of the peak, for both drives
    preset, drive, variant = column.split("_")
    result = spinbeam.run({"preset": preset, "model": {"drive": drive, "variant": variant}})
    assert result.case.model.terms == 12 and result.case.model.trial_functions == "legendre"
    ref = REFERENCE[column]
    got = result.tip_deflection[::10]
    assert np.array_equal(result.t[::10], REFERENCE["t"])
    error = np.abs(got - ref).max() / np.abs(ref).max()
    assert error < 1e-4
    # and far better than that in practice (measured: 1e-9 velocity, 3e-6 torque)
    assert error < (1e-7 if drive == "velocity" else 2e-5)


def test_the_papers_two_mode_discretisation_is_far_from_converged():
    # the paper used two terms of the exact modes; that basis is coarse under the torque
    # drive (hub–root coupling), which is why spinbeam defaults to 12 terms
    result = spinbeam.run(
        {
            "preset": "paper-hL0.10",
            "model": {"drive": "torque", "terms": 2, "trial_functions": "modes"},
        }
    )
    ref = REFERENCE["paper-hL0.10_torque_paper"]
    error = np.abs(result.tip_deflection[::10] - ref).max() / np.abs(ref).max()
    assert error > 1e-2

"""``simulation.accuracy``: the measured table chooses the Ritz terms and the tolerance, given
keys win, the chosen settings reach the accuracy on a case of the table (rerun here against a
converged run), ``check`` says whether a run met it, and the docs show the table as it is."""

from __future__ import annotations

import warnings

import pytest
from conftest import ROOT

import spinbeam
from spinbeam.core.errors import ConfigError
from spinbeam.inputs.accuracy import levels, settings_for, table_markdown
from spinbeam.inputs.accuracy_table import MEASURED_ON, TABLE
from spinbeam.outputs.summary import peak_error


def test_every_built_in_variant_and_drive_has_a_loosest_level():
    from spinbeam.core.registry import VARIANTS

    for variant in VARIANTS.names():
        for drive in ("velocity", "torque"):
            rows = TABLE[(variant, drive)]
            assert rows and rows[0][0] == 1e-2, (variant, drive)
            assert [r[0] for r in rows] == sorted((r[0] for r in rows), reverse=True)
            assert all(measured <= level for level, _t, _r, measured in rows)
            assert MEASURED_ON[(variant, drive)], (variant, drive)


def test_an_accuracy_between_two_levels_takes_the_stricter_one():
    rows = TABLE[("paper", "velocity")]
    assert settings_for("paper", "velocity", 1e-3) == rows[1][1:3]
    assert settings_for("paper", "velocity", 5e-3) == rows[1][1:3]
    assert settings_for("paper", "velocity", 1e-2) == rows[0][1:3]


def test_an_accuracy_the_table_cannot_reach_is_refused_in_one_line():
    strictest = levels("exact", "torque")[-1]
    with pytest.raises(ConfigError, match=r"simulation\.accuracy: expected at least") as info:
        settings_for("exact", "torque", strictest / 10)
    assert "\n" not in str(info.value)
    with pytest.raises(ConfigError, match=r"has none: give model\.terms"):
        settings_for("my-plug-in", "velocity", 1e-3)
    with pytest.raises(ConfigError, match=r"simulation\.accuracy"):  # outside the key's range
        spinbeam.load_config("paper-hL0.10", {"simulation": {"accuracy": 1e-9}})


def test_the_table_fills_only_the_keys_a_config_leaves_out():
    terms, rtol = settings_for("exact", "velocity", 1e-3)
    case = spinbeam.load_config(
        "paper-hL0.10", {"model": {"variant": "exact"}, "simulation": {"accuracy": 1e-3}}
    )
    assert (case.model.terms, case.simulation.rtol) == (terms, rtol)  # a preset's are defaults
    given = spinbeam.load_config(
        {"preset": "paper-hL0.10", "model": {"variant": "exact", "terms": 5},
         "simulation": {"accuracy": 1e-3}}
    )  # fmt: skip
    assert (given.model.terms, given.simulation.rtol) == (5, rtol)
    tight = spinbeam.load_config(
        "paper-hL0.10", {"model": {"variant": "exact"}, "simulation": {"accuracy": 1e-3,
                                                                      "rtol": 1e-9}}
    )  # fmt: skip
    assert (tight.model.terms, tight.simulation.rtol) == (terms, 1e-9)
    # a Case is a base like a preset; its saved form keeps the choice (terms and rtol given)
    again = spinbeam.load_config(spinbeam.case_to_dict(case))
    assert (again.model.terms, again.simulation.rtol) == (terms, rtol)
    assert again.simulation.accuracy == 1e-3
    other = spinbeam.load_config(
        spinbeam.preset("paper-hL0.10"), {"simulation": {"accuracy": 1e-2}}
    )
    assert (other.model.terms, other.simulation.rtol) == settings_for("paper", "velocity", 1e-2)


def _peaks(config):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return spinbeam.run(config).summary()


@pytest.mark.parametrize("drive", ["velocity", "torque"])
def test_the_chosen_settings_reach_the_accuracy_on_a_measured_case(drive):
    # the paper's beam (h/L = 0.1, one of the table's cases), 1e-3: the chosen run against
    # 24 terms at rtol = 1e-10, as the table was measured
    base = {"preset": "paper-hL0.10", "model": {"drive": drive, "variant": "paper"}}
    chosen = _peaks({**base, "simulation": {"accuracy": 1e-3}})
    converged = _peaks({**base, "model": {**base["model"], "terms": 24},
                        "simulation": {"rtol": 1e-10}})  # fmt: skip
    assert peak_error(chosen, converged, drive) <= 1e-3


@pytest.mark.slow
def test_the_chosen_exact_settings_reach_the_accuracy_on_the_slender_beam():
    # the exact variant on the slender beam (h/L = 0.01) at 1e-3, against 16 terms at 1e-8
    base = {"preset": "paper-hL0.10", "beam": {"height": 0.00725},
            "model": {"variant": "exact"}}  # fmt: skip
    chosen = _peaks({**base, "simulation": {"accuracy": 1e-3}})
    converged = _peaks({**base, "model": {"variant": "exact", "terms": 16},
                        "simulation": {"rtol": 1e-8}})  # fmt: skip
    assert peak_error(chosen, converged, "velocity") <= 1e-3


def test_the_exact_torque_rows_error_is_the_damped_jitter_of_the_hub_rate():
    """docs/numerics.md: at a loose tolerance the collocation steps damp the hub rate's fast
    jitter (more terms leave it as it was), so its peak is off by far more than the tip's;
    a tight tolerance resolves it. The maneuver alone of the h/L = 0.05 beam."""

    def peaks(terms, rtol):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            s = spinbeam.run(
                {
                    "preset": "paper-hL0.10",
                    "beam": {"height": 0.03625},
                    "model": {"variant": "exact", "drive": "torque", "terms": terms},
                    "simulation": {"rtol": rtol, "t_end": 0.1},
                }
            ).summary()
        return s["peak_theta_dot"], s["peak_tip_deflection_during"]

    (rate_12, tip_12), (rate_16, _tip_16) = peaks(12, 1e-3), peaks(16, 1e-3)
    rate_fine, tip_fine = peaks(12, 1e-6)
    assert rate_16 == pytest.approx(rate_12, rel=1e-6)  # damped, not converged in terms
    rate_error = abs(rate_12 - rate_fine) / rate_fine
    tip_error = abs(tip_12 - tip_fine) / tip_fine
    assert rate_error > 1e-2 and rate_error > 10.0 * tip_error, (rate_error, tip_error)


def test_check_says_whether_a_run_met_its_accuracy():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = spinbeam.run({"preset": "paper-hL0.10", "simulation": {"accuracy": 1e-2}})
        report = spinbeam.check(result)
        plain = spinbeam.check(spinbeam.run({"preset": "paper-hL0.10", "simulation": {"dt": 1e-3}}))
    assert report.accuracy == 1e-2 and report.met is True
    assert 0.0 <= report.peak_error <= 1e-2
    assert "simulation.accuracy = 0.01: met" in str(report)
    assert plain.met is None and "simulation.accuracy" not in str(plain)


def test_the_command_line_takes_an_accuracy(cli, tmp_path):
    done = cli("simulate", "--preset", "paper-hL0.10", "--accuracy", "1e-2", "--check",
               "--dt", "1e-3", "--out", tmp_path / "run.csv")  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "simulation.accuracy = 0.01: met" in done.stdout + done.stderr
    bad = cli("simulate", "--preset", "paper-hL0.10", "--accuracy", "1e-9", "--out",
              tmp_path / "bad.csv")  # fmt: skip
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
    assert "--accuracy" in bad.stderr and not (tmp_path / "bad.csv").exists()


def test_a_study_can_sweep_the_accuracy(tmp_path):
    from spinbeam.studies.study import load_study

    study = load_study(
        {"base": "paper-hL0.10", "axes": {"simulation.accuracy": [1e-2, 1e-4]}}
    )  # fmt: skip
    cases = [study.case((k,)) for k in range(2)]
    assert [(c.model.terms, c.simulation.rtol) for c in cases] == [
        settings_for("paper", "velocity", 1e-2),
        settings_for("paper", "velocity", 1e-4),
    ]


def test_the_docs_show_the_table_as_it_is():
    # regenerate with `python docs/config_reference.py`
    text = (ROOT / "docs" / "numerics.md").read_text(encoding="utf-8")
    embedded = text.split("<!-- begin accuracy -->\n", 1)[1].split("<!-- end accuracy -->")[0]
    assert embedded.strip() == table_markdown().strip()

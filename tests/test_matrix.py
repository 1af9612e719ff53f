"""Every feature with every variant, drive and bending plane, through every entry point.

Each combination either works or ends with one line naming what is not supported and why
(a ConfigError from the API, exit 2 from the command line), and never with a traceback. The
cases are short (4 terms, 0.1 s) so that all 20 combinations run through all the entry
points within the suite's budget.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import xarray as xr

import spinbeam
from spinbeam.analyses.convergence import convergence_study
from spinbeam.analyses.modal import campbell
from spinbeam.core.registry import VARIANTS
from spinbeam.studies.stiffening import stiffening_map

DRIVES = ("velocity", "torque")
PLANES = ("in-plane", "out-of-plane")
COMBINATIONS = list(itertools.product(VARIANTS.names(), DRIVES, PLANES))


def _config(variant: str, drive: str, bending: str) -> dict:
    return {
        "preset": "paper-hL0.10",
        "beam": {"height": 0.0145},  # slender enough to deflect, small enough for 4 terms
        "model": {"variant": variant, "drive": drive, "bending": bending, "terms": 4},
        "maneuver": {"angle": 0.3},
        "simulation": {"t_end": 0.1, "dt": 1e-3},
    }


def _unsupported(variant: str, drive: str, bending: str) -> str | None:
    """What the combination cannot do, as the error names it (None: it works)."""
    if VARIANTS.get(variant).large_deflection and bending != "in-plane":
        return "model.bending"
    return None


@pytest.fixture(scope="module")
def results():
    """One run of every combination that works (the others raise, checked below)."""
    out = {}
    for combination in COMBINATIONS:
        if _unsupported(*combination) is None:
            with _quiet():
                out[combination] = spinbeam.run(_config(*combination))
    return out


class _quiet:
    def __enter__(self):
        import warnings

        self._catch = warnings.catch_warnings()
        self._catch.__enter__()
        warnings.simplefilter("ignore", spinbeam.SpinbeamWarning)

    def __exit__(self, *exc):
        return self._catch.__exit__(*exc)


@pytest.mark.parametrize("variant, drive, bending", COMBINATIONS)
def test_a_run_and_everything_made_from_it(results, tmp_path, variant, drive, bending):
    combination = (variant, drive, bending)
    key = _unsupported(*combination)
    if key is not None:
        with pytest.raises(spinbeam.ConfigError) as error:
            spinbeam.run(_config(*combination))
        message = str(error.value)
        assert message.startswith(key) and "\n" not in message and variant in message
        return
    r = results[combination]
    assert r.status in ("ok", "diverged")
    summary = r.summary()
    assert summary["status"] == r.status
    if r.ok and bending == "out-of-plane":  # nothing drives it: zeros, with a note
        assert np.all(r.tip_deflection == 0.0)
        assert any("nothing excites the beam" in w for w in r.warnings)
    elif r.ok:
        assert summary["peak_tip_deflection"] > 0.0
    # the files and the tables
    path = r.save(tmp_path / "run")
    back = spinbeam.load_result(path)
    assert back.case == r.case and np.array_equal(back.t, r.t)
    x = [0.0, 0.3, r.case.beam.length]
    assert np.allclose(back.deflection(x), r.deflection(x), rtol=0, atol=1e-15)
    assert np.allclose(back.deflection([r.case.beam.length])[:, 0], r.tip_deflection, atol=1e-12)
    frame = r.to_dataframe()
    assert frame.attrs["units"]["tip_deflection"] == "m" and len(frame) == r.t.size
    data = r.to_xarray()
    assert isinstance(data, xr.Dataset) and data["tip_acceleration"].attrs["units"] == "m/s^2"
    assert back.residual(3) == r.residual(3) or not r.ok
    with pytest.raises(spinbeam.ConfigError):
        r.deflection([2.0 * r.case.beam.length])  # outside the beam: refused, not extrapolated
    if r.ok:
        r.animate(tmp_path / "a.gif", frames=3)
        assert (tmp_path / "a.gif").stat().st_size > 0


@pytest.mark.parametrize("variant, drive, bending", COMBINATIONS)
def test_modes_converge_and_linearize(variant, drive, bending):
    config = _config(variant, drive, bending)
    free_hub = drive == "torque"
    if _unsupported(variant, drive, bending):
        for call in (
            lambda: spinbeam.natural_frequencies(config, 10.0, free_hub=free_hub),
            lambda: spinbeam.linearize(config, 10.0),
        ):
            with pytest.raises(spinbeam.ConfigError):
                call()
        return
    modal = spinbeam.natural_frequencies(config, 10.0, free_hub=free_hub, count=2)
    assert modal.frequencies[modal.kinds.index("elastic")] > 0
    fan = campbell(config, [0.0, 20.0], free_hub=free_hub, count=2)
    assert fan.frequencies.shape[0] == 2
    study = convergence_study(config, [2, 4], ["legendre"], count=2, response=False)
    assert len(study.rows) == 2
    if VARIANTS.get(variant).large_deflection:
        # about its deformed equilibrium, in its own coordinates: no modal truncation
        with pytest.raises(spinbeam.ConfigError) as error:
            spinbeam.linearize(config, 10.0, modes=2)
        assert "\n" not in str(error.value) and "modal truncation" in str(error.value)
        plant = spinbeam.linearize(config, 10.0)
        assert plant.physical and plant.A.shape[0] == 2 * (1 + 3 * config["model"]["terms"])
        return
    plant = spinbeam.linearize(config, 10.0, modes=2)
    assert plant.A.shape == (6, 6)


def test_a_batch_and_a_sweep_of_every_combination(tmp_path):
    outcomes = spinbeam.run_batch([_config(*c) for c in COMBINATIONS])
    for combination, outcome in zip(COMBINATIONS, outcomes, strict=True):
        if _unsupported(*combination):
            assert outcome.status == "invalid" and "model.bending" in outcome.message
        else:
            assert outcome.status in ("ok", "diverged"), (combination, outcome.message)
    # the sweep: the three choices as axes, every combination one case
    study = spinbeam.sweep(
        base={k: v for k, v in _config("paper", "velocity", "in-plane").items()},
        axes={
            "model.variant": list(VARIANTS.names()),
            "model.drive": list(DRIVES),
            "model.bending": list(PLANES),
        },
        out=tmp_path / "all.zarr",
        workers=0,
        quiet=True,
    )
    status = study.dataset["status"]
    for variant, drive, bending in COMBINATIONS:
        value = str(status.sel({"model.variant": variant, "model.drive": drive,
                                "model.bending": bending}).values)  # fmt: skip
        single = outcomes[COMBINATIONS.index((variant, drive, bending))]
        assert value == single.status, (variant, drive, bending)


@pytest.mark.parametrize("pair", [("linear", "paper"), ("paper", "full"), ("paper", "exact")])
def test_the_stiffening_map_of_any_variant_pair(pair):
    m = stiffening_map(
        _config("paper", "velocity", "in-plane"),
        rate_ratios=[0.3],
        omega1_tc=[10.0],
        variants=pair,
        workers=0,
    )
    assert m.variants == pair
    for variant in pair:
        assert np.all(np.isfinite(m.dataset[f"peak_during_{variant}"].values))
    assert m.dataset.attrs["variants"] == ",".join(pair)


@pytest.mark.parametrize("variant, drive, bending", COMBINATIONS)
def test_the_command_line_never_shows_a_traceback(cli, tmp_path, variant, drive, bending):
    (tmp_path / "case.toml").write_text(
        'preset = "paper-hL0.10"\n[beam]\nheight = 0.0145\n[maneuver]\nangle = 0.3\n'
    )
    common = ["--config", tmp_path / "case.toml", "--variant", variant, "--drive", drive,
              "--bending", bending, "--terms", "4"]  # fmt: skip
    timed = ["--t-end", "0.1", "--dt", "1e-3"]
    commands = [
        ["simulate", *common, *timed, "--out", tmp_path / "s.npz"],
        ["modes", *common, "--spin-rate", "0,20", "--out", tmp_path / "m.csv"],
        ["linearize", *common, "--out", tmp_path / "l.npz"],
        ["report", *common, *timed, "--out", tmp_path / "r.html"],
    ]
    for argv in commands:
        r = cli(*argv)
        assert "Traceback" not in r.stderr, (argv, r.stderr)
        if r.returncode == 2:
            errors = [line for line in r.stderr.splitlines() if "error" in line]
            assert len(errors) == 1, r.stderr
        else:
            assert r.returncode in (0, 3), (argv, r.stderr)


def test_run_and_the_modal_functions_take_a_preset_name():
    assert spinbeam.run("paper-hL0.10").case.name == "paper-hL0.10"
    omega = spinbeam.natural_frequencies("paper-hL0.10", count=1).frequencies[0]
    assert math.isclose(omega, 299.087, rel_tol=1e-5)
    assert campbell("paper-hL0.10", [0.0, 10.0], count=1).frequencies.shape == (2, 1)
    with pytest.raises(spinbeam.ConfigError) as error:
        spinbeam.run("paper-hL0.5")
    assert str(error.value).startswith("config: expected a preset name ('paper-hL0.10'")

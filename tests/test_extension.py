"""Extending spinbeam takes one file each: a trial-function family, a maneuver profile, a
variant and an output signal, written as a plug-in module, work end to end — TOML, the
command line, the saved result and ``load_result`` — with no other change."""

from __future__ import annotations

import importlib.util
import sys
import textwrap

import numpy as np
import pytest

import spinbeam
from spinbeam.cli.base import COMMANDS
from spinbeam.core.registry import FAMILIES, PROFILES, VARIANTS
from spinbeam.core.signals import SIGNALS
from spinbeam.outputs.summary import SUMMARIES, summary_table

PLUGIN = '''
"""A plug-in: one family, one maneuver, one variant, one signal, one summary value and one
command."""
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

import spinbeam
from spinbeam.discretisation.basis.polynomial import IntegratedLegendre
from spinbeam.core.checks import param, validate_fields
from spinbeam.inputs.maneuvers import Maneuver
from spinbeam.core.piecewise import PiecewisePolynomial
from spinbeam.core.registry import FAMILIES, PROFILES, VARIANTS
from spinbeam.core.signals import Signal, register
from spinbeam.outputs.summary import SummaryValue, register_summary
from spinbeam.physics.variants import Paper


class Shifted(IntegratedLegendre):
    """Integrated Legendre functions in another order: the same space, another basis."""

    name = "reversed-legendre"

    def _coefficients(self, n, clamp):
        return super()._coefficients(n, clamp)[:, ::-1].copy()


FAMILIES.register("reversed-legendre", lambda n, problem: Shifted(n, problem.shear))


@PROFILES.register("plugin-bang-bang")
@dataclass(frozen=True)
class BangBang(Maneuver):
    """Constant acceleration for half the time, constant deceleration for the rest."""

    profile: ClassVar[str] = "plugin-bang-bang"
    summary: ClassVar[str] = "bang-bang rest-to-rest"
    angle: float = param(1.0, kind="finite", unit="rad", help="Total angle.")
    duration: float = param(0.1, unit="s", help="Maneuver time.")

    def __post_init__(self):
        validate_fields(self, "maneuver")

    @property
    def active_until(self):
        return self.duration

    @property
    def breakpoints(self):
        return (self.duration / 2, self.duration)

    def kinematics(self, t):
        t = np.asarray(t, dtype=float)
        a = 4.0 * self.angle / self.duration**2
        half = self.duration / 2
        tt = np.clip(t, 0.0, self.duration)
        accel = np.where(t < half, a, np.where(t <= self.duration, -a, 0.0))
        rate = np.where(tt < half, a * tt, a * (self.duration - tt))
        theta = np.where(
            tt < half, 0.5 * a * tt**2, self.angle - 0.5 * a * (self.duration - tt) ** 2
        )
        return theta, rate, accel

    def acceleration_polynomial(self):
        a = 4.0 * self.angle / self.duration**2
        half = self.duration / 2
        return PiecewisePolynomial((0.0, half, self.duration), ((a,), (-a,)))

    def rate_polynomial(self):
        a = 4.0 * self.angle / self.duration**2
        half = self.duration / 2
        return PiecewisePolynomial((0.0, half, self.duration), ((0.0, a), (a * half, -a)))


class HalfStiffened(Paper):
    """Half the geometric stiffening (a made-up variant for the test)."""

    name = "half-stiffened"

    def centrifugal(self, matrices):
        return 0.5 * matrices.geometric - matrices.softening


VARIANTS.register("half-stiffened", HalfStiffened())

register(
    Signal(
        "tip_velocity",
        "m/s",
        "tip velocity dw(L)/dt",
        compute=lambda ctx: ctx.rows["tip_deflection"] @ ctx.e_dot,
    )
)

from spinbeam.core.checks import Param
from spinbeam.cli.base import COMMANDS, Command, add_case_options, load_case, param_type


def _arguments(sub):
    add_case_options(sub)
    sub.add_argument("--at", type=param_type(Param(unit="s"), "--at"), required=True)


def _run(args):
    result = spinbeam.run(load_case(args))
    index = int(np.argmin(np.abs(result.t - args.at)))
    print(f"w(L) at t = {result.t[index]:.6g} s: {result.tip_deflection[index]:.6e} m")
    return 0


COMMANDS.register("tip-at", Command("tip-at", "the tip deflection at one time", _arguments, _run))

register_summary(
    SummaryValue(
        "peak_tip_velocity",
        "m/s",
        "peak |dw(L)/dt|",
        compute=lambda result: float(np.max(np.abs(result.signals["tip_velocity"]))),
        signals=("tip_velocity",),
    )
)
'''


@pytest.fixture
def plugin(tmp_path):
    path = tmp_path / "myplugin.py"
    path.write_text(textwrap.dedent(PLUGIN))
    spec = importlib.util.spec_from_file_location("myplugin", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules["myplugin"] = module
    spec.loader.exec_module(module)
    yield module
    FAMILIES.unregister("reversed-legendre")
    PROFILES.unregister("plugin-bang-bang")
    VARIANTS.unregister("half-stiffened")
    SIGNALS.pop("tip_velocity", None)
    SUMMARIES.unregister("peak_tip_velocity")
    COMMANDS.unregister("tip-at")
    sys.modules.pop("myplugin", None)
    # a plug-in adds names: it must not have replaced (and the teardown removed) a built-in
    assert "bang-bang" in PROFILES.names()


def test_a_plug_in_works_from_toml_through_the_cli_to_the_saved_result(plugin, cli, tmp_path):
    config = tmp_path / "case.toml"
    config.write_text(
        'preset = "paper-hL0.10"\n'
        '[model]\ntrial_functions = "reversed-legendre"\nterms = 8\n'
        '[maneuver]\nprofile = "plugin-bang-bang"\nangle = 0.5\nduration = 0.08\n'
        "[simulation]\nt_end = 0.2\ndt = 2e-4\n"
    )
    out = tmp_path / "run.npz"
    r = cli("simulate", "--config", config, "--variant", "half-stiffened", "--out", out)
    assert r.returncode == 0, r.stderr
    result = spinbeam.load_result(out)
    assert result.case.model.trial_functions == "reversed-legendre"
    assert result.case.model.variant == "half-stiffened"
    assert result.case.maneuver == plugin.BangBang(angle=0.5, duration=0.08)
    assert not result.warnings
    # the new signal is a column and an attribute, and integrates to the tip deflection
    from scipy.integrate import cumulative_trapezoid

    integral = cumulative_trapezoid(result.tip_velocity, result.t, initial=0.0)
    peak = np.abs(result.tip_deflection).max()
    assert np.abs(integral - result.tip_deflection).max() < 1e-3 * peak
    # the same basis in another order gives the same answer as the built-in family
    same = spinbeam.run(
        {
            "preset": "paper-hL0.10",
            "model": {"terms": 8, "variant": "half-stiffened"},
            "maneuver": {"profile": "plugin-bang-bang", "angle": 0.5, "duration": 0.08},
            "simulation": {"t_end": 0.2, "dt": 2e-4},
        }
    )
    peak = np.abs(same.tip_deflection).max()
    assert np.abs(same.tip_deflection - result.tip_deflection).max() < 1e-6 * peak


def test_a_plug_in_signal_carries_its_unit_into_every_output(plugin, tmp_path):
    # the units were copied from the registry at import, before the plug-in registered
    result = spinbeam.run({"preset": "paper-hL0.10", "simulation": {"t_end": 0.05, "dt": 1e-3}})
    assert result.to_dataframe().attrs["units"]["tip_velocity"] == "m/s"
    data = result.to_xarray()
    assert data["tip_velocity"].attrs["units"] == "m/s"
    assert data["tip_velocity"].attrs["long_name"] == "tip velocity dw(L)/dt"
    sidecar = result.to_csv(tmp_path / "run.csv").with_name("run.csv.json")
    import json

    assert json.loads(sidecar.read_text())["units"]["tip_velocity"] == "m/s"


def test_the_config_reference_documents_a_plug_in(plugin):
    from spinbeam.inputs.config import config_reference

    text = config_reference()
    assert '"reversed-legendre"' in text and '"half-stiffened"' in text
    assert '#### `profile = "plugin-bang-bang"`' in text
    # and the generated tables of docs/model.md: the variants and the signals
    from spinbeam.core.signals import signal_table
    from spinbeam.physics.variants.base import variant_table

    assert "| `half-stiffened` | K_σ − M_e |" in variant_table()
    assert "| `tip_velocity` | m/s | tip velocity dw(L)/dt |" in signal_table()


def test_registries_refuse_unknown_names_with_a_hint():
    with pytest.raises(spinbeam.ConfigError, match=r"^model\.variant: .*did you mean 'paper'"):
        spinbeam.ModelOptions(variant="papr")
    with pytest.raises(spinbeam.ConfigError, match=r"^maneuver\.profile: expected one of"):
        spinbeam.load_config({"preset": "paper-hL0.10", "maneuver": {"profile": "sine"}})


def test_a_plug_in_summary_value_reaches_runs_sweeps_and_the_docs_table(plugin, tmp_path):
    config = {"preset": "paper-hL0.10", "simulation": {"dt": 1e-3}}
    run = spinbeam.run(config)
    expected = float(np.max(np.abs(run.signals["tip_velocity"])))
    assert run.summary()["peak_tip_velocity"] == expected
    study = spinbeam.sweep(base=config, axes={"model.variant": ["linear", "paper"]},
                           workers=0, out=tmp_path / "s.zarr")  # fmt: skip
    stored = study.dataset["peak_tip_velocity"]
    assert stored.attrs["units"] == "m/s"
    assert float(stored.sel({"model.variant": "paper"})) == pytest.approx(expected, rel=1e-6)
    assert "`peak_tip_velocity` | m/s |" in summary_table()


def test_a_plug_in_command_runs_checks_its_options_and_is_listed(plugin, cli):
    r = cli("tip-at", "--preset", "paper-hL0.10", "--at", "0.05")
    assert r.returncode == 0, r.stderr
    expected = spinbeam.run("paper-hL0.10")
    index = int(np.argmin(np.abs(expected.t - 0.05)))
    assert f"{expected.tip_deflection[index]:.6e} m" in r.stdout
    bad = cli("tip-at", "--preset", "paper-hL0.10", "--at", "-1")
    assert bad.returncode == 2
    assert "argument --at: expected" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1
    assert "tip-at" in cli("--help").stdout

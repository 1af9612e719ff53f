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
from spinbeam.core.registry import FAMILIES, LOAD_TYPES, PROFILES, VARIANTS
from spinbeam.core.signals import SIGNALS
from spinbeam.outputs.summary import SUMMARIES, summary_table

PLUGIN = '''
"""A plug-in: one family, one maneuver, one variant, one signal, one summary value, one
command and one load type."""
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

from spinbeam.core.registry import LOAD_TYPES
from spinbeam.physics.loads import LoadType


def _row(function, m, x):
    """The row r with function(x, e) = r · e (deflection and axial displacement are linear)."""
    return function(np.array([x]), np.eye(m.size))[:, 0]


def _mid_force(m, case):
    half = 0.5 * case.beam.length
    return _row(m.deflection, m, half), case.hub.radius + half


def _mid_arm(m, case):  # the exact beam: the force's point moves out by u(L/2)
    return _row(m.axial, m, 0.5 * case.beam.length)


LOAD_TYPES.register(
    "mid_force",
    LoadType("mid_force", "N", "transverse force at mid-span, along +w", _mid_force, _mid_arm),
)
LOAD_TYPES.register(
    "mid_force_small", LoadType("mid_force_small", "N", "the same, small deflection only",
                                _mid_force),
)  # fmt: skip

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
    LOAD_TYPES.unregister("mid_force")
    LOAD_TYPES.unregister("mid_force_small")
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


def _static_mid_force_deflection(case, force):
    """w(L) of a clamped Timoshenko cantilever under a transverse force at a = L/2:
    F a²(3L − a)/(6EI) + F a/(κGA)."""
    b = case.beam
    a = 0.5 * b.length
    return force * a**2 * (3 * b.length - a) / (6 * b.bending_stiffness) + force * a / (
        b.shear_stiffness
    )


def test_a_plug_in_load_type_forces_every_variant_and_is_a_linear_input(plugin, cli, tmp_path):
    held = {
        "preset": "paper-hL0.10",
        "model": {"variant": "linear"},
        "maneuver": {"profile": "constant", "rate": 0.0},
        "damping": {"modal": 0.3},
        "simulation": {"t_end": 0.3, "dt": 1e-4},
    }
    # a [loads] key from TOML through the CLI, to the saved result and back
    config = tmp_path / "held.toml"
    config.write_text(
        'preset = "paper-hL0.10"\n[model]\nvariant = "linear"\n'
        '[maneuver]\nprofile = "constant"\nrate = 0.0\n[damping]\nmodal = 0.3\n'
        "[loads]\nmid_force = 10.0\n[simulation]\nt_end = 0.3\ndt = 2e-5\n"
    )
    out = tmp_path / "held.npz"
    r = cli("simulate", "--config", config, "--out", out)
    assert r.returncode == 0, r.stderr
    result = spinbeam.load_result(out)
    assert result.case.loads.extra[0][0] == "mid_force"
    static = _static_mid_force_deflection(result.case, 10.0)
    assert result.tip_deflection[-1] == pytest.approx(static, rel=1e-4)
    # its work enters the energy balance: h − h(0) = work + load_work − dissipated (the
    # rest is the output grid's quadrature of the step load's damped high modes: 7.8e-4 at
    # dt = 1e-4, 5.9e-5 at 2e-5, 7.8e-6 at 1e-5)
    balance = result.energy - result.energy[0] - result.work
    balance = balance + result.dissipated_work - result.load_work
    assert np.abs(balance).max() < 2e-4 * np.abs(result.load_work).max()
    assert "mid force" in result.case.loads.describe()
    # the geometrically exact beam takes it too (its kinematics declared): the same sag at
    # this small load, the point moving out by u(L/2)
    exact = spinbeam.run({**held, "model": {"variant": "exact"}, "loads": {"mid_force": 10.0}})
    assert exact.tip_deflection[-1] == pytest.approx(static, rel=2e-3)
    # a load type without exact kinematics is refused by 'exact' in one line
    with pytest.raises(spinbeam.ConfigError, match=r"^loads\.mid_force_small: expected a load"):
        spinbeam.run({**held, "model": {"variant": "exact"}, "loads": {"mid_force_small": 1.0}})
    # a linear model offers it as an input with its unit; its static gain is the compliance
    plant = spinbeam.linearize({**held, "model": {"drive": "velocity"}},
                               outputs=["tip_deflection"])  # fmt: skip
    assert "mid_force" in plant.input_names and plant.units["mid_force"] == "N"
    column = plant.input_names.index("mid_force")
    s = 1e-6j  # rad/s: static (the hub angle, a double integrator of θ̈, is not excited)
    eye = np.eye(plant.A.shape[0])
    gain = (plant.D + plant.C @ np.linalg.solve(s * eye - plant.A, plant.B))[0, column].real
    assert gain == pytest.approx(static / 10.0, rel=1e-4)
    # a name no load type has is refused, even from Python
    from spinbeam.inputs.loads import Loads

    with pytest.raises(spinbeam.ConfigError, match=r"^loads\.bogus: expected a registered plug"):
        Loads(extra=(("bogus", 1.0),))
    # and the config reference documents the key
    from spinbeam.inputs.config import config_reference

    assert "mid_force" in config_reference()

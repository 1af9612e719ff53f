"""The numbers the hand-written pages quote, and how each is checked.

A number in the prose of README.md, docs/*.md or benchmarks/README.md (outside code, the
generated blocks and the generated pages) is either

* followed by a marker ``<!-- check: NAME -->``: :data:`CLAIMS` computes it and says how the
  printed number must relate to the value (``printed``: equal at the precision printed;
  ``bound``: the value is at most the printed number; ``floor``: at least; ``equals``:
  exactly, for a setting or default of the code); or
* listed in :data:`DEFINED` for its page with the reason it needs no computation (a level the
  text chooses, an input of a case, a version, a citation).

``tests/test_docs_numbers.py`` enforces both.
"""

from __future__ import annotations

import functools
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Claim:
    relation: str  # printed | bound | floor | equals
    compute: Callable[[], float]


CLAIMS: dict[str, Claim] = {}


def claim(name: str, relation: str) -> Callable[[Callable[[], float]], Callable[[], float]]:
    def register(fn: Callable[[], float]) -> Callable[[], float]:
        CLAIMS[name] = Claim(relation, functools.cache(fn))
        return fn

    return register


def _docs_module(name: str):  # a script of docs/
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, ROOT / "docs" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


# ---------------------------------------------------------------- defaults and settings
@claim("stated-accuracy", "equals")
def _stated():
    from spinbeam.discretisation.eigen import STATED_ACCURACY

    return STATED_ACCURACY


@claim("refused-accuracy", "equals")
def _refused():
    from spinbeam.discretisation.eigen import REFUSED_ACCURACY

    return REFUSED_ACCURACY


@claim("small-deflection-limit", "equals")
def _limit():
    from spinbeam.inputs.case import SimulationOptions

    return SimulationOptions().small_deflection_limit


@claim("operating-at-rest", "equals")
def _at_rest():
    """The share of the run's largest hub rate below which a hub under gravity is at rest."""
    from spinbeam.analyses.operating import AT_REST

    return AT_REST


@claim("default-rtol", "equals")
def _rtol():
    from spinbeam.inputs.case import SimulationOptions

    return SimulationOptions().rtol


@claim("default-dt", "equals")
def _dt():
    from spinbeam.inputs.case import SimulationOptions

    return SimulationOptions().dt


@claim("python", "equals")
def _python():
    import tomllib

    text = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["requires-python"]
    return float(text.lstrip(">="))


# ---------------------------------------------------------------- accuracy of the defaults
def _paper_errors(drive: str) -> float:
    import numpy as np

    import spinbeam

    data = ROOT / "tests" / "data" / "paper_reference.csv"
    header = data.read_text().splitlines()[0].split(",")
    reference = dict(zip(header, np.loadtxt(data, delimiter=",", skiprows=1).T, strict=True))
    worst = 0.0
    for preset in ("paper-hL0.10", "paper-hL0.05"):
        r = spinbeam.run({"preset": preset, "model": {"drive": drive}})
        ref = reference[f"{preset}_{drive}_paper"]
        worst = max(worst, float(np.abs(r.tip_deflection[::10] - ref).max() / np.abs(ref).max()))
    return worst


@claim("paper-reference-torque", "bound")
def _ref_torque():
    return _paper_errors("torque")


@claim("paper-reference-velocity", "bound")
def _ref_velocity():
    return _paper_errors("velocity")


@claim("paper-two-modes", "floor")
def _two_modes():
    import numpy as np

    import spinbeam

    data = ROOT / "tests" / "data" / "paper_reference.csv"
    header = data.read_text().splitlines()[0].split(",")
    reference = dict(zip(header, np.loadtxt(data, delimiter=",", skiprows=1).T, strict=True))
    r = spinbeam.run(
        {"preset": "paper-hL0.10",
         "model": {"drive": "torque", "terms": 2, "trial_functions": "modes"}}
    )  # fmt: skip
    ref = reference["paper-hL0.10_torque_paper"]
    return float(np.abs(r.tip_deflection[::10] - ref).max() / np.abs(ref).max())


@claim("map-peaks", "bound")
def _map_peaks():
    """A map point's peaks against runs sampled 4000 times per period (the worst of both)."""
    import numpy as np

    import spinbeam
    from spinbeam.studies.stiffening import stiffening_map

    m = stiffening_map("paper-hL0.10", rate_ratios=[0.3], omega1_tc=[3.0], workers=0)
    period = 2 * math.pi / m.omega1
    tc = 3.0 / m.omega1
    worst = 0.0
    for drive in ("velocity", "torque"):
        for variant in ("linear", "paper"):
            r = spinbeam.run(
                {"preset": "paper-hL0.10", "model": {"drive": drive, "variant": variant},
                 "maneuver": {"angle": 0.3 * m.omega1 * tc / 1.875, "duration": tc},
                 "simulation": {"t_end": tc + 10 * period, "dt": period / 4000}}
            )  # fmt: skip
            w = np.abs(r.tip_deflection)
            point = m.dataset.sel(drive=drive).isel(rate_ratio=0, omega1_tc=0)
            for window, mask in (("during", r.t <= tc), ("after", r.t >= tc)):
                stored = float(point[f"peak_{window}_{variant}"])
                worst = max(worst, abs(stored - w[mask].max()) / w[mask].max())
    return worst


# ---------------------------------------------------------------- large deflection
def _large_deflection():
    ld = _docs_module("large_deflection")
    return ld.fit(ld.load())


@claim("large-deflection-coefficient", "printed")
def _ld_coefficient():
    return _large_deflection()[0]


@claim("large-deflection-threshold", "bound")
def _ld_threshold():
    """The default warning limit is the measured 1 % threshold, rounded down."""
    return _limit()


# ---------------------------------------------------------------- the stiffening answer
@claim("southwell-in-plane", "printed")
def _southwell():
    from spinbeam.analyses.modal import southwell

    return float(southwell("paper-hL0.10", count=1)[0])


@claim("southwell-exact", "printed")
def _southwell_exact():
    import numpy as np

    from spinbeam.analyses.modal import campbell

    return float(campbell("paper-hL0.10", np.array([0.0]), count=1, variant="exact").derivatives[0])


@claim("exact-coriolis-drop", "printed")
def _coriolis_drop():
    from spinbeam.analyses.modal import natural_frequencies

    exact = natural_frequencies("paper-hL0.10", 200.0, count=1, variant="exact")
    paper = natural_frequencies("paper-hL0.10", 200.0, count=1)
    return 1.0 - float(exact.frequencies[0]) / float(paper.frequencies[0])  # a fraction


# ---------------------------------------------------------------- laws of the variants
def _jacobi_imbalance(variant: str) -> float:
    """h − h(0) − ∫ M θ̇ dt relative to the work, the worst drive (tests/test_simulate.py)."""
    import numpy as np

    import spinbeam

    worst = 0.0
    for drive in ("torque", "velocity"):
        r = spinbeam.run(
            {"preset": "paper-hL0.10", "model": {"drive": drive, "variant": variant, "terms": 6},
             "simulation": {"t_end": 0.15, "dt": 1e-5, "rtol": 1e-9}}
        )  # fmt: skip
        gap = np.abs(r.energy - r.energy[0] - r.work).max() / np.abs(r.work).max()
        worst = max(worst, float(gap))
    return worst


@claim("jacobi-conserving", "bound")
def _jacobi_conserving():
    return max(_jacobi_imbalance("linear"), _jacobi_imbalance("full"))


@claim("jacobi-paper", "printed")
def _jacobi_paper():
    return _jacobi_imbalance("paper")


@claim("jacobi-softening", "printed")
def _jacobi_softening():
    return _jacobi_imbalance("softening")


def _caption_rates() -> list[float]:
    import spinbeam
    from spinbeam.inputs.presets import PAPER_HEIGHTS

    rates = []
    length = spinbeam.load_config("paper-hL0.10").beam.length
    for caption in PAPER_HEIGHTS.values():  # the beams of the captions' h/L
        height = caption * length
        case = spinbeam.load_config({"preset": "paper-hL0.10", "beam": {"height": height}})
        m = spinbeam.assemble(case.beam, case.hub, case.tip, case.model)
        rates += [m.critical_rate("paper"), m.critical_rate("full")]
    return rates


@claim("critical-rate-low", "printed")
def _critical_low():
    return min(_caption_rates())


@claim("critical-rate-high", "printed")
def _critical_high():
    return max(_caption_rates())


@claim("hub-equilibrium-24", "bound")
def _hub_equilibrium():
    import numpy as np

    import spinbeam

    r = spinbeam.run(
        {"preset": "paper-hL0.10", "model": {"terms": 24, "variant": "linear", "drive": "velocity"},
         "simulation": {"dt": 5e-4}}
    )  # fmt: skip
    gap = r.hub_torque - r.case.hub.inertia * r.theta_ddot + r.root_moment
    return float(np.abs(gap).max() / np.abs(r.hub_torque).max())


# ---------------------------------------------------------------- the control examples
def _example(name: str):
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, ROOT / "examples" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@functools.cache
def _pd_slew() -> dict[str, float]:
    import tempfile

    with tempfile.TemporaryDirectory() as out:
        return _example("pd_slew").main(Path(out))


@functools.cache
def _lqr() -> dict[str, float]:
    return _example("lqr_design").main()


def _register_example(prefix: str, source: Callable[[], dict[str, float]], key: str,
                      scale: float = 1.0, relation: str = "printed") -> None:  # fmt: skip
    claim(f"{prefix}-{key.replace('_', '-')}", relation)(lambda: scale * source()[key])


for _key in ("open_loop_angle_error", "pd_angle_error", "open_loop_peak_torque", "pd_peak_torque"):
    _register_example("pd-slew", _pd_slew, _key)
for _key in ("open_loop_residual", "pd_residual"):
    _register_example("pd-slew", _pd_slew, _key, scale=1e3)  # mm
for _key in ("open_loop_late_residual", "pd_late_residual", "lqr_late_residual"):
    _register_example("lqr", _lqr, _key, scale=1e3)  # mm
_register_example("lqr", _lqr, "prediction_gap", relation="bound")


@claim("critical-rate-paper", "printed")
def _critical_paper():
    import spinbeam

    case = spinbeam.load_config("paper-hL0.10")
    return spinbeam.assemble(case.beam, case.hub, case.tip, case.model).critical_rate("paper")


@claim("stiffening-velocity-1pct", "printed")
def _stiffening_threshold():
    """The lowest 1 % threshold during the maneuver, velocity drive, ω₁t_c ≥ 3, over the
    stored maps of docs/stiffening.md."""
    st = _docs_module("stiffening")
    return min(
        st._lowest(st.load(name).thresholds((0.01,)), "velocity", "during", 0.01, 3.0)
        for name, _config, _description in st.BEAMS
    )


@claim("exudyn-max-deflection", "printed")
def _exudyn_deflection():
    """The largest |w(L)|/L of the stored Exudyn runs on the paper's beams."""
    import numpy as np

    import spinbeam

    length = spinbeam.load_config("paper-hL0.10").beam.length
    worst = 0.0
    for path in sorted((ROOT / "reference" / "exudyn").glob("paper-*.csv")):
        data = np.genfromtxt(path, delimiter=",", names=True)
        worst = max(worst, float(np.nanmax(np.abs(data["tip_deflection"]))) / length)
    return worst


@claim("default-max-steps", "equals")
def _max_steps():
    from spinbeam.inputs.case import SimulationOptions

    return SimulationOptions().max_steps


@claim("dense-taylor-radius", "equals")
def _dense_taylor():
    from spinbeam.solvers import _compiled

    return _compiled._DENSE_SMALL


@claim("step-taylor-radius", "equals")
def _step_taylor():
    from spinbeam.solvers import _compiled

    return _compiled._SMALL


# ---------------------------------------------------------------- the paper's cases
def _paper_run(height: float | None, drive: str, variant: str = "paper"):
    import warnings

    import spinbeam

    config = {"preset": "paper-hL0.10", "model": {"drive": drive, "variant": variant}}
    if height is not None:
        config["beam"] = {"height": height}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", spinbeam.SpinbeamWarning)
        return spinbeam.run(config).summary()


def _caption_height(caption: float) -> float:
    import spinbeam

    return caption * spinbeam.load_config("paper-hL0.10").beam.length


claim("fig9-residual-mm", "printed")(
    lambda: 1e3 * _paper_run(None, "velocity")["peak_tip_deflection_after"]
)
for _caption in (0.01, 0.005):
    _tag = f"{_caption:g}".replace("0.", "")
    claim(f"caption-{_tag}-peak", "printed")(
        lambda c=_caption: _paper_run(_caption_height(c), "velocity")["peak_tip_deflection"]
    )
    claim(f"caption-{_tag}-peak-over-length", "printed")(
        lambda c=_caption: _paper_run(_caption_height(c), "velocity")["peak_tip_deflection"] / 0.725
    )
claim("caption-01-exact-during", "printed")(
    lambda: _paper_run(_caption_height(0.01), "velocity", "exact")["peak_tip_deflection_during"]
)
claim("caption-01-exact-after", "printed")(
    lambda: _paper_run(_caption_height(0.01), "velocity", "exact")["peak_tip_deflection_after"]
)


def _kinematics():
    import numpy as np

    import spinbeam

    maneuver = spinbeam.load_config("paper-hL0.10").maneuver
    t = np.linspace(0.0, maneuver.duration, 200_001)
    theta, rate, accel = maneuver.kinematics(t)
    return float(rate.max()), float(theta[-1] / maneuver.duration), float(np.abs(accel).max())


claim("paper-peak-rate", "printed")(lambda: _kinematics()[0])
claim("paper-mean-rate", "printed")(lambda: _kinematics()[1])
claim("paper-peak-acceleration", "printed")(lambda: _kinematics()[2])


def _preset(name: str):
    import spinbeam

    case = spinbeam.load_config(name)
    return case, spinbeam.assemble(case.beam, case.hub, case.tip, case.model)


claim("mu-hl010", "printed")(lambda: _preset("paper-hL0.10")[1].rigid_inertia)
claim("mu-hl005", "printed")(lambda: _preset("paper-hL0.05")[1].rigid_inertia)
claim("tip-mass", "printed")(lambda: _preset("paper-hL0.10")[0].tip.mass)
claim("e-over-g", "printed")(
    lambda: (
        _preset("paper-hL0.10")[0].beam.youngs_modulus
        / _preset("paper-hL0.10")[0].beam.shear_modulus
    )
)


def _ritz_convergence(drive: str) -> float:
    """The default terms against 24, relative to the peak, the worse of the two beams."""
    import numpy as np

    import spinbeam

    worst = 0.0
    for preset in ("paper-hL0.10", "paper-hL0.05"):
        runs = [
            spinbeam.run({"preset": preset, "model": {"drive": drive, **terms}})
            for terms in ({}, {"terms": 24})
        ]
        ref = runs[1].tip_deflection
        worst = max(worst, float(np.abs(runs[0].tip_deflection - ref).max() / np.abs(ref).max()))
    return worst


claim("default-terms-torque", "bound")(lambda: _ritz_convergence("torque"))
claim("default-terms-velocity", "bound")(lambda: _ritz_convergence("velocity"))


#: Numbers of each page that need no computation, with the reason.
DEFINED: dict[str, dict[str, str]] = {
    "docs/tutorials/researcher.md": {
        "1 %": "the levels the stiffening map reports thresholds at (its defaults)",
        "5 %": "the levels the stiffening map reports thresholds at (its defaults)",
    },
    "docs/sweeps.md": {
        "0.004": "an axis value of the study shown (its infeasibility: tests/test_sweep.py::"
        "test_a_study_of_designed_maneuvers_matches_single_designs)",
    },
    "README.md": {
        "1 %": "the level the text asks about (stiffening 'matters at the 1 % level')",
    },
    "docs/model.md": {
        "0.15": "the span of the energy-balance test run (an input; the limit is checked)",
        "1 %": "the level the warning is set at",
        "0.1": "h/L of the paper's beam (an input)",
        "200": "the spin rate of the comparison (an input)",
    },
    "docs/control.md": {
        # the tolerances of the tests the text names next to them
        "1e-4": "tests/test_damping.py::test_logarithmic_decrement_of_a_released_mode; "
        "tests/test_large_deflection.py::test_a_large_static_tip_load_is_the_elastica",
        "0.3": "the initial tip deflection (an input) of tests/test_large_deflection.py::"
        "test_released_from_a_large_static_shape_the_exact_beam_conserves_energy",
        "1e-5": "tests/test_control.py (a callable PD against the built-in one)",
        "1e-6": "tests/test_initial_loads.py, tests/test_damping.py, tests/test_linearize.py",
        "1e-7": "tests/test_damping.py (the exponential integrator against Radau)",
        "3e-6": "tests/test_linearize.py (the root shear)",
        "1e-9": "tests/test_linearize.py (Bode magnitudes)",
        "0.1": "h/L of the case (an input)",
        "0.01": "h/L of the slender case (an input)",
        "0.4": "when the examples measure the late residual (an input); the static tip "
        "deflection of tests/test_linearize.py's loaded exact beam (an input)",
        "1 %": "the bound of tests/test_damping.py::"
        "test_exact_material_damping_follows_the_deformed_beam_where_rayleigh_does_not",
    },
    "docs/reliability.md": {
        "1e-9": "the tolerance of tests/test_kernel.py (compiled against NumPy)",
        "1 %": "the level the small-deflection limit is set at",
        "1e-6": "the shear correction the message quotes (spinbeam/discretisation/eigen.py), and "
        "the E/G floor",
        "1.5": "the factor spinbeam.check applies to the Ritz terms "
        "(spinbeam/simulation/simulate.py)",
        # the limits table: the values spinbeam/inputs/case.py, spinbeam/core/checks.py and the CLI
        # refuse beyond (tests/test_validation.py, tests/test_cli.py)
        "1e-30": "a limit of spinbeam/inputs/case.py",
        "1e30": "a limit of spinbeam/inputs/case.py",
        "1e4": "a limit of spinbeam/inputs/case.py",
        "1e8": "a limit of spinbeam/inputs/case.py",
        "1e-13": "a limit of spinbeam/inputs/case.py",
        "0.1": "a limit of spinbeam/inputs/case.py",
        "5e7": "a limit of spinbeam/inputs/case.py",
        "2.6": "E/G of an isotropic material (ν = 0.3)",
        "0.0725": "the beam's h (an input)",
        "0.5 %": "the validation tolerance of docs/validation.md (an input of the test)",
        "1e-3": "ENERGY_BALANCE of tests/test_large_deflection.py",
        "1e-2": "ENERGY_BALANCE of tests/test_large_deflection.py",
    },
    "docs/interpretations.md": {
        # the paper's Table 1 and captions, as printed and as read (the inputs of the presets,
        # which tests/test_paper.py checks against these readings)
        "2.8": "Table 1 as printed",
        "2.753": "Table 1 as printed",
        "3.175": "Table 1 as printed",
        "2.8e10": "Table 1 as read",
        "3.175e-4": "Table 1 as read",
        "1.25e-3": "Table 1",
        "0.005": "a caption's h/L",
        "0.01": "a caption's h/L",
        "0.03625": "Table 1's h",
        "0.0725": "Table 1's h",
        "0.05": "Table 1's h over L",
        "0.10": "Table 1's h over L",
        "2.5": "the axis of the paper's Fig. 9",
        "1000": "the axis of the paper's Fig. 3",
        "0.1": "the paper's t_c (an input)",
    },
    "docs/numerics.md": {
        "1e-11": "the tolerance of a reference run (an input)",
        "2": "the size of the oscillator blocks (2×2)",
    },
}

"""spinbeam: a flexible Timoshenko beam with a tip body on a rotating hub.

Centrifugal (geometric) stiffening, Rayleigh–Ritz discretisation with several trial-function
families, prescribed-torque and prescribed-velocity maneuvers, exact reference solutions and
modal analysis against spin rate. SI units and rad/s throughout.

Quick use::

    import spinbeam
    result = spinbeam.run({"preset": "paper-hL0.10", "model": {"drive": "torque"}})
    result.tip_deflection        # numpy array, m
    result.to_csv("tip.csv")

Nothing is computed at import time; plotting imports matplotlib only when called.
"""

import spinbeam.profiles
import spinbeam.variants  # noqa: F401  (registers the built-in variants)
from spinbeam.batch import run_batch
from spinbeam.config import case_to_dict, load_config
from spinbeam.control import Control, ControlState
from spinbeam.damping import Damping
from spinbeam.errors import (
    AccuracyWarning,
    ConfigError,
    SimulationError,
    SimulationWarning,
    SmallDeflectionWarning,
    SpinbeamError,
    SpinbeamWarning,
)
from spinbeam.exact import clamped_frequencies, clamped_modes
from spinbeam.initial import Initial
from spinbeam.inputs import Beam, Case, Hub, ModelOptions, SimulationOptions, Tip
from spinbeam.linearize import LinearModel, linearize
from spinbeam.loads import Loads
from spinbeam.maneuver_design import Design, design
from spinbeam.maneuvers import ConstantRate, FunctionManeuver, Maneuver, Quintic, SpinUp, Table
from spinbeam.matrices import RitzMatrices, assemble
from spinbeam.modal import ModalResult, campbell, natural_frequencies
from spinbeam.presets import preset, preset_names
from spinbeam.results import SimulationResult, load_result
from spinbeam.simulate import CheckReport, check, run, simulate
from spinbeam.studies import SweepResult, open_sweep, sweep
from spinbeam.version import __version__

__all__ = [
    "AccuracyWarning",
    "Beam",
    "Case",
    "CheckReport",
    "ConfigError",
    "ConstantRate",
    "Control",
    "ControlState",
    "Damping",
    "Design",
    "FunctionManeuver",
    "Hub",
    "Initial",
    "LinearModel",
    "Loads",
    "Maneuver",
    "ModalResult",
    "ModelOptions",
    "Quintic",
    "RitzMatrices",
    "SimulationError",
    "SimulationOptions",
    "SimulationResult",
    "SimulationWarning",
    "SmallDeflectionWarning",
    "SpinUp",
    "SpinbeamError",
    "SpinbeamWarning",
    "SweepResult",
    "Table",
    "Tip",
    "__version__",
    "assemble",
    "campbell",
    "case_to_dict",
    "check",
    "clamped_frequencies",
    "clamped_modes",
    "design",
    "linearize",
    "load_config",
    "load_result",
    "natural_frequencies",
    "open_sweep",
    "preset",
    "preset_names",
    "run",
    "run_batch",
    "simulate",
    "sweep",
]

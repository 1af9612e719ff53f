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

import spinbeam.inputs.profiles
import spinbeam.physics.variants  # noqa: F401  (registers the built-in variants)
from spinbeam import _moved
from spinbeam.analyses.design import Design, design
from spinbeam.analyses.linearize import LinearModel, linearize
from spinbeam.analyses.modal import ModalResult, campbell, natural_frequencies
from spinbeam.core.errors import (
    AccuracyWarning,
    ConfigError,
    SimulationError,
    SimulationWarning,
    SmallDeflectionWarning,
    SpinbeamError,
    SpinbeamWarning,
)
from spinbeam.core.version import __version__
from spinbeam.discretisation.closed_form import (
    axial_frequencies,
    clamped_frequencies,
    clamped_modes,
)
from spinbeam.discretisation.matrices import RitzMatrices, assemble
from spinbeam.inputs.case import Beam, Case, Hub, ModelOptions, SimulationOptions, Tip
from spinbeam.inputs.config import case_to_dict, load_config
from spinbeam.inputs.control import Control, ControlState
from spinbeam.inputs.damping import Damping
from spinbeam.inputs.initial import Initial
from spinbeam.inputs.loads import Loads
from spinbeam.inputs.maneuvers import (
    ConstantRate,
    FunctionManeuver,
    Maneuver,
    Quintic,
    SpinUp,
    Table,
)
from spinbeam.inputs.presets import preset, preset_names
from spinbeam.outputs.results import SimulationResult, load_result
from spinbeam.simulation.batch import run_batch
from spinbeam.simulation.simulate import CheckReport, check, run, simulate
from spinbeam.studies import SweepResult, open_sweep, sweep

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
    "axial_frequencies",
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


# the module paths of spinbeam 0.x (spinbeam.modal, spinbeam.matrices, ...) keep working
_moved.alias_loaded()
_moved.install()


def __getattr__(name: str) -> object:
    module = _moved.old_module(name)  # spinbeam.matrices, ... (the 0.x module paths)
    if module is None:
        raise AttributeError(f"module 'spinbeam' has no attribute {name!r}")
    return module

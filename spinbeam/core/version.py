"""The package version (one place; ``pyproject.toml`` reads it from here)."""

__version__ = "0.2.0"

#: The version of the numbers: raised whenever a change makes spinbeam compute different
#: results for the same inputs (beyond rounding), so that a resumed study never mixes cases
#: computed by two models. 2: peaks from the quintic Hermite interpolant and the resolved
#: sampling, the residual vibration of the linear system after the maneuver.
MODEL_VERSION = 2

"""Named, ready-to-run cases: the paper's Table 1 systems and the spin-up benchmark.

=================  =============================================================================
``paper-hL0.10``   Table 1 beam with h = 0.0725 m (h/L = 0.10; the paper's captions: 0.01)
``paper-hL0.05``   Table 1 beam with h = 0.03625 m (h/L = 0.05; the paper's captions: 0.005)
``spin-up``        Kane, Ryan & Banerjee (1987) spin-up beam, Euler–Bernoulli
=================  =============================================================================

Table 1 is read as ``docs/interpretations.md`` explains: G = 2.8e10 Pa, ρ = 2753 kg/m³,
A = 3.175e-4 m², m_t = ρAL, J_t = I_h = 1.25e-3 kg m². The captions' ratios h/L = 0.01 and
0.005 are one override away: ``beam.height = 0.00725`` or ``0.003625``.

Examples
--------
>>> from spinbeam.inputs.presets import preset, preset_names
>>> preset_names()
('paper-hL0.10', 'paper-hL0.05', 'spin-up')
>>> case = preset("paper-hL0.05")
>>> round(case.beam.height / case.beam.length, 3), round(case.tip.mass, 4)
(0.05, 0.6337)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import cache

from spinbeam.core.errors import ConfigError
from spinbeam.inputs.case import Beam, Case, Hub, ModelOptions, SimulationOptions, Tip
from spinbeam.inputs.maneuvers import Quintic, SpinUp

__all__ = ["PAPER_HEIGHTS", "describe_preset", "paper_beam", "preset", "preset_names"]

#: The two heights of Table 1 (m) and the captions' h/L that the paper printed for them.
PAPER_HEIGHTS = {0.0725: 0.01, 0.03625: 0.005}


def paper_beam(height: float = 0.0725) -> tuple[Beam, Tip]:
    """The Table 1 beam of section height ``height`` and its tip body."""
    beam = Beam.rectangular(
        length=0.725,
        youngs_modulus=6.5e10,
        shear_modulus=2.8e10,
        density=2753.0,
        area=3.175e-4,
        height=height,
        shear_coefficient=5.0 / 6.0,
    )
    return beam, Tip(mass=beam.mass, rotary_inertia=1.25e-3)


def _paper(height: float) -> Case:
    beam, tip = paper_beam(height)
    return Case(
        beam=beam,
        hub=Hub(inertia=1.25e-3, radius=0.0),
        tip=tip,
        model=ModelOptions(),
        maneuver=Quintic(angle=math.pi / 2, duration=0.1),
        simulation=SimulationOptions(t_end=0.5, dt=1e-4),
        name=f"paper-hL{height / 0.725:.2f}",
    )


def _spin_up() -> Case:
    e = 7e10
    beam = Beam(
        length=10.0,
        youngs_modulus=e,
        shear_modulus=e / 2.6,
        density=3000.0,
        area=4e-4,
        area_moment=2e-7,
    )
    return Case(
        beam=beam,
        hub=Hub(inertia=0.0, radius=0.0),
        tip=Tip(),
        model=ModelOptions(shear=False, rotary_inertia=False),
        maneuver=SpinUp(rate=6.0, duration=15.0),
        simulation=SimulationOptions(t_end=20.0, dt=0.01),
        name="spin-up",
    )


_DESCRIPTIONS = {
    "paper-hL0.10": "the paper's Table 1 beam, h = 0.0725 m (h/L = 0.10; captions: 0.01)",
    "paper-hL0.05": "the paper's Table 1 beam, h = 0.03625 m (h/L = 0.05; captions: 0.005)",
    "spin-up": "Kane, Ryan & Banerjee (1987) spin-up beam, Euler-Bernoulli, 0-6 rad/s",
}

_PRESETS: dict[str, Callable[[], Case]] = {
    "paper-hL0.10": lambda: _paper(0.0725),
    "paper-hL0.05": lambda: _paper(0.03625),
    "spin-up": _spin_up,
}


def preset_names() -> tuple[str, ...]:
    """Names accepted by :func:`preset`."""
    return tuple(_PRESETS)


def describe_preset(name: str) -> str:
    """One line saying what the preset is."""
    return _DESCRIPTIONS[name]


@cache
def _built(name: str) -> Case:
    return _PRESETS[name]()


def preset(name: str) -> Case:
    """The named case (see the module docstring). Cases are immutable, so each preset is
    built once.

    Parameters
    ----------
    name
        One of :func:`preset_names`.

    Returns
    -------
    Case
        The case."""
    if not isinstance(name, str) or name not in _PRESETS:
        raise ConfigError("preset", "one of " + ", ".join(repr(p) for p in _PRESETS), name)
    return _built(name)

"""The linear system of a case at steady spin: one function for every analysis that needs it.

About steady spin at ``Ω`` (undeformed beam), every small-deflection variant linearises to

* hub **clamped** (held at the rate Ω; the velocity drive): ``y = e``,
  ``M_e ë + C_e ė + (K + Ω² K_c) e = f``;
* hub **free** (the torque drive): ``y = [θ; e]``, ``M₀ ÿ + C₀ ẏ + diag(0, K + Ω² K_c) y = f``
  with ``M₀ = [[μ, cᵀ], [c, M_e]]`` and ``C₀ = diag(0, C_e)``,

with ``K_c`` the variant's centrifugal matrix and ``C_e`` the ``[damping]`` section's matrix
(the θ̇² terms linearise to ``Ω² K_c e``; the deformation-dependent hub inertia is of second
order). :func:`steady_spin` returns it; modal analysis, the state-space export, the
residual vibration after a maneuver and the equations of motion all take it from here.

Examples
--------
>>> import spinbeam
>>> from spinbeam.discretisation.steady import steady_spin
>>> s = steady_spin(spinbeam.load_config("paper-hL0.10"), 100.0, free_hub=False)
>>> s.mass.shape, s.free_hub, round(float(s.modes().omega[0]), 2)
((24, 24), False, 302.15)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from spinbeam.core.registry import VARIANTS
from spinbeam.discretisation.eigen import (
    Modes,
    damping_matrix,
    free_hub_modes,
    free_hub_system,
    generalized_modes,
)

if TYPE_CHECKING:
    from spinbeam.discretisation.matrices import RitzMatrices
    from spinbeam.inputs.case import Case

__all__ = ["SteadySpin", "spin_stiffness", "steady_spin"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class SteadySpin:
    """``M ÿ + C ẏ + K y = f`` about steady spin at ``spin_rate`` (see the module).

    ``y`` is ``[θ; e]`` when ``free_hub`` (its first coordinate the hub angle), else ``e``;
    ``damping`` is ``None`` for an undamped model. ``matrices`` are the Ritz matrices it was
    built from (output rows, coupling, ``μ``).
    """

    mass: FloatArray
    damping: FloatArray | None
    stiffness: FloatArray
    spin_rate: float
    free_hub: bool
    matrices: RitzMatrices = field(repr=False)
    #: ``K + Ω² K_c`` of the beam alone (the elastic block)
    elastic_stiffness: FloatArray = field(repr=False)

    @property
    def offset(self) -> int:
        """Index of the first elastic coordinate in ``y``."""
        return 1 if self.free_hub else 0

    def row(self, name: str) -> FloatArray:
        """The output row of a linear signal (``tip_deflection``, ...) acting on ``y``."""
        row = self.matrices.rows[name]
        return np.concatenate([np.zeros(self.offset), row]) if self.free_hub else row

    def modes(self) -> Modes:
        """Mass-normalised undamped modes (with the exact rigid mode when the hub is free)."""
        m = self.matrices
        if self.free_hub:
            return free_hub_modes(self.elastic_stiffness, m.mass, m.coupling, m.rigid_inertia)
        return generalized_modes(self.elastic_stiffness, m.mass)


def spin_stiffness(matrices: RitzMatrices, variant: str, spin_rate: float) -> FloatArray:
    """``K + Ω² K_c``: the elastic stiffness of the named variant at steady spin ``Ω`` (``K``
    itself at Ω = 0 or for a variant without θ̇² terms). The one place this sum is formed.

    Parameters
    ----------
    matrices
        The Ritz matrices.
    variant
        A registered variant's name.
    spin_rate
        The spin rate Ω (rad/s).
    """
    entry = VARIANTS.get(variant)
    if spin_rate == 0.0 or not entry.rate_terms:
        return matrices.stiffness
    return matrices.stiffness + spin_rate**2 * entry.centrifugal(matrices)


def steady_spin(
    case: Case,
    spin_rate: float = 0.0,
    *,
    free_hub: bool,
    matrices: RitzMatrices | None = None,
    damping: bool = True,
) -> SteadySpin:
    """The linear system of ``case`` about steady spin at ``spin_rate`` (rad/s), with the hub
    free or clamped; ``damping=False`` leaves ``[damping]`` out. ``matrices`` defaults to
    those the case's variant is written on."""
    variant = VARIANTS.get(case.model.variant)
    m = matrices if matrices is not None else variant.matrices(case)
    elastic = spin_stiffness(m, variant.name, spin_rate)
    c_e = damping_matrix(case.damping, m.stiffness, m.mass) if damping else None
    if not free_hub:
        return SteadySpin(m.mass, c_e, elastic, float(spin_rate), False, m, elastic)
    mass, stiffness, c0 = free_hub_system(m.rigid_inertia, m.coupling, m.mass, elastic, c_e)
    return SteadySpin(mass, c0, stiffness, float(spin_rate), True, m, elastic)

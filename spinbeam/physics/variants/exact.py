"""The geometrically exact variant: the planar Simo–Reissner beam
(:mod:`spinbeam.physics.reissner`)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, ClassVar

from spinbeam.core.registry import VARIANTS
from spinbeam.physics.reissner import (
    ExactEquations,
    ExactMatrices,
    assemble_exact,
    require_exact_options,
)
from spinbeam.physics.variants import small  # noqa: F401  (the small variants are listed first)
from spinbeam.physics.variants.base import FloatArray, Variant

if TYPE_CHECKING:
    from spinbeam.discretisation.matrices import RitzMatrices
    from spinbeam.inputs.case import Case

__all__ = ["Exact"]


class Exact(Variant):
    """Large deflection: exact kinematics in the hub frame, axial and shear strains.

    No tension is assumed: the stiffening follows from the kinematics. Modal analysis and
    ``linearize`` linearise it about its stretched equilibrium at the spin rate, with the
    Coriolis coupling of axial and bending motion (``about_spin``).
    """

    name: ClassVar[str] = "exact"
    also_called: ClassVar[tuple[str, ...]] = ("geometrically-exact", "large-deflection")
    description: ClassVar[str] = (
        "geometrically exact (Simo–Reissner) beam: large deflection, axial stretch, no "
        "assumed tension; conserves energy"
    )
    spin_stiffness: ClassVar[str] = "(none assumed: the stiffening follows from the kinematics)"
    use_for: ClassVar[str] = (
        "slender beams and fast slews, beyond `simulation.small_deflection_limit` of tip "
        "deflection; checking any of the others"
    )
    conservative: ClassVar[bool] = True
    large_deflection: ClassVar[bool] = True
    modal: ClassVar[bool] = False
    linearisable: ClassVar[bool] = True
    axial_modes: ClassVar[bool] = True

    def matrices(self, case: Case) -> ExactMatrices:
        self.check_model(case.model)  # planar, shear-deformable, with rotary inertia
        return assemble_exact(case.beam, case.hub, case.tip, case.model)

    def centrifugal(self, matrices: RitzMatrices) -> FloatArray:
        return matrices.geometric - matrices.softening

    def check_model(self, model: Any) -> None:
        require_exact_options(model)

    def check(self, case: Case) -> None:
        require_exact_options(case.model)

    def equations(self, case: Case, matrices: RitzMatrices | None = None) -> Any:
        m = matrices if isinstance(matrices, ExactMatrices) else self.matrices(case)
        return ExactEquations(m, self, case)

    def critical_rate(self, matrices: RitzMatrices) -> float:
        return math.inf

    def explain_divergence(
        self,
        rate: float,
        critical: float,
        first_frequency: float,
        details: dict[str, float] | None = None,
    ) -> str:
        tip = (details or {}).get("max_tip_over_length")
        what = f" (the tip deflection had reached {tip:.3g} L)" if tip is not None else ""
        return (
            f"; the geometrically exact beam's response grew without bound{what}: check the "
            "inputs and the maneuver, or raise simulation.divergence_limit for a beam that "
            "may fold over"
        )


VARIANTS.register(Exact.name, Exact())

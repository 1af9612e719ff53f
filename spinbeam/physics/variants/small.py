"""The four small-deflection variants of the Ritz model (the paper's and two classic ones)."""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

import numpy as np

from spinbeam.core.registry import VARIANTS
from spinbeam.physics.variants.base import FloatArray, Variant

if TYPE_CHECKING:
    from spinbeam.discretisation.matrices import RitzMatrices

__all__ = ["Full", "Linear", "Paper", "Softening"]


class Linear(Variant):
    name: ClassVar[str] = "linear"
    also_called: ClassVar[tuple[str, ...]] = ("unstiffened",)
    description: ClassVar[str] = "no θ̇² terms: the paper's linear model"
    spin_stiffness: ClassVar[str] = "0"
    use_for: ClassVar[str] = "slow maneuvers; the classical hub–beam model"
    rate_terms: ClassVar[bool] = False
    conservative: ClassVar[bool] = True

    def centrifugal(self, matrices: RitzMatrices) -> FloatArray:
        return np.zeros_like(matrices.stiffness)


class Softening(Variant):
    name: ClassVar[str] = "softening"
    description: ClassVar[str] = (
        "spin softening without geometric stiffening (Kane et al. 1987): unstable above the "
        "first bending frequency"
    )
    spin_stiffness: ClassVar[str] = "−M_e"
    use_for: ClassVar[str] = "showing why stiffening matters"

    def centrifugal(self, matrices: RitzMatrices) -> FloatArray:
        return -matrices.softening

    def explain_divergence(
        self,
        rate: float,
        critical: float,
        first_frequency: float,
        details: dict[str, float] | None = None,
    ) -> str:
        if abs(rate) > critical:
            return (
                f"; the hub rate reached {abs(rate):.4g} rad/s, beyond {critical:.4g} rad/s, above "
                f"which the 'softening' stiffness K + θ̇² K_c is not positive definite (the "
                f"first bending frequency is {first_frequency:.4g} rad/s: spin softening "
                "without geometric stiffening is unstable above it; use variant 'paper' or "
                "'full')"
            )
        return super().explain_divergence(rate, critical, first_frequency, details)


class Paper(Variant):
    name: ClassVar[str] = "paper"
    also_called: ClassVar[tuple[str, ...]] = ("nonlinear", "stiffened", "stiffening")
    description: ClassVar[str] = (
        "softening + geometric stiffening: the paper's nonlinear model (eqs. 29/30)"
    )
    spin_stiffness: ClassVar[str] = "K_σ − M_e"
    use_for: ClassVar[str] = "reproducing the paper; the default"
    stiffening: ClassVar[bool] = True

    def centrifugal(self, matrices: RitzMatrices) -> FloatArray:
        return matrices.geometric - matrices.softening


class Full(Paper):
    name: ClassVar[str] = "full"
    also_called: ClassVar[tuple[str, ...]] = ()
    description: ClassVar[str] = (
        "paper + the deformation-dependent hub inertia; conserves energy exactly"
    )
    spin_stiffness: ClassVar[str] = "K_σ − M_e"
    use_for: ClassVar[str] = (
        "fast torque-driven maneuvers where energy must balance: its hub equation is "
        "`(μ + eᵀAe)θ̈ + 2θ̇eᵀAė + cᵀë = M`, `A = −K_c`"
    )
    hub_inertia: ClassVar[bool] = True
    conservative: ClassVar[bool] = True

    def explain_divergence(
        self,
        rate: float,
        critical: float,
        first_frequency: float,
        details: dict[str, float] | None = None,
    ) -> str:
        info = details or {}
        margin = info.get("hub_inertia_margin")
        if margin is not None and margin < 0.25:
            return (
                f"; the hub's effective inertia fell to {margin:.2g} of its undeformed value "
                f"{info['reduced_hub_inertia']:.3g} kg m² (the hub with the beam's reduced "
                "inertia): the 'full' variant's deformation-dependent inertia, a second-order "
                f"expansion, cancelled it at |w(L)| = {info['hub_inertia_tip']:.2g} L. With a "
                "hub this light the expansion fails; use a heavier hub (hub.inertia), variant "
                "'paper', or a smaller maneuver"
            )
        return super().explain_divergence(rate, critical, first_frequency, details)


for _variant in (Linear(), Softening(), Paper(), Full()):
    VARIANTS.register(_variant.name, _variant)

"""The :class:`Variant` interface."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from spinbeam.core.registry import VARIANTS
from spinbeam.discretisation.matrices import RitzMatrices, assemble
from spinbeam.physics.equations import RitzEquations

if TYPE_CHECKING:
    from spinbeam.inputs.case import Case

__all__ = ["Variant", "variant_table"]

FloatArray = NDArray[np.float64]


def variant_table() -> str:
    """The Markdown table of the registered variants (name, ``K_c``, what it is, what it is
    for) for the docs."""
    lines = [
        "| `variant` | K_c (in-plane) | what it is | use it for |",
        "|---|---|---|---|",
    ]
    for name, variant in VARIANTS.items():
        cells = (variant.spin_stiffness, variant.description, variant.use_for)
        lines.append(f"| `{name}` | " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines)


class Variant:
    """One model variant (see :mod:`spinbeam.physics.variants`).

    Attributes
    ----------
    name
        The config name (``model.variant``).
    also_called
        Other words for it (the source paper's, for instance): not accepted as its name, but
        an error for one of them points to this variant.
    description
        One line for the docs and captions.
    spin_stiffness, use_for
        For the docs' table of variants: ``K_c`` in the in-plane equations (Markdown), and
        what the variant is for.
    rate_terms
        The equations contain θ̇² terms (``K + θ̇² K_c`` with ``K_c ≠ 0``).
    hub_inertia
        The hub equation carries the deformation-dependent inertia
        ``(μ + eᵀAe) θ̈ + 2θ̇ eᵀAė`` (``A = −K_c``).
    stiffening
        ``K_c`` contains the geometric stiffness of the axial force (so the axial component
        of gravity stiffens or softens the beam too).
    conservative
        The variant comes from a Lagrangian, so the Jacobi integral changes only by the hub
        work (and the dissipated work): ``h(t) − h(0) = ∫ M θ̇ dt − ∫ ėᵀCė dt``.

    Capabilities (what the pipeline asks instead of testing a variant's name):

    large_deflection
        The model holds for any deflection (no small-deflection warning).
    modal
        Its equations are a linear model plus a remainder, integrated in the linear model's
        modes by the exponential integrator: its cases can be stacked into batches and run
        through the compiled kernels. ``False``: each case is integrated on its own by the
        variant's own stepper.
    linearisable
        Its equations linearise about steady spin (``spinbeam linearize``, ``modes`` at a
        spin rate); ``False``: ask for the small-deflection variant its linearisation equals.
    axial_modes
        Its coordinates include the beam's axial stretching, so its modes are the bending
        ones and the rod's (at rest: :func:`~spinbeam.discretisation.closed_form.
        axial_frequencies` among the bending frequencies).
    """

    name: ClassVar[str] = ""
    also_called: ClassVar[tuple[str, ...]] = ()
    description: ClassVar[str] = ""
    spin_stiffness: ClassVar[str] = ""
    use_for: ClassVar[str] = ""
    rate_terms: ClassVar[bool] = True
    hub_inertia: ClassVar[bool] = False
    stiffening: ClassVar[bool] = False
    conservative: ClassVar[bool] = False
    large_deflection: ClassVar[bool] = False
    modal: ClassVar[bool] = True
    linearisable: ClassVar[bool] = True
    axial_modes: ClassVar[bool] = False

    def matrices(self, case: Case) -> RitzMatrices:
        """The discretised model of ``case`` that this variant's equations are written on."""
        return assemble(case.beam, case.hub, case.tip, case.model)

    def centrifugal(self, matrices: RitzMatrices) -> FloatArray:
        """``K_c`` such that the elastic stiffness at spin rate θ̇ is ``K + θ̇² K_c``."""
        raise NotImplementedError

    def check_model(self, model: Any) -> None:
        """Raise a ConfigError if the variant cannot take these ``[model]`` options (bending
        plane, shear, ...), for any analysis of the case (default: it can)."""

    def check(self, case: Case) -> None:
        """Raise a ConfigError if the variant cannot model ``case`` (default: it can)."""

    def equations(self, case: Case, matrices: RitzMatrices | None = None) -> Any:
        """The equations of motion of ``case`` with this variant."""
        return RitzEquations(matrices if matrices is not None else self.matrices(case), self, case)

    def critical_rate(self, matrices: RitzMatrices) -> float:
        """Lowest constant spin rate at which ``K + θ̇² K_c`` stops being positive definite
        (rad/s); ``inf`` if it never does."""
        kc = self.centrifugal(matrices)
        if not np.any(kc):
            return math.inf
        chol = np.linalg.cholesky(matrices.stiffness)
        inner = np.linalg.solve(chol, np.linalg.solve(chol, kc).T)
        lowest = float(np.linalg.eigvalsh(0.5 * (inner + inner.T))[0])
        return math.sqrt(-1.0 / lowest) if lowest < 0.0 else math.inf

    def explain_divergence(
        self,
        rate: float,
        critical: float,
        first_frequency: float,
        details: dict[str, float] | None = None,
    ) -> str:
        """Why a run that passed ``rate`` diverged (appended to the divergence message);
        ``details`` is what the equations' ``diagnose`` found in the states."""
        if abs(rate) > critical:
            return (
                f"; the hub rate reached {abs(rate):.4g} rad/s, beyond {critical:.4g} rad/s, above "
                f"which the '{self.name}' stiffness K + θ̇² K_c is not positive definite "
                "(rotary softening of the sections and the tip body beats bending)"
            )
        tip = (details or {}).get("max_tip_over_length")
        if tip is not None and tip > 0.1:
            return (
                f"; the tip deflection had reached {tip:.3g} L, far beyond the range of "
                "small-deflection theory (about 0.1 L), where the model's θ̇² terms no longer "
                "bound the response (a smaller or slower maneuver, or a stiffer beam)"
            )
        return "; the response grew without bound (check the inputs and the maneuver)"

    def __repr__(self) -> str:
        return f"<variant {self.name!r}>"

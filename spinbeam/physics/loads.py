"""Load types: what each timed ``[loads]`` entry does to the equations, declared once.

A :class:`LoadType` is the generalised force of one kind of load per unit of its magnitude:
its vector on the elastic coordinates ``e`` and its moment arm about the hub axis (the hub
row) about the undeformed beam, and, for the geometrically exact beam, the part of that
moment the deformation adds (the load keeps its direction in the hub frame and acts at the
displaced point). The equations' forcing, the load work, :func:`spinbeam.linearize`'s inputs
and the docs read these declarations; nothing else names a load.

The built-in types are ``tip_force``, ``tip_moment`` and ``distributed`` (the fields of
:class:`spinbeam.inputs.loads.Loads`). A plug-in registers one more in
:data:`spinbeam.core.registry.LOAD_TYPES` and its name becomes a ``[loads]`` key taking a
function of time (a number, a table or a Python callable), like ``tip_force``.

Examples
--------
>>> from spinbeam.core.registry import LOAD_TYPES
>>> import spinbeam.physics.loads
>>> LOAD_TYPES.get("tip_force").unit
'N'
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from spinbeam.core.registry import LOAD_TYPES

__all__ = ["LOAD_TYPES", "LoadType", "load_inputs"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class LoadType:
    """One kind of timed load (module docstring).

    Parameters
    ----------
    name
        Its ``[loads]`` key and its name as an input of a linear model.
    unit
        The unit of its magnitude (``N``, ``N m``, ...).
    help
        One line for the config reference.
    force
        ``force(matrices, case) -> (vector, arm)``: the generalised force of a unit load on
        ``e`` and its moment arm about the hub axis (0 out of plane), about the undeformed
        beam; ``matrices`` is the variant's discretisation.
    deformed_arm
        ``deformed_arm(matrices, case) -> vector``: for the geometrically exact beam, the
        row ``r`` with which the deformation adds ``r · e`` to the moment arm; ``None``:
        the exact variant refuses this load.
    linear_input
        Offered as an input of :func:`spinbeam.linearize`.
    builtin
        A field of :class:`~spinbeam.inputs.loads.Loads` (not an extra ``[loads]`` key).
    """

    name: str
    unit: str
    help: str
    force: Callable[[Any, Any], tuple[Any, float]]
    deformed_arm: Callable[[Any, Any], Any] | None = None
    linear_input: bool = True
    builtin: bool = False

    def generalised_force(self, matrices: Any, case: Any) -> tuple[FloatArray, float]:
        """:attr:`force` as a fresh float vector and a float arm.

        Parameters
        ----------
        matrices
            The variant's discretisation (:class:`~spinbeam.discretisation.matrices.RitzMatrices`).
        case
            The case (its beam, hub, model options and loads).
        """
        vector, arm = self.force(matrices, case)
        in_plane = case.model.bending == "in-plane"
        return np.array(vector, dtype=float), (float(arm) if in_plane else 0.0)


def load_inputs() -> tuple[str, ...]:
    """The load types a linear model offers as inputs, in registration order."""
    return tuple(name for name, load in LOAD_TYPES.items() if load.linear_input)


def _tip_force(m: Any, case: Any) -> tuple[Any, float]:
    return m.rows["tip_deflection"], case.hub.radius + case.beam.length


def _tip_moment(m: Any, case: Any) -> tuple[Any, float]:
    return m.rows["tip_slope"], 1.0


def _distributed(m: Any, case: Any) -> tuple[Any, float]:
    density = case.loads.load_density(m.quadrature_points(), case.beam.length)
    return m.distributed_load(density)


for _load in (
    LoadType(
        "tip_force",
        "N",
        "transverse tip force, along +w in the hub frame",
        _tip_force,
        lambda m, case: m.rows["tip_axial_displacement"],  # its arm grows by u(L)
        builtin=True,
    ),
    LoadType(
        "tip_moment",
        "N m",
        "moment on the tip section, in the sense of ψ",
        _tip_moment,
        lambda m, case: np.zeros(m.size),  # a moment has no arm
        builtin=True,
    ),
    LoadType(
        "distributed",
        "1",
        "the time factor of the distributed load f(x) g(t)",
        _distributed,
        lambda m, case: m.axial_load(case.loads.load_density(m.quadrature_points(),
                                                             case.beam.length)),
        linear_input=False,  # its shape is a config value; linearise about it with gravity
        builtin=True,
    ),
):  # fmt: skip
    LOAD_TYPES.register(_load.name, _load)

"""Generalised symmetric eigenproblems ``K φ = ω² M φ``: one routine for the whole package.

Dense LAPACK (``scipy.linalg.eigh``) is used throughout: Ritz systems are small, and a dense
solver has no random start vector, so results are deterministic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from spinbeam.errors import ConfigError

__all__ = ["Modes", "free_hub_modes", "generalized_modes"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Modes:
    """Mass-normalised modes: ``Φᵀ M Φ = I`` and ``Φᵀ K Φ = diag(ω²)``.

    ``eigenvalues`` are ``ω²`` (negative when the stiffness is indefinite, i.e. unstable);
    ``omega`` is ``√ω²`` with 0 for rigid-body and unstable modes.
    """

    eigenvalues: FloatArray
    vectors: FloatArray
    mass: FloatArray

    @property
    def omega(self) -> FloatArray:
        return np.sqrt(np.clip(self.eigenvalues, 0.0, None))

    @property
    def rigid(self) -> NDArray[np.bool_]:
        """Modes with ``ω² = 0`` exactly (rigid-body modes)."""
        return self.eigenvalues == 0.0

    def to_modal(self, y: FloatArray) -> FloatArray:
        """Modal coordinates ``Φᵀ M y`` of physical coordinates ``y``."""
        return self.vectors.T @ (self.mass @ y)


def generalized_modes(
    stiffness: FloatArray, mass: FloatArray, *, what: str = "model.trial_functions"
) -> Modes:
    """Solve ``K φ = ω² M φ`` for all modes, lowest first.

    Parameters
    ----------
    stiffness, mass
        Symmetric matrices; ``mass`` must be positive definite.
    what
        Config key blamed if ``mass`` is numerically singular.
    """
    try:
        lam, vec = scipy.linalg.eigh(stiffness, mass, check_finite=True)
    except np.linalg.LinAlgError:
        raise ConfigError(
            what,
            "trial functions that are numerically independent (the mass "
            "matrix is singular to working precision); use fewer terms or the "
            "'legendre' family",
        ) from None
    except ValueError as exc:  # NaN or infinity in the matrices
        raise ConfigError(what, "finite Ritz matrices", str(exc)) from None
    return Modes(eigenvalues=lam, vectors=vec, mass=mass)


def free_hub_modes(
    stiffness: FloatArray,
    mass: FloatArray,
    coupling: FloatArray,
    rigid_inertia: float,
    *,
    what: str = "model.trial_functions",
) -> Modes:
    """Modes of the hub–beam system with the hub free: coordinates ``[θ, e]``.

    The system mass is ``[[μ, cᵀ], [c, M_e]]`` and the stiffness ``diag(0, K)``. The rigid
    mode ``[1/√μ, 0]`` is built exactly (``ω² = 0``, first); the elastic modes solve
    ``K φ = ω² (M_e − c cᵀ/μ) φ`` with the hub angle ``−cᵀφ/μ`` (eliminating θ̈ with the
    hub equation), which needs no threshold to tell rigid from elastic.
    """
    n = stiffness.shape[0]
    reduced = mass - np.outer(coupling, coupling) / rigid_inertia
    elastic = generalized_modes(stiffness, 0.5 * (reduced + reduced.T), what=what)
    vectors = np.zeros((n + 1, n + 1))
    vectors[0, 0] = 1.0 / np.sqrt(rigid_inertia)
    vectors[1:, 1:] = elastic.vectors
    vectors[0, 1:] = -(coupling @ elastic.vectors) / rigid_inertia
    full_mass = np.zeros((n + 1, n + 1))
    full_mass[0, 0] = rigid_inertia
    full_mass[0, 1:] = full_mass[1:, 0] = coupling
    full_mass[1:, 1:] = mass
    return Modes(
        eigenvalues=np.concatenate([[0.0], elastic.eigenvalues]), vectors=vectors, mass=full_mass
    )

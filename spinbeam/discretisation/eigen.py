"""Generalised symmetric eigenproblems ``K φ = ω² M φ``: one routine for the whole package.

Dense LAPACK (``scipy.linalg.eigh``) is used throughout: Ritz systems are small, and a dense
solver has no random start vector, so results are deterministic.

**Rounding.** For a Timoshenko beam the spectrum spans the shear modes (``κGA/ρI``) down to
bending (``EI/ρAL⁴``), a ratio of order ``S⁴`` in the slenderness ``S = L√(A/I)``, and the
low modes need ``ψ ≈ w'`` to a precision of ``1/S²``: at ``S ≈ 5000`` the first frequency is
uncertain by a few 1e-4 in double precision, at ``S ≈ 10⁴`` by per cents, whatever the
discretisation. :attr:`Modes.rounding` measures it: the eigenvalues are solved again with
every matrix entry perturbed at the level of its own rounding (4 ε, two fixed random
patterns), and three times the largest change is the estimate (it brackets the true error,
measured against the closed-form frequency equation, within a factor of 3 from S = 35 to 25 000).
:func:`check_rounding` warns beyond the package's stated accuracy and refuses beyond 1 %.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from spinbeam.core.errors import ConfigError

__all__ = [
    "REFUSED_ACCURACY",
    "STATED_ACCURACY",
    "Modes",
    "check_rounding",
    "damping_matrix",
    "free_hub_modes",
    "free_hub_system",
    "generalized_modes",
    "gyroscopic_modes",
]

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
    stiffness: FloatArray | None = field(default=None, repr=False)
    #: the modes whose eigenvalues these are, when built from another problem (free hub)
    inner: Modes | None = field(default=None, repr=False)

    @cached_property
    def rounding(self) -> FloatArray | None:
        """Estimated relative rounding error of each eigenvalue (see the module docstring);
        ``None`` when the matrices are not kept."""
        if self.inner is not None:
            inner = self.inner.rounding
            if inner is None:
                return None
            return np.concatenate([np.zeros(self.eigenvalues.size - inner.size), inner])
        if self.stiffness is None:
            return None
        change = np.zeros_like(self.eigenvalues)
        for p, q in _rounding_patterns(self.stiffness.shape[0]):
            k = self.stiffness * p
            m = self.mass * q
            # finite: these matrices passed the unperturbed solve
            try:
                lam = scipy.linalg.eigh(k, m, eigvals_only=True, check_finite=False)
            except np.linalg.LinAlgError:  # rounding alone makes M singular: no accuracy
                return np.where(self.eigenvalues != 0.0, np.inf, 0.0)
            with np.errstate(divide="ignore", invalid="ignore"):
                change = np.maximum(change, np.abs(lam / self.eigenvalues - 1.0))
        return np.where(self.eigenvalues != 0.0, 3.0 * change, 0.0)

    @cached_property
    def omega(self) -> FloatArray:
        """``√ω²`` (rad/s; 0 for rigid and unstable modes), made once: do not write to it."""
        return np.sqrt(np.clip(self.eigenvalues, 0.0, None))

    @cached_property
    def rigid(self) -> NDArray[np.bool_]:
        """Modes with ``ω² = 0`` exactly (rigid-body modes), made once: do not write to it."""
        return self.eigenvalues == 0.0

    def to_modal(self, y: FloatArray) -> FloatArray:
        """Modal coordinates ``Φᵀ M y`` of physical coordinates ``y``."""
        return self.vectors.T @ (self.mass @ y)


@lru_cache(maxsize=8)
def _rounding_patterns(size: int) -> tuple[tuple[FloatArray, FloatArray], ...]:
    """The two fixed perturbations of :attr:`Modes.rounding` for ``size × size`` matrices:
    factors ``1 + 2ε (P + Pᵀ)`` (stiffness) and ``1 + 2ε (Q + Qᵀ)`` (mass), P and Q uniform
    on [−1, 1] from the seeds 0 and 1; made once per size."""
    eps = np.finfo(float).eps
    out = []
    for seed in (0, 1):
        rng = np.random.default_rng(seed)
        p = rng.uniform(-1.0, 1.0, (size, size))
        q = rng.uniform(-1.0, 1.0, (size, size))
        pair = (1.0 + 2.0 * eps * (p + p.T), 1.0 + 2.0 * eps * (q + q.T))
        for factor in pair:
            factor.flags.writeable = False
        out.append(pair)
    return tuple(out)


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
    return Modes(eigenvalues=lam, vectors=vec, mass=mass, stiffness=stiffness)


def free_hub_system(
    rigid_inertia: float,
    coupling: FloatArray,
    mass: FloatArray,
    stiffness: FloatArray,
    damping: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray | None]:
    """The beam's matrices bordered by the free hub's angle, on ``y = [θ; e]``: the mass
    ``[[μ, cᵀ], [c, M_e]]``, the stiffness ``diag(0, K)`` and the damping ``diag(0, C_e)``
    (``None`` without damping).

    Parameters
    ----------
    rigid_inertia
        ``μ``, the rigid inertia about the hub axis (kg m²).
    coupling
        ``c``, the beam's coupling to the hub angle.
    mass, stiffness, damping
        The beam's ``M_e``, ``K`` and ``C_e`` on ``e``.
    """
    n = mass.shape[0]

    def bordered(block: FloatArray) -> FloatArray:
        out = np.zeros((n + 1, n + 1))
        out[1:, 1:] = block
        return out

    full_mass = bordered(mass)
    full_mass[0, 0] = rigid_inertia
    full_mass[0, 1:] = full_mass[1:, 0] = coupling
    return full_mass, bordered(stiffness), None if damping is None else bordered(damping)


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
    full_mass = free_hub_system(rigid_inertia, coupling, mass, stiffness)[0]
    return Modes(
        eigenvalues=np.concatenate([[0.0], elastic.eigenvalues]),
        vectors=vectors,
        mass=full_mass,
        inner=elastic,
    )


def gyroscopic_modes(
    stiffness: FloatArray, mass: FloatArray, damping: FloatArray, *, free_hub: bool = False
) -> tuple[Modes, NDArray[np.complex128]]:
    """Modes of ``M ÿ + D ẏ + K y = 0`` with a velocity coupling ``D`` (gyroscopic, skew: the
    Coriolis terms; or with damping), from its first-order form.

    Each mode is one eigenvalue ``λ`` of a pair: the one with ``Im λ > 0`` for an oscillating
    mode, the positive root of a divergent one; of a pair of real negative roots
    (overdamped), the slower. Its ``ω²`` is ``Re(−λ²)`` (``|λ|²`` when ``D`` is gyroscopic,
    negative for a divergent mode) and its vector is the displacement part of the complex
    eigenvector turned so that its largest entry is real, its real part, ``M``-normalised
    (the shape at the instant of largest deflection; exact for a real mode). With
    ``free_hub`` the first coordinate is a free hub's angle (its rows of ``K`` zero): the
    rigid mode comes first, exactly, with ``ω² = 0``.

    Parameters
    ----------
    stiffness, mass, damping
        ``K``, ``M`` (symmetric, positive definite) and ``D``, on ``y``.
    free_hub
        ``y = [θ; e]`` with a free hub.

    Returns
    -------
    modes, eigenvalues
        The modes (lowest first; no rounding estimate) and each one's ``λ``.
    """
    d = mass.shape[0]
    a = np.zeros((2 * d, 2 * d))
    a[:d, d:] = np.eye(d)
    solved = np.linalg.solve(mass, np.hstack([stiffness, damping]))
    a[d:, :d] = -solved[:, :d]
    a[d:, d:] = -solved[:, d:]
    offset = 1 if free_hub else 0
    keep = np.arange(offset, 2 * d)  # a free hub's angle drives nothing: drop it
    lam, vec = np.linalg.eig(a[np.ix_(keep, keep)])
    order = np.argsort(np.abs(lam), kind="stable")[offset:]  # and its rate's zero root
    lam, vec = lam[order], vec[:, order]
    size = np.abs(lam)
    upper = np.imag(lam) > 1e-10 * size
    real = np.abs(np.imag(lam)) <= 1e-10 * size
    count = d - offset
    chosen = list(np.flatnonzero(upper))
    roots = np.flatnonzero(real)
    roots = roots[np.argsort(-np.real(lam[roots]), kind="stable")]
    chosen += list(roots[: max(count - len(chosen), 0)])
    chosen = sorted(chosen[:count], key=lambda i: (size[i], i))
    lam, vec = lam[chosen], vec[:, chosen]
    if free_hub:  # the angle of each mode from its rate: θ = θ̇ / λ
        shapes = np.vstack([vec[d - 1] / lam, vec[: d - 1]])
    else:
        shapes = vec[:d]
    pivot = shapes[np.argmax(np.abs(shapes), axis=0), np.arange(shapes.shape[1])]
    shapes = np.real(shapes * (np.conj(pivot) / np.abs(pivot)))
    shapes /= np.sqrt(np.einsum("ik,ij,jk->k", shapes, mass, shapes))
    omega2 = np.real(-(lam**2))
    if free_hub:
        rigid = np.zeros((d, 1))
        rigid[0, 0] = 1.0 / math.sqrt(mass[0, 0])
        shapes = np.hstack([rigid, shapes])
        omega2 = np.concatenate([[0.0], omega2])
        lam = np.concatenate([[0.0 + 0.0j], lam])
    return Modes(eigenvalues=omega2, vectors=shapes, mass=mass), lam.astype(complex)


def damping_matrix(damping: Any, stiffness: FloatArray, mass: FloatArray) -> FloatArray | None:
    """The elastic damping matrix ``C_e`` of a :class:`spinbeam.inputs.damping.Damping` for the
    clamped beam ``(K, M_e)``; ``None`` when it is undamped.

    Modal: ``C_e = M_e Φ diag(2 ζ_k ω_k) Φᵀ M_e`` with the mass-normalised clamped modes
    ``Φ``, so that ``Φᵀ C_e Φ = diag(2 ζ_k ω_k)``. Rayleigh: ``C_e = α M_e + β K``.
    Material (Kelvin–Voigt): ``β K``, what it is in linear strains.
    """
    if damping is None or not damping.active:
        return None
    if damping.modal is None:  # Rayleigh, or material: β K in linear strains
        beta = damping.rayleigh_stiffness + damping.material
        c = damping.rayleigh_mass * mass + beta * stiffness
    else:
        modes = generalized_modes(stiffness, mass)
        zeta = np.asarray(damping.ratios(modes.eigenvalues.size))
        mp = mass @ modes.vectors
        c = (mp * (2.0 * zeta * modes.omega)) @ mp.T
    return np.asarray(0.5 * (c + c.T))


#: Relative accuracy of a frequency that spinbeam states (the 1e-4 target of its responses;
#: beyond it: an AccuracyWarning).
STATED_ACCURACY = 1e-4
#: Beyond this relative rounding error of the first frequency a result is refused.
REFUSED_ACCURACY = 1e-2


def check_rounding(modes: Modes, slenderness: float, shear: bool) -> str:
    """A note if rounding limits the first elastic frequency beyond :data:`STATED_ACCURACY`
    (``""`` if not); a :class:`~spinbeam.core.errors.ConfigError` beyond :data:`REFUSED_ACCURACY`.
    """
    if modes.rounding is None:
        return ""
    elastic = np.flatnonzero(modes.eigenvalues > 0.0)
    if elastic.size == 0:
        return ""
    error = 0.5 * float(modes.rounding[elastic[0]])  # of ω, half that of ω²
    if error <= STATED_ACCURACY:
        return ""
    advice = (
        f"use model.shear = false (the shear correction of the first frequency is about "
        f"{10.0 / slenderness**2:.1g} at this slenderness) or fewer model.terms"
        if shear
        else "use fewer model.terms"
    )
    what = (
        f"rounding limits the first frequency to a relative accuracy of about {error:.1g} "
        f"(slenderness L√(A/I) = {slenderness:.4g}: the Ritz eigenproblem spans too many "
        "orders of magnitude for double precision)"
    )
    if not np.isfinite(error):
        what = (
            "trial functions that stay independent when the Ritz matrices are perturbed at "
            "the level of their rounding (the mass matrix then turns singular: the family's "
            "functions are numerically dependent at this number of terms)"
        )
        raise ConfigError(
            "model.trial_functions",
            f"{what}; use fewer model.terms or the 'legendre' family",
        )
    if error > REFUSED_ACCURACY:
        raise ConfigError(
            "model.shear" if shear else "model.terms",
            f"a model double precision can solve to 1 %: {what}; {advice}",
        )
    return f"{what}; {advice}"

"""Rayleigh–Ritz matrices of spec §3, by Gauss–Legendre quadrature.

The elastic coordinates are ``e = [p; q]`` with ``w = Wᵀp`` and ``ψ = Ψᵀq`` (Timoshenko), or
``e = p`` with ``ψ = w' = W'ᵀp`` (shear-rigid, ``model.shear = false``). Both cases are
assembled by one code path through *field maps*: matrices ``Φ_w(x)``, ``Φ_ψ(x)`` with
``w = Φ_wᵀ e`` and ``ψ = Φ_ψᵀ e``. In terms of them, with ``σ(x)`` the centrifugal axial force
per unit ``θ̇²``:

==================  ==========================================================================
``mass``            ``M_e = ∫ρA Φ_wΦ_wᵀ + m_t Φ_w(L)Φ_w(L)ᵀ + ∫ρI Φ_ψΦ_ψᵀ + J_t Φ_ψ(L)Φ_ψ(L)ᵀ``
``stiffness``       ``K = ∫EI Φ_ψ'Φ_ψ'ᵀ + ∫κGA (Φ_w' − Φ_ψ)(Φ_w' − Φ_ψ)ᵀ``
``geometric``       ``K_σ = ∫σ Φ_w'Φ_w'ᵀ``
``softening``       in-plane ``M_e``; out-of-plane only the rotary part ``∫ρI Φ_ψΦ_ψᵀ + J_t …``
``coupling``        in-plane ``c = ∫ρA(R+x)Φ_w + m_t(R+L)Φ_w(L) + ∫ρIΦ_ψ + J_tΦ_ψ(L)``; else 0
``rigid_inertia``   ``μ`` (:func:`rigid_inertia`)
==================  ==========================================================================

For the Timoshenko beam these are exactly the block matrices of spec §3
(``M_e = diag(M_p, M_q)``, ``K = [[K_ww, −K_wψ], [−K_wψᵀ, K_ψψ + K_ψ'ψ']]``, ``c = [c_p; c_q]``).
The centrifugal matrix of a model variant is :meth:`RitzMatrices.centrifugal`
(``K_c = K_σ − softening`` for ``paper``/``full``).

Examples
--------
>>> from spinbeam.presets import preset
>>> from spinbeam.matrices import assemble
>>> case = preset("paper-hL0.10")
>>> m = assemble(case.beam, case.hub, case.tip, case.model)
>>> m.mass.shape, round(m.rigid_inertia, 5)
((24, 24), 0.4469)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from spinbeam.basis import Problem, TrialFunctions, build
from spinbeam.inputs import Beam, Hub, ModelOptions, Tip

__all__ = ["RitzMatrices", "assemble", "axial_force_coefficient", "rigid_inertia"]

FloatArray = NDArray[np.float64]


def axial_force_coefficient(beam: Beam, hub: Hub, tip: Tip, x: ArrayLike) -> FloatArray:
    """``σ(x) = m_t (R+L) + ½ ρA [(R+L)² − (R+x)²]``: axial force per unit ``θ̇²`` (kg m).

    The tension at ``x`` of a beam spinning at rate ``θ̇`` is ``θ̇² σ(x)`` (spec §2).
    """
    x = np.asarray(x, dtype=float)
    r, length = hub.radius, beam.length
    return tip.mass * (r + length) + 0.5 * beam.mass_per_length * ((r + length) ** 2 - (r + x) ** 2)


def rigid_inertia(
    beam: Beam, hub: Hub, tip: Tip, *, bending: str = "in-plane", rotary_inertia: bool = True
) -> float:
    """Total inertia ``μ`` of the undeformed system about the hub axis (kg m²).

    In-plane (spec §3): ``I_h + ∫ρA(R+x)² + ρI L + m_t (R+L)² + J_t``. Out-of-plane the
    sections' and the tip body's own inertia about the spin axis do not enter the model
    (spec §2), so ``μ = I_h + ∫ρA(R+x)² + m_t (R+L)²``.
    """
    r, length = hub.radius, beam.length
    mu = hub.inertia + beam.mass_per_length * ((r + length) ** 3 - r**3) / 3.0
    mu += tip.mass * (r + length) ** 2
    if bending == "in-plane":
        mu += tip.rotary_inertia
        if rotary_inertia:
            mu += beam.rotary_inertia_per_length * length
    return float(mu)


@dataclass(frozen=True, eq=False)
class FieldMaps:
    """``w = w_map.T @ e`` etc. at a set of points; derivatives are d/dx."""

    w: FloatArray
    dw: FloatArray
    psi: FloatArray
    dpsi: FloatArray
    d3w: FloatArray | None = None  # only for shear-rigid beams (root shear)


def field_maps(
    functions: TrialFunctions, length: float, x: ArrayLike, third: bool = False
) -> FieldMaps:
    """Field maps of ``functions`` at points ``x`` (m)."""
    xi = np.atleast_1d(np.asarray(x, dtype=float)) / length
    n = functions.n
    if functions.shear:
        wv = functions.w(xi, 1)
        pv = functions.psi(xi, 1)
        zero = np.zeros((n, xi.size))
        return FieldMaps(
            w=np.vstack([wv[0], zero]),
            dw=np.vstack([wv[1] / length, zero]),
            psi=np.vstack([zero, pv[0]]),
            dpsi=np.vstack([zero, pv[1] / length]),
        )
    wv = functions.w(xi, 3 if third else 2)
    return FieldMaps(
        w=wv[0],
        dw=wv[1] / length,
        psi=wv[1] / length,
        dpsi=wv[2] / length**2,
        d3w=wv[3] / length**3 if third else None,
    )


@dataclass(frozen=True, eq=False)
class RitzMatrices:
    """The assembled Ritz model (see the module docstring for the definitions).

    Output rows map the elastic coordinates ``e`` to named quantities, e.g.
    ``tip_deflection_row @ e = w(L)``.
    """

    beam: Beam
    hub: Hub
    tip: Tip
    model: ModelOptions
    functions: TrialFunctions
    mass: FloatArray
    stiffness: FloatArray
    geometric: FloatArray
    softening: FloatArray
    coupling: FloatArray
    rigid_inertia: float
    tip_deflection_row: FloatArray
    tip_slope_row: FloatArray
    root_moment_row: FloatArray
    root_shear_row: FloatArray
    transform: FloatArray | None = None

    @property
    def size(self) -> int:
        """Number of elastic coordinates ``N`` (``2n`` Timoshenko, ``n`` shear-rigid)."""
        return int(self.mass.shape[0])

    @property
    def coordinate_names(self) -> tuple[str, ...]:
        """``p1..pn`` (deflection) then ``q1..qn`` (rotation, Timoshenko only); with the
        massless rotations condensed out, ``qtip`` is the one left (if ``J_t > 0``)."""
        n = self.functions.n
        names = tuple(f"p{k + 1}" for k in range(n))
        if self.functions.shear:
            if self.transform is None:
                names += tuple(f"q{k + 1}" for k in range(n))
            elif self.size > n:
                names += ("qtip",)
        return names

    def expand(self, e: ArrayLike) -> FloatArray:
        """Coordinates ``[p; q]`` of the trial functions (undoes the condensation)."""
        e = np.asarray(e, dtype=float)
        return e if self.transform is None else e @ self.transform.T

    def centrifugal(self, variant: str) -> FloatArray:
        """``K_c`` of a model variant, so that the stiffness at rate θ̇ is ``K + θ̇² K_c``.

        ``linear``: 0; ``softening``: ``−softening``; ``paper``/``full``:
        ``geometric − softening`` (spec §4).
        """
        if variant == "linear":
            return np.zeros_like(self.stiffness)
        if variant == "softening":
            return -self.softening
        if variant in ("paper", "full"):
            return self.geometric - self.softening
        raise ValueError(f"unknown variant {variant!r}")

    def critical_rate(self, variant: str) -> float:
        """Lowest constant spin rate at which ``K + θ̇² K_c`` stops being positive definite
        (rad/s); ``inf`` if it never does. Above it the clamped free vibration of the
        variant is unstable (divergence): for ``softening`` near the first bending
        frequency, for ``paper`` only where rotary softening ``−θ̇²(ρI + J_t)`` beats
        bending.
        """
        kc = self.centrifugal(variant)
        if not np.any(kc):
            return math.inf
        chol = np.linalg.cholesky(self.stiffness)
        inner = np.linalg.solve(chol, np.linalg.solve(chol, kc).T)
        lowest = float(np.linalg.eigvalsh(0.5 * (inner + inner.T))[0])
        return math.sqrt(-1.0 / lowest) if lowest < 0.0 else math.inf

    def maps(self, x: ArrayLike) -> FieldMaps:
        """Field maps at points ``x`` (m)."""
        return field_maps(self.functions, self.beam.length, x)

    def deflection(self, x: ArrayLike, e: ArrayLike) -> FloatArray:
        """``w(x)`` for coordinates ``e`` of shape ``(N,)`` or ``(T, N)``: shape ``(…, len(x))``."""
        return self.expand(e) @ self.maps(x).w

    def rotation(self, x: ArrayLike, e: ArrayLike) -> FloatArray:
        """``ψ(x)`` for coordinates ``e`` of shape ``(N,)`` or ``(T, N)``."""
        return self.expand(e) @ self.maps(x).psi


def _symmetric(a: FloatArray) -> FloatArray:
    return 0.5 * (a + a.T)


def assemble(beam: Beam, hub: Hub, tip: Tip, model: ModelOptions) -> RitzMatrices:
    """Assemble the Ritz matrices of spec §3 for the given inputs and options."""
    functions = build(
        model.trial_functions,
        model.terms,
        Problem(beam=beam, tip=tip, shear=model.shear, rotary_inertia=model.rotary_inertia),
    )
    length, radius = beam.length, hub.radius
    xg, wg = np.polynomial.legendre.leggauss(model.n_quadrature)
    x = 0.5 * length * (xg + 1.0)
    wq = 0.5 * length * wg
    q = field_maps(functions, length, x)
    end = field_maps(functions, length, [length])
    root = field_maps(functions, length, [0.0], third=not model.shear)

    rho_a = beam.mass_per_length
    rho_i = beam.rotary_inertia_per_length if model.rotary_inertia else 0.0
    ei = beam.bending_stiffness
    wl, pl = end.w[:, 0], end.psi[:, 0]

    def integral(f: FloatArray, g: FloatArray, weight: FloatArray | float) -> FloatArray:
        return (f * (wq * weight)) @ g.T

    mass_w = integral(q.w, q.w, rho_a) + tip.mass * np.outer(wl, wl)
    mass_psi = integral(q.psi, q.psi, rho_i) + tip.rotary_inertia * np.outer(pl, pl)
    mass = _symmetric(mass_w + mass_psi)
    stiffness = integral(q.dpsi, q.dpsi, ei)
    if model.shear:
        strain = q.dw - q.psi
        stiffness = stiffness + integral(strain, strain, beam.shear_stiffness)
    stiffness = _symmetric(stiffness)
    sigma = axial_force_coefficient(beam, hub, tip, x)
    geometric = _symmetric(integral(q.dw, q.dw, sigma))

    if model.bending == "in-plane":
        softening = mass
        coupling = (
            q.w @ (wq * rho_a * (radius + x))
            + tip.mass * (radius + length) * wl
            + q.psi @ (wq * rho_i)
            + tip.rotary_inertia * pl
        )
    else:
        softening = _symmetric(mass_psi)
        coupling = np.zeros(mass.shape[0])

    if model.shear:
        root_shear = beam.shear_stiffness * (root.dw[:, 0] - root.psi[:, 0])
    else:
        assert root.d3w is not None
        root_shear = -ei * root.d3w[:, 0]

    rows = [wl.copy(), pl.copy(), ei * root.dpsi[:, 0], root_shear]
    transform = None
    if model.shear and not model.rotary_inertia:
        transform = _condensation(stiffness, pl[functions.n :], functions.n, tip.rotary_inertia)
        mass, stiffness, geometric, softening = (
            _symmetric(transform.T @ a @ transform) for a in (mass, stiffness, geometric, softening)
        )
        coupling = transform.T @ coupling
        rows = [transform.T @ r for r in rows]
    return RitzMatrices(
        beam=beam,
        hub=hub,
        tip=tip,
        model=model,
        functions=functions,
        mass=mass,
        stiffness=stiffness,
        geometric=geometric,
        softening=softening,
        coupling=coupling,
        rigid_inertia=rigid_inertia(
            beam, hub, tip, bending=model.bending, rotary_inertia=model.rotary_inertia
        ),
        tip_deflection_row=rows[0],
        tip_slope_row=rows[1],
        root_moment_row=rows[2],
        root_shear_row=rows[3],
        transform=transform,
    )


def _condensation(
    stiffness: FloatArray, psi_tip: FloatArray, n: int, tip_inertia: float
) -> FloatArray:
    """Exact static condensation of the massless rotations of a Timoshenko beam without
    rotary inertia.

    Without ``ρI`` the rotation coordinates ``q`` carry mass only through the tip body
    (``J_t Ψ_L Ψ_Lᵀ``, rank ≤ 1), so the mass matrix is singular. In the massless
    directions ``N`` the equations of motion reduce to ``Nᵀ K e = 0``: the centrifugal
    matrix (``K_σ`` acts on ``p``; ``−M`` vanishes on ``N``) and the hub coupling
    (``c ∈ range(M)``) have no component there. Hence ``e = S a`` with
    ``S = T − N K_NN⁻¹ K_NT`` is exact; ``T`` spans ``p`` and the massive rotation.
    """
    size = stiffness.shape[0]
    q_basis = np.linalg.svd(psi_tip[None, :])[2]  # rows: the Ψ_L direction, then the rest
    massive_q = q_basis[:1] if tip_inertia > 0.0 else q_basis[:0]
    massless_q = q_basis[1:] if tip_inertia > 0.0 else q_basis
    t = np.zeros((size, n + massive_q.shape[0]))
    t[:n, :n] = np.eye(n)
    t[n:, n:] = massive_q.T
    nn = np.zeros((size, massless_q.shape[0]))
    nn[n:, :] = massless_q.T
    k_nn = nn.T @ stiffness @ nn
    k_nt = nn.T @ stiffness @ t
    return t - nn @ np.linalg.solve(k_nn, k_nt)

"""Rayleigh–Ritz matrices of the hub–beam model, by Gauss–Legendre quadrature.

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
``rows``            one output row per linear signal of :mod:`spinbeam.core.signals`
==================  ==========================================================================

For the Timoshenko beam these are exactly the block matrices of the paper's Rayleigh–Ritz
model (``M_e = diag(M_p, M_q)``, ``K = [[K_ww, −K_wψ], [−K_wψᵀ, K_ψψ + K_ψ'ψ']]``,
``c = [c_p; c_q]``); ``tests/test_matrices.py`` writes those blocks out literally and compares.
The centrifugal matrix ``K_c`` of a model variant is the variant's business
(:meth:`spinbeam.physics.variants.Variant.centrifugal`; ``K_c = K_σ − softening`` for ``paper``).

The values of a family that does not depend on the beam (the polynomials) at the quadrature
points are computed once and reused.

Examples
--------
>>> from spinbeam.inputs.presets import preset
>>> from spinbeam.discretisation.matrices import assemble
>>> case = preset("paper-hL0.10")
>>> m = assemble(case.beam, case.hub, case.tip, case.model)
>>> m.mass.shape, round(m.rigid_inertia, 5)
((24, 24), 0.4469)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from spinbeam.core.registry import VARIANTS
from spinbeam.core.signals import SIGNALS
from spinbeam.discretisation.basis import Problem, TrialFunctions, build
from spinbeam.inputs.case import Beam, Hub, ModelOptions, Tip

__all__ = [
    "FieldMaps",
    "RitzMatrices",
    "assemble",
    "axial_force_coefficient",
    "field_maps",
    "rigid_inertia",
]

FloatArray = NDArray[np.float64]


def axial_force_coefficient(beam: Beam, hub: Hub, tip: Tip, x: ArrayLike) -> FloatArray:
    """``σ(x) = m_t (R+L) + ½ ρA [(R+L)² − (R+x)²]``: axial force per unit ``θ̇²`` (kg m).

    The tension at ``x`` of a beam spinning at rate ``θ̇`` is ``θ̇² σ(x)``.
    """
    x = np.asarray(x, dtype=float)
    r, length = hub.radius, beam.length
    return tip.mass * (r + length) + 0.5 * beam.mass_per_length * ((r + length) ** 2 - (r + x) ** 2)


def rigid_inertia(
    beam: Beam, hub: Hub, tip: Tip, *, bending: str = "in-plane", rotary_inertia: bool = True
) -> float:
    """Total inertia ``μ`` of the undeformed system about the hub axis (kg m²).

    In-plane: ``I_h + ∫ρA(R+x)² + ρI L + m_t (R+L)² + J_t``. Out-of-plane the sections' and
    the tip body's own inertia about the spin axis do not enter the model, so
    ``μ = I_h + ∫ρA(R+x)² + m_t (R+L)²``.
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


def _maps_dimensionless(
    functions: TrialFunctions, xi: FloatArray, third: bool
) -> tuple[FloatArray, ...]:
    """Field maps with d/dξ derivatives (scaled to d/dx by the caller)."""
    n = functions.n
    if functions.shear:
        wv = functions.w(xi, 1)
        pv = functions.psi(xi, 1)
        zero = np.zeros((n, xi.size))
        return (
            np.vstack([wv[0], zero]),
            np.vstack([wv[1], zero]),
            np.vstack([zero, pv[0]]),
            np.vstack([zero, pv[1]]),
        )
    wv = functions.w(xi, 3 if third else 2)
    return (wv[0], wv[1], wv[1], wv[2]) + ((wv[3],) if third else ())


@lru_cache(maxsize=128)
def _universal_maps(
    name: str, n: int, shear: bool, points: tuple[float, ...], third: bool
) -> tuple[FloatArray, ...]:
    functions = build(name, n, Problem(beam=None, tip=None, shear=shear))  # type: ignore[arg-type]
    out = _maps_dimensionless(functions, np.asarray(points), third)
    for a in out:
        a.setflags(write=False)
    return out


def field_maps(
    functions: TrialFunctions, length: float, x: ArrayLike, third: bool = False
) -> FieldMaps:
    """Field maps of ``functions`` at points ``x`` (m)."""
    xi = np.atleast_1d(np.asarray(x, dtype=float)) / length
    if functions.universal and xi.size <= 4096:
        raw = _universal_maps(
            functions.name, functions.n, functions.shear, tuple(float(v) for v in xi), third
        )
    else:
        raw = _maps_dimensionless(functions, xi, third)
    if functions.shear:
        w, dw, psi, dpsi = raw
        return FieldMaps(w=w, dw=dw / length, psi=psi, dpsi=dpsi / length)
    w, dw, _psi, ddw = raw[:4]
    return FieldMaps(
        w=w,
        dw=dw / length,
        psi=dw / length,
        dpsi=ddw / length**2,
        d3w=raw[4] / length**3 if third else None,
    )


@lru_cache(maxsize=64)
def _gauss(points: int) -> tuple[FloatArray, FloatArray]:
    x, w = np.polynomial.legendre.leggauss(points)
    return x, w


@dataclass(frozen=True, eq=False)
class _RowMaps:
    """What the signal registry's row builders see."""

    root: FieldMaps
    tip: FieldMaps
    ei: float
    kga: float
    shear: bool


@dataclass(frozen=True, eq=False)
class RitzMatrices:
    """The assembled Ritz model (see the module docstring for the definitions).

    ``rows[name] @ e`` is the linear output signal ``name`` (e.g. ``tip_deflection``);
    ``damping`` is the elastic damping matrix ``C_e`` (``None``: undamped).

    Parameters
    ----------
    beam, hub, tip, model
        The inputs it was assembled from.
    functions
        The trial functions (:mod:`spinbeam.discretisation.basis`).
    mass, stiffness
        ``M_e`` and ``K`` (N × N).
    geometric, softening
        ``K_σ`` (per unit ``θ̇²``) and the softening matrix (module docstring).
    coupling
        The hub coupling ``c`` (N).
    rigid_inertia
        ``μ``, the rigid inertia about the hub axis (kg m²).
    rows
        The output row of each linear signal, by name.
    transform
        The condensation of massless rotations (``e = T e_r``), or ``None``.
    damping
        ``C_e``, or ``None`` (undamped).
    extra
        Matrices of a family or variant beyond these (by name).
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
    rows: dict[str, FloatArray]
    transform: FloatArray | None = None
    damping: FloatArray | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def size(self) -> int:
        """Number of elastic coordinates ``N`` (``2n`` Timoshenko, ``n`` shear-rigid)."""
        return int(self.mass.shape[0])

    @property
    def tip_deflection_row(self) -> FloatArray:
        """The output row of the tip deflection ``w(L)``: ``rows["tip_deflection"]``."""
        return self.rows["tip_deflection"]

    @property
    def tip_slope_row(self) -> FloatArray:
        """The output row of the tip slope ``ψ(L)``: ``rows["tip_slope"]``."""
        return self.rows["tip_slope"]

    @property
    def root_moment_row(self) -> FloatArray:
        """The output row of the root bending moment: ``rows["root_moment"]``."""
        return self.rows["root_moment"]

    @property
    def root_shear_row(self) -> FloatArray:
        """The output row of the root shear force: ``rows["root_shear"]``."""
        return self.rows["root_shear"]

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
        """Coordinates ``[p; q]`` of the trial functions (undoes the condensation).

        Parameters
        ----------
        e
            Coordinates of this model, shape ``(N,)`` or ``(T, N)``.
        """
        e = np.asarray(e, dtype=float)
        return e if self.transform is None else e @ self.transform.T

    def centrifugal(self, variant: str) -> FloatArray:
        """``K_c`` of the named variant (its
        :meth:`~spinbeam.physics.variants.Variant.centrifugal`).

        Parameters
        ----------
        variant
            A registered variant's name (``"paper"``, ...).
        """
        return np.asarray(VARIANTS.get(variant).centrifugal(self))

    def critical_rate(self, variant: str) -> float:
        """Lowest constant spin rate at which ``K + θ̇² K_c`` of the named variant stops
        being positive definite (rad/s); ``inf`` if it never does.

        Parameters
        ----------
        variant
            A registered variant's name (``"paper"``, ...).
        """
        return float(VARIANTS.get(variant).critical_rate(self))

    def maps(self, x: ArrayLike) -> FieldMaps:
        """Field maps at points ``x`` (m).

        Parameters
        ----------
        x
            Stations along the beam (m).
        """
        return field_maps(self.functions, self.beam.length, x)

    def deflection(self, x: ArrayLike, e: ArrayLike) -> FloatArray:
        """``w(x)`` for coordinates ``e`` of shape ``(N,)`` or ``(T, N)``: shape ``(…, len(x))``.

        Parameters
        ----------
        x
            Stations along the beam (m), in ``[0, L]``.
        e
            Coordinates, shape ``(N,)`` or ``(T, N)``.
        """
        return self.expand(e) @ self.maps(x).w

    def rotation(self, x: ArrayLike, e: ArrayLike) -> FloatArray:
        """``ψ(x)`` for coordinates ``e`` of shape ``(N,)`` or ``(T, N)``.

        Parameters
        ----------
        x
            Stations along the beam (m), in ``[0, L]``.
        e
            Coordinates, shape ``(N,)`` or ``(T, N)``.
        """
        return self.expand(e) @ self.maps(x).psi

    def _quadrature(self) -> tuple[FloatArray, FloatArray, FieldMaps]:
        xg, wg = _gauss(self.model.n_quadrature)
        length = self.beam.length
        x = 0.5 * length * (xg + 1.0)
        return x, 0.5 * length * wg, self.maps(x)

    def _reduce(self, a: FloatArray) -> FloatArray:
        """A vector (or matrix) on the trial functions' coordinates, on ``e``."""
        if self.transform is None:
            return a
        return self.transform.T @ a if a.ndim == 1 else self.transform.T @ a @ self.transform

    def distributed_load(self, density: FloatArray | float) -> tuple[FloatArray, float]:
        """The generalised force of a transverse load ``f(x)`` (N/m, given at the quadrature
        points :meth:`quadrature_points` or as a constant): ``∫ f Φ_w dx`` on ``e`` and its
        moment about the hub axis ``∫ f (R + x) dx`` (in-plane; 0 out of plane).

        Parameters
        ----------
        density
            ``f`` at the quadrature points (N/m), or one value for a uniform load.
        """
        x, wq, q = self._quadrature()
        f = np.broadcast_to(np.asarray(density, dtype=float), x.shape)
        vector = self._reduce(q.w @ (wq * f))
        arm = float(np.sum(wq * f * (self.hub.radius + x)))
        return vector, (arm if self.model.bending == "in-plane" else 0.0)

    def quadrature_points(self) -> FloatArray:
        """The points ``x`` (m) at which :meth:`distributed_load` takes ``f``."""
        return self._quadrature()[0]

    def axial_matrix(self, force: FloatArray) -> FloatArray:
        """``∫ N(x) Φ_w′Φ_w′ᵀ dx``: the geometric stiffness of an axial force ``N`` (N, given
        at :meth:`quadrature_points`) acting along the beam.

        Parameters
        ----------
        force
            The axial force ``N`` at the quadrature points (N, tension positive).
        """
        _x, wq, q = self._quadrature()
        return _symmetric(self._reduce((q.dw * (wq * force)) @ q.dw.T))


def _symmetric(a: FloatArray) -> FloatArray:
    return 0.5 * (a + a.T)


def assemble(beam: Beam, hub: Hub, tip: Tip, model: ModelOptions) -> RitzMatrices:
    """Assemble the Ritz matrices (module docstring) for the given inputs and options.

    Parameters
    ----------
    beam, hub, tip
        The beam, the hub and the tip body.
    model
        The discretisation and the physics kept (terms, trial functions, bending plane,
        shear, rotary inertia).

    Returns
    -------
    RitzMatrices
        Mass, stiffness, the centrifugal parts, the couplings and the output rows."""
    functions = build(
        model.trial_functions,
        model.terms,
        Problem(beam=beam, tip=tip, shear=model.shear, rotary_inertia=model.rotary_inertia),
    )
    length, radius = beam.length, hub.radius
    xg, wg = _gauss(model.n_quadrature)
    x = 0.5 * length * (xg + 1.0)
    wq = 0.5 * length * wg
    q = field_maps(functions, length, 0.5 * (xg + 1.0) * length)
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

    row_maps = _RowMaps(root=root, tip=end, ei=ei, kga=beam.shear_stiffness, shear=model.shear)
    rows = {
        name: np.asarray(signal.row(row_maps), dtype=float).copy()
        for name, signal in SIGNALS.items()
        if signal.row is not None
    }
    transform = None
    if model.shear and not model.rotary_inertia:
        transform = _condensation(stiffness, pl[functions.n :], functions.n, tip.rotary_inertia)
        mass, stiffness, geometric, softening = (
            _symmetric(transform.T @ a @ transform) for a in (mass, stiffness, geometric, softening)
        )
        coupling = transform.T @ coupling
        rows = {name: transform.T @ r for name, r in rows.items()}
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
        rows=rows,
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

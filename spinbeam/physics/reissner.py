"""The geometrically exact (Simo–Reissner) planar beam on the rotating hub.

Kinematics, in the hub frame that turns with the hub angle θ: the material point at distance
``s`` from the root (at ``x = R``) moves to ``r(s, t) = (R + s + u, w)``; its section turns by
``φ(s, t)`` relative to the hub. The strains are

    ε = (1 + u′) cos φ + w′ sin φ − 1,   γ = w′ cos φ − (1 + u′) sin φ,   κ = φ′,

the strain energy ``V = ½∫(EA ε² + κGA γ² + EI κ²) ds`` and the kinetic energy is that of the
exact inertial velocity of every point: ``½∫ρA |ṙ + θ̇ ẑ × r|² ds + ½∫ρI (θ̇ + φ̇)² ds`` plus
the tip body at ``r(L)`` turning with ``θ + φ(L)`` and the hub ``½ I_h θ̇²``. No centrifugal
tension is assumed: stiffening follows from the kinematics.

Ritz fields ``w = Wᵀp``, ``φ = Ψᵀq`` (the trial functions of the small-deflection model) and
``u = Ψᵀa`` (the rotation functions, which vanish at the root) give ``e = [p; q; a]`` and the
Lagrangian

    L = ½ m(e) θ̇² + θ̇ b(e)·ė + ½ ėᵀ M_e ė − V(e),
    m(e) = μ + 2 g₀·e + eᵀ M_t e,   b(e) = c + S e,

with ``μ`` the rigid inertia of the straight beam, ``c`` its hub coupling, ``M_t`` the
translational mass (of ``w`` and ``u``), ``g₀`` the axial first moment and ``S`` the skew
matrix of ``∫ρA (u ẇ − w u̇)``. Lagrange's equations are exactly

    hub:      m(e) θ̈ + b(e)·ë + 2 θ̇ g(e)·ė = M,                 g(e) = g₀ + M_t e
    elastic:  M_e ë + b(e) θ̈ + 2 θ̇ S ė − θ̇² g(e) + f(e) = 0,     f = ∂V/∂e

(Coriolis ``2θ̇Sė``, centrifugal ``θ̇² g``, Euler ``b θ̈``). They are integrated by an implicit
collocation method (:mod:`spinbeam.solvers.implicit`) from their residual and its tangents:
the stiff axial and shear directions turn with the sections, which defeats the exponential
integrator's fixed linear part. The energy ``E = ½ m θ̇² + θ̇ b·ė + ½ ėᵀM_eė + V``
changes only by the hub work: ``dE/dt = M θ̇``.

At the clamped root ``φ = 0``, so the exact stress resultants there are linear in ``e``: the
root moment ``EIφ′(0)``, the shear ``κGA w′(0)`` and the axial force ``EA u′(0)``.

Examples
--------
>>> from spinbeam.inputs.presets import preset
>>> from spinbeam.physics.reissner import assemble_exact
>>> case = preset("paper-hL0.10")
>>> m = assemble_exact(case.beam, case.hub, case.tip, case.model)
>>> m.size  # p, q and a: 12 terms each
36
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from spinbeam.core.errors import ConfigError
from spinbeam.core.registry import LOAD_TYPES
from spinbeam.discretisation.matrices import RitzMatrices, _gauss, assemble, field_maps
from spinbeam.discretisation.steady import SteadySpin
from spinbeam.physics.equations import BeamEquations
from spinbeam.physics.forcing import ExternalForcing
from spinbeam.physics.outputs import RitzOutputs
from spinbeam.solvers import kernel
from spinbeam.solvers.driver import Status, Trajectory, integrate_states
from spinbeam.solvers.implicit import CollocationStepper

if TYPE_CHECKING:
    from spinbeam.core.signals import Context
    from spinbeam.inputs.case import Beam, Case, Hub, ModelOptions, Tip

__all__ = [
    "ExactEquations",
    "ExactMatrices",
    "assemble_exact",
    "internal_force_nonlinear",
    "internal_tangent",
    "internal_tangents",
    "strain_energy",
]

FloatArray = NDArray[np.float64]

#: The implicit stepper's longest step: this fraction of the first elastic period (L-stable
#: Radau IIA damps what its steps do not resolve).
STEP_PERIOD_FRACTION = 8.0


@dataclass(frozen=True, eq=False)
class ExactMatrices(RitzMatrices):
    """The Ritz data of the geometrically exact beam (``e = [p; q; a]``, ``3n`` values).

    The inherited fields hold the linear model of the straight beam (``mass``, ``stiffness``
    with the axial block, ``coupling``), ``geometric`` and ``softening`` are zero (nothing is
    assumed about the tension) and ``transform`` maps ``e`` to the bending coordinates
    ``[p; q]`` (so :meth:`deflection` and :meth:`rotation` work unchanged). The extra fields
    are the pieces of the exact Lagrangian (module docstring) and the quadrature data of the
    strain energy.
    """

    translational: FloatArray = dataclasses.field(default_factory=lambda: np.zeros((0, 0)))
    first_moment: FloatArray = dataclasses.field(default_factory=lambda: np.zeros(0))
    skew: FloatArray = dataclasses.field(default_factory=lambda: np.zeros((0, 0)))
    quadrature: dict[str, Any] = dataclasses.field(default_factory=dict)

    @property
    def coordinate_names(self) -> tuple[str, ...]:
        """``p1..pn`` (deflection), ``q1..qn`` (rotation), ``a1..an`` (axial)."""
        n = self.functions.n
        return tuple(f"{c}{k + 1}" for c in "pqa" for k in range(n))

    def hub_inertia(self, e: FloatArray, mu: float = 0.0) -> Any:
        """``μ + 2 f·e + eᵀ M_t e``: the inertia about the hub axis of the beam deformed by
        ``e`` (a vector: a number; states as columns: one per column), ``μ`` its undeformed
        value (default 0: the part the deformation adds).

        Parameters
        ----------
        e
            The coordinates.
        mu
            The inertia of the undeformed hub, beam and tip body (kg m²).
        """
        if e.ndim == 1:
            return mu + 2.0 * float(self.first_moment @ e) + float(e @ self.translational @ e)
        return mu + 2.0 * (self.first_moment @ e) + _dot(e, self.translational @ e)

    def axial_load(self, density: FloatArray | float) -> FloatArray:
        """``∫ f Ψ_u dx`` on ``e`` (the axial block): the generalised force of an axial load
        ``f`` (N/m, at :meth:`quadrature_points`, or one value), or the moment of a
        transverse one that the axial displacement adds to its arm.

        Parameters
        ----------
        density
            ``f`` at the quadrature points (N/m), or one value for a uniform load.
        """
        x, w, maps = self._quadrature()
        n = self.functions.n
        out = np.zeros(self.size)
        out[2 * n :] = maps.psi[n:] @ (w * np.broadcast_to(np.asarray(density, float), x.shape))
        return out

    def axial(self, x: Any, e: Any) -> FloatArray:
        """``u(x)`` for coordinates ``e`` of shape ``(N,)`` or ``(T, N)``."""
        n = self.functions.n
        maps = self.maps(x)
        return np.asarray(e, dtype=float)[..., 2 * n :] @ maps.psi[n:]


def require_exact_options(case_model: ModelOptions) -> None:
    if not case_model.shear:
        raise ConfigError(
            "model.shear",
            "true for variant 'exact' (the Simo–Reissner beam is shear-deformable; a large "
            "κGA approaches the shear-rigid limit)",
            case_model.shear,
        )
    if not case_model.rotary_inertia:
        raise ConfigError(
            "model.rotary_inertia",
            "true for variant 'exact' (its section rotations need the rotary inertia ρI)",
            case_model.rotary_inertia,
        )
    if case_model.bending != "in-plane":
        raise ConfigError(
            "model.bending",
            "'in-plane' for variant 'exact' (the geometrically exact variant is planar: "
            "bending in the plane of rotation)",
            case_model.bending,
        )


def assemble_exact(beam: Beam, hub: Hub, tip: Tip, model: ModelOptions) -> ExactMatrices:
    """The :class:`ExactMatrices` of the inputs (the bending blocks are those of
    :func:`spinbeam.discretisation.matrices.assemble`; the axial ones are added)."""
    require_exact_options(model)
    base = assemble(beam, hub, tip, model)
    functions = base.functions
    n = functions.n
    length, radius = beam.length, hub.radius
    points = max(model.n_quadrature, 3 * n + 24)  # the strain energy is not a polynomial
    xg, wg = _gauss(points)
    x = 0.5 * length * (xg + 1.0)
    wq = 0.5 * length * wg
    q = field_maps(functions, length, x)
    end = field_maps(functions, length, [length])
    root = field_maps(functions, length, [0.0])
    w_q, dw_q = q.w[:n], q.dw[:n]
    psi_q, dpsi_q = q.psi[n:], q.dpsi[n:]
    wl, ul = end.w[:n, 0], end.psi[n:, 0]
    rho_a, ea = beam.mass_per_length, beam.axial_stiffness

    mass_u = (psi_q * (wq * rho_a)) @ psi_q.T + tip.mass * np.outer(ul, ul)
    stiff_u = (dpsi_q * (wq * ea)) @ dpsi_q.T
    mass_w = (w_q * (wq * rho_a)) @ w_q.T + tip.mass * np.outer(wl, wl)
    cross = (w_q * (wq * rho_a)) @ psi_q.T + tip.mass * np.outer(wl, ul)  # ∫ρA W Uᵀ

    size = 3 * n
    p, qq, a = slice(0, n), slice(n, 2 * n), slice(2 * n, 3 * n)
    mass = np.zeros((size, size))
    mass[: 2 * n, : 2 * n] = base.mass
    mass[a, a] = 0.5 * (mass_u + mass_u.T)
    stiffness = np.zeros((size, size))
    stiffness[: 2 * n, : 2 * n] = base.stiffness
    stiffness[a, a] = 0.5 * (stiff_u + stiff_u.T)
    coupling = np.concatenate([base.coupling, np.zeros(n)])
    translational = np.zeros((size, size))
    translational[p, p] = 0.5 * (mass_w + mass_w.T)
    translational[a, a] = mass[a, a]
    first_moment = np.zeros(size)
    first_moment[a] = psi_q @ (wq * rho_a * (radius + x)) + tip.mass * (radius + length) * ul
    skew = np.zeros((size, size))
    skew[p, a] = cross
    skew[a, p] = -cross.T

    rows = {name: np.concatenate([row, np.zeros(n)]) for name, row in base.rows.items()}
    axial_row = np.zeros(size)
    axial_row[a] = ul
    rows["tip_axial_displacement"] = axial_row
    force_row = np.zeros(size)
    force_row[a] = ea * root.dpsi[n:, 0]
    rows["root_axial_force"] = force_row
    transform = np.zeros((2 * n, size))
    transform[:, : 2 * n] = np.eye(2 * n)
    zero = np.zeros((size, size))
    quadrature = {
        "weights": wq,
        "dw": dw_q,
        "psi": psi_q,
        "dpsi": dpsi_q,
        "ea": ea,
        "kga": beam.shear_stiffness,
        "ei": beam.bending_stiffness,
        "slices": (p, qq, a),
    }
    return ExactMatrices(
        beam=beam,
        hub=hub,
        tip=tip,
        model=model,
        functions=functions,
        mass=mass,
        stiffness=stiffness,
        geometric=zero,
        softening=zero,
        coupling=coupling,
        rigid_inertia=base.rigid_inertia,
        rows=rows,
        transform=transform,
        translational=translational,
        first_moment=first_moment,
        skew=skew,
        quadrature=quadrature,
    )


def _strains(m: ExactMatrices, e: FloatArray) -> dict[str, FloatArray]:
    """Strains and their pieces at the quadrature points for coordinates ``e`` (N, P)."""
    qd = m.quadrature
    p, q, a = qd["slices"]
    du = qd["dpsi"].T @ e[a]
    dw = qd["dw"].T @ e[p]
    phi = qd["psi"].T @ e[q]
    kappa = qd["dpsi"].T @ e[q]
    s, c = np.sin(phi), np.cos(phi)
    cm1 = -2.0 * np.sin(0.5 * phi) ** 2  # cos φ − 1 without cancellation
    # the strains minus their linear parts, written so that no large terms cancel
    eps_nl = du * cm1 + cm1 + dw * s
    gam_nl = dw * cm1 - du * s - (s - phi)
    return {
        "du": du,
        "dw": dw,
        "phi": phi,
        "kappa": kappa,
        "sin": s,
        "cos": c,
        "cm1": cm1,
        "eps": du + eps_nl,
        "gamma": dw - phi + gam_nl,
        "eps_nl": eps_nl,
        "gamma_nl": gam_nl,
    }


def internal_force_nonlinear(m: ExactMatrices, e: FloatArray) -> FloatArray:
    """``f(e) − K e``: the elastic force beyond its linear part, columns ``e`` (N, P).

    With ``N = EAε``, ``Q = κGAγ``: ``f_a = ∫(N cos φ − Q sin φ) U′``,
    ``f_p = ∫(N sin φ + Q cos φ) W′``, ``f_q = ∫EIφ′Ψ′ + (Nγ − Q(1 + ε)) Ψ``.
    """
    qd = m.quadrature
    p, q, a = qd["slices"]
    wq, ea, kga = qd["weights"], qd["ea"], qd["kga"]
    st = _strains(m, e)
    s, cm1 = st["sin"], st["cm1"]
    n_ax = ea * st["eps"]
    q_sh = kga * st["gamma"]
    # beyond the linear resultants EA u′ and κGA (w′ − φ)
    axial = ea * st["eps_nl"] * st["cos"] + ea * st["du"] * cm1 - q_sh * s
    transverse = n_ax * s + kga * st["gamma_nl"] * st["cos"] + kga * (st["dw"] - st["phi"]) * cm1
    # Nγ − Q(1 + ε) + κGA(w′ − φ) = Nγ − Qε − κGA γ_nl
    moment = n_ax * st["gamma"] - q_sh * st["eps"] - kga * st["gamma_nl"]
    out = np.zeros_like(e)
    out[a] = qd["dpsi"] @ (wq[:, None] * axial)
    out[p] = qd["dw"] @ (wq[:, None] * transverse)
    out[q] = qd["psi"] @ (wq[:, None] * moment)
    return out


def strain_energy(m: ExactMatrices, e: FloatArray) -> FloatArray:
    """``V(e)`` (J) for columns ``e`` (N, P)."""
    qd = m.quadrature
    st = _strains(m, e)
    density = qd["ea"] * st["eps"] ** 2 + qd["kga"] * st["gamma"] ** 2 + qd["ei"] * st["kappa"] ** 2
    return np.asarray(0.5 * (qd["weights"] @ density))


#: the nonzero entries (i ≤ j) of ∂²V/∂z² at a point, z = (u′, w′, φ, φ′)
_PAIRS = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2), (3, 3))


def _local_rates(m: ExactMatrices, ed: FloatArray) -> tuple[FloatArray, ...]:
    """``(u̇′, ẇ′, φ̇, φ̇′)`` at the quadrature points for rates ``ed`` (N, P)."""
    qd = m.quadrature
    p, q, a = qd["slices"]
    return qd["dpsi"].T @ ed[a], qd["dw"].T @ ed[p], qd["psi"].T @ ed[q], qd["dpsi"].T @ ed[q]


def material_damping_force(
    m: ExactMatrices, e: FloatArray, ed: FloatArray, beta: float
) -> FloatArray:
    """The generalised force of Kelvin–Voigt damping ``β`` (s) at states ``e`` and rates
    ``ed`` (N, P): the virtual work of the resultants ``β EA ε̇``, ``β κGA γ̇``, ``β EI κ̇``
    of the large-deflection strain rates.

    With ``z = (u′, w′, φ, φ′)``, ``ε̇ = c u̇′ + s ẇ′ + γ φ̇``, ``γ̇ = −s u̇′ + c ẇ′ −
    (1 + ε) φ̇`` and ``κ̇ = φ̇′``; the force is ``∫ (∂(ε, γ, κ)/∂z)ᵀ β D (ε̇, γ̇, κ̇)``
    mapped to the coordinates, i.e. ``β K_m(e) ė`` with ``K_m`` the material part of the
    tangent stiffness (:func:`internal_tangents` without the stress terms), so its power
    ``ėᵀ β K_m ė`` is never negative.
    """
    qd = m.quadrature
    p, q, a = qd["slices"]
    wq, ea, kga, ei = qd["weights"][:, None], qd["ea"], qd["kga"], qd["ei"]
    st = _strains(m, e)
    s, c, gam, one_eps = st["sin"], st["cos"], st["gamma"], 1.0 + st["eps"]
    dud, dwd, phid, kapd = _local_rates(m, ed)
    n_d = beta * ea * (c * dud + s * dwd + gam * phid)
    q_d = beta * kga * (-s * dud + c * dwd - one_eps * phid)
    out = np.zeros_like(e)
    out[a] = qd["dpsi"] @ (wq * (c * n_d - s * q_d))
    out[p] = qd["dw"] @ (wq * (s * n_d + c * q_d))
    out[q] = qd["psi"] @ (wq * (gam * n_d - one_eps * q_d)) + qd["dpsi"] @ (wq * (beta * ei * kapd))
    return out


def internal_tangents(m: ExactMatrices, e: FloatArray, *, stresses: bool = True) -> FloatArray:
    """``∂f/∂e`` at the states ``e`` (N, S): the tangent stiffnesses, shape (S, N, N).

    At each quadrature point the local variables are ``z = (u′, w′, φ, φ′)`` and
    ``∂²V/∂z² = JᵀDJ + N ∂²ε/∂z² + Q ∂²γ/∂z²`` with ``J = ∂(ε, γ, κ)/∂z`` and
    ``D = diag(EA, κGA, EI)``; only the φ row and column of the second derivatives of the
    strains are nonzero. ``stresses=False``: the material part ``JᵀDJ`` alone (what
    Kelvin–Voigt damping multiplies, :func:`material_damping_force`).
    """
    qd = m.quadrature
    p, q, a = qd["slices"]
    st = _strains(m, e)
    s, c = st["sin"], st["cos"]
    eps, gam = st["eps"], st["gamma"]
    ea, kga, ei = qd["ea"], qd["kga"], qd["ei"]
    n_ax, q_sh = (ea * eps, kga * gam) if stresses else (0.0 * eps, 0.0 * gam)
    one_eps = 1.0 + eps
    w = qd["weights"][:, None]
    h = {
        (0, 0): ea * c * c + kga * s * s,
        (0, 1): (ea - kga) * s * c,
        (0, 2): ea * c * gam + kga * s * one_eps - n_ax * s - q_sh * c,
        (1, 1): ea * s * s + kga * c * c,
        (1, 2): ea * s * gam - kga * c * one_eps + n_ax * c - q_sh * s,
        (2, 2): ea * gam * gam + kga * one_eps * one_eps - n_ax * one_eps - q_sh * gam,
    }
    maps = (qd["dpsi"], qd["dw"], qd["psi"], qd["dpsi"])
    blocks = (a, p, q, q)
    count = e.shape[1]
    out = np.zeros((count, e.shape[0], e.shape[0]))
    for i, j in _PAIRS:
        if (i, j) == (3, 3):
            block = np.broadcast_to(
                (maps[3] * (ei * qd["weights"])) @ maps[3].T, out[:, q, q].shape
            )
            out[:, q, q] += block
            continue
        value = (h[(i, j)] * w).T  # (S, Q)
        block = np.matmul(maps[i][None, :, :] * value[:, None, :], maps[j].T)
        out[:, blocks[i], blocks[j]] += block
        if i != j:
            out[:, blocks[j], blocks[i]] += np.transpose(block, (0, 2, 1))
    return out


def internal_tangent_material(m: ExactMatrices, e: FloatArray) -> FloatArray:
    """The material part ``JᵀDJ`` of ``∂f/∂e`` (N, N) at one state ``e`` (N,): what
    Kelvin–Voigt damping multiplies (:func:`material_damping_force`)."""
    return internal_tangents(m, e[:, None], stresses=False)[0]


def internal_tangent(m: ExactMatrices, e: FloatArray) -> FloatArray:
    """``∂f/∂e`` (N, N) at one state ``e`` (N,) (see :func:`internal_tangents`)."""
    return internal_tangents(m, e[:, None])[0]


def _compiled_kernels() -> Any:
    """The numba kernels of :mod:`spinbeam.physics._reissner_compiled`, or ``None`` without numba
    (or
    with ``SPINBEAM_COMPILED=0``)."""
    if not kernel.available():
        return None
    from spinbeam.physics import _reissner_compiled as _exact_compiled  # optional

    kernel.announce_compilation(
        (_exact_compiled.collocation, _exact_compiled.velocity_residual),
        "the geometrically exact beam's kernels",
        _exact_compiled.COMPILE_SECONDS,
    )
    return _exact_compiled


def _dot(x: FloatArray, y: FloatArray) -> FloatArray:
    return np.asarray(np.einsum("ij,ij->j", x, y))


class ExactForcing(ExternalForcing):
    """The loads and gravity on the geometrically exact beam: each load keeps its direction
    in the hub frame, transverse to the undeformed beam, at the displaced point it acts on
    (its arm about the hub axis grows by the load type's ``deformed_arm``), and gravity acts
    on every point at its displaced position (:class:`ExternalForcing` otherwise).

    Parameters
    ----------
    matrices
        The exact beam's :class:`ExactMatrices`.
    variant, case, **options
        As for :class:`~spinbeam.physics.forcing.ExternalForcing` (``drive``, ``mu``,
        ``kinematics``).
    """

    def __init__(self, matrices: ExactMatrices, variant: Any, case: Case, **options: Any) -> None:
        super().__init__(matrices, variant, case, **options)
        self.exact = matrices
        self.exact_loads = self._exact_load_terms()
        if self.gravity is not None:  # the axial weight vector: ∫ρA u dx + m_t u(L) per e
            self.gravity["axial"] = matrices.axial_load(case.beam.mass_per_length) + (
                case.tip.mass * np.asarray(matrices.rows["tip_axial_displacement"], dtype=float)
            )

    def _exact_load_terms(self) -> list[FloatArray]:
        """Per timed load (in :attr:`load_terms`' order), the row with which the
        deformation adds to its moment about the hub axis, as its load type declares it:
        ``u(L)`` for a tip force, ``∫ f u dx`` for a distributed load, 0 for a tip moment
        (the loads keep their direction in the hub frame, transverse to the undeformed beam,
        at the displaced points they act on)."""
        out = []
        for name, _g, _vector, _arm in self.load_terms:
            load = LOAD_TYPES.get(name)
            if load.deformed_arm is None:
                raise ConfigError(
                    f"loads.{name}",
                    "a load the 'exact' variant can take (this load type declares no exact "
                    "kinematics; use a small-deflection variant)",
                )
            out.append(np.array(load.deformed_arm(self.exact, self.case), dtype=float))
        return out

    def load_input(self, name: str, e: FloatArray | None = None) -> FloatArray:
        """A unit load's generalised force on ``y = [θ; e]`` about the deformed state ``e``:
        its moment arm grows by the load type's deformed arm ``r · e``.

        Parameters
        ----------
        name
            A registered load type.
        e
            The elastic state about which the model is linearised (``None``: straight).
        """
        out = super().load_input(name, e)
        load = LOAD_TYPES.get(name)
        if e is not None and load.deformed_arm is not None:
            out[0] += float(np.asarray(load.deformed_arm(self.exact, self.case), float) @ e)
        return out

    def gravity_force(self, theta: FloatArray, e: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Gravity's generalised force ``(Q_θ, Q_e)`` with the exact kinematics: the weight of
        every point at its displaced position ``(R + x + u, w)`` in the hub frame,
        ``Q_e = g [cos(θ−β) a − sin(θ−β) v]``, ``Q_θ = −g [sin(θ−β)(S + a·e) + cos(θ−β) v·e]``
        (``v``, ``a`` the transverse and axial weight vectors, ``S`` the first moment of mass).

        Parameters
        ----------
        theta
            Hub angles (rad), one per column of ``e``.
        e
            Coordinates, one column per angle.
        """
        grav = self.gravity
        assert grav is not None
        g, vector, axial = grav["g"], grav["vector"], grav["axial"]
        phase = theta - grav["direction"]
        sn, cs = np.sin(phase), np.cos(phase)
        q_e = g * (np.outer(axial, cs) - np.outer(vector, sn))
        q_theta = -g * (sn * (grav["first"] + axial @ e) + cs * (vector @ e))
        return q_theta, q_e

    def load_force(
        self, t: FloatArray, theta: FloatArray, e: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """All the loads' generalised force ``(Q_θ (P,), Q_e (N, P))``, exact kinematics."""
        q_theta = np.zeros(t.shape)
        q_e = np.zeros(e.shape)
        for (_name, g, vector, arm), extra in zip(self.load_terms, self.exact_loads, strict=True):
            value = np.asarray(g(t), dtype=float)
            q_e += np.outer(vector, value)
            q_theta += value * (arm + extra @ e)
        if self.gravity is not None:
            gq_theta, gq_e = self.gravity_force(theta, e)
            q_theta, q_e = q_theta + gq_theta, q_e + gq_e
        return q_theta, q_e

    def load_moment(self, t: FloatArray, theta: FloatArray, e: FloatArray) -> FloatArray:
        """The loads' moment about the hub axis (N m), the deformation's arm included.

        Parameters
        ----------
        t
            Times (s).
        theta
            Hub angles (rad) at ``t``.
        e
            Coordinates, one column per time.
        """
        return self.load_force(np.asarray(t, dtype=float), theta, e)[0]

    def load_power(self, ctx: Context) -> FloatArray | None:
        """The loads' power ``Q_θ θ̇ + Q_e·ė`` (W), ``None`` without loads.

        Parameters
        ----------
        ctx
            The outputs' context (times, hub motion, coordinates).
        """
        if self.loads is None:
            return None
        q_theta, q_e = self.load_force(ctx.t, ctx.theta, ctx.e)
        return np.asarray(q_theta * ctx.theta_dot + np.sum(q_e * ctx.e_dot, axis=0))

    def load_tangents(
        self, t: FloatArray, theta: FloatArray, e: FloatArray, gravity: bool = True
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``∂Q_θ/∂θ`` (P,), ``∂Q_θ/∂e`` (P, N) and ``∂Q_e/∂θ`` (N, P) of :meth:`load_force`
        (``Q_e`` does not depend on ``e``)."""
        d_tt = np.zeros(t.shape)
        d_te = np.zeros((t.size, e.shape[0]))
        d_et = np.zeros(e.shape)
        for (_name, g, _vector, _arm), extra in zip(self.load_terms, self.exact_loads, strict=True):
            d_te += np.outer(np.asarray(g(t), dtype=float), extra)
        grav = self.gravity
        if grav is not None and gravity:
            g, vector, axial = grav["g"], grav["vector"], grav["axial"]
            phase = theta - grav["direction"]
            sn, cs = np.sin(phase), np.cos(phase)
            d_tt += -g * (cs * (grav["first"] + axial @ e) - sn * (vector @ e))
            d_te += -g * (np.outer(sn, axial) + np.outer(cs, vector))
            d_et += -g * (np.outer(axial, sn) + np.outer(vector, cs))
        return d_tt, d_te, d_et

    def static_load(self, angle: float | None, time: float = 0.0) -> FloatArray:
        """``Q_e`` of ``[loads]`` at ``time`` (s; the loads keep their direction in the hub
        frame, so it does not depend on ``e``), with gravity at hub angle ``angle`` (rad) or
        without it (``None``: gravity turns in the hub frame of a spinning beam, which then
        has no static equilibrium under it)."""
        n = self.matrices.size
        q = np.zeros(n)
        for _name, g, vector, _arm in self.load_terms:
            q += float(np.asarray(g(np.array([float(time)])), dtype=float)[0]) * vector
        if self.gravity is not None and angle is not None:
            q += self.gravity_force(np.array([float(angle)]), np.zeros((n, 1)))[1][:, 0]
        return q


class ExactOutputs(RitzOutputs):
    """The exact beam's outputs: its hub torque and energy with the deformed inertia, the
    material damping's power, its axial signals; accelerations always from ``ÿ`` solved for
    (no linear-model shortcut).

    Parameters
    ----------
    eom
        The exact equations whose outputs these are.
    """

    eom: ExactEquations

    def dissipation_power(self, ctx: Context) -> FloatArray | None:
        """The power the damping dissipates (W): ``ė · f_d(e, ė)`` of the material damping in
        the large-deflection strain rates, else ``ėᵀC_e ė``; ``None`` when undamped."""
        eom = self.eom
        if eom._material > 0.0:
            force = material_damping_force(eom.exact, ctx.e, ctx.e_dot, eom._material)
            return _dot(ctx.e_dot, force)
        return super().dissipation_power(ctx)

    def hub_torque(self, ctx: Context) -> FloatArray:
        """Prescribed or the feedback law's (torque drive), or ``m(e)θ̈ + b(e)·ë + 2θ̇ g(e)·ė``
        (velocity drive)."""
        eom = self.eom
        if eom.free_hub:
            return super().hub_torque(ctx)
        m = eom.exact
        e, ed = ctx.e, ctx.e_dot
        mass = m.hub_inertia(e, eom.mu)
        b = m.coupling[:, None] + m.skew @ e
        g = m.first_moment[:, None] + m.translational @ e
        torque = mass * ctx.theta_ddot + _dot(b, ctx.e_ddot) + 2.0 * ctx.theta_dot * _dot(g, ed)
        if eom.loads is not None:  # what the loads' moment does not supply
            torque = torque - eom.forcing.load_moment(ctx.t, ctx.theta, e)
        return np.asarray(torque)

    def energy(self, ctx: Context) -> FloatArray:
        """``E = ½ m(e) θ̇² + θ̇ b(e)·ė + ½ ėᵀM_eė + V(e)`` (J); ``dE/dt = M θ̇``."""
        eom = self.eom
        m = eom.exact
        e, ed, rate = ctx.e, ctx.e_dot, ctx.theta_dot
        mass = m.hub_inertia(e, eom.mu)
        b = m.coupling[:, None] + m.skew @ e
        return np.asarray(
            0.5 * mass * rate**2
            + rate * _dot(b, ed)
            + 0.5 * _dot(ed, m.mass @ ed)
            + strain_energy(m, e)
        )

    def diagnose(self, y: FloatArray) -> dict[str, float]:
        """The largest tip deflection over the length at a diverged run's states (columns
        ``y``)."""
        eom = self.eom
        out: dict[str, float] = {}
        if y.shape[1] == 0:
            return out
        tip = eom.matrices.rows["tip_deflection"] @ eom.elastic(y)
        out["max_tip_over_length"] = float(np.max(np.abs(tip))) / eom.case.beam.length
        return out

    def row_acceleration(self, ctx: Context, row: FloatArray) -> FloatArray:
        """``rᵀë``: from the beam's accelerations (solved for; no linear-model shortcut)."""
        return np.asarray(row @ ctx.e_ddot)

    def signal(self, name: str, ctx: Context) -> FloatArray | None:
        """The axial signals, which only this model has."""
        eom = self.eom
        if name in ("tip_axial_displacement", "root_axial_force"):
            return np.asarray(eom.matrices.rows[name] @ ctx.e)
        return None

    def hub_acceleration(self, t: FloatArray, y: FloatArray, yd: FloatArray) -> FloatArray | None:
        """``None``: the exact beam's hub equation couples θ̈ to the beam's accelerations
        through its deformed inertia, so θ̈ comes with ``ÿ``."""
        return None


def _resampled(out: Trajectory, stepper: CollocationStepper, t_out: FloatArray) -> Trajectory:
    """``out`` at the output times ``t_out`` from its stepper's steps (no new integration)."""
    d = out.y.shape[0]
    u = stepper.states_at(np.asarray(t_out, dtype=float), out.t_stop)
    return dataclasses.replace(out, t=np.array(t_out, dtype=float), y=u[:d], yd=u[d:])


class ExactEquations(BeamEquations):
    """The equations of one case with the geometrically exact beam (module docstring).

    It builds on :class:`~spinbeam.physics.equations.BeamEquations`, the linear model of the
    straight, non-rotating beam (axial block included: ``mass``, ``stiffness``, the modes)
    with its drive, forcing and outputs parts (its own :class:`ExactForcing` and
    :class:`ExactOutputs`), as the small-deflection variants' equations do, and writes
    everything else exactly: :meth:`force` in the linear model's form, :meth:`residual` and
    :meth:`tangents` for the implicit stepper (:meth:`integrate`).
    """

    forcing_type: ClassVar[type[ExternalForcing]] = ExactForcing
    forcing: ExactForcing
    outputs_type: ClassVar[type[RitzOutputs]] = ExactOutputs

    def __init__(self, matrices: ExactMatrices, variant: Any, case: Case) -> None:
        super().__init__(matrices, variant, case)
        self.exact: ExactMatrices = matrices
        o = self.offset
        self._elastic_mass = np.ascontiguousarray(self.mass[o:, o:])
        self._elastic_stiffness = np.ascontiguousarray(self.stiffness[o:, o:])
        # [damping]: C_e of the linearised modes about the undeformed, non-rotating state
        # (modal ratios or Rayleigh α M + β K of the straight beam, axial block included),
        # a viscous force −C_e ė in the beam's coordinates
        self._elastic_damping = (
            None if self.damping is None else np.ascontiguousarray(self.damping[o:, o:])
        )
        # damping.material: Kelvin–Voigt in the beam's own strain rates (integration); the
        # linearisations (about_spin) keep its value at the straight beam, β K, above
        self._material = 0.0 if case.damping is None else float(case.damping.material)
        self._kernels: Any = _compiled_kernels()
        if self._kernels is not None:
            qd = matrices.quadrature
            bend = (qd["dpsi"] * (qd["ei"] * qd["weights"])) @ qd["dpsi"].T
            self._kernel_data = tuple(
                np.ascontiguousarray(a)
                for a in (qd["dw"], qd["psi"], qd["dpsi"], qd["weights"], bend)
            )
            self._n = matrices.functions.n

    def _kinematics(self, t: Any) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The maneuver at ``t``, remembered for the last few time arrays (Newton's
        iterations ask again and again at the same stage times)."""
        if isinstance(t, np.ndarray) and t.size <= 16:
            key = t.tobytes()
            cache = self.__dict__.setdefault("_stage_kinematics", {})
            value = cache.get(key)
            if value is None:
                if len(cache) > 64:
                    cache.clear()
                value = self.maneuver.kinematics(t)
                cache[key] = value
            return value
        return super()._kinematics(t)

    def static_tip_load(self, tip_deflection: float, steps: int = 10) -> tuple[FloatArray, float]:
        """The exact static equilibrium of the beam (hub at rest) under a tip force of fixed
        direction, perpendicular to the undeformed beam, that deflects the tip by
        ``tip_deflection`` (m): the coordinates ``e`` and the force ``P`` (N).

        Newton's method on ``f(e) = P r`` with ``r·e = w(L)`` (``f = ∂V/∂e`` the exact
        internal force, ``r`` the tip deflection's row), the target reached in ``steps``
        equal increments; a ConfigError if it does not converge (a beam folded over)."""
        m = self.exact
        row = np.asarray(m.rows["tip_deflection"], dtype=float)
        stiffness = self._elastic_stiffness
        n = row.size
        e = np.zeros(n)
        force = 0.0
        scale = float(np.max(np.abs(np.diag(stiffness)))) * max(abs(tip_deflection), 1e-300)
        for k in range(1, steps + 1):
            target = tip_deflection * k / steps
            for _ in range(50):
                internal = stiffness @ e + internal_force_nonlinear(m, e[:, None])[:, 0]
                r1 = internal - force * row
                r2 = float(row @ e) - target
                if np.max(np.abs(r1)) <= 1e-13 * scale and abs(r2) <= 1e-14 * abs(target):
                    break
                jac = np.zeros((n + 1, n + 1))
                jac[:n, :n] = internal_tangent(m, e)
                jac[:n, n] = -row
                jac[n, :n] = row
                step = np.linalg.solve(jac, -np.concatenate([r1, [r2]]))
                e = e + step[:n]
                force += float(step[n])
            else:
                raise ConfigError(
                    "initial.tip_deflection",
                    "a tip deflection the beam can hold under a tip force (Newton's method "
                    "did not converge)",
                    tip_deflection,
                )
        return e, force

    def spin_equilibrium(
        self,
        spin_rate: float,
        steps: int = 8,
        *,
        angle: float | None = None,
        loaded: bool = False,
        time: float = 0.0,
    ) -> FloatArray:
        """The beam's exact equilibrium in the hub frame at steady spin ``spin_rate``: the
        coordinates ``e`` of ``K e + f_nl(e) = Ω² g(e)`` (the beam stretched by its own
        centrifugal force and the tip body's, at rest relative to the hub), and with
        ``loaded`` the static loads ``+ Q_e`` of :meth:`static_load` (gravity at ``angle``).

        Newton's method with the tangent ``∂f/∂e − Ω² M_t``, Ω² and the loads reached in
        ``steps`` equal increments; a ValueError if it does not converge (a rate or a load
        beyond the beam's strength).

        Parameters
        ----------
        spin_rate
            The steady hub rate Ω (rad/s).
        steps
            Increments of Ω² and of the loads (continuation).
        angle
            The hub angle gravity acts at (rad; with ``loaded``).
        loaded
            Include the static loads.
        time
            With ``loaded``: the time the loads take their values at (s).
        """
        m = self.exact
        stiffness = self._elastic_stiffness
        n = stiffness.shape[0]
        e = np.zeros(n)
        load = self.forcing.static_load(angle, time) if loaded else np.zeros(n)
        if spin_rate == 0.0 and not np.any(load):
            return e
        scale = float(np.max(np.abs(stiffness @ np.ones(n)))) + 1e-300
        scale += float(np.max(np.abs(load)))
        for k in range(1, steps + 1):
            rate2 = spin_rate**2 * k / steps
            for _ in range(50):
                r = (
                    stiffness @ e
                    + internal_force_nonlinear(m, e[:, None])[:, 0]
                    - rate2 * (m.first_moment + m.translational @ e)
                    - (k / steps) * load
                )
                if np.max(np.abs(r)) <= 1e-14 * scale * (1.0 + float(np.max(np.abs(e)))):
                    break
                e = e - np.linalg.solve(internal_tangent(m, e) - rate2 * m.translational, r)
            else:
                raise ValueError(
                    f"no steady equilibrium of the exact beam at {spin_rate} rad/s"
                    + (" under its static loads" if loaded else "")
                )
        return e

    def hub_momentum(self, y: FloatArray, yd: FloatArray) -> float:
        """The angular momentum about the hub axis of the deformed beam, ``m(e)θ̇ + b(e)·ė``.

        Parameters
        ----------
        y, yd
            The state ``[θ; e]`` and its rate.
        """
        m = self.exact
        e, ed = y[1:], yd[1:]
        inertia = m.hub_inertia(e, self.mu)
        return inertia * float(yd[0]) + float((m.coupling + m.skew @ e) @ ed)

    def steady_rate(
        self, momentum: float, *, angle: float | None = None, time: float = 0.0
    ) -> float:
        """The steady hub rate Ω that holds the angular momentum ``momentum`` about the hub
        axis with the beam at rest in its equilibrium there: ``m(e*(Ω)) Ω = H``, with
        ``m(e) = μ + 2 f·e + eᵀ M_t e`` the deformed beam's inertia (:meth:`hub_momentum`)
        and ``e*`` the equilibrium under the static loads at ``time`` (gravity at ``angle``),
        by fixed-point iteration from ``H/μ``.

        Parameters
        ----------
        momentum
            The angular momentum H (kg m²/s).
        angle, time
            As for :meth:`spin_equilibrium` (with the loads).
        """
        m = self.exact
        rate = float(momentum) / self.mu
        for _ in range(50):
            try:
                e = self.spin_equilibrium(rate, angle=angle, loaded=True, time=time)
            except ValueError as exc:
                raise ConfigError(
                    "time", "a state whose spin the beam can hold", f"{rate:.6g} rad/s ({exc})"
                ) from None
            inertia = m.hub_inertia(e, self.mu)
            new = float(momentum) / inertia
            if abs(new - rate) <= 1e-13 * abs(new):
                return new
            rate = new
        return rate

    def operating_point(
        self,
        spin_rate: float,
        angle: float | None = None,
        *,
        loaded: bool = True,
        time: float = 0.0,
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """The exact equations linearised on ``y = [θ; e]`` about steady spin at
        ``spin_rate`` under the static loads (gravity at hub angle ``angle``; ``None``:
        none; with gravity only at rest; a ConfigError naming ``spin_rate`` where the beam has
        no such equilibrium): ``(e*, M, C, K)`` with
        ``M δÿ + C δẏ + K δy`` the change of the residual's
        rows (the hub row without the applied torque) and the equilibrium ``e*`` of
        :meth:`spin_equilibrium`. A unit load's generalised force there is
        :meth:`load_input` at ``e*`` (a tip force's hub row the arm ``R + L + u(L)``).

        Parameters
        ----------
        spin_rate
            The steady hub rate Ω (rad/s).
        angle
            The hub angle gravity acts at (rad), or ``None``.
        loaded
            ``False``: without the loads (the stretched beam alone, :meth:`about_spin`).
        time
            The time the loads take their values at (s).
        """
        m = self.exact
        rate = float(spin_rate)
        if loaded and self.forcing.gravity is not None and angle is not None and rate != 0.0:
            raise ConfigError(
                "spin_rate",
                "0 with gravity (gravity turns in the hub frame of a spinning beam, which then "
                "has no static equilibrium to linearise about)",
                spin_rate,
            )
        try:
            e = self.spin_equilibrium(rate, angle=angle, loaded=loaded, time=time)
        except ValueError as exc:  # Newton found no equilibrium: a rate or load too large
            raise ConfigError(
                "spin_rate", "a steady spin the beam can hold", f"{spin_rate} ({exc})"
            ) from None
        n = e.size
        elastic = internal_tangent(m, e) - rate**2 * m.translational
        g = m.first_moment + m.translational @ e
        mass = np.zeros((n + 1, n + 1))
        mass[0, 0] = m.hub_inertia(e, self.mu)
        mass[0, 1:] = m.coupling + m.skew @ e
        mass[1:, 0] = m.coupling + m.skew @ e
        mass[1:, 1:] = self._elastic_mass
        damping = np.zeros((n + 1, n + 1))
        damping[1:, 1:] = 2.0 * rate * m.skew
        if self._material > 0.0:  # Kelvin–Voigt about the deformed state: β K_m(e*)
            damping[1:, 1:] += self._material * internal_tangent_material(m, e)
        elif self._elastic_damping is not None:
            damping[1:, 1:] += self._elastic_damping
        damping[0, 1:] = 2.0 * rate * g
        damping[1:, 0] = -2.0 * rate * g
        stiffness = np.zeros((n + 1, n + 1))
        stiffness[1:, 1:] = elastic
        if self.loads is not None and loaded:  # − ∂Q/∂y of the loads (gravity at an angle)
            theta = np.array([0.0 if angle is None else float(angle)])
            d_tt, d_te, d_et = self.forcing.load_tangents(
                np.array([float(time)]), theta, e[:, None], gravity=angle is not None
            )
            stiffness[0, 0] -= float(d_tt[0])
            stiffness[0, 1:] -= d_te[0]
            stiffness[1:, 0] -= d_et[:, 0]
        return e, mass, damping, stiffness

    def about_spin(
        self,
        spin_rate: float,
        *,
        loaded: bool = False,
        angle: float | None = None,
        time: float = 0.0,
    ) -> SteadySpin:
        """The exact equations linearised about steady spin at ``spin_rate`` (rad/s): about
        the stretched equilibrium :meth:`spin_equilibrium` ``e*``, with the tangent
        stiffness ``∂f/∂e(e*) − Ω² M_t``, the Coriolis coupling ``2Ω S`` (gyroscopic, in
        the damping slot with ``[damping]``'s ``C_e``) and, for a free hub, the hub row of
        the deformed inertia ``m(e*)``, ``b(e*)`` and its Coriolis terms ``±2Ω g(e*)``:
        :meth:`operating_point`, without the loads unless ``loaded``.
        The frequencies are those the beam rings at after a maneuver that ends at Ω.

        Parameters
        ----------
        spin_rate
            The steady hub rate Ω (rad/s).
        loaded
            About the equilibrium under the static loads too (their values at ``time``).
        angle
            With ``loaded``: the hub angle gravity acts at (rad; ``None``: no gravity).
        time
            With ``loaded``: the time the loads take their values at (s).
        """
        rate = float(spin_rate)
        _e, mass, damping, stiffness = self.operating_point(rate, angle, loaded=loaded, time=time)
        elastic = stiffness[1:, 1:]
        gyro = damping[1:, 1:] if np.any(damping[1:, 1:]) else None  # 2ΩS and C_e
        if not self.free_hub:
            return SteadySpin(self._elastic_mass, gyro, elastic, rate, False, self.exact, elastic)
        if gyro is None:  # at rest, undamped: the straight beam's linear model
            return SteadySpin(self.mass, None, stiffness, rate, True, self.exact, elastic)
        return SteadySpin(mass, damping, stiffness, rate, True, self.exact, elastic)

    def initial_shape(self) -> tuple[FloatArray, FloatArray]:
        """``[initial]``'s ``e`` and ``ė``: a ``tip_deflection`` is the exact static shape
        under a tip force (:meth:`static_tip_load`, right at any amplitude); modal amplitudes
        and velocities are of the linear modes about the undeformed state."""
        e0, ed0 = super().initial_shape()
        if self.initial is not None and self.initial.tip_deflection is not None:
            e0 = self.static_tip_load(float(self.initial.tip_deflection))[0]
        return e0, ed0

    def remainder_vanishes_after(self) -> float:
        """Never: the elastic forces are nonlinear even at rest."""
        return float(np.inf)

    # ------------------------------------------------------------------ physics
    def _solve_hub(
        self, f: FloatArray, y: FloatArray, yd: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``ÿ`` of ``(M₀ + ΔM(e)) ÿ = f − K₀y − C₀ẏ`` (torque drive), with ``ΔM`` of rank two:
        ``ΔM = e₀dᵀ + ŝe₀ᵀ``, ``d = [δ; s]``, ``δ = m(e) − μ``, ``s = Se``."""
        m = self.exact
        e = self.elastic(y)
        s = m.skew @ e
        delta = m.hub_inertia(e)
        rhs = f - self.stiffness @ y
        if self.damping is not None:
            rhs = rhs - self.damping @ yd
        inv = self.inverse_mass
        z = inv @ rhs
        h0 = inv[:, 0]
        hs = inv[:, 1:] @ s
        d_z = delta * z[0] + _dot(s, z[1:])
        d_h0 = delta * h0[0] + s.T @ h0[1:]
        d_hs = delta * hs[0] + _dot(s, hs[1:])
        # (I + Qᵀ M₀⁻¹ P) [α; β] = Qᵀ z with Q = [d, e₀], P = [e₀, ŝ]
        a11, a12 = 1.0 + d_h0, d_hs
        a21, a22 = np.full_like(delta, h0[0]), 1.0 + hs[0]
        b1, b2 = d_z, z[0]
        det = a11 * a22 - a12 * a21
        alpha = (b1 * a22 - a12 * b2) / det
        beta = (a11 * b2 - a21 * b1) / det
        ydd = z - np.outer(h0, alpha) - hs * beta
        return ydd, delta, s

    def force(self, t: FloatArray | float, y: FloatArray, yd: FloatArray) -> FloatArray:
        """All the forcing ``f`` with ``M₀ÿ + C₀ẏ + K₀y = f`` (states as columns or one)."""
        single = y.ndim == 1
        y2 = y if y.ndim == 2 else y[:, None]
        yd2 = yd if yd.ndim == 2 else yd[:, None]
        cols = y2.shape[1]
        t_arr = np.broadcast_to(np.asarray(t, dtype=float), (cols,))
        m = self.exact
        e, ed = self.elastic(y2), self.elastic(yd2)
        g = m.first_moment[:, None] + m.translational @ e
        elastic = -internal_force_nonlinear(m, e)
        if self.free_hub:
            rate = yd2[0]
            torque = self._applied_torque(t_arr, y2, yd2)
            if self.forcing.pd:  # the linear part K₀, C₀ holds the PD law's −k_p θ − k_d θ̇
                assert self.control is not None
                torque = torque + self.control.kp * y2[0] + self.control.kd * yd2[0]
            elastic += -2.0 * rate * (m.skew @ ed) + rate**2 * g
            f = np.vstack([(torque - 2.0 * rate * _dot(g, ed))[None, :], elastic])
            if self.loads is not None:
                q_theta, q_e = self.forcing.load_force(t_arr, y2[0], e)
                f[0] += q_theta
                f[1:] += q_e
            ydd, delta, s = self._solve_hub(f, y2, yd2)
            f[0] -= delta * ydd[0] + _dot(s, ydd[1:])
            f[1:] -= s * ydd[0]
        else:
            rate, accel = self.rate_accel(t_arr)
            f = elastic - np.outer(m.coupling, accel)
            f += -(m.skew @ e) * accel - 2.0 * rate * (m.skew @ ed) + rate**2 * g
            if self.loads is not None:
                f = f + self.forcing.load_force(t_arr, self.forcing.prescribed_angle(t_arr), e)[1]
        return f[:, 0] if single else f

    def _applied_torque(self, t: FloatArray, y: FloatArray, yd: FloatArray) -> FloatArray:
        """The hub torque of a free hub at states given as columns: the feedback law's, or
        the maneuver's open-loop torque."""
        if self.control is not None:
            return np.asarray(self.forcing.control_torque(t, y, yd), dtype=float)
        return np.asarray(self.maneuver.torque(t, self.mu), dtype=float)

    def _control_tangents(
        self, t: FloatArray, y: FloatArray, yd: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """``∂M/∂θ`` and ``∂M/∂θ̇`` of the feedback torque per column: ``−k_p`` and ``−k_d``
        for the PD law (below its saturation), central differences for a callable law (its
        dependence on the beam's coordinates is left to Newton's iteration)."""
        assert self.control is not None
        torque = self.forcing.control_torque
        out = []
        for which, array in ((0, y), (1, yd)):
            step = 1e-6 * np.maximum(np.abs(array[0]), 1e-3)
            hi, lo = array.copy(), array.copy()
            hi[0] += step
            lo[0] -= step
            if which == 0:
                up, down = torque(t, hi, yd), torque(t, lo, yd)
            else:
                up, down = torque(t, y, hi), torque(t, y, lo)
            out.append((np.asarray(up) - np.asarray(down)) / (2.0 * step))
        return out[0], out[1]

    def modal_accelerations(self, t: FloatArray, y: FloatArray, yd: FloatArray) -> FloatArray:
        """The accelerations projected on the straight beam's modes (solved for)."""
        return self.modes().to_modal(self.accelerations(t, y, yd))

    # ------------------------------------------------------------------ implicit steps
    def _hub_rates(
        self, t: FloatArray, yd: FloatArray, ydd: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """θ̇ and θ̈ per column: from the state (torque drive) or the maneuver (velocity)."""
        if self.free_hub:
            return np.ascontiguousarray(yd[0]), np.ascontiguousarray(ydd[0])
        count = yd.shape[1]
        _, rate, accel = self._kinematics(np.asarray(t, dtype=float))
        rate, accel = np.asarray(rate, dtype=float), np.asarray(accel, dtype=float)
        if rate.shape != (count,):  # one time for every column
            rate, accel = np.full(count, float(rate)), np.full(count, float(accel))
        return rate, accel

    def _elastic_residual(
        self, e: FloatArray, ed: FloatArray, ee: FloatArray, rate: FloatArray, accel: FloatArray
    ) -> FloatArray:
        """The elastic rows of :meth:`residual`,
        ``M_e ë + (c + S e) θ̈ + K e + f_nl(e) + 2θ̇ S ė − θ̇² g(e)`` (numba kernel if there)."""
        m = self.exact
        if self._kernels is not None:
            dw, psi, dpsi, wq, _bend = self._kernel_data
            out = np.empty_like(e)
            self._kernels.velocity_residual(
                self._elastic_mass, self._elastic_stiffness, m.skew, m.translational,
                m.first_moment, m.coupling, dw, psi, dpsi, wq,
                float(m.quadrature["ea"]), float(m.quadrature["kga"]), self._n,
                e, ed, ee, rate, accel, out,
            )  # fmt: skip
            return out
        g = m.first_moment[:, None] + m.translational @ e
        return (
            self._elastic_mass @ ee
            + np.outer(m.coupling, accel)
            + (m.skew @ e) * accel
            + self._elastic_stiffness @ e
            + internal_force_nonlinear(m, e)
            + 2.0 * rate * (m.skew @ ed)
            - rate**2 * g
        )

    def _elastic_tangents(self, e: FloatArray, rate: FloatArray, accel: FloatArray) -> FloatArray:
        """``∂f/∂e − θ̇² M_t + θ̈ S`` per column, (S, N, N): the NumPy reference (the compiled
        Newton iteration has its own,
        :func:`spinbeam.physics._reissner_compiled.velocity_tangents`)."""
        m = self.exact
        return (
            internal_tangents(m, e)
            + accel[:, None, None] * m.skew
            - rate[:, None, None] ** 2 * m.translational
        )

    def residual(self, t: FloatArray, y: FloatArray, yd: FloatArray, ydd: FloatArray) -> FloatArray:
        """``M(y) ÿ + K₀y − F(t, y, ẏ)`` for states as columns: zero on a solution (what the
        implicit stepper solves; ``F`` holds the velocity terms and the nonlinear forces).

        The elastic rows are the same for both drives (θ̇, θ̈ from the maneuver or the state);
        the torque drive adds the hub row ``m(e) θ̈ + b(e)·ë + 2θ̇ g(e)·ė − M``."""
        o = self.offset
        rate, accel = self._hub_rates(t, yd, ydd)
        e, ed, ee = (np.ascontiguousarray(a[o:]) for a in (y, yd, ydd))
        elastic = self._elastic_residual(e, ed, ee, rate, accel)
        if self._material > 0.0:  # Kelvin–Voigt: in the large-deflection strain rates
            elastic = elastic + material_damping_force(self.exact, e, ed, self._material)
        elif self._elastic_damping is not None:
            elastic = elastic + self._elastic_damping @ ed
        q_theta = None
        if self.loads is not None:
            theta = (
                y[0] if self.free_hub else self.forcing.prescribed_angle(np.asarray(t, dtype=float))
            )
            q_theta, q_e = self.forcing.load_force(np.asarray(t, dtype=float), theta, e)
            elastic = elastic - q_e
        if not self.free_hub:
            return elastic
        m = self.exact
        g = m.first_moment[:, None] + m.translational @ e
        delta = m.hub_inertia(e)
        torque = self._applied_torque(t, y, yd)
        hub = (self.mu + delta) * accel + m.coupling @ ee + _dot(m.skew @ e, ee)
        hub = hub - torque + 2.0 * rate * _dot(g, ed)
        if q_theta is not None:
            hub = hub - q_theta
        return np.vstack([hub[None, :], elastic])

    def tangents(
        self, t: FloatArray, y: FloatArray, yd: FloatArray, ydd: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(M_J, K_T, C_T)``, each (S, d, d): the derivatives of :meth:`residual` with
        respect to ``ÿ``, ``y`` and ``ẏ`` at the states given as S columns (Newton's matrix
        in :class:`~spinbeam.solvers.implicit.CollocationStepper`)."""
        m = self.exact
        o = self.offset
        count, d = y.shape[1], self.size
        rate, accel = self._hub_rates(t, yd, ydd)
        e = np.ascontiguousarray(y[o:])
        elastic = self._elastic_tangents(e, rate, accel)
        damping: Any = 0.0 if self._elastic_damping is None else self._elastic_damping
        if self._material > 0.0:  # ∂f_d/∂ė = β K_m(e) (its small ∂f_d/∂e left out of Newton's)
            damping = self._material * internal_tangents(m, e, stresses=False)
        if not self.free_hub:  # (velocity drive: the loads' Q_e does not depend on e)
            c_t = 2.0 * rate[:, None, None] * m.skew + damping
            return np.broadcast_to(self.mass, (count, d, d)), elastic, c_t
        ed, ee = yd[o:], ydd[o:]
        g = m.first_moment[:, None] + m.translational @ e  # (N, S)
        k_t = np.zeros((count, d, d))
        k_t[:, 1:, 1:] = elastic
        # the hub row's dependence on e, the mass matrix's own included
        k_t[:, 0, 1:] = (2.0 * g * accel - m.skew @ ee + 2.0 * rate * (m.translational @ ed)).T
        c_t = np.zeros((count, d, d))
        c_t[:, 1:, 1:] = 2.0 * rate[:, None, None] * m.skew + damping
        c_t[:, 0, 0] = 2.0 * _dot(g, ed)
        if self.control is not None:  # the hub row's − M(t, θ, θ̇)
            d_theta, d_rate = self._control_tangents(t, y, yd)
            k_t[:, 0, 0] -= d_theta
            c_t[:, 0, 0] -= d_rate
        if self.loads is not None:  # the residual's − Q_θ and − Q_e
            d_tt, d_te, d_et = self.forcing.load_tangents(np.asarray(t, dtype=float), y[0], e)
            k_t[:, 0, 0] -= d_tt
            k_t[:, 0, 1:] -= d_te
            k_t[:, 1:, 0] -= d_et.T
        c_t[:, 0, 1:] = (2.0 * rate * g).T
        c_t[:, 1:, 0] = (2.0 * (m.skew @ ed) - 2.0 * rate * g).T
        s = m.skew @ e
        mass = np.repeat(self.mass[None], count, axis=0)
        mass[:, 0, 0] += m.hub_inertia(e)
        mass[:, 0, 1:] += s.T
        mass[:, 1:, 0] += s.T
        return mass, k_t, c_t

    @property
    def collocation_step(self) -> Any:
        """The compiled Newton iteration of one implicit step (numba, both drives), or
        ``None``: then :class:`~spinbeam.solvers.implicit.CollocationStepper` runs its own
        NumPy loop over :meth:`residual` and :meth:`tangents`."""
        plain = self._elastic_damping is None and self.control is None and self.loads is None
        if self._kernels is None or not plain:
            return None  # the compiled iteration has no damping, feedback or loads: NumPy's has
        return self._collocation_step

    def _kernel_model(self) -> tuple[Any, ...]:
        """The matrices and quadrature data of
        :func:`spinbeam.physics._reissner_compiled.collocation`,
        in its order."""
        cached = self.__dict__.get("_model_tuple")
        if cached is None:
            m = self.exact
            dw, psi, dpsi, wq, bend = self._kernel_data
            cached = self._model_tuple = (
                self._elastic_mass, self._elastic_stiffness, m.skew, m.translational,
                m.first_moment, m.coupling, dw, psi, dpsi, wq, bend,
                float(m.quadrature["ea"]), float(m.quadrature["kga"]), self._n,
                np.ascontiguousarray(self.mass), float(self.mu),
            )  # fmt: skip
        return cached

    def _collocation_step(
        self,
        times: FloatArray,
        h: float,
        y0: FloatArray,
        v0: FloatArray,
        a0: FloatArray,
        tableau: Any,
        rows: FloatArray,
        scale: FloatArray,
        rtol: float,
        refresh: float,
    ) -> tuple[FloatArray | None, int, int, FloatArray]:
        if self.free_hub:
            rate = accel = np.zeros(times.size)
            torque = np.asarray(self.maneuver.torque(times, self.mu), dtype=float)
        else:
            _, rate, accel = self._kinematics(times)
            torque = np.zeros(times.size)
        stages = np.empty((y0.size, times.size))
        counts = np.zeros(2, dtype=np.int64)
        end = np.empty(y0.size)
        ok = self._kernels.collocation(
            self._kernel_model(), self.free_hub, float(h), y0, v0, a0,
            tableau.c, tableau.a, tableau.abar,
            np.ascontiguousarray(rate, dtype=float), np.ascontiguousarray(accel, dtype=float),
            np.ascontiguousarray(torque), rows, scale, float(rtol), float(refresh), stages,
            counts, self.inverse_mass, end, *self._kernels.lapack(),
        )  # fmt: skip
        return (stages if ok else None), int(counts[0]), int(counts[1]), end

    def tangent(
        self, t: float, y: FloatArray, yd: FloatArray, ydd: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """:meth:`tangents` at one state."""
        out = self.tangents(np.array([t]), y[:, None], yd[:, None], ydd[:, None])
        return out[0][0], out[1][0], out[2][0]

    def accelerations(self, t: FloatArray | float, y: FloatArray, yd: FloatArray) -> FloatArray:
        """``ÿ`` from the equations of motion; under the velocity drive, whose mass is
        constant, ``ÿ = −M⁻¹ r(t, y, ẏ, 0)`` from :meth:`residual`."""
        if self.free_hub:
            return super().accelerations(t, y, yd)
        single = y.ndim == 1
        y2 = y[:, None] if single else y
        yd2 = yd[:, None] if single else yd
        t_arr = np.broadcast_to(np.asarray(t, dtype=float), (y2.shape[1],))
        out = -(self.inverse_mass @ self.residual(t_arr, y2, yd2, np.zeros_like(y2)))
        return out[:, 0] if single else out

    def integrate(self, t_out: FloatArray) -> Trajectory:
        """Integrate at the outputs ``t_out`` with the implicit collocation stepper (physical
        states: a :class:`~spinbeam.solvers.Trajectory`, as from the other integrators)."""
        sim = self.case.simulation
        y0, yd0 = self.initial_state()
        d = y0.size
        tip = self.output_row(self.matrices.rows["tip_deflection"])
        rows = [tip]
        floors = [self._quasi_static_tip()]
        if self.free_hub:
            hub = np.zeros(d)
            hub[0] = 1.0
            rows.append(hub)
            floors.append(max(abs(float(getattr(self.maneuver, "angle", 0.0) or 0.0)), 1e-3))
        modes = self.modes()
        elastic = modes.omega[~modes.rigid & (modes.omega > 0)]
        period = 2.0 * np.pi / float(elastic[0]) if elastic.size else float(t_out[-1])
        end = self.maneuver.active_until
        scale = min(period, float(end)) if end is not None and end > 0 else period
        stepper = CollocationStepper(
            self,
            np.array(rows),
            np.array(floors),
            rtol=sim.rtol,
            first=scale * 1e-3,
            longest=period / STEP_PERIOD_FRACTION,
        )
        with np.errstate(all="ignore"):
            out = integrate_states(
                stepper,
                t_out,
                y0,
                yd0,
                monitor_row=tip,
                limit=sim.divergence_limit * self.case.beam.length,
                stops=tuple(self.maneuver.breakpoints),
                max_steps=sim.max_steps,
            )
        if out.status == Status.OK and stepper.taken:
            out.resample = partial(_resampled, out, stepper)
        out.stats = {
            "method": "radau iia (implicit)",
            **out.stats,
            "rejected": stepper.rejected,
            "newton_iterations": stepper.iterations,
            "newton_matrices": stepper.jacobians,
            "newton_failures": stepper.newton_failures,
            "force_evaluations": stepper.evaluations,
            "modes": int(modes.omega.size),
            "highest_frequency": float(np.max(modes.omega)),
        }
        return out

    def _quasi_static_tip(self) -> float:
        """The tip deflection of the straight beam under the maneuver's largest hub
        acceleration, held (a size for the error norm before the response has built up)."""
        m = self.matrices
        peak = float(getattr(self.maneuver, "peak_acceleration", 0.0) or 0.0)
        if peak <= 0.0:
            t = np.linspace(0.0, float(self.maneuver.active_until or 1.0), 201)
            peak = float(np.max(np.abs(self.maneuver.kinematics(t)[2])))
        if self.free_hub:
            peak = max(peak, abs(float(self.maneuver.torque_at(0.0, self.mu))) / self.mu)
        static = np.linalg.solve(m.stiffness, m.coupling) * peak
        value = abs(float(m.rows["tip_deflection"] @ static))
        return max(value, 1e-9 * self.case.beam.length)

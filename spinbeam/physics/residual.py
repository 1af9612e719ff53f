"""The residual vibration after a maneuver: what rings, at which frequency, how much.

After the maneuver the system is (to first order) the linear system of
:mod:`spinbeam.discretisation.steady` at the final spin rate ``Ω_f``, with the feedback law's gains
(its
Jacobian with respect to the hub and beam state, by central differences: the built-in PD
law and the same law written as a Python callable give the same numbers) and the damping::

    ż = A (z − z_eq) + ż_eq,       z = [y; ẏ]

where ``z_eq`` is the (moving) equilibrium: the hub turning at ``Ω_f``, the beam at its
static deflection under constant loads. The state at the first output at or after the
maneuver's end and its rate ``ż`` (from the equations of motion: nonlinear terms, loads and
the law included) give the modal coefficients ``c = Λ⁻¹ W (ż − ż_eq)`` with ``A = V Λ W``
(``W = V⁻¹``), for every mode with ``λ ≠ 0``. Where the state there is not yet small (a
feedback law that has not caught up leaves the hub turning), ``ż`` carries nonlinear terms
that this projection would read as an offset of the equilibrium; so the equilibrium is
solved for (Newton on ``ÿ(y_eq, ẏ_eq) = 0`` from that estimate, the linear stiffness as its
Jacobian) and ``c = W (z − z_eq)``, wherever something holds the hub (clamped, or free
under a feedback law; a free hub without one has no fixed equilibrium, and a constant load
torque keeps it accelerating: there the projection stands), unless the equations are
linear from there on (their remainder vanishes: the projection is then exact). The undamped
open-loop case takes the same steps in the equations' own real modes. The tip
amplitude of a mode is ``2|r V_k c_k|`` (a complex pair; ``|r V_k c_k|`` for a real,
overdamped one), ``r`` the tip-deflection row.

**Beam modes and hub modes.** A free hub's rigid mode (``λ = 0``) does not vibrate; under a
feedback law it becomes a closed-loop hub mode (the hub swinging about its reference), which
is reported apart (:attr:`Residual.hub`): the modes whose shapes are closest to the rigid
rotation (the mass-weighted share of the rigid mode in them), as many as the hub has rigid
modes. The others are the beam's
modes (:attr:`Residual.beam`), numbered from the lowest frequency, and reported largest tip
amplitude first. Their amplitudes sum to at least the largest ``|w(L) − w_eq|`` after the
maneuver, ``w_eq`` the static tip deflection (:attr:`Residual.static_tip`), and each is at
most that peak (for a linear response; the θ̇² terms make it approximate).

The linear system is the equations' own
(:meth:`~spinbeam.physics.equations.RitzEquations.about_spin`).
The geometrically exact variant is linearised about its stretched equilibrium at ``Ω_f``
(:meth:`~spinbeam.physics.reissner.ExactEquations.about_spin`: the tangent stiffness there, the
Coriolis coupling of the axial and transverse motion, for a free hub the deformed inertia,
``Ω_f`` from the angular momentum ``H = m(e*) Ω_f``), so its frequencies are those the
spinning beam rings at. Where its motion after the maneuver is not small (beyond the
small-deflection limit, or the amplitudes inconsistent with the observed peak), the
amplitudes are omitted and :attr:`Residual.note` says why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from spinbeam.core.registry import VARIANTS

if TYPE_CHECKING:
    from spinbeam.inputs.case import Case
    from spinbeam.physics.equations import EquationsOfMotion

__all__ = ["Residual", "ResidualMode", "residual_vibration"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ResidualMode:
    """One mode of the residual vibration: its frequency, damping and tip amplitude.

    ``mode`` numbers the beam's modes from the lowest frequency (1 = the first elastic mode
    of the system after the maneuver) and the hub's closed-loop modes from 1 too;
    ``frequency_rad_s`` is the undamped natural frequency ``|λ|``; ``tip_amplitude`` the
    amplitude of the tip deflection it contributes when the maneuver ends (m).
    """

    mode: int
    frequency_rad_s: float
    tip_amplitude: float
    damping_ratio: float = 0.0
    kind: str = "beam"

    @property
    def frequency_hz(self) -> float:
        return self.frequency_rad_s / (2.0 * math.pi)


@dataclass(frozen=True)
class Residual:
    """The residual vibration of a run (see the module docstring)."""

    beam: tuple[ResidualMode, ...] = ()
    hub: tuple[ResidualMode, ...] = ()
    #: the static tip deflection the beam vibrates about (m)
    static_tip: float = 0.0
    #: the time the state was projected at (s; NaN if it was not)
    time: float = math.nan
    #: the final spin rate the system was linearised about (rad/s)
    spin_rate: float = 0.0
    #: why there are no amplitudes, if there are none
    note: str = ""
    #: how well the amplitudes are known (m): the integration's error is of the order of rtol
    #: times the run's largest deflection, whatever the size of a mode
    uncertainty: float = 0.0
    modes: int = field(default=0, repr=False)

    def largest(self, count: int = 3) -> list[ResidualMode]:
        """The ``count`` beam modes with the largest tip amplitudes, largest first."""
        return list(self.beam[:count])


def _control_jacobian(
    case: Case, eom: EquationsOfMotion, t: float, y: FloatArray, yd: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """``∂M/∂y`` and ``∂M/∂ẏ`` of the feedback law at the state, by central differences."""
    control = case.control
    assert control is not None and case.maneuver is not None
    m = eom.matrices
    n = y.size
    length = case.beam.length

    def torque(yy: FloatArray, yyd: FloatArray) -> float:
        value = control.torque(
            np.array([t]), yy[:1], yyd[:1], yy[1:, None], yyd[1:, None], m.rows,
            case.maneuver, m.rigid_inertia,
        )  # fmt: skip
        return float(value[0])

    scale_y = np.full(n, 1e-7 * length)
    scale_y[0] = 1e-7
    rate = max(abs(float(yd[0])), 1.0)
    scale_yd = np.full(n, 1e-7 * length * rate)
    scale_yd[0] = 1e-7 * rate
    jy, jyd = np.zeros(n), np.zeros(n)
    for k in range(n):
        for jac, base, scale, other, first in ((jy, y, scale_y, yd, True),
                                               (jyd, yd, scale_yd, y, False)):  # fmt: skip
            up, down = base.copy(), base.copy()
            up[k] += scale[k]
            down[k] -= scale[k]
            plus = torque(up, other) if first else torque(other, up)
            minus = torque(down, other) if first else torque(other, down)
            jac[k] = (plus - minus) / (2.0 * scale[k])
    return jy, jyd


def residual_vibration(
    case: Case,
    eom: EquationsOfMotion,
    t: FloatArray,
    theta: FloatArray,
    theta_dot: FloatArray,
    e: FloatArray,
    e_dot: FloatArray,
    *,
    peak_after: float = math.nan,
    largest: float = math.nan,
) -> Residual:
    """The residual vibration of a run with equations ``eom`` and outputs ``t`` (the hub
    motion and the beam's coordinates ``e`` (T, N) and rates), projected at the first output
    at or after the maneuver's end; ``peak_after`` (the observed peak of ``|w(L)|`` after it)
    is checked against the amplitudes of a large-deflection model; ``largest`` (the run's
    largest ``|w(L)|``) sets how well the amplitudes are known (:attr:`Residual.uncertainty`)."""
    maneuver = case.maneuver
    end = maneuver.active_until if maneuver is not None else None
    if end is None:
        return Residual(note="the maneuver does not end")
    if not t.size:
        return Residual(note="the run has no outputs")
    k = int(np.searchsorted(t, end - 1e-12 * max(end, 1.0)))
    if k >= t.size:
        return Residual(note="the run ended before the maneuver did")
    variant = VARIANTS.get(case.model.variant)
    free_hub = case.model.drive == "torque"
    m = eom.matrices
    e_k, ed_k = np.asarray(e[k], dtype=float), np.asarray(e_dot[k], dtype=float)
    if free_hub:
        y = np.concatenate([[theta[k]], e_k])
        yd = np.concatenate([[theta_dot[k]], ed_k])
    else:
        y, yd = e_k, ed_k
    if case.control is not None or not free_hub:
        rate = float(maneuver.final_rate) if maneuver is not None else 0.0
        system = eom.about_spin(rate)
    else:  # a free hub keeps its angular momentum H: H = m(e*) Ω at the equilibrium e*
        momentum = eom.hub_momentum(y, yd)
        rate = momentum / m.rigid_inertia
        system = eom.about_spin(rate)
        for _ in range(20):  # a fixed point where the inertia depends on the stretch
            previous, rate = rate, momentum / float(system.mass[0, 0])
            if abs(rate - previous) <= 1e-14 * abs(rate):
                break
            system = eom.about_spin(rate)
    simple = (
        case.control is None and system.damping is None and (rate == 0.0 or not variant.rate_terms)
    )
    if simple:  # undamped, open loop, the equations' own linear model: its real modes
        out = _real_modes(eom, system, float(t[k]), y, yd, rate)
        out = replace(
            out,
            uncertainty=2.0 * case.simulation.rtol * largest if math.isfinite(largest) else 0.0,
        )
        return _checked(out, case, variant, peak_after)
    stiffness = system.stiffness.copy()
    damping = np.zeros_like(stiffness) if system.damping is None else system.damping.copy()
    if case.control is not None:
        jy, jyd = _control_jacobian(case, eom, float(t[k]), y, yd)
        stiffness[0] -= jy
        damping[0] -= jyd
    # ÿ = Φ ẍ with ẍ = Φᵀ(f − K₀y − C₀ẏ) in the equations' own modes (no solve for ÿ)
    ydd = (
        eom.modes().vectors
        @ eom.modal_accelerations(np.array([t[k]]), y[:, None], yd[:, None])[:, 0]
    )
    n = y.size
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    solve = np.linalg.solve(system.mass, np.hstack([stiffness, damping]))
    a[n:, :n] = -solve[:, :n]
    a[n:, n:] = -solve[:, n:]
    lam, v = np.linalg.eig(a)
    w = np.linalg.inv(v)
    drift = np.zeros(2 * n)
    if free_hub:
        drift[0] = rate  # the hub turning at Ω_f: ż_eq = [Ω_f, 0, ..., 0]
    zdot = np.concatenate([yd, ydd]) - drift
    size = np.abs(lam)
    scale = float(np.max(size)) if size.size else 1.0
    moving = size > 1e-9 * scale + 1e-12
    coefficients = np.zeros(2 * n, dtype=complex)
    coefficients[moving] = (w @ zdot)[moving] / lam[moving]
    tip = system.row("tip_deflection")
    anchored = not free_hub or case.control is not None
    y_eq = _equilibrium(eom, float(t[k]), y, drift[:n], np.real(v[:n] @ coefficients), system,
                        stiffness, anchored)  # fmt: skip
    if y_eq is not None:  # the offset from the equilibrium itself, not from ż alone
        offset = np.concatenate([y - y_eq, yd - drift[:n]])
        coefficients[moving] = (w @ offset)[moving]
    contribution = tip @ v[:n] * coefficients  # each mode's tip displacement at t_k
    # hub modes: as many as the rigid ones a free hub has (a complex pair, or two real
    # roots), those whose shapes are closest to the rigid rotation (mass-weighted: the
    # rigid mode φ_r = [1/√μ; 0], share |φ_rᵀ M v|² / vᴴ M v)
    shapes = v[:n]
    energy = np.real(np.einsum("ik,ij,jk->k", shapes.conj(), system.mass, shapes))
    hub_share = np.zeros(2 * n)
    if free_hub:
        rigid = system.mass[0] / math.sqrt(m.rigid_inertia)  # φ_rᵀ M
        hub_share = np.abs(rigid @ shapes) ** 2 / np.maximum(energy, 1e-300)
    upper = np.imag(lam) >= 0.0  # one of each pair
    candidates = np.flatnonzero(moving & upper)
    hub_index: list[int] = []
    if free_hub and case.control is not None and candidates.size:
        order = candidates[np.argsort(-hub_share[candidates])]
        first = int(order[0])
        hub_index = [first]
        if abs(np.imag(lam[first])) <= 1e-12 * size[first] and order.size > 1:
            hub_index.append(int(order[1]))  # an overdamped hub: two real roots
    modes = []
    for i in candidates:
        pair = abs(np.imag(lam[i])) > 1e-12 * size[i]
        amplitude = (2.0 if pair else 1.0) * abs(contribution[i])
        zeta = float(-np.real(lam[i]) / size[i])
        modes.append((int(i), float(size[i]), float(amplitude), zeta))
    beam = sorted((mm for mm in modes if mm[0] not in hub_index), key=lambda mm: mm[1])
    hub = sorted((mm for mm in modes if mm[0] in hub_index), key=lambda mm: mm[1])

    def listed(items: list[tuple[int, float, float, float]], kind: str) -> tuple[ResidualMode, ...]:
        numbered = [
            ResidualMode(number, frequency, amplitude, zeta, kind)
            for number, (_i, frequency, amplitude, zeta) in enumerate(items, start=1)
        ]
        return tuple(sorted((r for r in numbered if r.tip_amplitude > 0.0),
                            key=lambda r: -r.tip_amplitude))  # fmt: skip

    static = (
        float(tip @ y_eq)
        if y_eq is not None
        else float(tip @ y - np.sum(np.real(contribution[moving])))
    )
    out = Residual(
        beam=listed(beam, "beam"),
        hub=listed(hub, "hub"),
        static_tip=static if abs(static) > 1e-12 * case.beam.length else 0.0,
        time=float(t[k]),
        spin_rate=rate,
        modes=len(beam),
        uncertainty=2.0 * case.simulation.rtol * largest if math.isfinite(largest) else 0.0,
    )
    return _checked(out, case, variant, peak_after)


#: Newton iterations for the equilibrium after the maneuver (:func:`_equilibrium`).
EQUILIBRIUM_ITERATIONS = 30


def _equilibrium(
    eom: EquationsOfMotion,
    t: float,
    y: FloatArray,
    rates: FloatArray,
    moving: FloatArray,
    system: Any,
    stiffness: FloatArray,
    anchored: bool,
) -> FloatArray | None:
    """The equilibrium ``y_eq`` the state ``y`` at ``t`` vibrates about, with the rates
    ``ẏ_eq = rates`` (the hub turning at Ω_f): ``ÿ(t, y_eq, ẏ_eq) = 0`` by Newton's method
    on the equations themselves, from the linear estimate ``y − moving`` (``moving`` the
    modes' part of ``y``, from ``ż``), with the linear stiffness (the feedback law's
    included) as its Jacobian. The linear estimate alone takes the nonlinear terms of the
    state at ``t`` (a hub still turning as the maneuver ends, say) for an offset of the
    equilibrium. ``None`` where the equations are linear from ``t`` on (the estimate is
    exact), where nothing holds the hub (not ``anchored``: a free hub without a feedback
    law, whose stiffness is singular and which a constant load torque keeps accelerating),
    and where the iteration does not settle."""
    if eom.remainder_vanishes_after() <= t:
        return None  # linear from t on: the projection is exact
    if not anchored:
        return None  # a free hub without a law: its equilibrium turns, if there is one
    y_eq = y - moving
    modes = eom.modes().vectors

    def acceleration(at: FloatArray) -> FloatArray:
        return np.asarray(
            modes @ eom.modal_accelerations(np.array([t]), at[:, None], rates[:, None])[:, 0]
        )

    top = max(float(np.max(np.abs(y))), float(np.max(np.abs(y_eq))), 1e-300)
    try:  # Δy = K⁻¹ M ÿ
        newton = np.linalg.solve(stiffness, system.mass)
    except np.linalg.LinAlgError:
        return None
    for _ in range(EQUILIBRIUM_ITERATIONS):
        step = newton @ acceleration(y_eq)
        if not np.all(np.isfinite(step)):
            return None
        y_eq = y_eq + step
        if float(np.max(np.abs(step))) <= 1e-12 * top:
            return y_eq  # settled (K regular: the accelerations vanish there)
    return None


def _real_modes(
    eom: EquationsOfMotion, system: Any, t: float, y: FloatArray, yd: FloatArray, rate: float
) -> Residual:
    """The undamped open-loop case in the equations' own real modes (the same numbers as
    the general path, without its eigenvalue problem): ``x_k − x_eq = −ẍ_k/ω_k²``, the
    modal amplitude ``√((ẍ_k/ω_k²)² + (ẋ_k/ω_k)²)``."""
    modes = eom.modes()
    elastic = ~modes.rigid & (modes.omega > 0.0)
    drift = np.zeros_like(yd)
    if system.free_hub:
        drift[0] = rate
    xd = modes.to_modal(yd - drift)
    xdd = eom.modal_accelerations(np.array([t]), y[:, None], yd[:, None])[:, 0]
    omega = np.where(elastic, modes.omega, 1.0)
    tip = system.row("tip_deflection") @ modes.vectors
    offset = np.where(elastic, -xdd / omega**2, 0.0)  # x_k − x_eq,k
    y_eq = _equilibrium(
        eom, t, y, drift, modes.vectors @ offset, system, system.stiffness, not system.free_hub
    )
    if y_eq is not None:  # the offset from the equilibrium itself (see the module)
        offset = np.where(elastic, modes.to_modal(y - y_eq), 0.0)
    amplitude = np.abs(tip) * np.sqrt(offset**2 + (xd / omega) ** 2)
    number = np.cumsum(elastic)
    beam = tuple(
        sorted(
            (
                ResidualMode(int(number[i]), float(modes.omega[i]), float(amplitude[i]))
                for i in np.flatnonzero(elastic)
                if amplitude[i] > 0.0
            ),
            key=lambda r: -r.tip_amplitude,
        )
    )
    static = (
        float(system.row("tip_deflection") @ y_eq)
        if y_eq is not None
        else float(system.row("tip_deflection") @ y - np.sum((tip * offset)[elastic]))
    )
    return Residual(
        beam=beam,
        static_tip=static if abs(static) > 1e-12 * eom.case.beam.length else 0.0,
        time=t,
        spin_rate=rate,
        modes=int(np.count_nonzero(elastic)),
    )


def _checked(out: Residual, case: Case, variant: Any, peak_after: float) -> Residual:
    """``out``, or no amplitudes with the reason where a large-deflection model's motion is
    not the small vibration its linearised modes describe."""
    if variant.large_deflection:
        limit = case.simulation.small_deflection_limit * case.beam.length
        biggest = out.beam[0].tip_amplitude if out.beam else 0.0
        beyond = math.isfinite(peak_after) and peak_after > limit
        inconsistent = math.isfinite(peak_after) and biggest > 1.05 * peak_after
        if beyond or inconsistent:
            why = (
                f"|w(L)| after the maneuver reaches {peak_after:.3g} m, beyond the "
                f"small-deflection limit {limit:.3g} m"
                if beyond
                else "the linearised modes do not describe it (their largest amplitude "
                f"{biggest:.3g} m exceeds the observed peak {peak_after:.3g} m)"
            )
            return Residual(
                time=out.time,
                spin_rate=out.spin_rate,
                note=f"no modal amplitudes for variant '{variant.name}': {why}",
            )
    return out

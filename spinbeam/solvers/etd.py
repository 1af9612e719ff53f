"""The step: ETDRK4 with exact polynomial forcing, an embedded error estimate and dense output.

Over a step of size ``h`` from ``(t, u)`` (see :mod:`spinbeam.solvers.problem`):

* the linear part is integrated exactly (:func:`~spinbeam.solvers.phi.block_coefficients`);
* the known forcing that is a polynomial on the step is integrated exactly:
  ``Q(t, s) = Σ_m s^{m+1} φ_{m+1}(sA) p^{(m)}(t)``;
* the remainder ``r`` is integrated by the fourth-order exponential Runge–Kutta scheme of
  Cox & Matthews (2002), ETDRK4 (S. M. Cox, P. C. Matthews, "Exponential time differencing
  for stiff systems", J. Comput. Phys. 176 (2002) 430–455, doi:10.1006/jcph.2002.6995):

      a = E(h/2) u + Q(t, h/2) + (h/2) φ₁(hA/2) r(t, u)
      b = E(h/2) u + Q(t, h/2) + (h/2) φ₁(hA/2) r(t + h/2, a)
      c = E(h/2) a + Q(t + h/2, h/2) + (h/2) φ₁(hA/2) (2 r_b − r_u)
      u⁺ = E(h) u + Q(t, h) + h [(φ₁ − 3φ₂ + 4φ₃) r_u + (2φ₂ − 4φ₃)(r_a + r_b) + (4φ₃ − φ₂) r_c]

* the error estimate is the difference from the exponential trapezoidal rule built from the
  same stages, ``h [(φ₁ − φ₂) r_u + φ₂ r_c]``: it involves only the remainder, so a step whose
  remainder vanishes is exact and may span the whole interval;
* the dense output at ``t + s`` (``θ = s/h``) integrates the quadratic through ``r_u``,
  ``(r_a + r_b)/2`` and ``r_c`` exactly:
  ``E(s) u + Q(t, s) + s [φ₁ c₀ + θ φ₂ c₁ + 2θ² φ₃ c₂]`` (all at ``sA``), which equals ``u⁺``
  at ``θ = 1``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from spinbeam.solvers import rules
from spinbeam.solvers.phi import blocks_from, eigenvalues
from spinbeam.solvers.problem import ModalProblem

__all__ = [
    "ETDRK4",
    "MAX_STEP_PERIODS",
    "NEGLIGIBLE_REMAINDER",
    "Attempt",
    "DenseBlock",
    "first_step",
    "max_step",
    "relaxed_cap",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
Blocks = list[tuple[FloatArray, FloatArray]]


@dataclass(eq=False)
class Attempt:
    """One attempted step for the columns ``cases`` (all arrays have a column per case)."""

    cases: IntArray
    t: FloatArray
    h: FloatArray
    u: FloatArray
    new: FloatArray
    error: tuple[FloatArray, FloatArray]  # (elastic, rigid) norms of the error estimate
    size: tuple[FloatArray, FloatArray]  # (elastic, rigid) norms of the new state
    taylor: list[FloatArray]  # per exact forcing term: derivatives at t, (d+1, P)
    stages: tuple[FloatArray, FloatArray, FloatArray] | None  # (c0, c1, c2) of the dense output
    t_new: FloatArray | None = None  # set by self-controlled steppers only
    failure: str | None = None  # a self-controlled stepper that could not continue says why
    interpolant: object = None  # a self-controlled stepper's dense output
    #: (elastic, rigid) norms of the largest remainder ``r`` sampled by the step (``None``:
    #: an exact step), for :func:`relaxed_cap`
    remainder_rate: tuple[FloatArray, FloatArray] | None = None

    @classmethod
    def step_taken(
        cls, cases: IntArray, t: FloatArray, u: FloatArray, t_new: float, new: FloatArray,
        interpolant: object,
    ) -> Attempt:  # fmt: skip
        """An accepted step of a self-controlled stepper (one case) to ``t_new``."""
        zero = np.zeros(1)
        h = np.array([t_new - float(t[0])])
        return cls(
            cases, t, h, u, new, (zero, zero), (zero, zero), [], None,
            t_new=np.array([t_new]), interpolant=interpolant,
        )  # fmt: skip

    @classmethod
    def failed(
        cls, cases: IntArray, t: FloatArray, h: FloatArray, u: FloatArray, why: str
    ) -> Attempt:
        """A self-controlled stepper that cannot continue, and why."""
        zero = np.zeros(1)
        return cls(
            cases, t, h, u, u, (zero, zero), (zero, zero), [], None, t_new=t.copy(), failure=why
        )


@dataclass(eq=False)
class DenseBlock:
    """What the dense output needs, one column per output time (see :meth:`ETDRK4.evaluate`)."""

    cases: IntArray
    h: FloatArray
    u: FloatArray
    taylor: list[FloatArray]
    stages: tuple[FloatArray, FloatArray, FloatArray] | None

    @staticmethod
    def concat(blocks: list[DenseBlock]) -> DenseBlock:
        if len(blocks) == 1:
            return blocks[0]
        staged = [b for b in blocks if b.stages is not None]
        stages = None
        if staged:
            parts = []
            for k in range(3):
                parts.append(
                    np.concatenate(
                        [
                            b.stages[k] if b.stages is not None else np.zeros_like(b.u)
                            for b in blocks
                        ],
                        axis=1,
                    )
                )
            stages = (parts[0], parts[1], parts[2])
        return DenseBlock(
            cases=np.concatenate([b.cases for b in blocks]),
            h=np.concatenate([b.h for b in blocks]),
            u=np.concatenate([b.u for b in blocks], axis=1),
            taylor=[
                np.concatenate([b.taylor[f] for b in blocks], axis=1)
                for f in range(len(blocks[0].taylor))
            ],
            stages=stages,
        )


class ETDRK4:
    """The ETDRK4 step for a :class:`~spinbeam.solvers.problem.ModalProblem`.

    Cases are addressed by column index; for a single case (``B = 1``) the coefficients of
    each step size are cached (steps sizes come from a ladder, so they repeat).
    """

    #: order of the embedded error estimate (the controller's exponent is −1/(order + 1))
    error_order = 2

    def __init__(self, problem: ModalProblem) -> None:
        self.p = problem
        n = problem.modes
        self.swap = np.concatenate([np.arange(n, 2 * n), np.arange(n)])
        self.single = problem.batch == 1
        self.nphi = max(4, problem.degree() + 2)
        self.exact_forcing = [f for f in problem.forcing if f.polynomial is not None]
        self.sampled_forcing = [f for f in problem.forcing if f.polynomial is None]
        self.degrees = [f.polynomial.degree for f in self.exact_forcing if f.polynomial]
        self._cache: dict[float, tuple[Blocks, list[list[FloatArray]]]] = {}
        self.lam = eigenvalues(problem.omega, problem.zeta)
        self.omega2 = problem.omega * problem.omega
        self.damp2 = 2.0 * problem.zeta * problem.omega
        # error-norm weights: ω̂² on displacements, 1 on velocities; rigid and elastic apart
        omega, rigid = problem.omega, problem.rigid
        elastic = ~rigid
        with np.errstate(invalid="ignore"):
            ref = np.where(
                np.any(elastic, axis=0),
                np.min(np.where(elastic, omega, np.inf), axis=0),
                1.0,
            )
        weight = np.where(rigid, ref, np.maximum(omega, ref))
        w2 = np.concatenate([weight * weight, np.ones_like(weight)])
        group = np.concatenate([elastic, elastic])
        self.weight_elastic = np.where(group, w2, 0.0)
        self.weight_rigid = np.where(group, 0.0, w2)
        self.has_rigid = bool(np.any(rigid))
        self.reference_frequency = ref  # (B,): lowest elastic frequency of each case

    # ------------------------------------------------------------------ pieces
    def _blocks(self, cases: IntArray | slice, s: FloatArray, count: int | None = None) -> Blocks:
        return blocks_from(
            self.lam[:, cases], self.omega2[:, cases], self.damp2[:, cases], s, count or self.nphi
        )

    def _apply(self, block: tuple[FloatArray, FloatArray], w: FloatArray) -> FloatArray:
        same, cross = block
        return same * w + cross * w[self.swap]

    def _forcing_terms(
        self, cases: IntArray | slice, s: FloatArray, blocks: Blocks
    ) -> list[list[FloatArray]]:
        """``s^{m+1} φ_{m+1}(sA) F_f`` for every exact forcing term f and order m."""
        out = []
        for f, degree in zip(self.exact_forcing, self.degrees, strict=True):
            vec = f.vectors[:, cases] if not self.single else f.vectors
            terms = []
            power = s
            for m in range(degree + 1):
                terms.append(power * self._apply(blocks[m + 1], vec))
                power = power * s
            out.append(terms)
        return out

    def _coefficients(
        self, cases: IntArray | slice, s: FloatArray
    ) -> tuple[Blocks, list[list[FloatArray]]]:
        if self.single:
            key = float(s[0])
            hit = self._cache.get(key)
            if hit is None:
                blocks = self._blocks(slice(None), s)
                hit = (blocks, self._forcing_terms(slice(None), s, blocks))
                if len(self._cache) > 256:
                    self._cache.pop(next(iter(self._cache)))
                self._cache[key] = hit
            return hit
        blocks = self._blocks(cases, s)
        return blocks, self._forcing_terms(cases, s, blocks)

    def _taylor(self, t: FloatArray, cases: IntArray | slice) -> list[FloatArray]:
        return [
            f.polynomial.derivatives(t, cases, d)  # type: ignore[union-attr]
            for f, d in zip(self.exact_forcing, self.degrees, strict=True)
        ]

    @staticmethod
    def _polynomial(
        taylor: list[FloatArray], terms: list[list[FloatArray]], u: FloatArray
    ) -> FloatArray:
        out = np.zeros_like(u)
        for coef, tf in zip(taylor, terms, strict=True):
            for m, term in enumerate(tf):
                out += coef[m] * term
        return out

    def remainder(self, t: FloatArray, u: FloatArray, cases: IntArray) -> FloatArray:
        """The remainder plus the forcing that has no polynomial form."""
        p = self.p
        r = p.remainder.evaluate(t, u, cases) if p.remainder is not None else np.zeros_like(u)
        for f in self.sampled_forcing:
            assert f.function is not None
            vec = f.vectors[:, cases]
            r = r + f.function(t, cases) * vec
        return r

    def norms(self, d: FloatArray, cases: IntArray | slice) -> tuple[FloatArray, FloatArray]:
        sq = d * d
        elastic = np.sqrt(np.sum(self.weight_elastic[:, cases] * sq, axis=0))
        if self.has_rigid:
            rigid = np.sqrt(np.sum(self.weight_rigid[:, cases] * sq, axis=0))
        else:
            rigid = np.zeros_like(elastic)
        return elastic, rigid

    # ------------------------------------------------------------------ the step
    def attempt(
        self,
        cases: IntArray,
        t: FloatArray,
        u: FloatArray,
        h: FloatArray,
        exact: NDArray[np.bool_],
        target: FloatArray | None = None,
    ) -> Attempt:
        """Attempt steps of sizes ``h`` from ``(t, u)``; ``exact`` marks cases whose
        remainder vanishes (their step is exact). ``target`` (the next stop) is not needed:
        the driver has already limited ``h``."""
        sel: IntArray | slice = slice(None) if self.single else cases
        half_blocks, half_terms = self._coefficients(sel, 0.5 * h)
        full_blocks, full_terms = self._coefficients(sel, h)
        taylor = self._taylor(t, sel)
        full = self._apply(full_blocks[0], u) + self._polynomial(taylor, full_terms, u)
        if np.all(exact):
            zero = np.zeros(t.shape)
            return Attempt(cases, t, h, u, full, (zero, zero), self.norms(full, sel), taylor, None)
        tm = t + 0.5 * h
        half_u = self._apply(half_blocks[0], u) + self._polynomial(taylor, half_terms, u)
        phi1 = half_blocks[1]
        hh = 0.5 * h
        r_u = self.remainder(t, u, cases)
        if np.any(exact):  # cases whose remainder vanishes take the exact step
            r_u[:, exact] = 0.0
        a = half_u + hh * self._apply(phi1, r_u)
        r_a = self.remainder(tm, a, cases)
        b = half_u + hh * self._apply(phi1, r_a)
        r_b = self.remainder(tm, b, cases)
        taylor_mid = self._taylor(tm, sel)
        c = (
            self._apply(half_blocks[0], a)
            + self._polynomial(taylor_mid, half_terms, a)
            + hh * self._apply(phi1, 2.0 * r_b - r_u)
        )
        r_c = self.remainder(t + h, c, cases)
        if np.any(exact):
            for r in (r_a, r_b, r_c):
                r[:, exact] = 0.0
        f1, f2, f3 = full_blocks[1], full_blocks[2], full_blocks[3]
        r_ab = r_a + r_b
        # the weights as blocks (same, cross): the error estimate is ETDRK4 − the
        # exponential trapezoidal rule (rules.etdrk4_weights)
        same = rules.etdrk4_weights(f1[0], f2[0], f3[0])
        cross = rules.etdrk4_weights(f1[1], f2[1], f3[1])
        w_u, w_ab, w_c, w_err = ((same[i], cross[i]) for i in range(4))
        ab = self._apply(w_ab, r_ab)
        new = full + h * (self._apply(w_u, r_u) + ab + self._apply(w_c, r_c))
        err = h * (self._apply(w_err, r_u + r_c) + ab)
        c1, c2 = rules.dense_stages(r_u, r_ab, r_c)
        sampled = [self.norms(r, sel) for r in (r_u, 0.5 * r_ab, r_c)]
        rate = (
            np.maximum(np.maximum(sampled[0][0], sampled[1][0]), sampled[2][0]),
            np.maximum(np.maximum(sampled[0][1], sampled[1][1]), sampled[2][1]),
        )
        return Attempt(
            cases, t, h, u, new, self.norms(err, sel), self.norms(new, sel), taylor, (r_u, c1, c2),
            remainder_rate=rate,
        )  # fmt: skip

    # ------------------------------------------------------------------ dense output
    def dense_block(self, att: Attempt, cols: IntArray) -> DenseBlock:
        """The dense-output data of the attempt's columns ``cols`` (one per output time)."""
        return DenseBlock(
            cases=att.cases[cols],
            h=att.h[cols],
            u=att.u[:, cols],
            taylor=[c[:, cols] for c in att.taylor],
            stages=None if att.stages is None else tuple(c[:, cols] for c in att.stages),  # type: ignore[arg-type]
        )

    def _needed(self, b: DenseBlock) -> int:
        needed = 1
        for coef, degree in zip(b.taylor, self.degrees, strict=True):
            for m in range(degree + 1):
                if np.any(coef[m]):
                    needed = max(needed, m + 2)
        return max(needed, 4) if b.stages is not None else needed

    def evaluate(self, blocks: list[DenseBlock], s: FloatArray) -> FloatArray:
        """The states at offsets ``s`` (one per column of the concatenated ``blocks``).

        Blocks are grouped by the φ-functions they need, so that a free response (only
        ``E(s)``) costs one trigonometric evaluation per mode and output time.
        """
        groups: dict[int, list[tuple[DenseBlock, slice]]] = {}
        start = 0
        for b in blocks:
            count = b.cases.size
            groups.setdefault(self._needed(b), []).append((b, slice(start, start + count)))
            start += count
        out = np.empty((2 * self.p.modes, start))
        for needed, items in groups.items():
            block = DenseBlock.concat([i[0] for i in items])
            index = np.concatenate([np.arange(i[1].start, i[1].stop) for i in items])
            out[:, index] = self._evaluate(block, s[index], needed)
        return out

    def _propagate(self, cases: IntArray, s: FloatArray, u: FloatArray) -> FloatArray:
        """``E(s) u`` for undamped oscillators by cosines and sines."""
        n = self.p.modes
        omega = self.p.omega[:, cases]
        ws = omega * s
        c, sn = np.cos(ws), np.sin(ws)
        safe = np.where(omega > 0.0, omega, 1.0)
        sinc = np.where(omega > 0.0, sn / safe, s)
        x, v = u[:n], u[n:]
        out = np.empty_like(u)
        out[:n] = c * x + sinc * v
        out[n:] = c * v - (omega * sn) * x
        return out

    def _evaluate(self, b: DenseBlock, s: FloatArray, needed: int) -> FloatArray:
        cases = b.cases
        if needed == 1 and not np.any(self.p.zeta[:, cases]):
            return self._propagate(cases, s, b.u)
        blocks_s = self._blocks(cases, s, needed)
        out = self._apply(blocks_s[0], b.u)
        for f, coef, degree in zip(self.exact_forcing, b.taylor, self.degrees, strict=True):
            vec = f.vectors[:, cases]
            power = s
            for m in range(degree + 1):
                if m + 1 < needed and np.any(coef[m]):
                    out += (coef[m] * power) * self._apply(blocks_s[m + 1], vec)
                power = power * s
        if b.stages is not None:
            c0, c1, c2 = b.stages
            theta = s / b.h
            out += s * (
                self._apply(blocks_s[1], c0)
                + theta * self._apply(blocks_s[2], c1)
                + (2.0 * theta * theta) * self._apply(blocks_s[3], c2)
            )
        return out


#: The longest step in which the remainder acts, in periods of the lowest elastic mode.
#: The stages sample the remainder at 0, h/2 and h; a remainder that oscillates with the
#: response (θ̇² K_c e rings with e) is under-resolved by longer steps, and the embedded
#: estimate, built from the same samples, does not see it. Measured on the torque drive's
#: small residual after a slow maneuver (peak rate 0.033 ω₁, ω₁t_c = 100, rtol = 1e-6):
#: without a limit the run took 8 steps and missed the stiffening effect on the residual;
#: with 1/8 of a period it was 3 times too large; with 1/16 it is within 0.4 % of a run at
#: rtol = 1e-11 (and within 0.06 % on two other points).
MAX_STEP_PERIODS = 1.0 / 16.0

#: The limit lapses while the remainder is negligible: a step may be longer than
#: :data:`MAX_STEP_PERIODS` when the remainder's whole contribution over it, the largest
#: sampled ``‖r‖`` times the step, is at most this share of the step's tolerance
#: (``rtol`` times the state's norm, as the controller measures it). Then however badly its
#: samples resolve the remainder, the error they can make stays within the tolerance: e.g.
#: the free hub after a rest-to-rest torque maneuver, where the θ̇² terms are of the order
#: of the residual vibration squared. The share is measured after the last accepted step.
NEGLIGIBLE_REMAINDER = 0.1


def relaxed_cap(
    cap: FloatArray,
    longest: float,
    rtol: float,
    floor: float,
    peak: tuple[FloatArray, FloatArray],
    size: tuple[FloatArray, FloatArray],
    rate: tuple[FloatArray, FloatArray],
) -> FloatArray:
    """The step cap per case after an accepted staged step (:data:`NEGLIGIBLE_REMAINDER`).

    Parameters
    ----------
    cap
        :func:`max_step`'s cap (on the step-size ladder).
    longest
        The longest step allowed at all (the interval).
    rtol, floor
        The controller's tolerance and its floor on the peak norm.
    peak, size
        (elastic, rigid) norms: the largest so far and the new state's.
    rate
        (elastic, rigid) norms of the largest remainder the step sampled.
    """
    return rules.per_case(
        rules.relaxed_cap, cap, longest, NEGLIGIBLE_REMAINDER, rtol, floor,
        peak[0], size[0], peak[1], size[1], rate[0], rate[1],
    )  # fmt: skip


def max_step(stepper: ETDRK4) -> FloatArray:
    """The longest staged step per case: :data:`MAX_STEP_PERIODS` periods of its lowest
    elastic mode (no limit without one)."""
    ref = stepper.reference_frequency
    usable = np.isfinite(ref) & (ref > 0.0)
    return np.where(usable, MAX_STEP_PERIODS * 2.0 * np.pi / np.where(usable, ref, 1.0), np.inf)


def first_step(stepper: ETDRK4) -> FloatArray:
    """A first step size per case: 0.02/ω of its lowest elastic mode (1 ms without one)."""
    ref = stepper.reference_frequency
    usable = np.isfinite(ref) & (ref > 0.0)
    return np.where(usable, 0.02 / np.where(usable, ref, 1.0), 1e-3)

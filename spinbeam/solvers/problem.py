"""What the exponential integrator solves: a batch of modal problems.

Every case of a batch is, in the coordinates of its linear part,

    u̇ = A u + Σ_f a_f(t) F_f + r(t, u),        u = [x; v] (2N values)

with ``A`` block-diagonal (one damped oscillator per mode: :mod:`spinbeam.solvers.phi`),
``a_f(t) F_f`` the *known* forcing (scalar functions of time times fixed vectors; those that
are piecewise polynomials are integrated exactly) and ``r`` the *remainder*, which may depend
on the state (the θ̇² terms, the deformation-dependent hub inertia, geometric nonlinearity).
Arrays carry the batch along their last axis (``(2N, B)``); one case is ``B = 1``.

The remainder is an object with a vectorised :meth:`Remainder.evaluate` ``(t, u, cases)`` so
that cases of different physics can share a batch; after ``zero_after[b]`` the remainder of
case ``b`` vanishes identically and its solution is propagated in closed form.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from spinbeam.core.piecewise import BatchPiecewise, PiecewisePolynomial

__all__ = ["CompiledRemainder", "KnownForcing", "ModalProblem", "Remainder"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


@dataclass(frozen=True, eq=False)
class CompiledRemainder:
    """A one-case remainder ``r = [0; g(t, u)]`` in the compiled kernel's form: a numba
    function of signature :data:`spinbeam.solvers._compiled.REMAINDER`,
    ``function(t, u, g, real, ints, work)``, and the data it reads. The physics side writes
    the function and lays out its data (e.g. :mod:`spinbeam.physics._ritz_compiled`); the
    solver layer only passes them on.

    Attributes
    ----------
    function
        The compiled remainder (``None``: no remainder).
    real, ints
        Its data: float64 and int64 arrays, laid out as ``function`` reads them.
    work
        The length of the scratch array it is given.
    """

    function: Any
    real: FloatArray
    ints: NDArray[np.int64]
    work: int = 1

    @classmethod
    def none(cls) -> CompiledRemainder:
        """The form of "no remainder"."""
        return cls(None, np.zeros(1), np.zeros(1, dtype=np.int64))


class Remainder(Protocol):
    """The state-dependent (or not exactly integrable) part of the forcing."""

    def evaluate(self, t: FloatArray, u: FloatArray, cases: IntArray) -> FloatArray:
        """``r`` at per-column times ``t`` (P,), states ``u`` (2N, P) of cases ``cases``."""
        ...

    def compiled(self) -> CompiledRemainder | None:
        """This (one-case) remainder in the compiled kernel's form, or ``None`` if it has
        none (the NumPy integrator then runs it)."""
        ...


@dataclass(frozen=True, eq=False)
class KnownForcing:
    """``a(t) F`` for a batch: per-case scalar functions and vectors ``F`` (2N, B).

    ``polynomial`` (one per case, stacked) makes the forcing exact; a forcing without one
    is evaluated by ``function(t, cases)`` inside the remainder's stages instead.
    """

    vectors: FloatArray
    polynomial: BatchPiecewise | None = None
    function: Callable[[FloatArray, IntArray], FloatArray] | None = None

    @classmethod
    def single(
        cls,
        vector: FloatArray,
        polynomial: PiecewisePolynomial | None,
        function: Callable[[float], float] | None = None,
    ) -> KnownForcing:
        """One case: ``vector`` (2N,), a polynomial or a scalar function of time."""
        batch = None if polynomial is None else BatchPiecewise.stack([polynomial])
        wrapped = None
        if polynomial is None and function is not None:
            f = function

            def wrapped(t: FloatArray, cases: IntArray) -> FloatArray:
                return np.array([f(float(x)) for x in t])

        return cls(
            vectors=np.asarray(vector, dtype=float)[:, None], polynomial=batch, function=wrapped
        )


@dataclass(eq=False)
class ModalProblem:
    """A batch of ``B`` cases with ``N`` modes each (see the module docstring).

    Attributes
    ----------
    omega, zeta
        (N, B): the oscillator blocks of the linear part (``ω = 0``: rigid-body mode).
    rigid
        (N, B): which modes are rigid (measured separately by the error norm).
    u0
        (2N, B): the initial state.
    forcing
        The known forcing terms.
    remainder
        The remainder, or ``None`` if it vanishes for every case.
    zero_after
        (B,): the time from which case ``b``'s remainder vanishes (``inf``: never).
    stops
        Per case, the times (within the span) that steps must land on: breakpoints of the
        forcing, where polynomial pieces change.
    monitor
        (2N, B): a row whose value ``monitor · u`` is checked against ``limit`` (B,) after
        every step (divergence detection); ``None`` for no check.
    limit
        (B,): the bound on ``|monitor · u|``.
    guard, guard_limit
        A second row and its bound, checked the same way (``None``: no second check; an
        infinite bound: none for that case): e.g. a rate past which a case cannot recover.
    velocity_remainder
        The remainder and the forcing without a polynomial act on the velocities only
        (``r = [0; g]``, as in uncoupled modal coordinates): the compiled kernel can then
        call them back in Python when they have no compiled form.
    data
        Whatever the physics side keeps with the problem (not read by the solvers).
    """

    omega: FloatArray
    zeta: FloatArray
    rigid: NDArray[np.bool_]
    u0: FloatArray
    forcing: list[KnownForcing] = field(default_factory=list)
    remainder: Remainder | None = None
    zero_after: FloatArray | None = None
    stops: Sequence[Sequence[float]] = ()
    monitor: FloatArray | None = None
    limit: FloatArray | None = None
    guard: FloatArray | None = None
    guard_limit: FloatArray | None = None
    velocity_remainder: bool = False
    data: dict[str, Any] = field(default_factory=dict)

    @property
    def modes(self) -> int:
        return int(self.omega.shape[0])

    @property
    def batch(self) -> int:
        return int(self.omega.shape[1])

    @classmethod
    def stack(cls, problems: Sequence[ModalProblem], remainder: Remainder | None) -> ModalProblem:
        """The cases of ``problems`` (same number of modes and forcing terms) as one batch,
        with the stacked ``remainder`` (the caller stacks it: it knows its type)."""
        forcing = []
        for j in range(len(problems[0].forcing)):
            terms = [p.forcing[j] for p in problems]
            vectors = np.concatenate([f.vectors for f in terms], axis=1)
            if all(f.polynomial is not None for f in terms):
                poly = BatchPiecewise.concat([f.polynomial for f in terms])  # type: ignore[misc]
                forcing.append(KnownForcing(vectors=vectors, polynomial=poly))
                continue
            functions = [f.function for f in terms]

            def sampled(t: FloatArray, cases: IntArray, fs: list[Any] = functions) -> FloatArray:
                return np.array(
                    [
                        float(fs[c](np.array([x]), np.array([0]))[0])
                        for x, c in zip(t, cases, strict=True)
                    ]
                )

            forcing.append(KnownForcing(vectors=vectors, function=sampled))
        zero = [
            p.zero_after if p.zero_after is not None else np.full(p.batch, np.inf) for p in problems
        ]
        return cls(
            omega=np.concatenate([p.omega for p in problems], axis=1),
            zeta=np.concatenate([p.zeta for p in problems], axis=1),
            rigid=np.concatenate([p.rigid for p in problems], axis=1),
            u0=np.concatenate([p.u0 for p in problems], axis=1),
            forcing=forcing,
            remainder=remainder,
            zero_after=np.concatenate(zero),
            stops=[s for p in problems for s in p.stops],
            monitor=None
            if any(p.monitor is None for p in problems)
            else np.concatenate([p.monitor for p in problems], axis=1),
            limit=None
            if any(p.limit is None for p in problems)
            else np.concatenate([p.limit for p in problems]),
            guard=None
            if all(p.guard is None for p in problems)
            else np.concatenate(
                [p.guard if p.guard is not None else np.zeros_like(p.u0) for p in problems],
                axis=1,
            ),
            guard_limit=None
            if all(p.guard is None for p in problems)
            else np.concatenate(
                [
                    p.guard_limit
                    if p.guard is not None and p.guard_limit is not None
                    else np.full(p.batch, np.inf)
                    for p in problems
                ]
            ),
        )

    def degree(self) -> int:
        """Highest polynomial degree among the exact forcing terms (−1 if none)."""
        return max(
            (f.polynomial.degree for f in self.forcing if f.polynomial is not None), default=-1
        )

"""The integrator in parts: φ-functions of the oscillator blocks, the ETDRK4 step (exact for
the linear part and for polynomial forcing, fourth order otherwise), its dense output, the
controller, the driver's stops and monitor, Radau through the same driver, and batches."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from spinbeam.core.piecewise import PiecewisePolynomial
from spinbeam.solvers import (
    ETDRK4,
    KnownForcing,
    ModalProblem,
    RadauStepper,
    Status,
    StepController,
    first_step,
    integrate,
)
from spinbeam.solvers.linear import oscillators
from spinbeam.solvers.phi import block_coefficients


def _phi_matrix(a: np.ndarray, j: int) -> np.ndarray:
    """φ_j(A) from the exponential of an augmented block matrix (Saad 1992)."""
    n = a.shape[0]
    big = np.zeros((n * (j + 1), n * (j + 1)))
    big[:n, :n] = a
    for k in range(j):
        big[k * n : (k + 1) * n, (k + 1) * n : (k + 2) * n] = np.eye(n)
    return scipy.linalg.expm(big)[:n, j * n : (j + 1) * n]


@pytest.mark.parametrize(
    "omega, zeta, s",
    [(3.0, 0.0, 0.7), (0.0, 0.0, 2.0), (50.0, 0.3, 0.05), (10.0, 0.9, 0.3), (2.0, 0.05, 1e-9)],
)
def test_block_functions_equal_the_matrix_functions(omega, zeta, s):
    a = np.array([[0.0, 1.0], [-(omega**2), -2 * zeta * omega]])
    for j, (same, cross) in enumerate(block_coefficients([omega], [zeta], s, 5)):
        block = np.array([[same[0], cross[0]], [cross[1], same[1]]])
        assert block == pytest.approx(_phi_matrix(s * a, j), rel=1e-11, abs=1e-13)


def _problem(omegas, force=None, *, polynomial=None, vector=None, u0=None, zeta=None):
    omegas = np.asarray(omegas, dtype=float)
    n = omegas.size
    forcing = []
    if polynomial is not None:
        forcing.append(KnownForcing.single(np.concatenate([np.zeros(n), vector]), polynomial))
    remainder = None
    if force is not None:

        class R:
            def evaluate(self, t, u, cases):
                return np.concatenate([np.zeros((n, u.shape[1])), force(t, u[:n], u[n:])])

            def compiled(self):
                return None  # the NumPy integrator runs it

        remainder = R()
    return ModalProblem(
        omega=omegas[:, None],
        zeta=(np.zeros(n) if zeta is None else np.asarray(zeta))[:, None],
        rigid=(omegas == 0.0)[:, None],
        u0=(np.zeros(2 * n) if u0 is None else np.asarray(u0, dtype=float))[:, None],
        forcing=forcing,
        remainder=remainder,
        zero_after=np.array([0.0 if remainder is None else np.inf]),
        stops=[tuple(polynomial.breaks) if polynomial is not None else ()],
    )


def _run(problem, t, *, rtol=1e-6, step=None):
    stepper = ETDRK4(problem)
    store = np.empty((problem.u0.shape[0], t.size))

    def sink(cases, index, states):
        store[:, index] = states

    sol = integrate(
        stepper,
        t,
        problem.u0,
        sink=sink,
        controller=StepController(rtol=rtol),
        stops=problem.stops,
        zero_after=problem.zero_after,
        first_step=first_step(stepper),
        fixed_step=step,
    )
    return store, sol


def test_cubic_forcing_is_integrated_exactly_in_one_step():
    # ẍ + ω²x = a + b t + c t² + d t³ on a rigid mode, a slow mode and a 4e5 rad/s mode:
    # the solution is elementary; the polynomial forcing and the linear part are exact, so
    # the driver takes a single step and every dense output is exact.
    omegas = np.array([0.0, 3.0, 4.0e5])
    coef = (2.0, -1.5, 0.7, 0.25)
    poly = PiecewisePolynomial((0.0, 2.0), (coef,))
    t = np.linspace(0.0, 2.0, 41)
    store, sol = _run(_problem(omegas, polynomial=poly, vector=np.ones(3)), t)
    assert sol.steps[0] == 1 and sol.status[0] == Status.OK
    a, b, c, d = coef
    rigid = a * t**2 / 2 + b * t**3 / 6 + c * t**4 / 12 + d * t**5 / 20
    assert store[0] == pytest.approx(rigid, rel=1e-12, abs=1e-13)
    for k, w in ((1, 3.0), (2, 4.0e5)):
        # particular solution p(t) = Σ polynomial terms, plus homogeneous part from x(0)=v(0)=0
        w2 = w * w
        p = (a + b * t + c * t**2 + d * t**3) / w2 - (2 * c + 6 * d * t) / w2**2
        p0, dp0 = a / w2 - 2 * c / w2**2, b / w2 - 6 * d / w2**2
        exact = p - p0 * np.cos(w * t) - dp0 / w * np.sin(w * t)
        assert np.allclose(store[k], exact, rtol=1e-9, atol=1e-12 * np.abs(exact).max() + 1e-20)


def _duffing(t, x, v):
    return -0.3 * (1.0 + np.sin(7.0 * t)) * x**3


def test_fourth_order_in_the_step_size():
    # a time-dependent, nonlinear remainder: ẍ + ω²x = −ε (1 + sin 7t) x³
    problem = _problem([2.0, 5.0], _duffing, u0=[1.0, 0.5, 0.0, 0.0])
    t = np.linspace(0.0, 4.0, 5)
    ref = _run(problem, t, step=1.25e-3)[0][:, -1]
    errors = [np.abs(_run(problem, t, step=h)[0][:, -1] - ref).max() for h in (0.04, 0.02, 0.01)]
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(rates > 3.7) and np.all(rates < 4.6)


def test_dense_output_between_steps_is_accurate():
    # outputs fall inside steps (no step lands on them): the dense output must be as good as
    # the steps themselves
    problem = _problem([2.0, 5.0], _duffing, u0=[1.0, 0.5, 0.0, 0.0])
    t = np.linspace(0.0, 1.5, 1501)
    coarse, sol = _run(problem, t, rtol=1e-8)
    assert sol.steps[0] < t.size / 3  # most outputs fall inside steps
    fine = _run(problem, t, step=5e-4)[0]
    assert np.abs(coarse - fine).max() < 1e-7 * np.abs(fine).max()


def test_damped_oscillators_decay_exactly():
    omega, zeta = 10.0, 0.05
    problem = _problem([omega], u0=[1.0, 0.0], zeta=[zeta])
    t = np.linspace(0.0, 3.0, 301)
    store, sol = _run(problem, t)
    wd = omega * np.sqrt(1 - zeta**2)
    exact = np.exp(-zeta * omega * t) * (np.cos(wd * t) + zeta * omega / wd * np.sin(wd * t))
    assert sol.steps[0] == 1
    assert store[0] == pytest.approx(exact, abs=1e-13)


def test_non_classical_damping_is_diagonalised_into_oscillator_blocks():
    rng = np.random.default_rng(4)
    omega = np.array([0.0, 3.0, 7.0, 20.0])
    rigid = omega == 0.0
    c = rng.normal(size=(3, 3))
    c = 0.2 * (c @ c.T)
    damping = np.zeros((4, 4))
    damping[1:, 1:] = c  # the rigid mode is not damped
    osc = oscillators(omega, rigid, damping)
    assert osc.transform is not None and np.all(osc.zeta[~rigid] > 0)
    # in the new coordinates the first-order system is block-companion
    n = omega.size
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -np.diag(omega**2)
    a[n:, n:] = -damping
    blocks = osc.inverse @ a @ osc.transform
    expected = np.zeros_like(blocks)
    expected[:n, n:] = np.eye(n)
    expected[n:, :n] = -np.diag(osc.omega**2)
    expected[n:, n:] = -np.diag(2 * osc.zeta * osc.omega)
    assert blocks == pytest.approx(expected, abs=1e-9 * np.abs(a).max())


def test_monitor_stops_a_growing_solution_and_says_so():
    # an unstable remainder (negative stiffness added) must end as DIVERGED at the limit
    problem = _problem([1.0], lambda t, x, v: 4.0 * x, u0=[1e-3, 0.0])
    t = np.linspace(0.0, 20.0, 201)
    stepper = ETDRK4(problem)
    seen = []
    sol = integrate(
        stepper,
        t,
        problem.u0,
        sink=lambda cases, index, states: seen.append(index.max()),
        controller=StepController(1e-6),
        zero_after=problem.zero_after,
        monitor=lambda states, cases: states[0],
        limit=np.array([1.0]),
    )
    assert sol.status[0] == Status.DIVERGED and sol.status[0] == "diverged"
    growth = np.sqrt(3.0)
    assert sol.t_stop[0] == pytest.approx(np.log(2000.0) / growth, rel=0.05)
    assert sol.reached[0] < t.size


def test_step_limit_ends_as_failed():
    problem = _problem([2.0, 5.0], _duffing, u0=[1.0, 0.5, 0.0, 0.0])
    t = np.linspace(0.0, 4.0, 5)
    stepper = ETDRK4(problem)
    sol = integrate(
        stepper,
        t,
        problem.u0,
        sink=lambda *a: None,
        controller=StepController(1e-10),
        zero_after=problem.zero_after,
        max_steps=20,
    )
    assert sol.status[0] == Status.FAILED and "step limit of 20" in sol.message[0]


def test_a_batch_equals_its_cases_run_one_by_one():
    cases = [([2.0, 5.0], [1.0, 0.5, 0.0, 0.0]), ([3.0, 9.0], [0.2, -0.4, 0.1, 0.0])]
    t = np.linspace(0.0, 3.0, 31)
    singles = [_run(_problem(w, _duffing, u0=u), t, rtol=1e-9)[0] for w, u in cases]
    n = 2

    class R:
        def evaluate(self, tt, u, which):
            return np.concatenate([np.zeros((n, u.shape[1])), _duffing(tt, u[:n], u[n:])])

        def compiled(self):
            return None

    batch = ModalProblem(
        omega=np.array([c[0] for c in cases], dtype=float).T,
        zeta=np.zeros((n, 2)),
        rigid=np.zeros((n, 2), dtype=bool),
        u0=np.array([c[1] for c in cases], dtype=float).T,
        remainder=R(),
        zero_after=np.full(2, np.inf),
        stops=[(), ()],
    )
    stepper = ETDRK4(batch)
    store = np.empty((2 * n, t.size, 2))

    def sink(which, index, states):
        store[:, index, which] = states

    integrate(
        stepper,
        t,
        batch.u0,
        sink=sink,
        controller=StepController(1e-9),
        zero_after=batch.zero_after,
        first_step=first_step(stepper),
    )
    for b, single in enumerate(singles):
        assert np.abs(store[:, :, b] - single).max() < 1e-12 * np.abs(single).max()


def test_radau_runs_through_the_same_driver():
    # the same Duffing oscillators in physical first-order form
    omegas = np.array([2.0, 5.0])

    def accelerations(t, y, yd):
        return -(omegas**2) * y + _duffing(t, y, yd)

    stepper = RadauStepper(
        accelerations, np.eye(2), np.diag(omegas**2), None, rtol=1e-10, atol=1e-12
    )
    t = np.linspace(0.0, 4.0, 81)
    store = np.empty((4, t.size))

    def sink(cases, index, states):
        store[:, index] = states

    sol = integrate(stepper, t, np.array([[1.0], [0.5], [0.0], [0.0]]), sink=sink)
    etd = _run(_problem(omegas, _duffing, u0=[1.0, 0.5, 0.0, 0.0]), t, rtol=1e-10)[0]
    assert sol.status[0] == Status.OK and sol.steps[0] > 10
    assert np.abs(store - etd).max() < 1e-7


def test_the_step_limit_lapses_while_the_remainder_is_negligible():
    # after a rest-to-rest torque maneuver the free hub's θ̇² terms are of the order of the
    # residual vibration squared: the 1/16-period limit on staged steps (etd.MAX_STEP_PERIODS)
    # used to cost 1950 steps over the 0.4 s after the paper's maneuver; with it lifted while
    # the remainder's contribution is below a tenth of the tolerance, ~180. The residual is
    # as accurate as before: its peak within 1e-7 of the peak during the maneuver of an
    # rtol = 1e-11 run's (the controller's target is rtol = 1e-6 of the peak)
    import spinbeam

    def run(t_end, rtol=1e-6):
        config = {"preset": "paper-hL0.10", "model": {"drive": "torque"},
                  "simulation": {"t_end": t_end, "rtol": rtol}}  # fmt: skip
        return spinbeam.run(config)

    during, whole = run(0.1), run(0.5)
    assert whole.stats["steps"] - during.stats["steps"] < 400
    reference = run(0.5, rtol=1e-11).summary()
    mine = whole.summary()
    peak = reference["peak_tip_deflection_during"]
    for key in ("peak_tip_deflection_during", "peak_tip_deflection_after"):
        assert abs(mine[key] - reference[key]) <= 1e-7 * peak

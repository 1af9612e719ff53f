"""Speed and accuracy of one case: the paper's eight cases, each timed three ways in one run.

    python benchmarks/bench_paper.py            # run() and the v0.1 integrator (~20 s)
    python benchmarks/bench_paper.py --radau    # also full-order SciPy Radau (minutes)

Each case simulates 0.5 s with 5001 output points and the default discretisation
(12 integrated-Legendre terms; 24 coordinates, 25 under the torque drive) at the default
accuracy (rtol = 1e-6). Reported per case:

* ``run`` — ``spinbeam.run`` end to end (config, matrices, integration, every signal), best
  and median of twenty; with numba installed it uses the compiled fast path;
* ``v0.1`` — the previous integrator (ETDRK4 landing a step on every output time;
  ``benchmarks/baseline_v01.py``), integration only, best of three;
* ``Radau`` — SciPy's Radau on the full first-order system, its tolerance tightened from 1e-3
  until its error is below 1e-4 of the peak;
* ``error`` — the largest tip-deflection difference from a run at rtol = 1e-11, relative to
  the peak: the time-integration error of each method.

Speed-ups are ratios of times measured in this run on this machine.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import spinbeam
from spinbeam.core.registry import VARIANTS
from spinbeam.solvers import RadauStepper, integrate, kernel

sys.path.insert(0, str(Path(__file__).parent))
import baseline_v01

CASES = [
    (p, d, v)
    for p in ("paper-hL0.10", "paper-hL0.05")
    for d in ("velocity", "torque")
    for v in ("linear", "paper")
]


class _OutOfTime(Exception):
    pass


def timed(fn, repeats):
    times, value = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - start)
    return sorted(times), value


def best(fn, repeats):
    times, value = timed(fn, repeats)
    return times[0], value


def radau(case, rtol, budget):
    eom = VARIANTS.get(case.model.variant).equations(case)
    y0, yd0 = eom.initial_state()
    t = case.simulation.output_times()
    start = time.perf_counter()
    calls = [0]

    def accelerations(tt, y, yd):
        calls[0] += 1
        if calls[0] % 2000 == 0 and time.perf_counter() - start > budget:
            raise _OutOfTime
        return eom.accelerations(tt, y, yd)

    stepper = RadauStepper(
        accelerations, eom.mass, eom.stiffness, eom.damping, rtol=rtol, atol=rtol * 1e-3
    )
    d = y0.size
    store = np.empty((2 * d, t.size))

    def sink(cases, index, states):
        store[:, index] = states

    try:
        integrate(stepper, t, np.concatenate([y0, yd0])[:, None], sink=sink,
                  stops=[case.maneuver.breakpoints])  # fmt: skip
    except _OutOfTime:
        return time.perf_counter() - start, None
    seconds = time.perf_counter() - start
    return seconds, eom.output_row(eom.matrices.rows["tip_deflection"]) @ store[:d]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--radau", action="store_true", help="also time SciPy Radau")
    parser.add_argument("--budget", type=float, default=300.0, help="seconds per Radau solve")
    args = parser.parse_args()
    print(f"compiled fast path: {'yes (numba)' if kernel.available() else 'no (NumPy reference)'}")
    head = (
        f"{'case':<32} {'run (ms)':>9} {'median':>7} {'error':>8} {'v0.1 (ms)':>10} {'error':>8} "
        f"{'v0.1/run':>9}"
    )
    if args.radau:
        head += f" {'Radau (s)':>10} {'error':>8} {'Radau/run':>10}"
    print(head)
    spinbeam.run({"preset": "paper-hL0.10"})  # warm up (numba cache, imports)
    for preset, drive, variant in CASES:
        config = {"preset": preset, "model": {"drive": drive, "variant": variant}}
        case = spinbeam.load_config(config)
        times, result = timed(lambda c=config: spinbeam.run(c), 20)
        seconds, median = times[0], times[len(times) // 2]
        ref = spinbeam.run({**config, "simulation": {"rtol": 1e-11}}).tip_deflection
        peak = np.abs(ref).max()
        error = np.abs(result.tip_deflection - ref).max() / peak
        old, (tip, _stats) = best(lambda c=case: baseline_v01.run(c), 3)
        old_error = np.abs(tip - ref).max() / peak
        line = (
            f"{preset + ' ' + drive + ' ' + variant:<32} {1e3 * seconds:>9.1f} "
            f"{1e3 * median:>7.1f} {error:>8.1e} "
            f"{1e3 * old:>10.1f} {old_error:>8.1e} {old / seconds:>8.0f}×"
        )
        if args.radau:
            for rtol in (1e-3, 1e-4, 1e-5, 1e-6):
                rs, rtip = radau(case, rtol, args.budget)
                if rtip is None:
                    line += f" {'>' + format(args.budget, '.0f'):>10} {'—':>8} {'—':>10}"
                    break
                rerr = np.abs(rtip - ref).max() / peak
                if rerr < 1e-4:
                    line += f" {rs:>10.1f} {rerr:>8.1e} {rs / seconds:>9.0f}×"
                    break
            else:
                line += f" {'(1e-6 not enough)':>30}"
        print(line, flush=True)


if __name__ == "__main__":
    main()

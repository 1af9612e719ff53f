"""Sweep throughput: 10 000 paper-type cases, against a loop over spinbeam.run, in one run.

    python benchmarks/bench_sweep.py                 # 10 000 cases on all cores
    python benchmarks/bench_sweep.py --size 20       # 20 × 20 × 2 × 2 = 1600 cases

The study: both drives × the linear and paper variants × section heights (h/L from 0.03 to
0.1) × maneuver times (0.05 to 0.5 s) of the paper's quintic rest-to-rest maneuver, 0.5 s
simulated, 5001 outputs, default accuracy. The loop baseline runs ``spinbeam.run`` on a
random sample of the same cases on one core (and the v0.1 integrator on a smaller sample);
cases/s is printed for each, and the ratios; and the share of the loop's time spent in the
time integration proper (the compiled kernels), which bounds what any engine that integrates
each case with those kernels can gain over the loop.
"""

from __future__ import annotations

import argparse
import os
import random
import shutil
import sys
import tempfile
import time
import warnings
from pathlib import Path

import spinbeam
from spinbeam.solvers import kernel

sys.path.insert(0, str(Path(__file__).parent))
import baseline_v01


def study(size: int) -> dict:
    return {
        "base": "paper-hL0.10",
        "axes": {
            "model.drive": ["velocity", "torque"],
            "model.variant": ["linear", "paper"],
            "beam.height": {
                "start": 0.03 * 0.725,
                "stop": 0.1 * 0.725,
                "num": size,
                "scale": "log",
            },
            "maneuver.duration": {"start": 0.05, "stop": 0.5, "num": size, "scale": "log"},
        },
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=50, help="points per continuous axis (50)")
    parser.add_argument("--workers", type=int, default=os.cpu_count(), help="processes")
    parser.add_argument("--sample", type=int, default=60, help="cases in the run() loop")
    args = parser.parse_args()
    spec = study(args.size)
    total = 4 * args.size**2
    print(f"{total} cases; compiled fast path: {'yes' if kernel.available() else 'no'}; "
          f"{args.workers} workers")  # fmt: skip
    spinbeam.run({"preset": "paper-hL0.10"})  # warm up
    folder = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    try:
        start = time.perf_counter()
        result = spinbeam.sweep(spec, folder / "s.zarr", workers=args.workers, quiet=False)
        sweep_seconds = time.perf_counter() - start
        counts = result.counts()
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    sweep_rate = total / sweep_seconds
    print(f"sweep: {sweep_seconds:.1f} s, {sweep_rate:.1f} cases/s ({counts})")

    loaded = spinbeam.studies.load_study(spec)
    rng = random.Random(1)
    indices = list(loaded.indices())
    sample = rng.sample(indices, min(args.sample, len(indices)))
    spent = [0.0]  # seconds inside the time integration proper (the compiled kernels)
    integrate = kernel.integrate_compiled

    def timed(*args, **kwargs):
        begin = time.perf_counter()
        try:
            return integrate(*args, **kwargs)
        finally:
            spent[0] += time.perf_counter() - begin

    kernel.integrate_compiled = timed
    start = time.perf_counter()
    try:
        with warnings.catch_warnings():  # the sweep records them per case; so does the loop
            warnings.simplefilter("ignore")
            for index in sample:
                spinbeam.run(loaded.case(index))
    finally:
        kernel.integrate_compiled = integrate
    loop_seconds = time.perf_counter() - start
    loop_rate = len(sample) / loop_seconds
    share = spent[0] / loop_seconds
    old_sample = sample[: max(1, len(sample) // 6)]
    start = time.perf_counter()
    for index in old_sample:
        baseline_v01.run(loaded.case(index))
    old_rate = len(old_sample) / (time.perf_counter() - start)
    print(f"loop over spinbeam.run (1 core, {len(sample)} cases): {loop_rate:.1f} cases/s")
    print(
        f"loop over the v0.1 integrator (1 core, {len(old_sample)} cases): {old_rate:.2f} cases/s"
    )
    print(f"sweep / run loop: {sweep_rate / loop_rate:.1f}×; sweep / v0.1 loop: "
          f"{sweep_rate / old_rate:.0f}×")  # fmt: skip
    # the ceiling of the first ratio: an engine that integrates each case with the same
    # kernels (same steps, same outputs) and did nothing else would still pay this share
    print(f"time integration in the run loop: {share:.0%} of its time, so an engine "
          f"integrating each case with the same kernels on {args.workers} cores is at most "
          f"{args.workers / share:.1f}× the loop")  # fmt: skip


if __name__ == "__main__":
    main()

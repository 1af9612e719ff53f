"""The memory a sweep takes in its main process: a 10 000-case study with a stored history.

    python benchmarks/bench_memory.py                 # 10 000 cases, 5001-sample history
    python benchmarks/bench_memory.py --cases 2000    # quicker

The study runs as ``spinbeam sweep`` in a subprocess; this script polls the peak resident
set (``VmHWM`` in ``/proc/PID/status``, Linux) of that process alone, not of its workers. The
stored history alone is ``cases × 5001 × 8`` bytes (400 MB for 10 000 cases): a main process
far below that holds neither the template nor the results in memory.
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

STUDY = """
base = "paper-hL0.10"
[set]
"model.terms" = 4
"model.variant" = "linear"
[axes]
"maneuver.duration" = {{ start = 0.05, stop = 0.3, num = {n}, scale = "log" }}
"tip.mass" = {{ start = 0.05, stop = 0.2, num = 10 }}
[simulation]
t_end = 0.5
dt = 1e-4
[output]
histories = ["tip_deflection"]
"""


def peak_rss(pid: int) -> int | None:
    """VmHWM of ``pid`` (bytes), or None once it is gone."""
    try:
        text = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return None
    for line in text.splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) * 1024
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=10_000)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    per_axis = max(1, math.ceil(args.cases / 10))
    with tempfile.TemporaryDirectory() as folder:
        study = Path(folder) / "study.toml"
        study.write_text(STUDY.format(n=per_axis))
        start = time.perf_counter()
        run = subprocess.Popen(
            [sys.executable, "-m", "spinbeam", "sweep", str(study), "--out",
             str(Path(folder) / "s.zarr"), "--workers", str(args.workers), "--quiet"],
        )  # fmt: skip
        peak = 0
        while run.poll() is None:
            value = peak_rss(run.pid)
            if value is not None:
                peak = max(peak, value)
            time.sleep(0.2)
        seconds = time.perf_counter() - start
        if run.returncode != 0:
            raise SystemExit(f"the sweep failed with exit code {run.returncode}")
    cases = per_axis * 10
    history = cases * 5001 * 8
    print(
        f"{cases} cases with a 5001-sample history ({history / 1e6:.0f} MB stored) on "
        f"{args.workers} workers in {seconds:.1f} s: the main process peaked at "
        f"{peak / 2**20:.0f} MiB resident"
    )


if __name__ == "__main__":
    main()

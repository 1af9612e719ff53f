"""A large summaries-only study on a dask cluster: its time and its main process's memory.

    python benchmarks/bench_scale.py                      # 10^5 cases, then 2 × 10^4
    python benchmarks/bench_scale.py --cases 20000 40000  # other sizes

Each study runs as ``spinbeam sweep --scheduler local`` (a dask LocalCluster of two worker
processes on this machine) in a subprocess; this script polls the peak resident set of that
process alone (the sweep, the store writer and the cluster's scheduler; ``VmHWM``, Linux),
not of its workers. The study: the paper's beam (4 terms, ``linear`` variant, 501 outputs)
over maneuver times × tip masses, summaries only. Two sizes tell the memory's growth per case
from its fixed part; the time and memory of 10^6 cases are projected from the larger one.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from bench_memory import peak_rss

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
dt = 1e-3
"""


def measure(cases: int, workers: int) -> tuple[float, int]:
    """Seconds and the main process's peak resident bytes of a ``cases``-case study."""
    with tempfile.TemporaryDirectory() as folder:
        study = Path(folder) / "study.toml"
        study.write_text(STUDY.format(n=max(1, cases // 10)))
        start = time.perf_counter()
        run = subprocess.Popen(
            [sys.executable, "-m", "spinbeam", "sweep", str(study), "--out",
             str(Path(folder) / "s.zarr"), "--workers", str(workers), "--scheduler", "local",
             "--quiet", "--max-cases", str(max(cases, 1_000_000))],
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
    return seconds, peak


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, nargs=2, default=[100_000, 20_000])
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    (big, small) = sorted(args.cases, reverse=True)
    t_big, m_big = measure(big, args.workers)
    _t_small, m_small = measure(small, args.workers)
    per_case = max(m_big - m_small, 0) / (big - small)
    million = 1_000_000
    print(
        f"{big} cases on {args.workers} dask workers in {t_big:.0f} s; the main process peaked "
        f"at {m_big / 2**20:.0f} MiB ({small} cases: {m_small / 2**20:.0f} MiB, "
        f"{per_case:.0f} bytes more a case); projected for {million} cases: "
        f"{t_big * million / big:.0f} s and {(m_big + per_case * (million - big)) / 2**20:.0f} "
        "MiB"
    )


if __name__ == "__main__":
    main()

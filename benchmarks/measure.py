"""Measure what the docs say about speed, and write it down once: ``benchmarks/results.md``.

    python benchmarks/measure.py                  # single cases, the paper job, compilation
    python benchmarks/measure.py --all            # also the default map, a 10 000-case
                                                  # sweep, its memory, a 10^5-case study on
                                                  # dask and the test suite

Every timing the README and the docs give comes from here: this script writes
``benchmarks/results.json`` (the numbers), ``benchmarks/results.md`` (the table the docs link
to) and the README's block between ``<!-- measured: begin -->`` and ``<!-- measured: end -->``
(``tests/test_docs_numbers.py`` checks that block against the JSON). Run it on the machine you
quote, with spinbeam installed as the README installs it; measurements not asked for this time
keep their previous values, with their dates. The machine is shared and noisy: speed-ups are
ratios measured in the same run, the absolute times are context.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results.json"
TABLE = HERE / "results.md"
README = ROOT / "README.md"
BEGIN, END = "<!-- measured: begin -->", "<!-- measured: end -->"
CASES = [(p, d) for p in ("paper-hL0.10", "paper-hL0.05") for d in ("velocity", "torque")]


def _spinbeam(*args: str, env: dict[str, str] | None = None, cwd: Path | None = None) -> float:
    """Wall time of ``spinbeam ARGS`` in a new process (s)."""
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "spinbeam", *args],
        check=True,
        env=env,
        cwd=cwd,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    return time.perf_counter() - start


def _floor(config: dict[str, Any]) -> dict[str, Any]:
    """The unavoidable work of one case, timed alone (best of 20): its steps and its 5001
    requested outputs in the compiled kernel, on the modal problem built beforehand (no
    config, matrices, signals or summaries); its steps and rejected attempts; and the steps
    it takes without the cap of a sixteenth of the first period on steps in which the θ̇²
    terms act (``solvers.etd.MAX_STEP_PERIODS``), which says whether the cap or the error
    estimate sets them."""
    import math

    import spinbeam
    from spinbeam.simulation.simulate import equations_of
    from spinbeam.solvers import etd, kernel

    case = spinbeam.load_config(config)
    eom = equations_of(case)
    t_out = case.simulation.output_times()
    problem, _modes, _osc = eom.modal_problem(float(t_out[-1]))
    sim = case.simulation

    def integrate() -> Any:
        return kernel.integrate_compiled(problem, t_out, rtol=sim.rtol, max_steps=sim.max_steps)

    times = []
    for _ in range(20):
        start = time.perf_counter()
        solution = integrate()
        times.append(time.perf_counter() - start)
    capped = etd.MAX_STEP_PERIODS
    etd.MAX_STEP_PERIODS = math.inf
    try:
        uncapped = integrate()
    finally:
        etd.MAX_STEP_PERIODS = capped
    return {
        "floor_ms": 1e3 * min(times),
        "steps": solution.steps,
        "rejected": solution.rejected,
        "steps_uncapped": uncapped.steps,
    }


def single_cases() -> dict[str, Any]:
    """``spinbeam.run`` of the paper's cases (best and median of 20) and the v0.1
    integrator on the same cases (best of 3), in this process; and each case's floor
    (:func:`_floor`)."""
    import spinbeam

    sys.path.insert(0, str(HERE))
    import baseline_v01

    spinbeam.run("paper-hL0.10")  # compiled kernels loaded
    out = {}
    for preset, drive in CASES:
        config = {"preset": preset, "model": {"drive": drive}}
        times = []
        for _ in range(20):
            start = time.perf_counter()
            spinbeam.run(config)
            times.append(time.perf_counter() - start)
        times.sort()
        case = spinbeam.load_config(config)
        old = []
        for _ in range(3):
            start = time.perf_counter()
            baseline_v01.run(case)
            old.append(time.perf_counter() - start)
        floor = _floor(config)
        out[f"{preset} {drive}"] = {
            "best_ms": 1e3 * times[0],
            "median_ms": 1e3 * times[10],
            "v01_ms": 1e3 * min(old),
            "speedup_v01": min(old) / times[0],
            **floor,
            "over_floor": 1e3 * times[0] / floor["floor_ms"],
        }
    return out


def compilation() -> dict[str, Any]:
    """The first run on a fresh install: the kernels compiled from an empty numba cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        with tempfile.TemporaryDirectory() as folder:
            cold = _spinbeam("simulate", "--preset", "paper-hL0.10", "--drive", "torque",
                             "--out", str(Path(folder) / "r.csv"), env=env)  # fmt: skip
            warm = _spinbeam("simulate", "--preset", "paper-hL0.10", "--drive", "torque",
                             "--out", str(Path(folder) / "r.csv"), env=env)  # fmt: skip
    return {"first_run_s": cold, "second_run_s": warm, "compile_s": cold - warm}


def paper_job() -> dict[str, Any]:
    """``spinbeam paper --out DIR`` (figures included), warm, best of three."""
    times = []
    with tempfile.TemporaryDirectory() as folder:
        for k in range(3):
            times.append(_spinbeam("paper", "--out", str(Path(folder) / f"p{k}"), "--quiet"))
    return {"best_s": min(times), "slowest_s": max(times)}


def default_map() -> dict[str, Any]:
    """The default stiffening map (30 × 30 × 2 drives × 2 variants) on the cores there are."""
    with tempfile.TemporaryDirectory() as folder:
        seconds = _spinbeam("stiffening-map", "--preset", "paper-hL0.10", "--out",
                            str(Path(folder) / "m"), "--quiet")  # fmt: skip
    return {"seconds": seconds, "cases": 3600}


def sweep_10000() -> dict[str, Any]:
    """benchmarks/bench_sweep.py's 10 000-case study on the cores there are."""
    sys.path.insert(0, str(HERE))
    import bench_sweep

    import spinbeam

    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        result = spinbeam.sweep(bench_sweep.study(50), Path(folder) / "s.zarr", quiet=True)
        seconds = time.perf_counter() - start
    return {"seconds": seconds, "cases": int(result.dataset["status"].size)}


def memory() -> dict[str, Any]:
    """benchmarks/bench_memory.py: the main process of a 10 000-case sweep with a history."""
    out = subprocess.run(
        [sys.executable, str(HERE / "bench_memory.py")], capture_output=True, text=True, check=True
    ).stdout
    peak = float(re.search(r"peaked at (\d+) MiB", out).group(1))  # type: ignore[union-attr]
    return {"peak_mib": peak, "history_mb": 400}


def scale() -> dict[str, Any]:
    """benchmarks/bench_scale.py: a 10^5-case summaries-only study on a dask LocalCluster
    (and a 2 × 10^4 one for the memory's growth), projected to 10^6 cases."""
    out = subprocess.run(
        [sys.executable, str(HERE / "bench_scale.py")], capture_output=True, text=True, check=True
    ).stdout
    found = re.search(
        r"(\d+) cases on (\d+) dask workers in (\d+) s; the main process peaked at (\d+) MiB "
        r"\((\d+) cases: (\d+) MiB, (\d+) bytes more a case\); projected for (\d+) cases: "
        r"(\d+) s and (\d+) MiB",
        out,
    )
    assert found is not None, out
    names = ("cases", "workers", "seconds", "peak_mib", "small_cases", "small_mib",
             "bytes_per_case", "projected_cases", "projected_s", "projected_mib")  # fmt: skip
    return {name: float(value) for name, value in zip(names, found.groups(), strict=True)}


def suite() -> dict[str, Any]:
    """The README's test command (without the install), on this checkout."""
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "pytest", "-q"], cwd=ROOT, check=True,
                   stdout=subprocess.DEVNULL)  # fmt: skip
    return {"seconds": time.perf_counter() - start}


def _cpu() -> str:
    """The processor's model name: ratios against NumPy-bound code such as the v0.1
    integrator differ by half from one processor to another (2026-12-18 and -23: 164× and
    109× for the same code)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return " ".join(line.split(":", 1)[1].split())
    except OSError:
        pass
    return platform.processor() or platform.machine() or "?"


def _host() -> dict[str, Any]:
    import numba
    import numpy
    import scipy

    import spinbeam

    return {
        "date": dt.date.today().isoformat(),
        "cpu": _cpu(),
        "cores": len(os.sched_getaffinity(0))
        if hasattr(os, "sched_getaffinity")
        else os.cpu_count(),
        "python": platform.python_version(),
        "spinbeam": spinbeam.__version__,
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
    }


def table(data: dict[str, Any]) -> str:
    """``benchmarks/results.md`` from the measurements."""
    lines = [
        "# Measured speed",
        "",
        "<!-- generated by `python benchmarks/measure.py`; do not edit by hand -->",
        "",
        "What the README and the docs say about speed, measured by `benchmarks/measure.py`. "
        "Each row says when and on what it was measured; speed-ups are ratios of times "
        "measured in the same run (the machine is shared, so absolute times vary by tens of "
        "per cent from one hour to the next).",
        "",
        "| what | measured | when, where |",
        "|---|---|---|",
    ]

    def row(what: str, value: str, key: str) -> None:
        host = data.get(key, {}).get("host", {})
        where = (
            f"{host.get('date', '?')}, {host.get('cores', '?')} cores"
            + (f" of {host['cpu']}" if host.get("cpu") else "")
            + f", numba {host.get('numba', '?')}"
        )
        lines.append(f"| {what} | {value} | {where} |")

    single = data.get("single", {}).get("values", {})
    for name, v in sorted(single.items()):
        row(
            f"`spinbeam.run` of {name} (0.5 s, 5001 outputs, 12 terms)",
            f"{v['best_ms']:.1f} ms best, {v['median_ms']:.1f} ms median of 20; "
            f"{v['speedup_v01']:.0f}× the v0.1 integrator",
            "single",
        )
    for name, v in sorted(single.items()):
        if "floor_ms" not in v:
            continue
        row(
            f"the floor of {name}: its steps and its 5001 outputs in the compiled kernel alone",
            f"{v['floor_ms']:.1f} ms ({v['steps']} steps, {v['rejected']} rejected; "
            f"{v['steps_uncapped']} without the step cap); `spinbeam.run` takes "
            f"{v['over_floor']:.1f}× the floor",
            "single",
        )
    if "compilation" in data:
        v = data["compilation"]["values"]
        row(
            "first run on a fresh install (the kernels compiled once)",
            f"{v['first_run_s']:.0f} s (the next: {v['second_run_s']:.1f} s)",
            "compilation",
        )
    if "paper" in data:
        v = data["paper"]["values"]
        row(
            "`spinbeam paper --out DIR` (Figs. 2–9, figures included)",
            f"{v['best_s']:.1f} s best of three (slowest {v['slowest_s']:.1f} s)",
            "paper",
        )
    if "map" in data:
        v = data["map"]["values"]
        row("the default stiffening map (3600 runs)", f"{v['seconds']:.0f} s", "map")
    if "sweep" in data:
        v = data["sweep"]["values"]
        row(f"`spinbeam sweep` of {v['cases']} paper-type cases", f"{v['seconds']:.0f} s", "sweep")
    if "memory" in data:
        v = data["memory"]["values"]
        row("the main process of a 10 000-case sweep with a 5001-sample history (400 MB)",
            f"{v['peak_mib']:.0f} MiB resident at its peak", "memory")  # fmt: skip
    if "scale" in data:
        v = data["scale"]["values"]
        row(f"a {v['cases']:.0f}-case summaries-only study on a dask LocalCluster "
            f"({v['workers']:.0f} workers; benchmarks/bench_scale.py)",
            f"{v['seconds']:.0f} s; the main process peaked at {v['peak_mib']:.0f} MiB "
            f"({v['small_cases']:.0f} cases: {v['small_mib']:.0f} MiB); projected for "
            f"{v['projected_cases']:.0f} cases: {v['projected_s'] / 60:.0f} min, "
            f"{v['projected_mib']:.0f} MiB", "scale")  # fmt: skip
    if "suite" in data:
        v = data["suite"]["values"]
        row("the test suite (`python -m pytest`, without the install)",
            f"{v['seconds'] / 60:.1f} min", "suite")  # fmt: skip
    return "\n".join(lines) + "\n"


def readme_block(data: dict[str, Any]) -> str:
    """The README's lines between the markers (what its text quotes)."""
    single = data.get("single", {}).get("values", {})
    velocity = [v["best_ms"] for k, v in single.items() if k.endswith("velocity")]
    torque = [v["best_ms"] for k, v in single.items() if k.endswith("torque")]
    parts = []

    def span(times: list[float]) -> str:  # "3 ms", or "7 to 11 ms" (as printed)
        low, high = f"{min(times):.0f}", f"{max(times):.0f}"
        return f"{low} ms" if low == high else f"{low} to {high} ms"

    if velocity and torque:
        parts.append(
            f"a paper case takes {span(velocity)} under the velocity drive and {span(torque)} "
            "under the torque drive"
        )
    if "paper" in data:
        parts.append(f"`spinbeam paper` {data['paper']['values']['best_s']:.0f} s")
    if "compilation" in data:
        parts.append(
            f"the first run after installing {data['compilation']['values']['first_run_s']:.0f} s "
            "(numba compiles the kernels once)"
        )
    if "suite" in data:
        parts.append(f"the test suite {data['suite']['values']['seconds'] / 60:.0f} min")
    date = data.get("single", {}).get("host", {}).get("date", "?")
    return (
        f"Measured on {date} on 2 cores ([benchmarks/results.md](benchmarks/results.md)): "
        + "; ".join(parts)
        + "."
    )


def write(data: dict[str, Any]) -> None:
    RESULTS.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    TABLE.write_text(table(data), encoding="utf-8")
    text = README.read_text(encoding="utf-8")
    if BEGIN in text and END in text:
        head, rest = text.split(BEGIN, 1)
        _old, tail = rest.split(END, 1)
        README.write_text(head + BEGIN + "\n" + readme_block(data) + "\n" + END + tail,
                          encoding="utf-8")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--all", action="store_true", help="also the slow measurements")
    parser.add_argument("--only", nargs="*", default=None, help="just these measurements")
    args = parser.parse_args()
    quick = {"single": single_cases, "compilation": compilation, "paper": paper_job}
    slow = {
        "map": default_map, "sweep": sweep_10000, "memory": memory, "scale": scale,
        "suite": suite,
    }  # fmt: skip
    chosen = {**quick, **(slow if args.all else {})}
    if args.only:
        chosen = {k: v for k, v in {**quick, **slow}.items() if k in args.only}
    data = json.loads(RESULTS.read_text(encoding="utf-8")) if RESULTS.is_file() else {}
    host = _host()
    for name, measure in chosen.items():
        print(f"measuring {name} ...", flush=True)
        data[name] = {"values": measure(), "host": host}
        write(data)
    print(TABLE.read_text(encoding="utf-8"))


if __name__ == "__main__":
    shutil.which("spinbeam")  # (the subprocesses use this interpreter's spinbeam)
    main()

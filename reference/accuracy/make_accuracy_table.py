"""Measure the table behind ``simulation.accuracy``: for each variant and drive, the cheapest
number of Ritz terms and step tolerance whose peaks are within each accuracy level of the
converged answer, on the paper's beam at three slendernesses.

    python reference/accuracy/make_accuracy_table.py          # about 15 minutes on 2 cores
    python reference/accuracy/make_accuracy_table.py --table  # the table from the stored runs

The first measures every setting of the grid and stores the runs in
``reference/accuracy/measurements.json``; both then write ``spinbeam/inputs/accuracy_table.py``
(a generated module; do not edit it by hand) from the stored runs.

Cases: the paper's beam, hub, tip body and maneuver (quintic slew of π/2 in 0.1 s, 0.5 s
simulated) at h/L = 0.1, 0.05 and 0.01, under the drive of the entry. Error of a setting:
the largest, over the cases, of :func:`spinbeam.outputs.summary.peak_error` against the
converged run (the peaks of |w(L)| during and after the maneuver relative to the overall
peak, and the hub's peak relative to itself). Converged answer: 24 terms at
rtol = 1e-10 (small-deflection variants), 16 terms at 1e-8 (exact). Cost: the wall time of
``spinbeam.run`` summed over the cases; the cheapest setting that meets a level, and whose
next tighter tolerance (same terms) meets it too, is kept: the second condition keeps out a
setting that met the level by luck (the error of the exact variant's hub rate under the
torque drive is not monotone in the tolerance).
Cases whose converged run diverges (a small-deflection variant past its range under the
torque drive) do not count; the table says which cases each entry was measured on.
"""

from __future__ import annotations

import argparse
import datetime
import itertools
import json
import math
import sys
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import spinbeam  # noqa: E402
from spinbeam.outputs.summary import peak_error  # noqa: E402

LEVELS = (1e-2, 1e-3, 1e-4, 1e-5, 1e-6)
CASES = {"h/L = 0.1": 0.0725, "h/L = 0.05": 0.03625, "h/L = 0.01": 0.00725}
SMALL = {"terms": (4, 6, 8, 10, 12, 16, 20), "rtol": (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8),
         "reference": (24, 1e-10)}  # fmt: skip
EXACT = {"terms": (4, 6, 8, 10, 12), "rtol": (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7),
         "reference": (16, 1e-8)}  # fmt: skip
OUT = ROOT / "spinbeam" / "inputs" / "accuracy_table.py"
MEASUREMENTS = Path(__file__).with_name("measurements.json")


def run(variant: str, drive: str, height: float, terms: int, rtol: float):
    config = {
        "preset": "paper-hL0.10",
        "beam": {"height": height},
        "model": {"variant": variant, "drive": drive, "terms": terms},
        "simulation": {"rtol": rtol},
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        start = time.perf_counter()
        result = spinbeam.run(config)
        return result, time.perf_counter() - start


def measure(variant: str, drive: str) -> dict[str, object]:
    """Every setting of the grid on the cases whose converged run is ok."""
    grid = EXACT if variant == "exact" else SMALL
    references = {}
    for name, height in CASES.items():
        result, _ = run(variant, drive, height, *grid["reference"])
        if result.ok:
            references[name] = result.summary()
    settings = []
    for terms in grid["terms"]:
        for rtol in grid["rtol"]:
            worst, cost = 0.0, 0.0
            for name, ref in references.items():
                result, seconds = run(variant, drive, CASES[name], terms, rtol)
                cost += seconds
                err = peak_error(result.summary(), ref, drive) if result.ok else math.inf
                worst = max(worst, err)
            settings.append({"terms": terms, "rtol": rtol, "error": worst, "seconds": cost})
            print(f"  {variant:9} {drive:8} {terms:2} {rtol:7.0e}  error {worst:9.2e}  "
                  f"{cost:7.3f} s", flush=True)  # fmt: skip
    return {"variant": variant, "drive": drive, "cases": list(references), "settings": settings}


def entries(measured: dict) -> list[tuple[float, int, float, float]]:
    """The table's rows of one variant and drive from its stored runs."""
    by = {(s["terms"], s["rtol"]): s for s in measured["settings"]}
    tolerances = sorted({s["rtol"] for s in measured["settings"]}, reverse=True)
    tighter = dict(itertools.pairwise(tolerances))
    rows = []
    for level in LEVELS:
        met = []
        for s in measured["settings"]:
            nxt = by.get((s["terms"], tighter.get(s["rtol"])))
            if s["error"] <= level and nxt is not None and nxt["error"] <= level:
                met.append(s)
        if not met:
            break
        best = min(met, key=lambda s: (s["seconds"], s["terms"]))
        rows.append((level, best["terms"], best["rtol"], best["error"]))
    return rows


def write_table(runs: dict) -> None:
    lines = [
        '"""The measured table behind ``simulation.accuracy`` (generated; do not edit).',
        "",
        "Made by ``python reference/accuracy/make_accuracy_table.py`` from the runs of",
        f"spinbeam {runs['version']} on {runs['date']} (reference/accuracy/measurements.json);",
        "that script's docstring says how each entry was measured. Per (variant, drive): rows",
        "of ``(accuracy, terms, rtol, measured error)``, loosest first.",
        '"""',
        "",
        "TABLE: dict[tuple[str, str], tuple[tuple[float, int, float, float], ...]] = {",
    ]
    for measured in runs["entries"]:
        key = (measured["variant"], measured["drive"])
        lines.append(f"    {key!r}: (")
        for level, terms, rtol, worst in entries(measured):
            lines.append(f"        ({level:.0e}, {terms}, {rtol:.0e}, {worst:.2e}),")
        lines.append("    ),")
    lines += ["}", "", "#: the cases each entry was measured on",
              "MEASURED_ON: dict[tuple[str, str], tuple[str, ...]] = {"]  # fmt: skip
    for measured in runs["entries"]:
        key = (measured["variant"], measured["drive"])
        lines.append(f"    {key!r}: {tuple(measured['cases'])!r},")
    lines += ["}", ""]
    OUT.write_text("\n".join(lines), encoding="utf-8")
    print(f"wrote {OUT.relative_to(ROOT)}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--table", action="store_true", help="only the table, from the stored runs")
    args = parser.parse_args()
    if not args.table:
        runs = {"version": spinbeam.__version__, "date": datetime.date.today().isoformat(),
                "entries": []}  # fmt: skip
        for variant in ("linear", "softening", "paper", "full", "exact"):
            for drive in ("velocity", "torque"):
                runs["entries"].append(measure(variant, drive))
        MEASUREMENTS.write_text(json.dumps(runs, indent=1) + "\n", encoding="utf-8")
    write_table(json.loads(MEASUREMENTS.read_text(encoding="utf-8")))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

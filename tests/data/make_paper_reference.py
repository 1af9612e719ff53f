"""Regenerate tests/data/paper_reference.csv: converged tip deflection of the paper cases.

    python tests/data/make_paper_reference.py

Converged settings: 24 integrated-Legendre terms per field, rtol = 1e-10, output every
1e-4 s, stored every 1 ms. Before writing, the script checks that a second, independent
discretisation (20 exact-mode trial functions) agrees to 1e-6 of the peak, so the stored
numbers are converged in the basis and not only in n.
"""

from pathlib import Path

import numpy as np

import spinbeam
from spinbeam.outputs.io import write_csv

CASES = [
    (p, d, v)
    for p in ("paper-hL0.10", "paper-hL0.05")
    for d in ("velocity", "torque")
    for v in ("linear", "paper")
]


def converged(
    preset: str, drive: str, variant: str, family: str = "legendre", terms: int = 24
) -> spinbeam.SimulationResult:
    return spinbeam.run(
        {
            "preset": preset,
            "model": {
                "drive": drive,
                "variant": variant,
                "terms": terms,
                "trial_functions": family,
            },
            "simulation": {"rtol": 1e-10, "dt": 1e-4},
        }
    )


def main() -> None:
    columns = {}
    for preset, drive, variant in CASES:
        ref = converged(preset, drive, variant)
        other = converged(preset, drive, variant, family="modes", terms=20)
        peak = np.abs(ref.tip_deflection).max()
        gap = np.abs(ref.tip_deflection - other.tip_deflection).max() / peak
        print(
            f"{preset} {drive:8} {variant:7} peak {peak:.6e} m, legendre-24 vs modes-20 {gap:.1e}"
        )
        assert gap < 1e-6, gap
        columns.setdefault("t", ref.t[::10])
        columns[f"{preset}_{drive}_{variant}"] = ref.tip_deflection[::10]
    out = Path(__file__).with_name("paper_reference.csv")
    write_csv(out, columns)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()

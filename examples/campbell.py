"""A Campbell diagram
===================

The bending frequencies of the paper's h/L = 0.05 beam against the hub's spin rate, clamped
to a hub held at each rate: geometric stiffening raises them, and the excitation lines kΩ
mark where a rotating-frame harmonic meets a branch.

Run: ``python examples/campbell.py`` (writes campbell.png where you run it).
"""

from pathlib import Path

import numpy as np

import spinbeam
from spinbeam.outputs.plotting import figure, save_figure


def main(out_dir: Path = Path(".")) -> dict[str, float]:
    rates = np.linspace(0.0, 300.0, 31)  # rad/s
    diagram = spinbeam.campbell("paper-hL0.05", rates, count=3)
    first = diagram.frequencies[:, 0]
    print(f"first bending frequency: {first[0]:.2f} rad/s at rest, "
          f"{first[-1]:.2f} rad/s at {rates[-1]:g} rad/s")  # fmt: skip
    fig, ax = figure(6.4, 4.2)
    diagram.plot(ax=ax)
    save_figure(fig, out_dir / "campbell.png")
    return {"at_rest": float(first[0]), "spinning": float(first[-1])}


if __name__ == "__main__":
    main()

"""When does stiffening matter for your beam?
============================================

A stiffening map of a beam of your own (a longer, thinner aluminium arm than the paper's) on
a coarse grid of the maneuver's rate θ̇_max/ω₁ and time ω₁t_c: the relative difference of the
peak tip deflection between the stiffened (``paper``) and the linear model.

Run: ``python examples/stiffening_of_your_beam.py`` (writes stiffening.png where you run it).
"""

from pathlib import Path

import numpy as np

from spinbeam.studies.stiffening import stiffening_map


def main(out_dir: Path = Path(".")) -> dict[str, float]:
    beam = {"preset": "paper-hL0.10", "beam": {"length": 1.2, "height": 0.02}}
    result = stiffening_map(beam, rate_ratios=np.geomspace(0.05, 0.6, 5),
                            omega1_tc=(10.0, 30.0), workers=0)  # fmt: skip
    print(f"ω₁ of this beam: {result.omega1:.2f} rad/s")
    for row in result.thresholds(levels=(0.01,)):
        rate = row["rate_ratio_0.01"]
        where = f"θ̇_max/ω₁ = {rate:.3g}" if np.isfinite(rate) else "not within the grid"
        print(f"{row['drive']:>8} {row['window']:>6} ω₁t_c = {row['omega1_tc']:g}: 1 % at {where}")
    result.plot(out_dir / "stiffening.png")
    return {"omega1": float(result.omega1)}


if __name__ == "__main__":
    main()

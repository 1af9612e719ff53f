"""A slew that leaves the beam still
==================================

Three rest-to-rest maneuvers of the same angle and time on the paper's h/L = 0.05 beam: the
quintic, a ZV shaper designed on the linear clamped frequency, and the optimal profile
designed on the stiffened model itself, each verified by simulation in the stiffened model.

Run: ``python examples/vibration_free_slew.py`` (writes slew_design.png where you run it).
"""

from pathlib import Path

import spinbeam
from spinbeam.outputs.plotting import save_figure


def main(out_dir: Path = Path(".")) -> dict[str, float]:
    case = {"preset": "paper-hL0.05", "maneuver": {"angle": 6.0, "duration": 0.2}}
    optimal = spinbeam.design(case)
    zv = spinbeam.design(case, method="zv", design_variant="linear", basis="clamped")
    quintic = optimal.verify_reference("paper").residual_after
    out = {"quintic": quintic}
    for name, d in (("ZV on linear", zv), ("optimal on paper", optimal)):
        residual = d.verify("paper").residual_after
        out[name] = residual
        print(f"{name:>17}: residual |w(L)| {1e3 * residual:.3g} mm "
              f"({residual / quintic:.2g} of the quintic's {1e3 * quintic:.3g} mm)")  # fmt: skip
    save_figure(optimal.plot(), out_dir / "slew_design.png")
    return out


if __name__ == "__main__":
    main()

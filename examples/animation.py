"""An animated slew
=================

The hub and the deformed beam during the paper's velocity maneuver on the h/L = 0.05 beam, in
the hub's frame (the deflection magnified so that it shows), as a GIF.

Run: ``python examples/animation.py`` (writes slew.gif where you run it).
"""

from pathlib import Path

import spinbeam


def main(out_dir: Path = Path(".")) -> dict[str, float]:
    result = spinbeam.run({"preset": "paper-hL0.05", "simulation": {"t_end": 0.2, "dt": 1e-3}})
    path = result.animate(out_dir / "slew.gif", frames=40)
    print(f"wrote {path.name}: {path.stat().st_size / 1024:.0f} KiB")
    return {"bytes": float(path.stat().st_size)}


if __name__ == "__main__":
    main()

"""A maneuver of your own
======================

A tabulated torque profile and a Python-function maneuver, from a dict config.

Run: ``python examples/custom_maneuver.py``.
"""

import numpy as np

import spinbeam


def bang_bang(t):
    """+2 N m for 50 ms, −2 N m for 50 ms, then coast (a rest-to-rest torque pulse)."""
    t = np.asarray(t, dtype=float)
    return np.where(t < 0.05, 2.0, np.where(t < 0.1, -2.0, 0.0))


def main() -> dict[str, float]:
    # 1. a Python callable driving the hub torque (breakpoints help the integrator)
    pulse = spinbeam.run(
        {
            "preset": "paper-hL0.05",
            "model": {"drive": "torque"},
            "maneuver": {"profile": "callable", "function": bang_bang, "breakpoints": [0.05, 0.1]},
        }
    )
    # 2. the same pulse as a table (linear interpolation between samples)
    times = [0.0, 0.05, 0.05 + 1e-9, 0.1, 0.1 + 1e-9, 0.2]
    table = spinbeam.run(
        {
            "preset": "paper-hL0.05",
            "model": {"drive": "torque"},
            "maneuver": {
                "profile": "table",
                "times": times,
                "values": [2.0, 2.0, -2.0, -2.0, 0.0, 0.0],
            },
        }
    )
    gap = float(np.abs(pulse.tip_deflection - table.tip_deflection).max())
    print(
        f"hub angle after the pulse: {pulse.theta[-1]:.4f} rad; "
        f"peak |w(L)| {1e3 * np.abs(pulse.tip_deflection).max():.3f} mm; "
        f"callable vs table: {gap:.2e} m"
    )
    return {"gap": gap, "peak": float(np.abs(pulse.tip_deflection).max())}


if __name__ == "__main__":
    main()

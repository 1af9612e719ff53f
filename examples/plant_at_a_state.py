"""A plant about the state a run reaches
=====================================

A slender arm (the paper's beam and tip body with h/L = 0.01) on a free hub, spun up by a
torque to 30 rad/s in 0.2 s on the geometrically exact model, then left to spin. The run
passes through a steady state: the spin its angular momentum holds, with the beam stretched
by it. ``spinbeam.linearize(result, time=...)`` gives the state-space plant about that state,
for a controller that must work at speed; next to it, the plant at rest. The centrifugal
stretch raises the first frequency, and the frequency response from the hub torque to the
tip deflection moves with it.

The same from the command line::

    spinbeam simulate --config arm.toml --out run.npz
    spinbeam linearize --result run.npz --time 0.4 --out plant.npz

Run: ``python examples/plant_at_a_state.py`` (writes plant_at_a_state.png where you run it).
"""

from pathlib import Path

import numpy as np

import spinbeam
from spinbeam.outputs.plotting import figure, save_figure

ARM = {
    "preset": "paper-hL0.10",
    "beam": {"height": 0.00725},
    "model": {"drive": "torque", "variant": "exact", "terms": 6},
    "maneuver": {"profile": "spin-up", "rate": 30.0, "duration": 0.2},
    "simulation": {"t_end": 0.4, "dt": 0.001, "rtol": 1e-5},
}


def main(out_dir: Path = Path(".")) -> dict[str, float]:
    run = spinbeam.run(ARM)
    spinning = spinbeam.linearize(run, time=0.4, inputs="hub_torque", outputs="tip_deflection")
    at_rest = spinbeam.linearize(ARM, 0.0, inputs="hub_torque", outputs="tip_deflection")
    rate = spinning.point.spin_rate
    first = {name: float(m.frequencies()[1]) for name, m in (("rest", at_rest),
                                                             ("spinning", spinning))}  # fmt: skip
    print(f"the run's steady state at t = 0.4 s: {rate:.4f} rad/s (the spin-up's 30 rad/s, "
          "less the stretched beam's larger inertia)")  # fmt: skip
    print(f"first elastic frequency: {first['rest']:.2f} rad/s at rest, "
          f"{first['spinning']:.2f} rad/s about the spinning state")  # fmt: skip

    omega = np.geomspace(10.0, 2000.0, 400)
    fig, ax = figure(6.4, 4.2)
    for label, model in (("at rest", at_rest), (f"spinning at {rate:.1f} rad/s", spinning)):
        gain = np.abs(model.frequency_response(omega)[0, 0])
        ax.loglog(omega, gain, label=label)
    ax.set_xlabel("ω (rad/s)")
    ax.set_ylabel("|w(L)/M| (m/(N m))")
    ax.set_title("hub torque to tip deflection, exact beam, free hub", fontsize="small")
    ax.legend(fontsize="small")
    save_figure(fig, out_dir / "plant_at_a_state.png")
    return {"spin_rate": rate, "omega1_rest": first["rest"], "omega1_spinning": first["spinning"]}


if __name__ == "__main__":
    main()

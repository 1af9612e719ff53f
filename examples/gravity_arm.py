"""A slender arm under gravity, slewed by a PD law
================================================

A slender arm (the paper's beam and tip body with h/L = 0.01) in a vertical plane, raised
from horizontal to vertical in 0.2 s by a PD law tracking a quintic, with gravity acting on
every point of it. The small-deflection model (``paper``) against the geometrically exact
beam (``exact``): the tip swings out to about half the arm's length, where the
small-deflection model overestimates the deflection and the torque it needs. The same case
as TOML::

    preset = "paper-hL0.10"
    [beam]
    height = 0.00725
    [model]
    drive = "torque"
    variant = "exact"        # or "paper"
    [maneuver]
    profile = "quintic"
    angle = 1.5707963
    duration = 0.2
    [loads]
    gravity = 9.81
    [control]
    kp = 400.0
    kd = 40.0
    [simulation]
    t_end = 1.5
    dt = 0.001

Run: ``python examples/gravity_arm.py`` (writes gravity_arm.png where you run it).
"""

import warnings
from pathlib import Path

import numpy as np

import spinbeam

CASE = {
    "preset": "paper-hL0.10",
    "beam": {"height": 0.00725},
    "model": {"drive": "torque", "terms": 8},
    "maneuver": {"profile": "quintic", "angle": 0.5 * np.pi, "duration": 0.2},
    "loads": {"gravity": 9.81},
    "control": {"kp": 400.0, "kd": 40.0},
    "simulation": {"t_end": 1.5, "dt": 0.001},
}


def main(out_dir: Path = Path(".")) -> dict[str, float]:
    results = {}
    for variant in ("paper", "exact"):
        config = CASE | {"model": CASE["model"] | {"variant": variant}}
        with warnings.catch_warnings():  # paper warns that it is past its range: the point
            warnings.simplefilter("ignore", spinbeam.SmallDeflectionWarning)
            results[variant] = spinbeam.run(config)
    length = results["exact"].case.beam.length
    out = {}
    for variant, r in results.items():
        s = r.summary()
        out[f"{variant}_peak"] = s["peak_tip_deflection"]
        out[f"{variant}_torque"] = float(np.abs(r.hub_torque).max())
        print(
            f"{variant:>5}: peak |w(L)| = {s['peak_tip_deflection']:.4f} m "
            f"({s['peak_tip_deflection'] / length:.2f} L), peak hub torque "
            f"{out[f'{variant}_torque']:.1f} N m, final angle error "
            f"{abs(r.theta[-1] - 0.5 * np.pi):.2g} rad"
        )
    out["deflection_error"] = out["paper_peak"] / out["exact_peak"] - 1.0
    out["torque_error"] = out["paper_torque"] / out["exact_torque"] - 1.0
    print(
        f"the small-deflection model overestimates the peak deflection by "
        f"{100 * out['deflection_error']:.1f} % and the peak torque by "
        f"{100 * out['torque_error']:.1f} %"
    )

    from matplotlib.figure import Figure

    from spinbeam.outputs.plotting import save_figure

    fig = Figure(figsize=(6.4, 5.2), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    for variant, r in results.items():
        top.plot(r.t, r.tip_deflection / length, label=variant)
        bottom.plot(r.t, r.hub_torque, label=variant)
    top.set_ylabel("tip deflection w(L)/L")
    bottom.set_ylabel("hub torque (N m)")
    bottom.set_xlabel("t (s)")
    top.legend(fontsize="small")
    save_figure(fig, out_dir / "gravity_arm.png")
    return out


if __name__ == "__main__":
    main()

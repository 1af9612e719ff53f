"""A PD slew of the flexible arm
=============================

A PD slew of the paper's beam to π/2, against the paper's open-loop torque.

The hub torque is the PD law tracking the paper's quintic, with the open-loop torque as
feed-forward: ``M = μ θ̈_ref + k_p (θ_ref − θ) + k_d (θ̇_ref − θ̇)``, gains from a
closed-loop bandwidth ω_c and damping 0.7 of the rigid hub (``k_p = μ ω_c²``,
``k_d = 2·0.7·μ ω_c``). The same case as TOML::

    preset = "paper-hL0.10"
    [model]
    drive = "torque"
    [control]
    law = "pd"
    kp = 178.8
    kd = 12.5

Run: ``python examples/pd_slew.py`` (writes pd_slew.png where you run it).
"""

from pathlib import Path

import numpy as np

import spinbeam


def main(out_dir: Path = Path("."), bandwidth: float = 20.0) -> dict[str, float]:
    base = {"preset": "paper-hL0.10", "model": {"drive": "torque", "variant": "paper"}}
    open_loop = spinbeam.run(base)
    mu = open_loop.matrices.rigid_inertia
    kp, kd = mu * bandwidth**2, 2 * 0.7 * mu * bandwidth
    closed = spinbeam.run(base | {"control": {"law": "pd", "kp": kp, "kd": kd}})
    out = {}
    for name, r in (("open_loop", open_loop), ("pd", closed)):
        s = r.summary()
        out[f"{name}_angle_error"] = float(abs(r.theta[-1] - np.pi / 2))
        out[f"{name}_residual"] = s["peak_tip_deflection_after"]
        out[f"{name}_peak_torque"] = float(np.abs(r.hub_torque).max())
        print(
            f"{name:>9}: final angle error {out[f'{name}_angle_error']:.3g} rad, residual "
            f"|w(L)| {1e3 * s['peak_tip_deflection_after']:.4f} mm, peak torque "
            f"{out[f'{name}_peak_torque']:.1f} N m"
        )
    print(
        f"PD gains: kp = {kp:.1f} N m/rad, kd = {kd:.2f} N m s/rad ({closed.stats['steps']} steps)"
    )

    from matplotlib.figure import Figure

    from spinbeam.outputs.plotting import save_figure

    fig = Figure(figsize=(6.4, 5.2), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    for label, r in (("open-loop torque (paper)", open_loop), ("PD with feed-forward", closed)):
        reference = r.case.maneuver.kinematics(r.t)[0]
        top.plot(r.t, 1e3 * (r.theta - reference), label=label)
        bottom.plot(r.t, 1e3 * r.tip_deflection, label=label)
    top.set_ylabel("θ − θ_ref (mrad)")
    bottom.set_ylabel("tip deflection (mm)")
    bottom.set_xlabel("t (s)")
    top.legend(fontsize="small")
    save_figure(fig, out_dir / "pd_slew.png")
    return out


if __name__ == "__main__":
    main()

"""An LQR design on the exported plant
===================================

An LQR slew controller designed on spinbeam's exported model with python-control.

1. Export the plant: the paper's beam on its hub, torque drive, linearised at rest
   (:func:`spinbeam.linearize`), and a design model truncated to two elastic modes.
2. Design an LQR on the design model (python-control's ``lqr``): it weighs the hub angle,
   the tip's deflection rate (to damp the vibration) and the torque.
3. Predict the closed-loop slew with python-control: the law tracks the paper's quintic,
   ``M = μ θ̈_ref + K (x_ref − x)`` with ``x_ref`` the rigid motion along the reference.
4. Check the prediction with spinbeam itself: the same law as a Python torque law
   (``Control(law=...)``) on the ``linear`` variant (equal to the prediction) and on the
   stiffened ``paper`` variant.

Run: ``python examples/lqr_design.py`` (needs python-control: ``pip install spinbeam[control]``).
"""

import dataclasses

import numpy as np

import spinbeam


def main(terms: int = 6) -> dict[str, float]:
    import control

    config = {
        "preset": "paper-hL0.10",
        "model": {"drive": "torque", "variant": "linear", "terms": terms},
    }
    case = spinbeam.load_config(config)
    plant = spinbeam.linearize(case, inputs=["hub_torque"])  # all modes
    design = spinbeam.linearize(case, inputs=["hub_torque"], modes=2)
    mu = float(plant.mass[0, 0])

    # 2. the LQR: angle, tip deflection (1 mm ~ 0.03 rad) and torque weights
    theta_row = design.C[design.output_names.index("theta")]
    tip_row = design.C[design.output_names.index("tip_deflection")]
    half = design.A.shape[0] // 2
    tip_rate_row = np.concatenate([np.zeros(half), tip_row[:half]])  # on the modal rates
    q = 1e2 * np.outer(theta_row, theta_row) + 1e1 * np.outer(tip_rate_row, tip_rate_row)
    gain, _, design_poles = control.lqr(design.A, design.B, q, np.array([[1e-2]]))

    # 3. the closed loop on the full plant, tracking the rigid reference motion
    k, kf = design.A.shape[0] // 2, plant.A.shape[0] // 2
    projection = np.zeros((2 * k, 2 * kf))  # design state = the kept modes of the plant's
    projection[:k, :k] = np.eye(k)
    projection[k:, kf : kf + k] = np.eye(k)
    feedback = gain @ projection
    rigid = np.column_stack([plant.state(theta=1.0), plant.state(theta_dot=1.0)])
    loop = control.ss(
        plant.A - plant.B @ feedback,
        np.column_stack([plant.B[:, 0], plant.B @ feedback @ rigid]),
        plant.C,
        0,
        outputs=list(plant.output_names),
    )
    reference = case.maneuver
    t = case.simulation.output_times()
    theta_ref, rate_ref, accel_ref = reference.kinematics(t)
    predicted = control.forced_response(
        loop, T=t, U=np.vstack([mu * accel_ref, theta_ref, rate_ref])
    )
    tip_predicted = predicted.outputs[plant.output_names.index("tip_deflection")]

    # 4. the same law in spinbeam (a Python torque law sees the named signals)
    def lqr_law(time, s):
        x = design.state(theta=s.theta, theta_dot=s.theta_dot, e=s.e, e_dot=s.e_dot)
        x_ref = design.state(theta=s.theta_ref, theta_dot=s.theta_dot_ref)
        return mu * s.theta_ddot_ref + float((gain @ (x_ref - x))[0])

    closed = dataclasses.replace(case, control=spinbeam.Control(law=lqr_law))
    linear = spinbeam.run(closed)
    stiffened = spinbeam.run(closed.with_model(variant="paper"))
    open_loop = spinbeam.run(case.with_model(variant="paper"))
    pd = spinbeam.run(  # the PD slew of examples/pd_slew.py, for comparison
        dataclasses.replace(
            case.with_model(variant="paper"),
            control=spinbeam.Control(kp=mu * 400.0, kd=2 * 0.7 * mu * 20.0),
        )
    )
    peak = np.abs(linear.tip_deflection).max()
    out = {
        "design_pole_max": float(np.abs(design_poles).max()),
        # the modes the design left out keep their (zero) damping: stable, not asymptotically
        "closed_loop_stable": float(np.all(loop.poles().real < 1e-9 * np.abs(loop.poles()).max())),
        "prediction_gap": float(np.abs(tip_predicted - linear.tip_deflection).max() / peak),
    }
    late = t > 0.4
    for name, r in (("open_loop", open_loop), ("pd", pd), ("lqr", stiffened)):
        s = r.summary()
        out[f"{name}_residual"] = s["peak_tip_deflection_after"]
        out[f"{name}_late_residual"] = float(np.abs(r.tip_deflection[late]).max())
        out[f"{name}_angle_error"] = float(abs(r.theta[-1] - np.pi / 2))
        after_mm = 1e3 * s["peak_tip_deflection_after"]
        late_mm = 1e3 * out[f"{name}_late_residual"]
        print(
            f"{name:>9} (paper variant): |w(L)| after t_c {after_mm:.4f} mm, after 0.4 s "
            f"{late_mm:.4f} mm, final angle error {out[f'{name}_angle_error']:.2e} rad, "
            f"peak torque {np.abs(r.hub_torque).max():.1f} N m"
        )
    print(
        "python-control's prediction against spinbeam (linear variant): "
        f"{out['prediction_gap']:.1e} of the peak tip deflection"
    )
    return out


if __name__ == "__main__":
    main()

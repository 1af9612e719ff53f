"""State-space export: eigenvalues, time response, frequency response, truncation, files.

The exported model is checked against the simulator (python-control's ``forced_response``
under the paper's torque equals ``spinbeam.run`` of the ``linear`` variant), against the
modal analysis (its poles are ±iω of the free-hub modes with the rigid mode's double zero),
and against an independent frequency-response solve ``(K − ω²M)⁻¹``.
"""

import numpy as np
import pytest
import scipy.io

import spinbeam
from spinbeam import ConfigError, linearize, load_config
from spinbeam.analyses.modal import natural_frequencies

control = pytest.importorskip("control")


def _plant(case):
    m = spinbeam.assemble(case.beam, case.hub, case.tip, case.model)
    n = m.size
    mass = np.zeros((n + 1, n + 1))
    mass[0, 0] = m.rigid_inertia
    mass[0, 1:] = mass[1:, 0] = m.coupling
    mass[1:, 1:] = m.mass
    stiffness = np.zeros((n + 1, n + 1))
    stiffness[1:, 1:] = m.stiffness
    return m, mass, stiffness


@pytest.mark.parametrize("spin_rate", [0.0, 60.0])
def test_poles_are_plus_minus_i_omega_of_the_free_hub_modes(spin_rate):
    config = {"preset": "paper-hL0.10", "model": {"variant": "paper", "terms": 8}}
    model = linearize(config, spin_rate, drive="torque")
    modes = natural_frequencies(config, spin_rate, free_hub=True)
    poles = model.poles()
    zero = np.abs(poles) < 1e-6
    assert np.count_nonzero(zero) == 2  # the rigid mode's double zero
    ours = np.sort(np.abs(poles[~zero].imag))
    expected = np.sort(np.repeat(modes.frequencies[1:], 2))
    assert np.allclose(ours, expected, rtol=1e-10)
    assert np.allclose(poles[~zero].real, 0.0, atol=1e-9 * expected.max())


def test_forced_response_under_the_paper_torque_equals_the_simulation():
    case = load_config(
        {
            "preset": "paper-hL0.10",
            "model": {"drive": "torque", "variant": "linear"},
            "simulation": {"t_end": 0.3, "dt": 2e-5},
        }
    )
    r = spinbeam.run(case)
    model = linearize(case, inputs=["hub_torque"])
    sys = model.to_control()
    assert list(sys.input_labels) == ["hub_torque"]
    assert list(sys.output_labels) == list(model.output_names)
    response = control.forced_response(sys, T=r.t, U=r.hub_torque)
    # python-control interpolates the sampled torque linearly; root shear, which carries
    # the most of the high modes, sees that interpolation at a few 1e-6
    for name, tol in (("theta", 1e-6), ("theta_dot", 1e-6), ("tip_deflection", 1e-6),
                      ("root_moment", 1e-6), ("root_shear", 3e-6)):  # fmt: skip
        y = response.outputs[model.output_names.index(name)]
        ref = r.signals[name]
        assert np.abs(y - ref).max() < tol * np.abs(ref).max(), name


def test_velocity_drive_hub_torque_output_equals_the_simulation():
    case = load_config(
        {
            "preset": "paper-hL0.10",
            "model": {"drive": "velocity", "variant": "linear"},
            "simulation": {"t_end": 0.3, "dt": 2e-5},
        }
    )
    r = spinbeam.run(case)
    model = linearize(case, inputs="hub_acceleration", outputs="theta,tip_deflection,hub_torque")
    response = control.forced_response(model.to_control(), T=r.t, U=r.theta_ddot)
    for k, name in enumerate(model.output_names):
        ref = r.signals[name]
        assert np.abs(response.outputs[k] - ref).max() < 1e-6 * np.abs(ref).max(), name


@pytest.mark.parametrize("frequency", [5.0, 300.0, 2500.0, 9000.0])
def test_frequency_response_equals_a_direct_solve(frequency):
    case = load_config(
        {"preset": "paper-hL0.10", "model": {"drive": "torque", "variant": "linear"}}
    )
    model = linearize(case)
    m, mass, stiffness = _plant(case)
    dynamic = stiffness - frequency**2 * mass
    length = case.beam.length + case.hub.radius
    forces = {
        "hub_torque": np.eye(m.size + 1)[0],
        "tip_force": np.concatenate([[length], m.rows["tip_deflection"]]),
        "tip_moment": np.concatenate([[1.0], m.rows["tip_slope"]]),
    }
    g = model.frequency_response([frequency])[:, :, 0]
    sys = model.to_control()
    mag = np.abs(sys(1j * frequency))
    for j, inp in enumerate(model.input_names):
        y = np.linalg.solve(dynamic, forces[inp])
        for i, out in enumerate(model.output_names):
            if out == "theta_dot":
                direct = 1j * frequency * y[0]
            elif out == "theta":
                direct = y[0]
            else:
                direct = np.concatenate([[0.0], m.rows[out]]) @ y
            assert abs(abs(g[i, j]) - abs(direct)) < 1e-9 * abs(direct), (inp, out)
            assert mag[i, j] == pytest.approx(abs(direct), rel=1e-9)


def test_truncation_keeps_the_static_gain_and_the_kept_poles():
    config = {"preset": "paper-hL0.10", "model": {"variant": "paper"}}
    full = linearize(config, 40.0, drive="velocity")
    small = linearize(config, 40.0, drive="velocity", modes=2)
    assert small.A.shape == (6, 6)
    assert small.state_names == (
        "theta",
        "mode1",
        "mode2",
        "theta_rate",
        "mode1_rate",
        "mode2_rate",
    )
    low = 1e-3
    g_full, g_small = full.frequency_response([low]), small.frequency_response([low])
    for name in ("tip_deflection", "root_moment", "root_shear", "tip_slope"):
        i = full.output_names.index(name)
        for j in range(len(full.input_names)):
            assert g_small[i, j, 0] == pytest.approx(g_full[i, j, 0], rel=1e-6), name
    kept = np.sort(np.abs(small.poles().imag))[2:]
    assert np.allclose(kept[::2], full.frequencies()[1:3], rtol=1e-12)


def test_damping_enters_the_exported_model():
    model = linearize({"preset": "paper-hL0.10", "damping": {"modal": 0.02}}, drive="velocity")
    poles = model.poles()
    elastic = poles[np.abs(poles) > 1e-6]
    zeta = -elastic.real / np.abs(elastic)
    assert np.allclose(zeta, 0.02, atol=1e-10)


def test_files_npz_and_mat(tmp_path, cli):
    for name in ("model.npz", "model.mat"):
        out = tmp_path / name
        r = cli("linearize", "--preset", "paper-hL0.10", "--drive", "torque", "--truncate", "3",
                "--spin-rate", "20", "--out", out)  # fmt: skip
        assert r.returncode == 0, r.stderr
        assert "8 states" in r.stdout
        data = np.load(out) if name.endswith(".npz") else scipy.io.loadmat(out)
        assert data["A"].shape == (8, 8)
        model = linearize("paper-hL0.10", 20.0, drive="torque", modes=3)
        assert np.allclose(data["A"], model.A) and np.allclose(data["D"], model.D)
        if name.endswith(".npz"):
            assert tuple(data["state_names"]) == model.state_names
            assert str(data["spinbeam_version"]) == spinbeam.__version__


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--outputs", "tip_deflectoin"), "did you mean 'tip_deflection'"),
        (("--drive", "torque", "--inputs", "hub_acceleration"), "inputs: expected names among"),
        (("--truncate", "0"), "--truncate"),
        (("--spin-rate", "nan"), "--spin-rate"),
        (("--variant", "exact", "--truncate", "3"), "no modal truncation for variant 'exact'"),
    ],
)
def test_bad_linearize_arguments(tmp_path, cli, args, message):
    out = tmp_path / "m.npz"
    r = cli("linearize", "--preset", "paper-hL0.10", *args, "--out", out)
    assert r.returncode == 2
    assert message in r.stderr and "Traceback" not in r.stderr
    assert not out.exists()


def test_wrong_output_suffix_and_unstable_spin_are_refused(tmp_path, cli):
    r = cli("linearize", "--preset", "paper-hL0.10", "--out", tmp_path / "m.txt")
    assert r.returncode == 2 and ".npz or .mat" in r.stderr
    with pytest.raises(ConfigError, match="critical rate"):
        linearize({"preset": "paper-hL0.10", "model": {"variant": "softening"}}, 1e4)


def test_to_control_without_python_control_is_a_clear_error(monkeypatch):
    import builtins

    real = builtins.__import__

    def blocked(name, *args, **kwargs):
        if name == "control":
            raise ImportError("no control")
        return real(name, *args, **kwargs)

    model = linearize("paper-hL0.10", modes=1)
    monkeypatch.setattr(builtins, "__import__", blocked)
    with pytest.raises(ConfigError, match="pip install"):
        model.to_control()


def test_a_pd_loop_closed_in_python_control_equals_spinbeams_pd_slew():
    # the exported plant with u = μθ̈_ref + kp (θ_ref − θ) + kd (θ̇_ref − θ̇), closed in
    # python-control, against spinbeam's own PD law (its gains sit in the linear part)
    config = {
        "preset": "paper-hL0.10",
        "model": {"drive": "torque", "variant": "linear"},
        "simulation": {"dt": 2e-5, "t_end": 0.3},
    }
    plant = linearize(config, inputs=["hub_torque"])
    mu = float(plant.mass[0, 0])
    kp, kd = 400.0 * mu, 28.0 * mu
    r = spinbeam.run(config | {"control": {"law": "pd", "kp": kp, "kd": kd}})
    feedback = (kp * plant.C[0] + kd * plant.C[1])[None, :]
    rigid = np.column_stack([plant.state(theta=1.0), plant.state(theta_dot=1.0)])
    loop = control.ss(
        plant.A - plant.B @ feedback,
        np.column_stack([plant.B[:, 0], plant.B @ feedback @ rigid]),
        plant.C,
        0,
    )
    theta, rate, accel = r.case.maneuver.kinematics(r.t)
    y = control.forced_response(loop, T=r.t, U=np.vstack([mu * accel, theta, rate])).outputs
    peak = np.abs(r.tip_deflection).max()
    assert np.abs(y[2] - r.tip_deflection).max() < 1e-6 * peak
    assert np.abs(y[0] - r.theta).max() < 1e-6 * np.abs(r.theta).max()


# ------------------------------------------------------------ the exact beam, deformed
SLENDER = {"preset": "paper-hL0.10", "beam": {"height": 0.00725},
           "model": {"variant": "exact", "terms": 8}}  # fmt: skip


@pytest.mark.parametrize("drive", ["torque", "velocity"])
def test_the_exact_beam_at_rest_linearises_to_the_straight_beams_model(drive):
    # unloaded and at rest the exact beam's equilibrium is the straight beam, whose linear
    # model is the small-deflection one (plus the axial modes, far above these); to the
    # rounding of the poles of A, whose stiff modes reach 1e5 rad/s
    exact = linearize(SLENDER, 0.0, drive=drive)
    paper = linearize({**SLENDER, "model": {"variant": "paper", "terms": 8}}, 0.0, drive=drive)
    assert exact.physical and not paper.physical
    np.testing.assert_allclose(exact.frequencies()[:4], paper.frequencies()[:4], rtol=1e-6,
                               atol=1e-6)  # fmt: skip
    assert exact.state_names[:2] == ("theta", "p1") and exact.state_units[:2] == ("rad", "m")


def test_about_a_large_static_load_the_exact_beam_rings_at_its_linear_frequency():
    # a tip force that holds the slender tip at 0.4 L: the linear model about that deformed
    # equilibrium against the free vibration of the exact beam released 1 % beyond it
    from spinbeam.core.spectral import dominant_frequency
    from spinbeam.simulation.simulate import equations_of

    length = 0.725
    _shape, force = equations_of(load_config(SLENDER)).static_tip_load(0.4 * length)
    loaded = {**SLENDER, "loads": {"tip_force": force}}
    model = linearize(loaded, 0.0, drive="velocity")
    first = float(model.frequencies()[1])
    unloaded = float(linearize(SLENDER, 0.0, drive="velocity").frequencies()[1])
    assert first > 1.1 * unloaded  # the deformed beam is another beam
    run = spinbeam.run({**loaded, "initial": {"tip_deflection": 0.404 * length},
                        "maneuver": {"profile": "constant", "rate": 0.0},
                        "simulation": {"t_end": 1.0, "dt": 1e-3, "rtol": 1e-8}})  # fmt: skip
    tip = run.tip_deflection
    assert abs(float(tip.mean()) / length - 0.4) < 0.01
    measured = dominant_frequency(run.t, tip - tip.mean())
    assert abs(measured / first - 1.0) < 1e-3


def test_the_exact_linearisation_refuses_what_it_cannot_do_in_one_line():
    with pytest.raises(ConfigError, match="spin_rate: expected 0 with gravity"):
        linearize({**SLENDER, "loads": {"gravity": 9.81}}, 10.0)
    with pytest.raises(ConfigError, match="outputs"):
        linearize(SLENDER, 0.0, outputs=["root_shear"])
    at_rest = linearize({**SLENDER, "loads": {"gravity": 9.81}}, 0.0, drive="velocity")
    assert at_rest.frequencies()[1] > 0.0


def test_spinbeam_linearize_takes_the_exact_variant(tmp_path, cli):
    out = tmp_path / "m.npz"
    r = cli("linearize", "--preset", "paper-hL0.10", "--variant", "exact", "--terms", "6",
            "--spin-rate", "50", "--out", out)  # fmt: skip
    assert r.returncode == 0, r.stderr
    with np.load(out) as data:
        assert str(data["variant"]) == "exact" and data["A"].shape == (38, 38)


def test_material_damping_linearises_about_the_deformed_state():
    # Kelvin–Voigt damping linearises to β K_m(e*), the material tangent at the operating
    # point: at rest and straight that is β K (Rayleigh), under a large tip load it is not
    from spinbeam.physics.reissner import internal_tangent_material
    from spinbeam.simulation.simulate import equations_of

    damped = {**SLENDER, "damping": {"material": 1e-4}}
    straight = linearize(damped, 0.0, drive="velocity")
    rayleigh = linearize({**SLENDER, "damping": {"rayleigh": {"stiffness": 1e-4}}}, 0.0,
                         drive="velocity")  # fmt: skip
    np.testing.assert_allclose(
        straight.A, rayleigh.A, rtol=1e-9, atol=1e-9 * np.abs(rayleigh.A).max()
    )
    eom = equations_of(load_config(damped))
    shape, force = eom.static_tip_load(0.3 * 0.725)
    _e, _mass, damping, _k = equations_of(
        load_config({**damped, "loads": {"tip_force": force}})
    ).operating_point(0.0, 0.0)
    expected = 1e-4 * internal_tangent_material(eom.exact, shape)
    np.testing.assert_allclose(
        damping[1:, 1:], expected, rtol=1e-6, atol=1e-9 * np.abs(expected).max()
    )
    straight_tangent = 1e-4 * internal_tangent_material(eom.exact, np.zeros_like(shape))
    assert not np.allclose(damping[1:, 1:], straight_tangent, rtol=1e-3)  # bent: another K_m

"""Maneuver profiles: the paper's numbers (its eq. 31) and internal consistency."""

import math

import numpy as np
import pytest
from scipy.integrate import trapezoid

from spinbeam import ConfigError, ConstantRate, FunctionManeuver, Quintic, SpinUp, Table


def test_quintic_reproduces_the_papers_rates():
    # the paper (eq. 31 read as in docs/interpretations.md): θ_f = π/2, t_c = 0.1 s gives
    # θ̇_max = 29.45 s⁻¹ and θ̇_avg = 15.71 s⁻¹
    # (the paper's numbers), peak acceleration ≈ 906.9 s⁻².
    q = Quintic(angle=math.pi / 2, duration=0.1)
    t = np.linspace(0.0, 0.1, 200001)
    _, rate, accel = q.kinematics(t)
    assert rate.max() == pytest.approx(29.45, abs=0.005)
    assert trapezoid(rate, t) / 0.1 == pytest.approx(15.71, abs=0.005)
    assert np.abs(accel).max() == pytest.approx(906.9, abs=0.05)
    assert q.kinematics(0.3)[0] == pytest.approx(math.pi / 2)
    assert q.kinematics(0.3)[1] == 0.0 and q.kinematics(0.3)[2] == 0.0


@pytest.mark.parametrize(
    "maneuver",
    [Quintic(angle=1.2, duration=0.2), SpinUp(rate=6.0, duration=15.0), ConstantRate(rate=3.0)],
    ids=lambda m: m.profile,
)
def test_derivatives_are_consistent_and_fast_path_agrees(maneuver):
    end = 2.0 * (maneuver.active_until or 1.0)
    t = np.linspace(0.0, end, 4001)
    theta, rate, accel = maneuver.kinematics(t)
    assert np.allclose(np.gradient(theta, t), rate, atol=1e-3 * max(1.0, np.abs(rate).max()))
    assert np.allclose(
        np.gradient(rate, t)[1:-1], accel[1:-1], atol=2e-2 * max(1.0, np.abs(accel).max())
    )
    for tk in t[::97]:
        assert maneuver.at(float(tk)) == pytest.approx(
            tuple(float(a) for a in maneuver.kinematics(tk)), rel=1e-12, abs=1e-12
        )
        assert maneuver.torque_at(float(tk), 2.0) == pytest.approx(
            float(maneuver.torque(tk, 2.0)), rel=1e-12, abs=1e-12
        )


def test_spin_up_matches_kane_profile():
    # Kane, Ryan & Banerjee (1987), J. Guid. Control Dyn. 10(2): Ω(t) = (Ω_s/T_s)[t − (T_s/2π)
    # sin(2πt/T_s)], Ω_s after T_s
    s = SpinUp(rate=6.0, duration=15.0)
    t = np.array([0.0, 5.0, 7.5, 15.0, 20.0])
    expected = 6.0 / 15.0 * (t - 15.0 / (2 * math.pi) * np.sin(2 * math.pi * t / 15.0))
    expected[t >= 15.0] = 6.0
    assert np.allclose(s.kinematics(t)[1], expected, rtol=1e-14, atol=1e-14)


def test_table_interpolates_and_holds_the_final_rate(tmp_path):
    q = Quintic()
    t = np.linspace(0.0, 0.1, 201)
    path = tmp_path / "theta.csv"
    theta = q.kinematics(t)[0]
    path.write_text(
        "t,theta\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, theta, strict=True))
    )
    table = Table.from_csv(path)
    tt = np.linspace(0.0, 0.1, 37)
    assert np.allclose(table.kinematics(tt)[1], q.kinematics(tt)[1], atol=2e-3)
    assert np.allclose(table.kinematics(tt)[2], q.kinematics(tt)[2], atol=1.0)
    assert table.kinematics(0.2)[1] == pytest.approx(table.kinematics(0.1)[1])
    assert table.supports("velocity") and not table.supports("torque")


@pytest.mark.parametrize(
    "text, message",
    [
        ("t,theta\n0,0\n0.1,1\n", "at least 4"),
        ("t,angle\n0,0\n", "'theta' or 'torque' column"),
        ("t,torque\n0,1\nx,2\n", "numbers in every row"),
        ("t,torque\n0.1,1\n0.2,2\n", "a first time of 0 s"),
        ("t,torque\n0,1\n0,2\n", "strictly increasing times"),
    ],
)
def test_bad_tables_are_reported(tmp_path, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ConfigError, match=r"maneuver.file") as info:
        Table.from_csv(path)
    assert message in str(info.value)


def test_function_maneuver_accepts_scalar_only_functions():
    def scalar_only(t):
        return 2.0 * math.sin(t)  # math.sin rejects arrays

    m = FunctionManeuver(scalar_only, quantity="torque")
    assert m.torque(np.array([0.0, 1.0]), 1.0) == pytest.approx([0.0, 2.0 * math.sin(1.0)])
    with pytest.raises(ConfigError, match=r"maneuver.function"):
        FunctionManeuver(lambda t: (t, t), quantity="theta")

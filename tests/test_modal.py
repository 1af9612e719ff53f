"""Modal analysis against spin rate: limits, identities, tracking, Southwell."""

import numpy as np
import pytest

import spinbeam
from spinbeam import ConfigError
from spinbeam.analyses.modal import campbell, natural_frequencies, southwell

UNIT = {
    "beam": {"length": 1.0, "youngs_modulus": 1.0, "density": 1.0, "area": 1.0, "area_moment": 1.0}
}
EB = {"shear": False, "rotary_inertia": False, "terms": 16}


def test_frequencies_at_rest_are_the_exact_ones_in_both_planes():
    case = spinbeam.preset("paper-hL0.10")
    exact = spinbeam.clamped_frequencies(case.beam, case.tip, 3)
    for bending in ("in-plane", "out-of-plane"):
        m = natural_frequencies(case, spin_rate=0.0, count=3, bending=bending)
        assert m.frequencies == pytest.approx(exact, rel=1e-9)
        assert m.frequencies_hz == pytest.approx(exact / (2 * np.pi), rel=1e-9)


def test_linear_variant_does_not_depend_on_spin():
    case = spinbeam.preset("paper-hL0.05")
    a = natural_frequencies(case, 0.0, count=3, variant="linear").frequencies
    b = natural_frequencies(case, 500.0, count=3, variant="linear").frequencies
    assert np.array_equal(a, b)


def test_stiffening_raises_and_softening_lowers_the_frequencies():
    case = spinbeam.preset("paper-hL0.05")
    rest = natural_frequencies(case, 0.0, count=3).frequencies
    paper = natural_frequencies(case, 100.0, count=3).frequencies
    soft = natural_frequencies(case, 100.0, count=3, variant="softening").frequencies
    assert np.all(paper > rest) and np.all(soft < rest)
    # in-plane softening alone: ω² = ω₀² − Ω² exactly (K_c = −M)
    assert soft**2 == pytest.approx(rest**2 - 100.0**2, rel=1e-9)


def test_softening_goes_unstable_exactly_at_the_first_frequency():
    case = spinbeam.preset("spin-up")
    first = natural_frequencies(case, 0.0, count=1).frequencies[0]
    below = natural_frequencies(case, 0.999 * first, count=1, variant="softening")
    above = natural_frequencies(case, 1.001 * first, count=1, variant="softening")
    assert below.stable[0] and not above.stable[0] and np.isnan(above.frequencies[0])
    m = spinbeam.assemble(case.beam, case.hub, case.tip, case.model)
    assert m.critical_rate("softening") == pytest.approx(first, rel=1e-9)
    assert m.critical_rate("linear") == np.inf


def test_free_hub_has_an_exact_rigid_mode_and_tends_to_clamped_for_a_heavy_hub():
    case = spinbeam.preset("paper-hL0.05")
    free = natural_frequencies(case, 50.0, free_hub=True, count=3)
    assert free.kinds == ("rigid", "elastic", "elastic", "elastic")
    assert free.frequencies[0] == 0.0 and free.eigenvalues[0] == 0.0
    heavy = spinbeam.load_config({"preset": "paper-hL0.05", "hub": {"inertia": 1e9}})
    a = natural_frequencies(heavy, 50.0, free_hub=True, count=3).frequencies[1:]
    b = natural_frequencies(heavy, 50.0, free_hub=False, count=3).frequencies
    assert a == pytest.approx(b, rel=1e-7)
    # a light hub stiffens the first mode (the beam behaves nearly as pinned with a tip body)
    assert free.frequencies[1] > 5 * natural_frequencies(case, 50.0, count=1).frequencies[0]


def test_mode_shapes_are_normalised_and_satisfy_the_root_conditions():
    m = natural_frequencies({"preset": "paper-hL0.10"}, 0.0, count=3)
    w, psi = m.shapes(np.linspace(0.0, 0.725, 201))
    assert np.allclose(np.max(np.abs(w), axis=1), 1.0)
    assert np.allclose(np.max(w, axis=1), 1.0)  # the largest deflection is positive
    assert np.allclose(w[:, 0], 0.0, atol=1e-12) and np.allclose(psi[:, 0], 0.0, atol=1e-12)
    # mode k has k−1 interior nodes
    signs = np.sign(w[:, 5:])
    changes = np.sum(signs[:, 1:] != signs[:, :-1], axis=1)
    assert changes.tolist() == [0, 1, 2]


def test_campbell_tracks_branches_by_shape_not_by_order():
    # out-of-plane with a huge hub radius: modes veer closely; sorting would swap labels,
    # MAC tracking must keep every step's match near 1
    fan = campbell(UNIT, np.linspace(0.0, 12.0, 49), count=3, bending="out-of-plane", **EB)
    assert fan.frequencies.shape == (49, 3)
    assert fan.mac.min() > 0.9
    assert np.all(np.diff(fan.frequencies, axis=0) > 0)  # flapwise stiffening: monotone
    rows = fan.rows()
    assert rows[0] == {
        "spin_rate": 0.0,
        "mode": 1,
        "frequency_rad_s": pytest.approx(3.51601527),
        "frequency_hz": pytest.approx(3.51601527 / (2 * np.pi)),
        "kind": "elastic",
        "stable": True,
        "omega": 0.0,
    }


def test_tracking_follows_a_crossing():
    # in-plane softening of a spun-up beam: the first branch falls through zero while others
    # rise; tracked branches keep their shape
    fan = campbell({"preset": "spin-up"}, np.linspace(0.0, 8.0, 81), count=2, variant="softening")
    assert np.all(np.isnan(fan.frequencies[fan.spin_rates > 3.81, 0]))
    assert np.all(np.isfinite(fan.frequencies[:, 1]))
    assert fan.mac.min() > 0.9


def test_southwell_exact_and_fitted_agree():
    # exact perturbation values φ = 1.1933, 6.4782, 17.8595 (δ = 0)
    fan = campbell(UNIT, np.linspace(0.0, 0.5, 11), count=3, bending="out-of-plane", **EB)
    s = fan.southwell()
    assert s["exact"] == pytest.approx([1.1933, 6.4782, 17.8595], abs=5e-5)
    assert s["fit"] == pytest.approx(s["exact"], rel=1e-3)
    assert southwell(UNIT, bending="out-of-plane", **EB) == pytest.approx(s["exact"])


def test_bad_modal_arguments():
    with pytest.raises(ConfigError, match=r"^free_hub: expected true or false"):
        natural_frequencies({"preset": "paper-hL0.10"}, free_hub="yes")
    with pytest.raises(ConfigError, match=r"^spin_rates: expected strictly increasing"):
        campbell({"preset": "paper-hL0.10"}, [10.0, 5.0])
    with pytest.raises(ConfigError, match=r"^model.bending: "):
        natural_frequencies({"preset": "paper-hL0.10"}, bending="sideways")
    for count in (0, -2, 1.5):
        with pytest.raises(ConfigError, match=r"^count: expected a whole number"):
            campbell({"preset": "paper-hL0.10"}, [0.0], count=count)
    with pytest.raises(ConfigError, match=r"^spin_rate: expected a finite spin rate"):
        natural_frequencies({"preset": "paper-hL0.10"}, spin_rate=float("nan"))


def test_the_old_keywords_still_work_with_a_deprecation_warning():
    with pytest.warns(DeprecationWarning, match="free_hub"):
        old = natural_frequencies({"preset": "paper-hL0.10"}, hub="free", count=2)
    with pytest.warns(DeprecationWarning, match="spin_rate"):
        spun = natural_frequencies({"preset": "paper-hL0.10"}, omega=100.0, count=2)
    new = natural_frequencies({"preset": "paper-hL0.10"}, free_hub=True, count=2)
    assert np.array_equal(old.frequencies, new.frequencies) and spun.spin_rate == 100.0
    with pytest.raises(ConfigError, match=r"^hub: expected 'clamped' or 'free'"):
        with pytest.warns(DeprecationWarning):
            natural_frequencies({"preset": "paper-hL0.10"}, hub="pinned")


def test_tidy_csv_and_dataframe(tmp_path):
    fan = campbell({"preset": "paper-hL0.10"}, [0.0, 100.0, 200.0], free_hub=True, count=2)
    path = fan.to_csv(tmp_path / "modes.csv")
    lines = path.read_text().splitlines()
    assert lines[0] == "spin_rate,mode,frequency_rad_s,frequency_hz,kind,stable,omega"
    assert len(lines) == 1 + 3 * 3 and lines[1] == "0.0,0,0.0,0.0,rigid,True,0.0"
    frame = fan.to_dataframe()
    assert set(frame["mode"]) == {0, 1, 2}


# --------------------------------------------- the exact beam about its stretched state
def test_the_exact_beam_at_rest_has_the_straight_beams_bending_modes_and_its_axial_ones():
    paper = natural_frequencies("paper-hL0.10", 0.0, count=3)
    exact = natural_frequencies("paper-hL0.10", 0.0, variant="exact")
    bending = [k for k, kind in enumerate(exact.kinds) if kind == "elastic"][:3]
    np.testing.assert_allclose(exact.frequencies[bending], paper.frequencies, rtol=1e-9)
    assert "axial" in exact.kinds  # the exact beam's third field
    w, _psi = exact.shapes()
    assert np.allclose(np.abs(w[bending]).max(axis=1), 1.0)


@pytest.mark.parametrize("free_hub", [False, True])
def test_exact_modes_at_spin_are_its_linearisation_about_the_stretched_equilibrium(free_hub):
    # the same linear model as `linearize` (Coriolis coupling of the axial and bending
    # motion included), which no small-deflection variant has: the first clamped mode sits
    # 0.2 % below paper's at 200 rad/s (the free hub's 0.07 % above)
    config = {"preset": "paper-hL0.10", "model": {"variant": "exact"}}
    drive = "torque" if free_hub else "velocity"
    model = spinbeam.linearize(config, spin_rate=200.0, drive=drive)
    poles = np.linalg.eigvals(model.A)
    expected = np.sort(np.abs(poles[poles.imag > 1e-6]))[:4]
    exact = natural_frequencies(config, 200.0, free_hub=free_hub)
    elastic = exact.frequencies[np.array(exact.kinds) != "rigid"][:4]
    np.testing.assert_allclose(elastic, expected, rtol=1e-9)
    paper = natural_frequencies("paper-hL0.10", 200.0, count=1, free_hub=free_hub)
    change = elastic[0] / paper.frequencies[-1] - 1.0
    assert change == pytest.approx(7e-4 if free_hub else -2.0e-3, abs=2e-4)


def test_a_steadily_spinning_exact_beam_rings_at_its_modal_frequency_not_papers():
    from spinbeam.core.spectral import dominant_frequency

    spin = {"preset": "paper-hL0.10", "model": {"variant": "exact", "terms": 8}}
    run = spinbeam.run(
        {
            **spin,
            "model": {"variant": "exact", "terms": 8, "drive": "velocity"},
            "maneuver": {"profile": "constant", "rate": 200.0},
            "initial": {"modal_amplitudes": [0.002]},
            "simulation": {"t_end": 0.2, "dt": 2e-5},
        }
    )
    ringing = dominant_frequency(run.t, run.tip_deflection)
    exact = float(natural_frequencies(spin, 200.0, count=1).frequencies[0])
    paper = float(natural_frequencies(spin, 200.0, count=1, variant="paper").frequencies[0])
    # measured: 310.206 rad/s rung, 310.228 exact's first mode, 310.838 paper's
    assert abs(ringing - exact) < 0.1 * abs(paper - exact)


def test_an_exact_campbell_diagram_tracks_its_branches_below_papers():
    rates = np.linspace(0.0, 300.0, 7)
    paper = campbell("paper-hL0.10", rates, count=2)
    exact = campbell("paper-hL0.10", rates, count=2, variant="exact")
    assert exact.mac.min() > 0.99
    assert np.all(exact.frequencies[1:, 0] < paper.frequencies[1:, 0])
    np.testing.assert_allclose(exact.frequencies[0], paper.frequencies[0], rtol=1e-9)
    # the Southwell coefficient dω²/dΩ² of the first branch: the difference quotient at
    # the first rate against the frequencies at 30 rad/s
    at = natural_frequencies("paper-hL0.10", 30.0, count=1, variant="exact").eigenvalues[0]
    slope = (at - exact.eigenvalues[0, 0]) / 30.0**2
    assert exact.derivatives[0] == pytest.approx(slope, rel=2e-3)
    assert exact.derivatives[0] < 0.97 * paper.derivatives[0]


def test_exact_modes_about_a_large_static_load_are_linearizes_and_gravity_needs_rest():
    # a tip force holding the slender arm at 0.4 L: the modes about that equilibrium (its
    # released run rings at the first, tests/test_linearize.py), not the straight beam's
    from spinbeam.simulation.simulate import equations_of

    slender = {"preset": "paper-hL0.10", "beam": {"height": 0.00725},
               "model": {"variant": "exact", "terms": 8}}  # fmt: skip
    _shape, force = equations_of(spinbeam.load_config(slender)).static_tip_load(0.4 * 0.725)
    loaded = {**slender, "loads": {"tip_force": force}}
    modes = natural_frequencies(loaded, 0.0, count=2)
    model = spinbeam.linearize(loaded, 0.0, drive="velocity")
    np.testing.assert_allclose(modes.frequencies, model.frequencies()[1:3], rtol=1e-7)
    assert modes.frequencies[0] > 1.1 * natural_frequencies(slender, 0.0, count=1).frequencies[0]
    heavy = {**slender, "loads": {"gravity": 9.81}}
    with pytest.raises(ConfigError, match=r"^spin_rate: expected 0 with gravity"):
        natural_frequencies(heavy, 10.0)


def test_spinbeam_modes_of_the_exact_variant_from_the_command_line(cli, tmp_path):
    import csv

    out = tmp_path / "modes.csv"
    r = cli("modes", "--preset", "paper-hL0.10", "--variant", "exact", "--spin-rate", "200",
            "--out", out)  # fmt: skip
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(out.open()))
    expected = natural_frequencies("paper-hL0.10", 200.0, variant="exact")
    assert [row["kind"] for row in rows] == list(expected.kinds[: len(rows)])
    first = float(rows[0]["frequency_rad_s"])
    assert first == pytest.approx(float(expected.frequencies[0]), rel=1e-12)
    assert "axial" in {row["kind"] for row in rows}
    assert "310.228" in r.stdout  # the exact beam's first mode at 200 rad/s, not paper's


def test_a_spin_the_exact_beam_cannot_hold_is_one_line_for_modes_and_linearize():
    # 10^6 rad/s: Newton finds no stretched equilibrium (the operating point says so once,
    # for both analyses)
    config = {"preset": "paper-hL0.10", "model": {"variant": "exact"}}
    expected = r"^spin_rate: expected a steady spin the beam can hold, got '1000000.0 \(no"
    with pytest.raises(ConfigError, match=expected):
        natural_frequencies(config, 1e6, count=1)
    with pytest.raises(ConfigError, match=expected):
        spinbeam.linearize(config, spin_rate=1e6)


@pytest.mark.parametrize("free_hub", [False, True])
def test_damped_exact_modes_at_rest_are_papers(free_hub):
    # [damping] on the exact beam's modes: at rest its linearisation is the straight beam's,
    # so frequencies and damping ratios are paper's (the rigid mode's ratio 0, as there)
    damped = {"preset": "paper-hL0.10", "damping": {"modal": 0.02}}
    paper = natural_frequencies(damped, 0.0, count=2, free_hub=free_hub)
    exact = natural_frequencies({**damped, "model": {"variant": "exact"}}, 0.0, count=2,
                                free_hub=free_hub)  # fmt: skip
    np.testing.assert_allclose(exact.frequencies, paper.frequencies, rtol=1e-9)
    np.testing.assert_allclose(exact.damping_ratios, paper.damping_ratios, rtol=1e-7, atol=1e-12)
    assert not np.signbit(exact.damping_ratios).any()

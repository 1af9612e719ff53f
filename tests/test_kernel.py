"""The compiled fast path computes what the NumPy reference computes: the same steps, the
same numbers to rounding, the same statuses; numba is a core dependency, and its first
compilation is announced in one line."""

from __future__ import annotations

import itertools
import math
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest

import spinbeam
from spinbeam.solvers import kernel

pytestmark = pytest.mark.skipif(not kernel.available(), reason="SPINBEAM_COMPILED=0")


def test_numba_is_a_core_dependency():
    import tomllib

    from conftest import ROOT

    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert any(d.startswith("numba>=") for d in project["dependencies"])


def test_the_first_compilation_is_announced_once_and_a_cached_one_not(tmp_path):
    # a cached numba function in a module of its own, with an empty numba cache: the first
    # process compiles it (one line on stderr), the second loads it from the cache (silent)
    (tmp_path / "tiny.py").write_text(
        textwrap.dedent(
            """
            import numba

            @numba.njit(cache=True)
            def twice(x):
                return 2.0 * x
            """
        )
    )
    script = textwrap.dedent(
        """
        import tiny
        from spinbeam.solvers import kernel
        for _ in range(2):
            kernel.announce_compilation((tiny.twice,), "the tiny kernel", 1.0)
        print(kernel.cold((tiny.twice,)), tiny.twice(1.5))
        print(kernel.cold((tiny.twice,)))
        """
    )
    env = {"PYTHONPATH": str(tmp_path), "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "PATH": ""}
    runs = [
        subprocess.run(
            [sys.executable, "-c", script], capture_output=True, text=True, env=env, check=True
        )
        for _ in range(2)
    ]
    first, second = runs
    assert first.stderr.count("spinbeam: compiling the tiny kernel, once, about 1 s") == 1
    assert first.stdout.split() == ["True", "3.0", "False"]
    assert second.stderr == "" and second.stdout.split() == ["False", "3.0", "False"]


def test_a_cache_of_the_same_source_with_another_closure_constant_counts_as_cold(tmp_path):
    # the kernel's entry point is a closure over the rules' digest: after an edit of the
    # rules, numba's index still holds the old digest's entry, which is not this function's
    (tmp_path / "keyed.py").write_text(
        textwrap.dedent(
            """
            import os
            import numba

            def _keyed(key):
                @numba.njit(cache=True)
                def scaled(x):
                    return key * x
                return scaled

            scaled = _keyed(float(os.environ["KEY"]))
            """
        )
    )
    script = "import keyed\nfrom spinbeam.solvers import kernel\n"
    script += "print(kernel.cold((keyed.scaled,)), keyed.scaled(1.5))"
    env = {"PYTHONPATH": str(tmp_path), "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "PATH": ""}

    def run(key):
        process = subprocess.run(
            [sys.executable, "-c", script],
            capture_output=True,
            text=True,
            env={**env, "KEY": key},
            check=True,
        )
        return process.stdout.split()

    assert run("2") == ["True", "3.0"]  # nothing cached
    assert run("2") == ["False", "3.0"]  # cached with this key
    assert run("3") == ["True", "4.5"]  # cached with another key only


def _both(monkeypatch, config):
    monkeypatch.setenv("SPINBEAM_COMPILED", "0")
    reference = spinbeam.run(config)
    monkeypatch.setenv("SPINBEAM_COMPILED", "1")
    compiled = spinbeam.run(config)
    return reference, compiled


def _integrated_both(monkeypatch, case):
    """``[(equations, trajectory)]`` of ``case`` integrated on the reference path, then on
    the compiled one (the integrator's own output, before the signals)."""
    from spinbeam.simulation.simulate import equations_of, integrate_case

    runs = []
    for flag in ("0", "1"):
        monkeypatch.setenv("SPINBEAM_COMPILED", flag)
        eom = equations_of(case)
        runs.append((eom, integrate_case(case, eom)))
    return runs


@pytest.mark.parametrize("variant", ["linear", "softening", "paper", "full"])
@pytest.mark.parametrize("drive", ["torque", "velocity"])
def test_compiled_and_reference_paths_agree(monkeypatch, variant, drive):
    config = {
        "preset": "paper-hL0.05",
        "model": {"drive": drive, "variant": variant, "terms": 6},
        "simulation": {"t_end": 0.2, "dt": 2e-4},
    }
    reference, compiled = _both(monkeypatch, config)
    assert reference.stats["method"] == "etd"
    assert compiled.stats["method"] == "etd (compiled)"
    assert compiled.stats["steps"] == reference.stats["steps"]
    assert compiled.stats["rejected"] == reference.stats["rejected"]
    for name in ("tip_deflection", "theta_dot", "root_moment", "hub_torque"):
        a, b = getattr(reference, name), getattr(compiled, name)
        assert np.abs(a - b).max() <= 1e-9 * np.abs(a).max(), name


@pytest.mark.parametrize("drive", ["torque", "velocity"])
def test_compiled_dense_output_agrees_where_high_modes_decay_within_a_step(monkeypatch, drive):
    # stiffness-proportional damping leaves the highest modes barely underdamped: their
    # e^{sλ} decays by more than e^30 over a step, which the dense output computes afresh
    # instead of carrying it across the step (and a coarse output grid of uneven spacing
    # relative to the steps)
    config = {
        "preset": "paper-hL0.05",
        "model": {"drive": drive, "variant": "paper", "terms": 6},
        "damping": {"rayleigh": {"mass": 0.0, "stiffness": 4.0e-6}},
        "simulation": {"t_end": 0.2, "dt": 3e-4},
    }
    reference, compiled = _both(monkeypatch, config)
    assert compiled.stats["method"] == "etd (compiled)"
    for name in ("tip_deflection", "theta_dot", "root_moment", "energy"):
        a, b = getattr(reference, name), getattr(compiled, name)
        assert np.abs(a - b).max() <= 1e-9 * np.abs(a).max(), name


@pytest.mark.parametrize("drive", ["torque", "velocity"])
def test_a_full_step_record_grows_and_the_run_goes_on_unchanged(monkeypatch, drive):
    # with room for 8 steps the record fills many times (the paper cases take 180 to 2700
    # steps); each time it grows and the kernel goes on from the step that did not fit
    # (it does not start over), so the run is the one with ample room, bit for bit
    from spinbeam.solvers import _compiled

    config = {"preset": "paper-hL0.10", "model": {"drive": drive}}
    ample = spinbeam.run(config)
    calls = []  # (steps recorded when the call starts, steps recorded when it returns)
    advance = _compiled.advance

    def counted(*args):
        start = int(args[-2][4])
        out = advance(*args)
        calls.append((start, int(out[1])))
        return out

    monkeypatch.setattr(kernel, "RECORD_ROWS", 8)
    monkeypatch.setattr(_compiled, "advance", counted)
    small = spinbeam.run(config)
    assert len(calls) >= 4  # it did fill up
    assert calls[0][0] == 0
    assert all(later[0] == earlier[1] for earlier, later in itertools.pairwise(calls))
    assert small.stats["steps"] == ample.stats["steps"]
    assert small.stats["rejected"] == ample.stats["rejected"]
    for name in ("tip_deflection", "theta_dot", "hub_torque", "energy"):
        assert np.array_equal(getattr(small, name), getattr(ample, name)), name


def test_compiled_path_reports_divergence_like_the_reference(monkeypatch):
    config = {"preset": "spin-up", "model": {"variant": "softening"}}
    with pytest.warns(spinbeam.SimulationWarning):
        reference, compiled = _both(monkeypatch, config)
    assert reference.status == compiled.status == "diverged"
    assert compiled.t[-1] == reference.t[-1] and compiled.message == reference.message


def test_both_paths_hand_the_diagnosis_the_state_where_a_run_stopped(monkeypatch):
    # a softening torque slew guarded past 4 × its critical rate between two outputs: both
    # paths stop at the same step and hand on that step's state (not the last output's), from
    # which the divergence is explained (the CI's oldest libraries once stopped a run between
    # outputs where the last output did not show why)
    from spinbeam.inputs.config import load_config
    from spinbeam.simulation.simulate import equations_of, integrate_case

    case = load_config(
        {"preset": "paper-hL0.05", "model": {"variant": "softening", "drive": "torque"},
         "maneuver": {"duration": 0.02}}
    )  # fmt: skip
    stops = []
    for _eom, out in _integrated_both(monkeypatch, case):
        assert out.status == "diverged" and out.y_stop is not None
        assert out.t_stop > out.t[-1]  # it stopped between outputs
        assert out.y_stop[0] > out.y[0, -1] > 0.0  # the hub angle went on past the output
        stops.append(out.y_stop)
    assert np.allclose(stops[1], stops[0], rtol=1e-9, atol=0.0)
    # a run that did not diverge carries no stop state
    calm = load_config("paper-hL0.05")
    assert integrate_case(calm, equations_of(calm)).y_stop is None


def test_the_full_hub_inertias_collapse_stops_the_run_at_its_floor_on_both_paths(monkeypatch):
    # the paper's beam under a 0.02 s torque slew on `full`: the deformation-dependent
    # inertia cancels the hub's at 1.35 ms. The run stops once the effective inertia is below
    # HUB_INERTIA_FLOOR of its undeformed value (a few hundred steps), where it went on for
    # 522 000 steps until the state became non-finite; the same on both paths
    from spinbeam.inputs.config import load_config
    from spinbeam.physics.equations import HUB_INERTIA_FLOOR

    case = load_config(
        {"preset": "paper-hL0.10", "model": {"variant": "full", "drive": "torque"},
         "maneuver": {"duration": 0.02}}
    )  # fmt: skip
    runs = []
    for eom, out in _integrated_both(monkeypatch, case):
        assert out.status == "diverged" and out.stats["steps"] < 2000
        margin = eom.diagnose(out.y_stop[:, None])["hub_inertia_margin"]
        # the last accepted state is just above the floor (its next step's stages below)
        assert HUB_INERTIA_FLOOR <= margin < 10 * HUB_INERTIA_FLOOR
        runs.append(out)
    assert runs[0].t_stop == pytest.approx(runs[1].t_stop, rel=1e-6)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", spinbeam.SpinbeamWarning)
        result = spinbeam.run(case)
    assert result.status == "diverged"
    assert "the hub's effective inertia fell to 0.001 of its undeformed value" in result.message
    # the output stops at the last grid row the run reached
    assert result.t[-1] <= runs[1].t_stop < result.t[-1] + (result.t[1] - result.t[0])
    assert 0.00134 < runs[1].t_stop <= 0.00136


def test_problems_the_kernel_cannot_take_fall_back_to_the_reference(monkeypatch):
    # Rayleigh damping overdamps the stiffest modes: the reference path integrates them
    monkeypatch.setenv("SPINBEAM_COMPILED", "1")
    result = spinbeam.run(
        {"preset": "paper-hL0.05", "damping": {"rayleigh": {"mass": 0.1, "stiffness": 1e-5}},
         "simulation": {"t_end": 0.05}}
    )  # fmt: skip
    assert result.stats["method"] == "etd"


def _law(t, s):
    return 180 * (s.theta_ref - s.theta) + 12.5 * (s.theta_dot_ref - s.theta_dot)


@pytest.mark.parametrize(
    "config",
    [
        # a spin-up's θ̈ is not a polynomial: sampled inside the steps
        {"preset": "spin-up", "simulation": {"t_end": 0.05}},
        # a callable feedback law: in the remainder, in Python
        {
            "preset": "paper-hL0.10",
            "model": {"drive": "torque"},
            "simulation": {"t_end": 2e-4},
            "control": {"law": _law},
        },
    ],
    ids=["sampled-forcing", "callable-law"],
)
def test_a_remainder_in_python_is_called_back_from_the_kernel(monkeypatch, config):
    """What has no compiled form (a callable law, forcing sampled inside the steps) is
    called back from the compiled kernel in Python: the same steps and states as the
    reference path."""
    from spinbeam.inputs.config import load_config

    law = config.pop("control", None)
    case = load_config(config)
    if law is not None:
        import dataclasses

        case = dataclasses.replace(case, control=spinbeam.Control(**law))
    (_e0, reference), (_e1, compiled) = _integrated_both(monkeypatch, case)
    assert compiled.stats["method"] == "etd (compiled)" and reference.stats["method"] == "etd"
    assert compiled.stats["steps"] == reference.stats["steps"]
    scale = np.max(np.abs(reference.y))
    np.testing.assert_allclose(compiled.y, reference.y, rtol=0.0, atol=1e-10 * scale)


def test_an_error_in_a_python_remainder_reaches_the_caller():
    # an exception cannot cross the compiled call back: it is kept and raised after the run
    import dataclasses

    case = spinbeam.load_config({"preset": "paper-hL0.10", "model": {"drive": "torque"}})
    law = spinbeam.Control(law=lambda t, s: math.nan if t > 0.01 else 0.0)
    with pytest.raises(spinbeam.ConfigError, match=r"control\.law.*finite torques"):
        spinbeam.run(dataclasses.replace(case, control=law))


def test_a_change_of_the_rules_recompiles_the_kernel_instead_of_loading_a_stale_one():
    """numba's cache checks only the file of the function it caches; the rules, compiled
    into the kernel, live in another. The cached entry point therefore carries the rules'
    digest as a closure constant (part of numba's cache key), and what calls a rule is not
    cached on its own (its cached copy would keep the old rules)."""
    import hashlib

    from spinbeam.solvers import _compiled, rules

    digest = hashlib.sha256(Path(rules.__file__).read_bytes()).hexdigest()
    cells = [c.cell_contents for c in _compiled.advance.py_func.__closure__ or ()]
    assert digest in cells
    for uncached in (_compiled._advance, _compiled._combine):
        assert type(uncached._cache).__name__ == "NullCache", uncached


def test_the_step_size_rules_are_written_once():
    """The kernel's step-size rules are :mod:`spinbeam.solvers.rules`' own functions
    compiled (the same code), and give the reference's values (to rounding: compiled and
    interpreted calls of the math library may differ in the last bit on some builds)."""
    from spinbeam.solvers import _compiled, rules

    rng = np.random.default_rng(3)
    for name, compiled in _compiled._RULES.items():
        assert compiled.py_func.__code__ is getattr(rules, name).__code__
    for _ in range(200):
        h, size = 10.0 ** rng.uniform(-6, -1, 2)
        ratio = float(10.0 ** rng.uniform(-4, 3)) if rng.random() > 0.1 else 0.0
        norms = [float(v) for v in 10.0 ** rng.uniform(-5, 1, 6)]
        accept, landing = bool(rng.random() > 0.3), bool(rng.random() > 0.5)
        cases = [
            ("on_ladder", (h,)),
            ("error_ratio", (*norms, 1e-6, 0.1)),
            ("step_factor", (ratio,)),
            ("next_step", (h, size, rules.step_factor(ratio), accept, landing)),
            ("relaxed_cap", (h, 0.5, 0.1, 1e-6, 0.1, *norms[:4], norms[4] * 1e-6, 0.0)),
        ]
        for name, args in cases:
            expected = getattr(rules, name)(*args)
            assert _compiled._RULES[name](*args) == pytest.approx(expected, rel=1e-14), name
    # the reference's array form walks the cases
    got = rules.per_case(rules.next_step, np.array([1e-3, 1e-3]), 1e-3, 2.0, np.array([1, 0]), 0)
    assert got[0] == rules.on_ladder(2e-3) and got[1] == rules.on_ladder(0.9e-3)

"""Validation gallery: spinbeam against published and exact results (``docs/validation.md``).

    python docs/validation.py            # writes docs/validation.md and docs/validation/*.png
    python docs/validation.py --out DIR  # elsewhere

Every case is a function that returns :class:`Comparison` rows: the reference value and its
source, spinbeam's value, the error and the tolerance the source supports. The tests
(``tests/test_validation.py``) call the same functions and require every row within its
tolerance, so the gallery cannot drift from what is tested. The reference values and their
citations live in :mod:`spinbeam.core.references`. Where a source states no tolerance, the one
used is half a unit in the last digit printed.
"""

from __future__ import annotations

import argparse
import math
import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from spinbeam.analyses.modal import campbell, natural_frequencies, southwell
from spinbeam.core.references import (
    EB_EXACT,
    FLAPWISE_EXACT,
    FLAPWISE_PUBLISHED,
    HINDAWI_TIP_MASS,
    IN_PLANE_LAMBDA12,
    PAPER_BEAMS,
    SOURCES,
    SOUTHWELL,
    THOMSON,
    TIMOSHENKO_S10,
)
from spinbeam.discretisation.closed_form import clamped_frequencies
from spinbeam.discretisation.collocation import rotating_frequencies
from spinbeam.inputs.case import Beam, Case, Hub, ModelOptions, Tip
from spinbeam.inputs.config import load_config
from spinbeam.inputs.presets import paper_beam, preset
from spinbeam.outputs.io import write_text
from spinbeam.outputs.plotting import figure, save_figure
from spinbeam.simulation.simulate import equations_of, simulate

WRIGHT = SOURCES["wright1982"].short()
HAMZA = SOURCES["hamza2004"].short()
KANE = SOURCES["kane1987"].short()

__all__ = ["CASES", "Comparison", "Section", "build_gallery", "main"]


@dataclass(frozen=True)
class Comparison:
    """One reference value against spinbeam's."""

    label: str
    reference: float
    ours: float
    tolerance: float  # absolute
    source: str
    #: the relative rounding error of ``ours`` where it limits the digits (the Ritz
    #: eigenproblem of a slender Timoshenko beam); 0: printed to 9 digits
    rounding: float = 0.0

    @property
    def error(self) -> float:
        return self.ours - self.reference

    @property
    def ok(self) -> bool:
        return abs(self.error) <= self.tolerance


@dataclass
class Section:
    """One gallery section: prose, comparison rows, optional figure."""

    title: str
    text: str
    rows: list[Comparison] = field(default_factory=list)
    figure: Callable[[Path], Path] | None = None
    notes: str = ""


# ---------------------------------------------------------------------------- helpers
def unit_beam(slenderness: float | None = None, e_over_kg: float = 3.12) -> Beam:
    """A beam with ρA = EI = L = 1 (so ω̄ = ω, λ = Ω); Timoshenko if ``slenderness``."""
    area_moment = 1.0 if slenderness is None else 1.0 / slenderness**2
    youngs = 1.0 / area_moment
    shear = youngs / e_over_kg / (5.0 / 6.0) if slenderness is not None else None
    return Beam(
        length=1.0,
        youngs_modulus=youngs,
        shear_modulus=shear,
        density=1.0,
        area=1.0,
        area_moment=area_moment,
    )


def _case(beam: Beam, tip: Tip | None = None, radius: float = 0.0, **model: Any) -> Case:
    options = {"terms": 16, **model}
    return Case(beam=beam, hub=Hub(radius=radius), tip=tip or Tip(), model=ModelOptions(**options))


EB: dict[str, Any] = {"shear": False, "rotary_inertia": False}


def _rows(
    label: str,
    reference: Iterable[float],
    ours: Iterable[float],
    tolerance: float,
    source: str,
    relative: bool = False,
    rounding: Iterable[float] | None = None,
) -> list[Comparison]:
    out = []
    ours = list(ours)
    errors = [0.0] * len(ours) if rounding is None else [float(e) for e in rounding]
    for k, (r, o) in enumerate(zip(reference, ours, strict=True)):
        tol = tolerance * abs(r) if relative else tolerance
        out.append(Comparison(f"{label}, mode {k + 1}", float(r), float(o), tol, source, errors[k]))
    return out


def _rounding(case: Case, count: int) -> np.ndarray:
    """The relative rounding error of the first ``count`` clamped Ritz frequencies of
    ``case``, as spinbeam estimates it with the modes (half that of ω²)."""
    modes = equations_of(case).modes()
    elastic = modes.eigenvalues > 0.0
    if modes.rounding is None:
        return np.zeros(count)
    return 0.5 * np.asarray(modes.rounding)[elastic][:count]


# ---------------------------------------------------------------------------- cases
def cantilever() -> Section:
    case = _case(unit_beam(), **EB)
    ritz = natural_frequencies(case, count=3).frequencies
    exact = clamped_frequencies(case.beam, None, 3, shear=False, rotary_inertia=False)
    coll = rotating_frequencies(case.beam, count=3, **EB)
    ex = "exact (cos βL cosh βL = −1)"
    rows = (
        _rows("Ritz, published", THOMSON.values, ritz, THOMSON.tolerance, "Thomson, App. D")
        + _rows("Ritz, exact", EB_EXACT.values, ritz, EB_EXACT.tolerance, ex)
        + _rows("frequency equation", EB_EXACT.values, exact, EB_EXACT.tolerance, ex)
        + _rows("collocation", EB_EXACT.values, coll, EB_EXACT.tolerance, ex)
    )
    return Section(
        "Non-rotating Euler–Bernoulli cantilever",
        "ω̄ = ω√(ρAL⁴/EI) of the clamped-free uniform beam. spinbeam: 16 Legendre "
        "terms, shear-rigid, no rotary inertia; also the closed-form frequency "
        "equation (`spinbeam.discretisation.closed_form`) and the collocation solver "
        "(`spinbeam.discretisation.collocation`).",
        rows,
    )


HINDAWI = HINDAWI_TIP_MASS.values


def tip_mass() -> Section:
    case = _case(unit_beam(), Tip(mass=1.0), terms=20, **EB)
    ritz = natural_frequencies(case, count=5).frequencies
    exact = clamped_frequencies(case.beam, case.tip, 5, shear=False, rotary_inertia=False)
    src = "Math. Probl. Eng. 2017, art. 1568019, Table 1 (μ_t = 1)"
    rows = _rows("Ritz", HINDAWI, ritz, 5e-7, src, True) + _rows(
        "frequency equation", HINDAWI, exact, 5e-7, src, True
    )
    return Section(
        "Cantilever with a tip mass (μ_t = 1)",
        "Euler–Bernoulli beam with a point tip mass equal to the beam's mass, no "
        "rotary inertia; five modes; 20 Legendre terms.",
        rows,
    )


HCH_FLAP = FLAPWISE_PUBLISHED
FLAP_EXACT = FLAPWISE_EXACT


def _flap(radius: float = 0.0, terms: int = 16) -> Case:
    return _case(unit_beam(), radius=radius, terms=terms, bending="out-of-plane", **EB)


def rotating_flapwise() -> Section:
    case = _flap()
    lam = np.array(sorted(FLAP_EXACT))
    fan = campbell(case, lam, count=3)
    rows: list[Comparison] = []
    for i, value in enumerate(lam):
        rows += _rows(
            f"λ = {value:g}",
            FLAP_EXACT[int(value)],
            fan.frequencies[i],
            5e-9,
            f"exact ({WRIGHT})",
            True,
        )
    for value, ref in HCH_FLAP.items():
        terms = 30 if value == 50 else 16
        ours = natural_frequencies(_flap(terms=terms), float(value), count=1).frequencies[0]
        tol = 1e-3 if value == 50 else 1e-4
        rows.append(
            Comparison(
                f"λ = {value:g}, mode 1 (published)",
                ref,
                float(ours),
                tol,
                f"{HAMZA}, Table 2",
            )
        )

    def plot(out: Path) -> Path:
        fine = campbell(case, np.linspace(0.0, 12.0, 97), count=3)
        fig, ax = figure(6.4, 4.0)
        fine.plot(ax=ax)
        for k in range(3):
            ax.plot(
                lam,
                [FLAP_EXACT[int(v)][k] for v in lam],
                "ko",
                ms=3.5,
                label="exact" if k == 0 else None,
            )
        ax.set_xlabel("spin parameter λ = Ω√(ρAL⁴/EI)")
        ax.set_ylabel("ω̄ = ω√(ρAL⁴/EI)")
        ax.legend(fontsize="small")
        ax.set_title("Rotating cantilever, flapwise, δ = 0", fontsize="small")
        return save_figure(fig, out / "flapwise.png")

    return Section(
        "Rotating cantilever, out-of-plane (flapwise), δ = 0",
        "Euler–Bernoulli, no tip mass, no rotary inertia; 16 Legendre terms (30 at λ = 50). "
        "Branches tracked across λ by the modal assurance criterion.",
        rows,
        plot,
        notes="The published four-decimal values appear truncated, not rounded: at λ = 6 the "
        "exact 7.36037302 is printed as 7.3603. Their tolerance is therefore one unit "
        "in the last digit (1e-4). "
        "At λ = 50 the published first frequency, 51.0805, is 6.9e-4 (1.4e-5 relative) "
        "above ours. Two independent methods, Ritz with 30 Legendre terms and collocation "
        "of the strong form, both give 51.0798113 and agree to 1e-10. The published "
        "value is therefore taken to be slightly unconverged, and the tolerance at "
        "λ = 50 is 1e-3.",
    )


def southwell_coefficients() -> Section:
    rows: list[Comparison] = []
    for delta in (0.0, 0.5, 1.0, 2.0):
        phi = southwell(_flap(radius=delta), count=3)
        ref = [a + b * delta for a, b in SOUTHWELL]
        rows += _rows(f"δ = {delta:g}", ref, phi, 5e-5 * (1 + delta), "exact perturbation")
    return Section(
        "Southwell coefficients against hub radius",
        "ω̄² ≈ ω̄₀² + φ λ² for small λ; φ_k = a_k + b_k δ with δ = R/L. spinbeam: the "
        "eigenvalue derivative φᵀK_cφ of the mass-normalised mode at Ω = 0 (16 terms).",
        rows,
        notes="The tolerance grows with δ because the table's coefficients a_k and b_k are "
        "each rounded to four decimals.",
    )


IN_PLANE_12 = IN_PLANE_LAMBDA12.values


def in_plane() -> Section:
    ritz = natural_frequencies(_case(unit_beam(), **EB), 12.0, count=3).frequencies
    coll = rotating_frequencies(unit_beam(), spin_rate=12.0, count=3, bending="in-plane", **EB)
    flap = natural_frequencies(_flap(), 12.0, count=3).frequencies
    rows = (
        _rows("λ = 12, Ritz", IN_PLANE_12, ritz, 2e-9, "exact", True)
        + _rows("λ = 12, collocation", IN_PLANE_12, coll, 2e-9, "exact", True)
        + _rows(
            "λ = 12, √(ω̄²_flap − λ²)",
            IN_PLANE_12,
            np.sqrt(flap**2 - 144.0),
            2e-9,
            "identity ω̄²_in = ω̄²_flap − λ²",
            True,
        )
    )
    return Section(
        "In-plane (chordwise) bending, inextensible",
        "For the inextensible Euler–Bernoulli beam without tip mass, in-plane and flapwise "
        "frequencies satisfy ω̄²_in = ω̄²_flap − λ² exactly: the in-plane equation differs "
        "only by the spin-softening term.",
        rows,
        notes="**Why published chordwise tables differ.** Tables for beams *with* axial "
        "stretching and Coriolis coupling lie below this model's values. For example, "
        f"{HAMZA} (slenderness 70) give 4.97 at λ = 10, against 5.04897 "
        "here. In an extensible beam the chordwise motion couples through Coriolis forces "
        "to axial motion, which lowers the frequency. The small-deflection variants are "
        "inextensible, so those rows are not a valid reference for them and are not tested.",
    )


def timoshenko_tip_body() -> Section:
    rows: list[Comparison] = []
    beam = unit_beam(slenderness=10.0)
    for (mt, j), ref in TIMOSHENKO_S10.items():
        tip = Tip(mass=mt, rotary_inertia=j)
        scale = beam.frequency_scale
        ritz = natural_frequencies(_case(beam, tip, terms=20), count=3).frequencies / scale
        exact = clamped_frequencies(beam, tip, 3) / scale
        coll = rotating_frequencies(beam, tip=tip, count=3) / scale
        label = f"μ_t = {mt:g}, j = {j:g}"
        src = "exact (frequency equation)"
        rows += (
            _rows(f"{label}, Ritz", ref, ritz, 6e-6, src)
            + _rows(f"{label}, frequency equation", ref, exact, 6e-6, src)
            + _rows(f"{label}, collocation", ref, coll, 6e-6, src)
        )
    return Section(
        "Non-rotating Timoshenko cantilever with a tip body (S = 10)",
        "E/(κG) = 3.12, rotary inertia of the sections included; 20 Legendre terms.",
        rows,
    )


def paper_beams() -> Section:
    rows: list[Comparison] = []
    for h, ref in PAPER_BEAMS.items():
        beam, tip = paper_beam(h)
        case = replace(preset("paper-hL0.10"), beam=beam, tip=tip)
        ritz = natural_frequencies(case, count=3).frequencies
        coll = rotating_frequencies(beam, tip=tip, count=3)
        src = "exact (frequency equation, 3 decimals)"
        rounding = _rounding(case, 3)
        rows += _rows(f"h = {h:g} m, Ritz", ref, ritz, 6e-4, src, rounding=rounding) + _rows(
            f"h = {h:g} m, collocation", ref, coll, 6e-4, src
        )
    return Section(
        "The paper's Table 1 beams",
        "Non-rotating frequencies (rad/s) of the Timoshenko beam clamped at the "
        "hub, with tip mass and tip rotary inertia; 12 Legendre terms (the "
        "default). For the slender beams rounding limits the Ritz eigenproblem (shear "
        "stiffness κGA dwarfs bending EI/L²): their Ritz values and differences are printed "
        "to the digits that the rounding estimate spinbeam computes with the modes leaves "
        "(the same estimate behind its accuracy note).",
        rows,
    )


def beyond_tables() -> Section:
    """Cases with no published table: Ritz against the independent collocation solver."""
    rows: list[Comparison] = []
    src = "collocation (strong form)"
    specs = [
        ("EB flapwise, δ = 1, λ = 8", unit_beam(), Tip(), 1.0, 8.0, "out-of-plane", EB),
        (
            "EB in-plane, δ = 0.5, μ_t = 0.5, j = 0.01, λ = 5",
            unit_beam(),
            Tip(mass=0.5, rotary_inertia=0.01),
            0.5,
            5.0,
            "in-plane",
            EB,
        ),
        ("EB flapwise, μ_t = 2, λ = 10", unit_beam(), Tip(mass=2.0), 0.0, 10.0, "out-of-plane", EB),
        (
            "Timoshenko S = 20, in-plane, μ_t = 1, j = 0.05, δ = 0.2, λ = 4",
            unit_beam(slenderness=20.0),
            Tip(mass=1.0, rotary_inertia=0.05),
            0.2,
            4.0,
            "in-plane",
            {},
        ),
        (
            "Timoshenko S = 20, flapwise, μ_t = 1, j = 0.05, δ = 0.2, λ = 4",
            unit_beam(slenderness=20.0),
            Tip(mass=1.0, rotary_inertia=0.05),
            0.2,
            4.0,
            "out-of-plane",
            {},
        ),
        (
            "Timoshenko S = 50, flapwise, no rotary inertia, λ = 6",
            unit_beam(slenderness=50.0),
            Tip(mass=0.2),
            0.0,
            6.0,
            "out-of-plane",
            {"rotary_inertia": False},
        ),
    ]
    for label, beam, tip, radius, lam, bending, options in specs:
        omega = lam * beam.frequency_scale
        case = _case(beam, tip, radius=radius, terms=20, bending=bending, **options)
        ritz = natural_frequencies(case, omega, count=3).frequencies
        ref = rotating_frequencies(
            beam,
            Hub(radius=radius),
            tip,
            spin_rate=omega,
            count=3,
            bending=bending,
            shear=options.get("shear", True),
            rotary_inertia=options.get("rotary_inertia", True),
        )
        scale = beam.frequency_scale
        rows += _rows(label, ref / scale, ritz / scale, 1e-8, src, True)
    return Section(
        "Beyond the tables: hub radius, tip bodies, slenderness, both planes",
        "No published table covers these cases, so the reference is spinbeam's Chebyshev "
        "collocation of the strong-form equations (`spinbeam.discretisation.collocation`). It "
        "shares "
        "nothing with the Ritz code but the inputs: it discretises the field equations "
        "and boundary conditions pointwise, the Ritz code the energy. Values are ω̄; "
        "Ritz uses 20 Legendre terms.",
        rows,
    )


def hub_free_limits() -> Section:
    case = preset("paper-hL0.05")
    rows: list[Comparison] = []
    clamped = natural_frequencies(case, count=3).frequencies
    heavy = replace(case, hub=Hub(inertia=1e9))
    free = natural_frequencies(heavy, free_hub=True, count=3).frequencies[1:]
    rows += _rows("I_h = 1e9 kg m², free hub → clamped", clamped, free, 1e-7, "limit", True)
    free_small = natural_frequencies(case, free_hub=True, count=1)
    rows.append(
        Comparison(
            "rigid-body mode of the free hub, ω (rad/s)",
            0.0,
            float(free_small.frequencies[0]),
            0.0,
            "exact by construction",
        )
    )
    return Section(
        "Hub free: limits",
        "With the hub free, the system has a rigid-body mode (reported as such, ω = 0 "
        "exactly) and elastic modes of the hub–beam system. As I_h → ∞ the elastic modes "
        "tend to the clamped ones.",
        rows,
        notes=f"For the Table 1 hub (I_h = 1.25e-3 kg m²) the first hub-free frequency is "
        f"{natural_frequencies(case, free_hub=True, count=1).frequencies[1]:.2f} rad/s "
        f"for h = 0.03625 m: the light hub turns the clamped beam into nearly a "
        f"pinned one carrying a tip body.",
    )


def spin_up() -> Section:
    results = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for variant in ("paper", "full", "linear", "softening"):
            results[variant] = simulate(
                load_config({"preset": "spin-up", "model": {"variant": variant}})
            )
    paper = results["paper"]
    beam = paper.matrices.beam if paper.matrices is not None else None
    assert beam is not None
    length = beam.length
    first = float(clamped_frequencies(beam, None, 1, shear=False, rotary_inertia=False)[0])
    soft = results["softening"]
    crossing = float(paper.t[np.argmax(paper.theta_dot > first)])
    rows = [
        Comparison(
            "paper: peak |w(L)| < L/10 (m)",
            0.1 * length,
            float(np.abs(paper.tip_deflection).max()),
            0.1 * length,
            f"{KANE}: bounded",
        ),
        Comparison("first bending frequency (rad/s)", 3.80, first, 0.005, f"{KANE}"),
    ]
    after = paper.t > 15.0
    table = [
        ("variant", "status", "peak |w(L)| (m)", "peak after T_s (m)", "ends at t (s)"),
    ]
    for name, r in results.items():
        post = r.t > 15.0
        table.append(
            (
                name,
                r.status,
                f"{np.abs(r.tip_deflection).max():.4f}",
                f"{np.abs(r.tip_deflection[post]).max():.4f}" if np.any(post) else "—",
                f"{r.t[-1]:.3f}",
            )
        )

    def plot(out: Path) -> Path:
        fig, ax = figure(6.4, 4.0)
        for name, style in (("paper", "C0"), ("linear", "C2"), ("softening", "C3")):
            r = results[name]
            ax.plot(r.t, r.tip_deflection, color=style, lw=1.2, label=name)
        ax.set_ylim(-1.5, 1.5)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("tip deflection w(L) (m)")
        ax.axvline(crossing, color="0.5", ls=":", lw=0.8)
        ax.axvline(15.0, color="0.7", ls="--", lw=0.8)
        ax.legend(fontsize="small")
        ax.set_title("Spin-up to 6 rad/s in 15 s (Kane, Ryan & Banerjee 1987)", fontsize="small")
        return save_figure(fig, out / "spin_up.png")

    text = (
        "Kane, Ryan & Banerjee's beam (L = 10 m, EI = 1.4e4 N m², ρA = 1.2 kg/m), "
        "in-plane, spun up by Ω(t) = (Ω_s/T_s)[t − (T_s/2π) sin(2πt/T_s)] to 6 rad/s in "
        "15 s and held to 20 s (preset `spin-up`; Euler–Bernoulli, 12 Legendre "
        "terms). The references state behaviour, not numbers; spinbeam's own numbers "
        "follow.\n\n"
        + "\n".join(
            "| " + " | ".join(r) + " |" if i else "| " + " | ".join(r) + " |\n|" + "---|" * len(r)
            for i, r in enumerate(table)
        )
    )
    peak = float(np.abs(paper.tip_deflection).max())
    notes = (
        f"With stiffening (`paper`, `full`) the tip deflection peaks at {peak:.3f} m "
        f"({peak / length:.3f} L) "
        f"and falls to a residual of {np.abs(paper.tip_deflection[after]).max() * 1e3:.1f} mm "
        f"after the spin-up. Without it (`softening`) θ̇ passes the first bending frequency "
        f"{first:.3f} rad/s at t = {crossing:.2f} s; the tip deflection then grows "
        f"exponentially and passes 100 L at t = {soft.t[-1]:.2f} s, when θ̇ = "
        f"{soft.theta_dot[-1]:.2f} rad/s. `full` and `paper` agree to "
        f"{np.abs(results['full'].tip_deflection - paper.tip_deflection).max():.1e} m."
    )
    return Section("Spin-up benchmark (Kane, Ryan & Banerjee 1987)", text, rows, plot, notes)


def _peer() -> Any:
    """The peer-reference script (its case list and :func:`converged`), loaded by path."""
    import importlib.util

    path = Path(__file__).resolve().parents[1] / "reference" / "exudyn" / "make_exudyn_reference.py"
    spec = importlib.util.spec_from_file_location("make_exudyn_reference", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


#: windows whose peak depends on rounding-level details of the iteration (sensitive response)
SENSITIVE = {("paper-hL0.005-torque", "after")}


def large_deflection() -> Section:
    """``exact`` against Exudyn's geometrically exact beam (stored peer results)."""
    peer = _peer()
    gerstmayr = SOURCES["gerstmayr2024"].short()
    rows: list[Comparison] = []
    table = [("case", "window", "Exudyn (converged)", "how", "spinbeam exact", "difference")]
    runs = {}
    inconclusive = []
    for name in peer.CASES:
        case = peer.spinbeam_case(name)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            runs[name] = simulate(case)
        summary = runs[name].summary()
        for window in ("during", "after"):
            reference, uncertainty, how = peer.converged(name, window)
            ours = float(summary[f"peak_tip_deflection_{window}"])
            known = 0.0 if np.isnan(uncertainty) else float(uncertainty)
            sensitive = (name, window) in SENSITIVE
            table.append(
                (
                    name,
                    window,
                    f"{reference:.5f} m",
                    how,
                    "not reproducible (below)" if sensitive else f"{ours:.5f} m",
                    "—" if sensitive else f"{100 * (ours - reference) / reference:+.2f} %",
                )
            )
            if (not np.isnan(uncertainty) and uncertainty > 0.005 * reference) or sensitive:
                inconclusive.append(f"{name} ({window})")
                continue
            rows.append(
                Comparison(
                    f"{name}: peak |w(L)| {window} (m)",
                    reference,
                    ours,
                    0.005 * reference + known,
                    f"{gerstmayr}, Exudyn 1.13.6",
                )
            )

    def plot(out: Path) -> Path:
        import csv

        fig, first = figure(10.0, 3.8)
        fig.delaxes(first)
        axes = fig.subplots(1, 2)
        for ax, name in zip(axes, ("paper-hL0.01-velocity", "paper-hL0.01-torque"), strict=True):
            with (Path(peer.HERE) / f"{name}.csv").open(newline="") as f:
                data = list(csv.DictReader(f))
            t = np.array([float(r["t"]) for r in data])
            w = np.array([float(r["tip_deflection"]) for r in data])
            r = runs[name]
            ax.plot(r.t, r.tip_deflection, color="C0", lw=1.4, label="spinbeam exact")
            ax.plot(t[::5], w[::5], "o", ms=2.5, color="C1", label="Exudyn (finest run)")
            if name.endswith("velocity"):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    small = simulate(replace(r.case, model=replace(r.case.model, variant="paper")))
                ax.plot(
                    small.t,
                    small.tip_deflection,
                    color="C2",
                    lw=1.0,
                    ls="--",
                    label="spinbeam paper (small deflection)",
                )
            ax.set_xlabel("time (s)")
            ax.set_ylabel("tip deflection w(L) (m)")
            ax.set_title(name.replace("-", " "), fontsize="small")
            ax.legend(fontsize="x-small")
        return save_figure(fig, out / "large_deflection.png")

    text = (
        "The geometrically exact variant (`exact`, planar Simo–Reissner beam) against an "
        f"independent geometrically exact code: {gerstmayr}'s Exudyn "
        "(`ObjectBeamGeometricallyExact2D`, 2-node elements, generalized-α), on the paper's "
        "beam, hub and tip body at the captions' slenderness h/L = 0.01 and 0.005 under both "
        "drives, and on Kane et al.'s spin-up (with shear and rotary inertia). The peer's "
        "results are stored in `reference/exudyn/` with the script that made them "
        "(`make_exudyn_reference.py`: 16 and 32 elements, several time steps); its converged "
        "answer is extrapolated in the element size. Tolerance: 0.5 % of the peak plus the "
        "peer's own uncertainty.\n\n"
        + "\n".join(
            "| " + " | ".join(r) + " |" if i else "| " + " | ".join(r) + " |\n|" + "---|" * len(r)
            for i, r in enumerate(table)
        )
    )
    notes = (
        "Not compared (the peer's own answer is not converged): "
        + ", ".join(inconclusive)
        + ". After the torque pulse the slender beam's free hub and large vibration exchange "
        "energy; the peer's peaks there move by several % between time steps (and its 32-element "
        "runs at h/L = 0.005 stop in Newton failures); the spin-up's residual is 0.6 % of its "
        "peak and the peer's meshes disagree on it by 3 %. The h/L = 0.005 torque case after "
        "the pulse is sensitive in spinbeam too: its peak moves between 0.65 and 0.68 m when "
        "rounding-level changes of the implicit iteration (NumPy or compiled arithmetic) change "
        "the step sequence, so no code pins it down at the default tolerance and it is not shown. "
        "spinbeam's other values are converged in terms and tolerance to better than 0.1 % "
        "(`tests/test_validation_peer.py` runs the comparison)."
    )
    return Section("Large deflection: the exact variant against Exudyn", text, rows, plot, notes)


CASES: list[Callable[[], Section]] = [
    cantilever,
    tip_mass,
    rotating_flapwise,
    southwell_coefficients,
    in_plane,
    timoshenko_tip_body,
    paper_beams,
    beyond_tables,
    hub_free_limits,
    spin_up,
]
#: sections that take long (tested in their own slow test, not in tests/test_validation.py)
SLOW_CASES: list[Callable[[], Section]] = [large_deflection]


# ---------------------------------------------------------------------------- output
def _fmt(x: float, rounding: float = 0.0) -> str:
    """``x`` to 9 significant digits, or to those its relative ``rounding`` leaves."""
    if rounding <= 0.0 or x == 0.0:
        return f"{x:.9g}"
    digits = int(np.clip(math.floor(-math.log10(2.0 * rounding)), 3, 9))
    return f"{x:.{digits}g}"


def _fmt_error(r: Comparison) -> str:
    """The difference to two digits, or, where rounding limits ``ours``, to the decimals
    that leaves (ten times its rounding error)."""
    if r.rounding <= 0.0:
        return f"{r.error:.1e}"
    spread = 10.0 * r.rounding * abs(r.ours)
    decimals = max(0, -math.floor(math.log10(spread)))
    return f"{r.error:.{decimals}f}"


def _sources() -> list[str]:
    keys = (
        "thomson",
        "hindawi2017",
        "hamza2004",
        "wright1982",
        "hodges1981",
        "kane1987",
        "gerstmayr2024",
    )
    return (
        ["## Sources", ""]
        + [f"- {SOURCES[k].cite()}" for k in keys]
        + [
            "",
            '"Exact" values solve the governing equations to the digits shown by an independent '
            "high-accuracy method: spinbeam's closed-form frequency equation "
            "(`spinbeam.discretisation.closed_form`), "
            "its Chebyshev collocation of the strong form "
            "(`spinbeam.discretisation.collocation`), or a power "
            "series; they agree with the classic tables of the publications above to the digits "
            "those print.",
            "",
        ]
    )


def build_gallery(out: Path, figures: bool = True) -> str:
    """The Markdown of the gallery; writes figures to ``out/validation/`` if asked."""
    lines = [
        "# Validation gallery",
        "",
        "<!-- generated by `python docs/validation.py`; do not edit by hand -->",
        "",
        "spinbeam against published and exact results. Each section gives the reference and "
        "its source, spinbeam's value, the difference, and the tolerance the source supports "
        "(half a unit in the last printed digit unless stated). `tests/test_validation.py` "
        "requires every row within its tolerance. Regenerate this page with "
        "`python docs/validation.py`.",
        "",
        "Nondimensional quantities: ω̄ = ω√(ρAL⁴/EI), λ = Ω√(ρAL⁴/EI), δ = R/L, "
        "μ_t = m_t/(ρAL), j = J_t/(ρAL³), S = L√(A/I).",
        "",
    ]
    figdir = out / "validation"
    for number, make in enumerate([*CASES, *SLOW_CASES], start=1):
        section = make()
        lines += [f"## {number}. {section.title}", "", section.text, ""]
        if section.rows:
            lines += [
                "| case | reference | spinbeam | difference | tolerance | source |",
                "|---|---|---|---|---|---|",
            ]
            for r in section.rows:
                lines.append(
                    f"| {r.label} | {_fmt(r.reference)} | {_fmt(r.ours, r.rounding)} | "
                    f"{_fmt_error(r)} | {r.tolerance:.0e} | {r.source} |"
                )
            worst = max(abs(r.error) / r.tolerance if r.tolerance else 0.0 for r in section.rows)
            lines += [
                "",
                f"All {len(section.rows)} rows within tolerance"
                f" (largest difference {worst:.2f} of its tolerance)."
                if all(r.ok for r in section.rows)
                else "**Some rows fail.**",
                "",
            ]
        if section.figure is not None and figures:
            figdir.mkdir(parents=True, exist_ok=True)
            path = section.figure(figdir)
            lines += [f"![{section.title}](validation/{path.name})", ""]
        if section.notes:
            lines += [section.notes, ""]
    lines += _sources()
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Command line: write ``validation.md`` (and figures) to ``--out`` (default: this folder)."""
    parser = argparse.ArgumentParser(
        prog="python docs/validation.py", description="Regenerate the validation gallery."
    )
    parser.add_argument(
        "--out", default=str(Path(__file__).parent), help="output folder (default docs)"
    )
    args = parser.parse_args(argv)
    import matplotlib  # optional

    matplotlib.use("Agg")
    out = Path(args.out)
    text = build_gallery(out)
    write_text(out / "validation.md", text)
    failing = text.count("**Some rows fail.**")
    print(
        f"wrote {out / 'validation.md'}"
        + (f"; {failing} section(s) FAIL" if failing else "; every row within tolerance")
    )
    return 1 if failing else 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())

"""Regenerate docs/maneuver-design.md: shapers and designs on the stiffened model, compared.

    python docs/maneuver_design.py           # run the designs (about three minutes), write the page
    python docs/maneuver_design.py --page    # rewrite the page and figures from the stored data

Three studies, stored in docs/maneuver-design/ as CSV with their figures:

* ``designs.csv``: for the paper's two beams of Table 1 and a slender one (h/L = 0.01), one
  rest-to-rest slew (velocity drive, θ̇_max/ω₁ = 0.5, ω₁t_c = 30), and the same for the torque
  drive on one beam: the quintic, ZV/ZVD/EI shapers designed on the linear clamped frequency
  and the optimal design made on ``linear`` and on ``paper``, each verified by simulation in
  every variant;
* ``threshold.csv``: the linear ZV shaper's residual in ``paper`` over the rate θ̇_max/ω₁ at
  three maneuver times, against the quintic's and against its own residual in ``linear``:
  where stiffening starts to matter for design;
* ``sensitivity.csv``: residual against an error of the first frequency (±30 %) of the
  shapers, the optimal design and the robust one.

``tests/test_maneuver_design_page.py`` checks that the page is what the stored data give and
that stored rows are what spinbeam computes today.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import warnings
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
DATA = HERE / "maneuver-design"
PAGE = HERE / "maneuver-design.md"
DESIGNS = DATA / "designs.csv"
THRESHOLD = DATA / "threshold.csv"
SENSITIVITY = DATA / "sensitivity.csv"

#: (label, preset, beam height override or None)
BEAMS = (
    ("paper-hL0.10", "paper-hL0.10", None),
    ("paper-hL0.05", "paper-hL0.05", None),
    ("slender (h/L = 0.01)", "paper-hL0.10", 0.00725),
)
#: (drive, θ̇_max/ω₁, ω₁t_c, the beams it is run on)
CASES = (
    ("velocity", 0.5, 30.0, tuple(b[0] for b in BEAMS)),
    ("torque", 0.4, 50.0, ("paper-hL0.05",)),
)
#: (label, method, design variant): the rows of each table
METHODS = (
    ("quintic", "quintic", ""),
    ("ZV (linear, clamped ω₁)", "zv", "linear"),
    ("ZVD (linear, clamped ω₁)", "zvd", "linear"),
    ("EI 5 % (linear, clamped ω₁)", "ei", "linear"),
    ("optimal on linear", "optimal", "linear"),
    ("optimal on paper", "optimal", "paper"),
)
VARIANTS = ("linear", "paper", "full")
#: the beams whose deflection leaves small-deflection theory: verified in `exact` too
EXACT_BEAMS = ("slender (h/L = 0.01)",)

THRESHOLD_BEAM = "paper-hL0.05"
THRESHOLD_RATES = (0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7)
THRESHOLD_TIMES = (10.0, 30.0, 100.0)
#: stiffening matters for design once the linear shaper's residual in `paper` is this many
#: times its residual in `linear` ...
DOMINANT = 10.0
#: ... or exceeds this fraction of the quintic's residual (what the optimal design reaches)
TARGET = 1e-3

SENSITIVITY_CASE = ("paper-hL0.05", "velocity", 0.3, 20.0)
SENSITIVITY_ERRORS = tuple(np.round(np.linspace(-0.3, 0.3, 13), 10))
SENSITIVITY_METHODS = (
    ("ZV (linear)", "zv", "linear", 0.0),
    ("ZVD (linear)", "zvd", "linear", 0.0),
    ("EI 5 % (linear)", "ei", "linear", 0.0),
    ("optimal on paper", "optimal", "paper", 0.0),
    ("robust 0.1 on paper", "optimal", "paper", 0.1),
)


# ---------------------------------------------------------------- the cases
def config(beam: str, drive: str, ratio: float, w1tc: float) -> dict[str, Any]:
    """The case of a table row: the beam, a quintic of the rate ratio and ω₁t_c."""
    from spinbeam.analyses.modal import natural_frequencies
    from spinbeam.inputs.config import case_to_dict, load_config
    from spinbeam.studies.stiffening import _case_config

    _label, preset, height = next(b for b in BEAMS if b[0] == beam)
    raw: dict[str, Any] = {"preset": preset}
    if height is not None:
        raw["beam"] = {"height": height}
    base = case_to_dict(load_config(raw))
    w1 = float(natural_frequencies(load_config(raw), 0.0, count=1).frequencies[0])
    return _case_config(base, drive, "paper", w1, ratio, w1tc)


def make(cfg: dict[str, Any], method: str, variant: str, robust: float = 0.0) -> Any:
    from spinbeam.analyses.design import design

    if method == "quintic":
        d = design(cfg, method="zv", design_variant="paper")  # only its reference is used
        return d, d.reference()
    if method == "optimal":
        d = design(cfg, design_variant=variant, robust=robust)
    else:
        d = design(cfg, method=method, design_variant=variant, basis="clamped")
    return d, d.maneuver


def design_row(beam: str, drive: str, ratio: float, w1tc: float, label: str) -> dict[str, Any]:
    """One row of ``designs.csv``: the maneuver verified in every variant."""
    from spinbeam.analyses.design import verify

    _, method, variant = next(m for m in METHODS if m[0] == label)
    cfg = config(beam, drive, ratio, w1tc)
    d, maneuver = make(cfg, method, variant)
    variants = VARIANTS + (("exact",) if beam in EXACT_BEAMS else ())
    row: dict[str, Any] = {
        "beam": beam,
        "drive": drive,
        "rate_over_omega1": ratio,
        "omega1_tc": w1tc,
        "method": label,
        "duration": d.duration,
    }
    for v in ("linear", "paper", "full", "exact"):
        if v not in variants:
            row[f"{v}_residual"] = math.nan
            continue
        check = verify(d.case, maneuver, v)
        row[f"{v}_residual"] = check.residual_after if check.status == "ok" else math.nan
        if v == "paper":
            row["peak_torque"] = check.peak_torque
            row["peak_during"] = check.peak_during
    return row


def threshold_row(ratio: float, w1tc: float) -> dict[str, Any]:
    cfg = config(THRESHOLD_BEAM, "velocity", ratio, w1tc)
    zv, _ = make(cfg, "zv", "linear")
    best, _ = make(cfg, "optimal", "paper")
    return {
        "rate_over_omega1": ratio,
        "omega1_tc": w1tc,
        "quintic_paper": zv.verify_reference("paper").residual_after,
        "quintic_linear": zv.verify_reference("linear").residual_after,
        "zv_paper": zv.verify("paper").residual_after,
        "zv_linear": zv.verify("linear").residual_after,
        "optimal_paper": best.verify("paper").residual_after,
    }


def sensitivity_rows() -> list[dict[str, Any]]:
    beam, drive, ratio, w1tc = SENSITIVITY_CASE
    cfg = config(beam, drive, ratio, w1tc)
    rows: list[dict[str, Any]] = []
    reference = None
    for label, method, variant, robust in SENSITIVITY_METHODS:
        d, _ = make(cfg, method, variant, robust)
        s = d.sensitivity("frequency", SENSITIVITY_ERRORS, variant="paper")
        if reference is None:
            reference = s.reference
            rows += [
                {"method": "quintic", "error": e, "residual": r}
                for e, r in zip(s.errors, s.reference, strict=True)
            ]
        rows += [
            {"method": label, "error": e, "residual": r}
            for e, r in zip(s.errors, s.design, strict=True)
        ]
    return rows


# ---------------------------------------------------------------- storage
def _write(path: Path, rows: list[dict[str, Any]]) -> None:
    from spinbeam.outputs.io import atomic_write

    fields = list(rows[0])

    def write(p: Path) -> None:
        with p.open("w", newline="", encoding="utf-8") as f:
            writer = csv.DictWriter(f, fieldnames=fields)
            writer.writeheader()
            for row in rows:
                writer.writerow(
                    {k: (f"{v:.10g}" if isinstance(v, float) else v) for k, v in row.items()}
                )

    atomic_write(path, write)


def _read(path: Path) -> list[dict[str, Any]]:
    def value(v: str) -> Any:
        try:
            return float(v)
        except ValueError:
            return v

    with path.open(encoding="utf-8") as f:
        return [{k: value(v) for k, v in row.items()} for row in csv.DictReader(f)]


def compute() -> dict[str, list[dict[str, Any]]]:
    DATA.mkdir(exist_ok=True)
    designs = []
    for drive, ratio, w1tc, beams in CASES:
        for beam in beams:
            for label, _, _ in METHODS:
                designs.append(design_row(beam, drive, ratio, w1tc, label))
                print(f"{drive} {beam}: {label}", flush=True)
    _write(DESIGNS, designs)
    threshold = [threshold_row(q, t) for t in THRESHOLD_TIMES for q in THRESHOLD_RATES]
    _write(THRESHOLD, threshold)
    print("threshold scan done", flush=True)
    sensitivity = sensitivity_rows()
    _write(SENSITIVITY, sensitivity)
    return {"designs": designs, "threshold": threshold, "sensitivity": sensitivity}


def load() -> dict[str, list[dict[str, Any]]]:
    return {
        "designs": _read(DESIGNS),
        "threshold": _read(THRESHOLD),
        "sensitivity": _read(SENSITIVITY),
    }


# ---------------------------------------------------------------- what the data say
def _crossing(x: Iterable[float], y: Iterable[float], level: float) -> float:
    """The first x at which y reaches ``level`` (log-log interpolation; NaN if never)."""
    xs, ys = list(x), list(y)
    if ys and ys[0] >= level:
        return xs[0]
    for k in range(1, len(xs)):
        if ys[k] >= level > ys[k - 1]:
            f = (math.log(level) - math.log(ys[k - 1])) / (math.log(ys[k]) - math.log(ys[k - 1]))
            return math.exp(math.log(xs[k - 1]) + f * (math.log(xs[k]) - math.log(xs[k - 1])))
    return math.nan


def thresholds(rows: list[dict[str, Any]]) -> list[tuple[float, float, float]]:
    """Per ω₁t_c: the rate where the linear ZV's residual in ``paper`` reaches DOMINANT times
    its residual in ``linear``, and where it reaches TARGET of the quintic's."""
    out = []
    for w1tc in THRESHOLD_TIMES:
        sel = sorted(
            (r for r in rows if r["omega1_tc"] == w1tc), key=lambda r: r["rate_over_omega1"]
        )
        rates = [r["rate_over_omega1"] for r in sel]
        dominant = _crossing(rates, [r["zv_paper"] / r["zv_linear"] for r in sel], DOMINANT)
        target = _crossing(rates, [r["zv_paper"] / r["quintic_paper"] for r in sel], TARGET)
        out.append((w1tc, dominant, target))
    return out


def peak_threshold() -> float:
    """The stiffening map's 1 % threshold for the peak during the maneuver under the velocity
    drive on the same beam (the lowest over ω₁t_c ≥ 3), from docs/stiffening's stored map."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("stiffening_page", HERE / "stiffening.py")
    assert spec is not None and spec.loader is not None
    stiffening = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(stiffening)
    rows = stiffening.load(THRESHOLD_BEAM).thresholds()
    return float(stiffening._lowest(rows, "velocity", "during", 0.01, 3.0))


# ---------------------------------------------------------------- figures
def figures(data: dict[str, list[dict[str, Any]]]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    fig, ax = plt.subplots(figsize=(7.4, 5.2), constrained_layout=True)
    for k, w1tc in enumerate(THRESHOLD_TIMES):
        sel = sorted(
            (r for r in data["threshold"] if r["omega1_tc"] == w1tc),
            key=lambda r: r["rate_over_omega1"],
        )
        q = [r["rate_over_omega1"] for r in sel]
        ax.loglog(q, [r["zv_paper"] / r["quintic_paper"] for r in sel], "o-", color=f"C{k}",
                  label=f"ZV (linear) in paper, ω₁t_c = {w1tc:g}")  # fmt: skip
        ax.loglog(q, [r["zv_linear"] / r["quintic_linear"] for r in sel], ":", color=f"C{k}",
                  label=f"ZV (linear) in linear, ω₁t_c = {w1tc:g}")  # fmt: skip
        label = f"optimal on paper, ω₁t_c = {w1tc:g}"
        ax.loglog(q, [r["optimal_paper"] / r["quintic_paper"] for r in sel], "s--",
                  color=f"C{k}", alpha=0.6, label=label)  # fmt: skip
    ax.axhline(TARGET, color="0.4", lw=0.8, ls="--")
    ax.set_xlabel("maneuver rate θ̇_max / ω₁")
    ax.set_ylabel("residual / quintic's residual (same model)")
    ax.set_title(f"{THRESHOLD_BEAM}, velocity drive")
    ax.set_xticks(THRESHOLD_RATES, labels=[f"{q:g}" for q in THRESHOLD_RATES])
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.legend(fontsize=6.5, ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.15))
    fig.savefig(DATA / "threshold.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    labels = ["quintic", *(m[0] for m in SENSITIVITY_METHODS)]
    for k, label in enumerate(labels):
        sel = [r for r in data["sensitivity"] if r["method"] == label]
        ax.semilogy([100 * r["error"] for r in sel], [1e3 * r["residual"] for r in sel],
                    "o-" if label == "quintic" else ".-", color=f"C{k}", label=label)  # fmt: skip
    beam, drive, ratio, w1tc = SENSITIVITY_CASE
    ax.set_xlabel("error of the first frequency (%)")
    ax.set_ylabel("residual peak |w(L)| in paper (mm)")
    ax.set_title(f"{beam}, {drive} drive, θ̇_max/ω₁ = {ratio:g}, ω₁t_c = {w1tc:g}")
    ax.legend(fontsize=7)
    fig.savefig(DATA / "sensitivity.png", dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------- the page
def _mm(x: float) -> str:
    return "—" if not math.isfinite(x) else f"{1e3 * x:.2g}"


def _table(rows: list[dict[str, Any]], exact: bool) -> list[str]:
    cols = ["linear", "paper", "full"] + (["exact"] if exact else [])
    lines = [
        "| maneuver | t_c (s) | peak torque (N m) | peak \\|w(L)\\| during (mm) | "
        + " | ".join(f"residual in {c} (mm)" for c in cols)
        + " |",
        "|---|---|---|---|" + "---|" * len(cols),
    ]
    for r in rows:
        cells = [
            r["method"],
            f"{r['duration']:.4g}",
            f"{r['peak_torque']:.3g}",
            _mm(r["peak_during"]),
            *(_mm(r[f"{c}_residual"]) for c in cols),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _ratio(rows: list[dict[str, Any]], label: str, variant: str) -> float:
    quintic = next(r for r in rows if r["method"] == "quintic")[f"{variant}_residual"]
    return next(r for r in rows if r["method"] == label)[f"{variant}_residual"] / quintic


def page(data: dict[str, list[dict[str, Any]]]) -> str:
    from spinbeam.analyses.design import RESIDUAL_PERIODS, DesignSettings
    from spinbeam.inputs.config import params_table

    designs = data["designs"]
    lines = [
        "# Maneuver design: slews that leave the beam still",
        "",
        "<!-- generated by docs/maneuver_design.py from docs/maneuver-design/*.csv -->",
        "",
        "`spinbeam design` (and `spinbeam.design`) makes a rest-to-rest maneuver of angle θ_f",
        "in time t_c that leaves the beam still, either with a classical input shaper on a",
        "chosen frequency or by optimising a smooth profile on the stiffened model itself, and",
        "verifies the result by simulation in every variant asked for:",
        "",
        "```bash",
        "spinbeam design --preset paper-hL0.05 --out my-design",
        "spinbeam simulate --config my-design/design.toml --out my-design/run.csv",
        "```",
        "",
        "The folder receives `maneuver.csv` (columns `t, theta, theta_dot, theta_ddot,",
        "hub_torque`, with its provenance sidecar), `design.toml` (a config that runs the",
        "design), `summary.json` (the verification, against the quintic of the same time and",
        "angle and against ZV/ZVD shapers on the linear frequency) and two figures. The",
        f"*residual* is the peak |w(L)| over the {RESIDUAL_PERIODS:g} first periods after t_c.",
        "",
        "## The methods",
        "",
        "* **Input shapers** (`--method zv|zvd|zvdd|ei`) convolve a base profile's hub",
        "  acceleration (velocity drive) or torque (torque drive) with a train of impulses",
        "  that cancels the vibration of an oscillator of frequency ω and damping ratio ζ",
        "  (from `[damping]`). With K = exp(−ζπ/√(1−ζ²)) and the damped half period",
        "  T_d/2 = π/(ω√(1−ζ²)):",
        "  * ZV (Singer & Seering, *J. Dyn. Syst. Meas. Control* 112, 1990, 76–82): amplitudes",
        "    1/(1+K) and K/(1+K) at 0 and T_d/2;",
        "  * ZVD (same paper): 1, 2K, K² over (1+K)², at 0, T_d/2, T_d; zero slope of the",
        "    residual at ω, so it tolerates frequency errors; ZVDD adds one more derivative",
        "    (1, 3K, 3K², K³ over (1+K)³);",
        "  * EI (Singhose, Seering & Singer, *J. Mech. Des.* 116, 1994, 654–659): three impulses",
        "    that leave at most `--tolerance` (default 5 %) of the vibration at ω and none at",
        "    two frequencies around it (for ζ = 0: (1+V)/4, (1−V)/2, (1+V)/4 at 0, T/2, T;",
        "    damped: the six conditions solved numerically).",
        "",
        "  `--modes K` convolves the shapers of the first K modes. The frequencies come from",
        "  `--basis`: the clamped beam (the velocity drive's default), the free hub (the",
        "  torque drive's) or `stiffened`, the clamped frequency at the maneuver's peak rate.",
        "  `--base` is the profile shaped: `quintic`, `bang-bang` or `trapezoid`.",
        "* **Optimal** (`--method optimal`, the default) adds to the quintic a quintic B-spline",
        "  correction of θ̈ (12 coefficients; 20 when robust) that keeps the rest-to-rest",
        "  conditions, and chooses it by SciPy's least squares (trust-region reflective) on the",
        "  modal state at t_c of the design variant's own equations, simulated by spinbeam's",
        "  integrator: the state's energy norm is the residual vibration's energy, so a zero",
        "  residual leaves the beam still. With limits the problem becomes SciPy's SLSQP with",
        "  the peak torque, rate and acceleration as constraints. `--robust δ` adds the final",
        "  states of the same maneuver on beams whose frequencies are off by ±δ (six points",
        "  across the band). We chose a direct shooting on the fast simulator over CasADi's",
        "  collocation: every residual evaluation is a run of the very equations being",
        "  verified (the stiffened, geometrically nonlinear ones included), a design takes",
        "  seconds, and the package needs no extra dependency.",
        "* `--min-time --residual R` finds the shortest maneuver whose verified residual is at",
        "  most R (m) within the limits: a scan from the rigid body's bound up, then a",
        "  bisection to 0.1 %. Infeasible requests (a limit below what θ_f in t_c needs, a",
        "  shaper longer than t_c) exit with status 2 and one line naming the least feasible",
        "  value.",
        "",
        "The `exact` variant verifies designs (`--verify exact`) but is not designed on.",
        "",
        "## The design keys",
        "",
        "The inputs of a design, as `spinbeam.design` arguments, `spinbeam design` options",
        "(`--max-rate` for `max_rate`, `--design-variant` for `variant`) and the keys of a",
        "study's `[design]` section or its `design.*` axes ([sweeps.md](sweeps.md)), from one",
        "declaration (`spinbeam.analyses.design.DesignSettings`):",
        "",
        *params_table(DesignSettings),
        "",
    ]
    for drive, ratio, w1tc, beams in CASES:
        lines += [
            f"## {drive.capitalize()} drive, θ̇_max/ω₁ = {ratio:g}, ω₁t_c = {w1tc:g}",
            "",
        ]
        for beam in beams:
            rows = [r for r in designs if r["beam"] == beam and r["drive"] == drive]
            lines += [f"**{beam}** (θ_f = {_angle(beam, drive, ratio, w1tc, rows):.3g} rad)", ""]
            lines += _table(rows, exact=beam in EXACT_BEAMS)
            lines.append("")
        lines += _notes(drive, designs)
    w = thresholds(data["threshold"])
    lines += [
        "## When does stiffening matter for design?",
        "",
        "![threshold](maneuver-design/threshold.png)",
        "",
        f"A shaper designed on the linear model's clamped ω₁ ({THRESHOLD_BEAM}, velocity drive)",
        "leaves, in the linear model, the same small fraction of the quintic's residual at",
        "every rate; in the stiffened model that fraction grows with the rate, because the",
        "beam it meets is stiffer than the one it was designed for:",
        "",
        "| ω₁t_c | linear ZV's residual in paper ≥ "
        f"{DOMINANT:g}× its residual in linear | ≥ {TARGET:g} of the quintic's |",
        "|---|---|---|",
    ]
    top = max(THRESHOLD_RATES)

    def cell(x: float) -> str:
        return f"θ̇_max/ω₁ = {x:.2g}" if math.isfinite(x) else f"not reached up to {top:g}"

    for w1tc, dominant, target in w:
        lines.append(f"| {w1tc:g} | {cell(dominant)} | {cell(target)} |")
    reached = [x for x in w if math.isfinite(x[1])]
    never = [f"{x[0]:g}" for x in w if not math.isfinite(x[1])]
    lines += (
        [
            "",
            "In plain words: **for the peak deflection stiffening starts to matter (1 %) at",
            f"θ̇_max/ω₁ ≈ {peak_threshold():.2g}** (see [stiffening.md](stiffening.md)); **for a",
            "vibration-free design it matters from θ̇_max/ω₁ ≈ "
            f"{_span([x[1] for x in reached])} on** in maneuvers of ω₁t_c ≤ "
            f"{max(x[0] for x in reached):g}, where the stiffening, not the shaper's own",
            "approximation, sets what a linear design leaves behind; by θ̇_max/ω₁ ≈ "
            f"{_span([x[2] for x in reached])} a linear shaper",
            f"leaves more than {TARGET:g} of the quintic's residual. In slow maneuvers (ω₁t_c = "
            f"{', '.join(never)}) it does not matter up to θ̇_max/ω₁ = {top:g}. The optimal design",
            "made on `paper` stays below "
            f"{max(r['optimal_paper'] / r['quintic_paper'] for r in data['threshold']):.1g} of the",
            "quintic's residual over the whole scan.",
            "",
        ]
        if reached
        else ["", "(no threshold reached in the scan)", ""]
    )
    lines += [
        "## Robustness",
        "",
        "![sensitivity](maneuver-design/sensitivity.png)",
        "",
        _sensitivity_text(data["sensitivity"]),
        "",
        "Regenerate with `python docs/maneuver_design.py` (a few minutes).",
        "",
    ]
    return "\n".join(lines)


def _span(values: list[float]) -> str:
    low, high = f"{min(values):.2g}", f"{max(values):.2g}"
    return low if low == high else f"{low}–{high}"


def _angle(beam: str, drive: str, ratio: float, w1tc: float, rows: list[dict[str, Any]]) -> float:
    """θ_f of a table: from the rate ratio and the stored duration (θ̇_max = 15/8 θ_f/t_c)."""
    duration = next(r for r in rows if r["method"] == "quintic")["duration"]
    omega1 = w1tc / duration
    return ratio * omega1 * duration / 1.875


def _notes(drive: str, designs: list[dict[str, Any]]) -> list[str]:
    rows = [r for r in designs if r["drive"] == drive]
    beams = sorted({r["beam"] for r in rows})
    per = {b: [r for r in rows if r["beam"] == b] for b in beams}
    small = [b for b in beams if b not in EXACT_BEAMS]
    zv = max(_ratio(per[b], "ZV (linear, clamped ω₁)", "paper") for b in small)
    best = max(_ratio(per[b], "optimal on paper", "paper") for b in small)
    if drive == "velocity":
        full = max(_ratio(per[b], "optimal on paper", "full") for b in small)
        out = [
            "Under the velocity drive the optimal design made on `paper` leaves at most "
            f"{best:.1g}",
            f"of the quintic's residual in `paper` and {full:.1g} in `full` (whose beam equations",
            "are the same under a prescribed hub motion), where the linear ZV leaves up to "
            f"{zv:.2g}.",
        ]
        for b in EXACT_BEAMS:
            if b in per:
                e = _ratio(per[b], "optimal on paper", "exact")
                out += [
                    f"On the {b.split(' (')[0]} beam the deflection leaves small-deflection "
                    "theory:",
                    f"the design made on `paper` leaves {e:.2g} of the quintic's residual in",
                    "`exact`, so for such a beam the residual that counts is the `exact` column,",
                    "and the design must be checked there (`--verify exact`).",
                ]
    else:
        full = max(_ratio(per[b], "optimal on paper", "full") for b in small)
        out = [
            f"Under the torque drive the design made on `paper` leaves {best:.1g} of the",
            f"quintic's residual in `paper` but {full:.2g} in `full`: under a prescribed torque",
            "the two variants differ in the hub's own equation (the θ̇²-dependent inertia of the",
            "deformed beam), so the hub follows a different path and the design's cancellation",
            "is lost. A torque-drive design is good for the variant it is made on.",
        ]
    return [*out, ""]


def _sensitivity_text(rows: list[dict[str, Any]]) -> str:
    def at_zero(label: str) -> float:
        return float(next(r["residual"] for r in rows if r["method"] == label and r["error"] == 0))

    nominal = at_zero("quintic")
    robust_nominal = at_zero("robust 0.1 on paper")

    def worst(label: str, band: float) -> float:
        sel = [r for r in rows if r["method"] == label and abs(r["error"]) <= band + 1e-9]
        return max(r["residual"] for r in sel) / nominal

    beam, drive, ratio, w1tc = SENSITIVITY_CASE
    return (
        f"Residual in `paper` against an error of the first frequency ({beam}, {drive} drive,"
        f" θ̇_max/ω₁ = {ratio:g}, ω₁t_c = {w1tc:g}; the beam's moduli scaled by (1 + ε)²),"
        f" as a fraction of the quintic's residual at the design frequency ({_mm(nominal)} mm;"
        " the quintic's own residual passes near zero inside the band, so a ratio at equal"
        " error would mislead). Worst within ±10 %: "
        f"{worst('ZV (linear)', 0.1):.2g} for ZV, {worst('ZVD (linear)', 0.1):.2g} for ZVD, "
        f"{worst('EI 5 % (linear)', 0.1):.2g} for EI, "
        f"{worst('optimal on paper', 0.1):.2g} for the optimal design and "
        f"{worst('robust 0.1 on paper', 0.1):.2g} for the robust one (`--robust 0.1`); "
        f"within ±5 %: {worst('optimal on paper', 0.05):.2g} and "
        f"{worst('robust 0.1 on paper', 0.05):.2g}; within ±30 %: "
        f"{worst('optimal on paper', 0.3):.2g} and {worst('robust 0.1 on paper', 0.3):.2g}. "
        "The optimal design cancels the vibration of the beam it was made for and little "
        f"else; the robust one trades a residual of {_mm(robust_nominal)} mm at the design "
        "frequency for insensitivity across its band."
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--page", action="store_true", help="rewrite the page from stored data")
    args = parser.parse_args(argv)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        data = load() if args.page else compute()
    figures(data)
    PAGE.write_text(page(data), encoding="utf-8")
    print(f"wrote {PAGE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

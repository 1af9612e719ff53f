"""Regenerate docs/large-deflection.md: where the paper's small-deflection model stops being right.

    python docs/large_deflection.py           # compute the map (about two minutes), write the page
    python docs/large_deflection.py --page    # rewrite the page and figure from the stored maps
    python docs/large_deflection.py --two-drives  # recompute the two-drive map (TWO_DRIVES)

The map compares the ``paper`` variant with the geometrically exact one (``exact``) on the
paper's beam, hub and tip body over the slenderness h/L and the maneuver's rate θ̇_max/ω₁
(quintic rest-to-rest slews of π/2 under the velocity drive). It is stored as
docs/large-deflection/map.csv with its figure; ``tests/test_large_deflection_map.py`` checks
that the page matches the data, that a stored point is what spinbeam computes today, and that
the default ``simulation.small_deflection_limit`` is the threshold the map measures.

The page's second map is the output of one ``spinbeam stiffening-map`` command
(:data:`TWO_DRIVES`), both drives over a 20 × 20 grid, stored as it writes it in
docs/large-deflection/two-drives/.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DATA = HERE / "large-deflection"
TABLE = DATA / "map.csv"
FIGURE = DATA / "map.png"
PAGE = HERE / "large-deflection.md"
FULL = DATA / "two-drives"
#: the command that writes :data:`FULL` (run from the repository's root; about 15 minutes on
#: two cores)
TWO_DRIVES = (
    "spinbeam stiffening-map --preset paper-hL0.10 --variants paper,exact "
    "--rate-ratio 0.02:0.5:20 --omega1-tc 1:100:20 --terms 8 "
    "--out docs/large-deflection/two-drives --force"
)

SLENDERNESS = (0.1, 0.05, 0.02, 0.01, 0.005)
RATES = (0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5)
LENGTH = 0.725
ANGLE = 0.5 * math.pi
#: the level the warning is set for
LEVEL = 0.01
FIELDS = (
    "h_over_L",
    "rate_over_omega1",
    "duration",
    "omega1",
    "paper_during",
    "paper_after",
    "exact_during",
    "exact_after",
    "error_during",
    "error_after",
    "paper_peak_over_L",
)


def config(h_over_l: float, rate: float, variant: str) -> dict:
    """The case of one map point (velocity drive)."""
    from spinbeam.analyses.modal import natural_frequencies

    beam = {"height": h_over_l * LENGTH}
    omega1 = float(
        natural_frequencies({"preset": "paper-hL0.10", "beam": beam}, count=1).frequencies[0]
    )
    duration = 1.875 * ANGLE / (rate * omega1)  # θ̇_max = 15/8 θ_f / t_c for the quintic
    period = 2.0 * math.pi / omega1
    t_end = duration + 2.0 * period
    dt = min(duration / 200.0, period / 64.0)
    model = {"variant": variant}
    simulation = {"t_end": t_end, "dt": dt}
    if variant == "exact":
        model["terms"] = 8
        simulation["rtol"] = 1e-7
    return {
        "preset": "paper-hL0.10",
        "beam": beam,
        "maneuver": {"profile": "quintic", "angle": ANGLE, "duration": duration},
        "model": model,
        "simulation": simulation,
    }


def point(h_over_l: float, rate: float) -> dict[str, float]:
    import spinbeam

    out: dict[str, float] = {"h_over_L": h_over_l, "rate_over_omega1": rate}
    for variant in ("paper", "exact"):
        cfg = config(h_over_l, rate, variant)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = spinbeam.run(cfg)
        s = r.summary()
        out["duration"] = cfg["maneuver"]["duration"]
        out[f"{variant}_during"] = s["peak_tip_deflection_during"] if r.ok else math.nan
        out[f"{variant}_after"] = s["peak_tip_deflection_after"] if r.ok else math.nan
    out["omega1"] = 1.875 * ANGLE / (rate * out["duration"])
    for window in ("during", "after"):
        exact = out[f"exact_{window}"]
        out[f"error_{window}"] = abs(out[f"paper_{window}"] - exact) / exact
    out["paper_peak_over_L"] = max(out["paper_during"], out["paper_after"]) / LENGTH
    return out


def compute() -> list[dict[str, float]]:
    rows = []
    for h in SLENDERNESS:
        for rate in RATES:
            row = point(h, rate)
            print(
                f"h/L = {h:g}, rate = {rate:g}: error during {row['error_during']:.3g}, "
                f"after {row['error_after']:.3g}",
                flush=True,
            )
            rows.append(row)
    from spinbeam.outputs.io import atomic_write

    DATA.mkdir(exist_ok=True)

    def write(path: Path) -> None:
        with path.open("w", newline="", encoding="utf-8") as f:
            writer = csv.DictWriter(f, fieldnames=FIELDS)
            writer.writeheader()
            for row in rows:
                writer.writerow({k: f"{row[k]:.10g}" for k in FIELDS})

    atomic_write(TABLE, write)
    return rows


def limit() -> float:
    """The default ``simulation.small_deflection_limit`` (what the page quotes)."""
    from spinbeam.inputs.case import SimulationOptions

    return float(SimulationOptions().small_deflection_limit)


def load() -> list[dict[str, float]]:
    with TABLE.open(encoding="utf-8") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def fit(rows: list[dict[str, float]]) -> tuple[float, float]:
    """``error ≈ C (w/L)²`` over the points with errors above 1e-4 (the worse of the two
    windows, against the paper model's own peak |w(L)|/L); returns ``C`` and the |w(L)|/L at
    which the error reaches :data:`LEVEL`."""
    x = np.array([r["paper_peak_over_L"] for r in rows])
    y = np.array([max(r["error_during"], r["error_after"]) for r in rows])
    keep = np.isfinite(y) & (y > 1e-4) & (x < 1.0)
    coefficient = float(np.exp(np.mean(np.log(y[keep]) - 2.0 * np.log(x[keep]))))
    # the threshold is set on the conservative side: the smallest w/L with an error ≥ LEVEL,
    # or the fit, whichever is smaller
    over = x[np.isfinite(y) & (y >= LEVEL)]
    threshold = math.sqrt(LEVEL / coefficient)
    if over.size:
        threshold = min(threshold, float(over.min()))
    return coefficient, threshold


def crossing(rows: list[dict[str, float]]) -> float:
    """The rate θ̇_max/ω₁ at which the error (worst over the slendernesses) reaches
    :data:`LEVEL`, by log-log interpolation between the map's rates."""
    worst = [
        max(max(r["error_during"], r["error_after"]) for r in rows if r["rate_over_omega1"] == q)
        for q in RATES
    ]
    for k in range(1, len(RATES)):
        if worst[k] >= LEVEL > worst[k - 1]:
            f = (math.log(LEVEL) - math.log(worst[k - 1])) / (
                math.log(worst[k]) - math.log(worst[k - 1])
            )
            return math.exp(
                math.log(RATES[k - 1]) + f * (math.log(RATES[k]) - math.log(RATES[k - 1]))
            )
    return math.nan


def figure(rows: list[dict[str, float]]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    coefficient, threshold = fit(rows)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10.5, 4.2), constrained_layout=True)
    for h in SLENDERNESS:
        sel = [r for r in rows if r["h_over_L"] == h]
        rates = [r["rate_over_omega1"] for r in sel]
        ax1.loglog(
            rates,
            [max(r["error_during"], r["error_after"]) for r in sel],
            "o-",
            label=f"h/L = {h:g}",
        )
    ax1.axhline(LEVEL, color="0.4", lw=0.8, ls="--")
    ax1.set_xlabel("maneuver rate θ̇_max / ω₁")
    ax1.set_ylabel("relative error of the paper model's peak |w(L)|")
    ax1.set_title("paper vs exact, quintic slews of π/2")
    ax1.legend(fontsize=8)
    x = np.array([r["paper_peak_over_L"] for r in rows])
    y = np.array([max(r["error_during"], r["error_after"]) for r in rows])
    ax2.loglog(x, y, "o", color="C0", label="map points")
    grid = np.logspace(np.log10(max(x.min(), 1e-4)), np.log10(x.max()), 50)
    ax2.loglog(grid, coefficient * grid**2, "-", color="C1", label=f"{coefficient:.3g} (w/L)²")
    ax2.axhline(LEVEL, color="0.4", lw=0.8, ls="--")
    ax2.axvline(threshold, color="C3", lw=1.0, label=f"warning at |w(L)| = {threshold:.3g} L")
    ax2.set_xlabel("peak |w(L)| / L of the paper model")
    ax2.set_ylabel("relative error")
    ax2.legend(fontsize=8)
    fig.savefig(FIGURE, dpi=110)
    plt.close(fig)


def page(rows: list[dict[str, float]]) -> str:
    coefficient, threshold = fit(rows)
    lines = [
        "# Where the paper's model stops being right",
        "",
        "<!-- generated by docs/large_deflection.py from docs/large-deflection/map.csv -->",
        "",
        "The paper's model (and every small-deflection variant) expands the strains to second",
        "order in the deformation and takes the axial force as the centrifugal tension of an",
        'inextensible beam. The geometrically exact variant (`variant = "exact"`, the planar',
        "Simo–Reissner beam, see [model.md](model.md)) makes neither assumption. This map runs",
        "both on the paper's beam, hub and tip body over the slenderness h/L and the maneuver",
        "rate θ̇_max/ω₁ (quintic rest-to-rest slews of π/2 under the velocity drive; ω₁ the first",
        "clamped frequency of each beam) and reports the relative error of the paper model's",
        "peak |w(L)| during and after the maneuver (the worse of the two).",
        "",
        "![paper vs exact](large-deflection/map.png)",
        "",
        "| h/L | " + " | ".join(f"θ̇/ω₁ = {r:g}" for r in RATES) + " |",
        "|---|" + "---|" * len(RATES),
    ]
    for h in SLENDERNESS:
        sel = {r["rate_over_omega1"]: r for r in rows if r["h_over_L"] == h}
        cells = []
        for rate in RATES:
            r = sel[rate]
            err = max(r["error_during"], r["error_after"])
            cells.append(f"{100 * err:.2g} % (w = {r['paper_peak_over_L']:.2g} L)")
        lines.append(f"| {h:g} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "What the map says:",
        "",
        f"* The error grows like the square of the deflection: error ≈ {coefficient:.3g} "
        "(w/L)², whatever the slenderness and rate that produced it, with w the paper model's",
        "  own peak |w(L)| (the terms the model drops are of second order in the deflection).",
        f"* The paper model is off by more than {100 * LEVEL:g} % once its peak |w(L)| passes "
        f"**{threshold:.3g} L**. The default of `simulation.small_deflection_limit` is that",
        f"  threshold rounded down, {limit():g} L: a run of a small-deflection variant whose tip",
        "  deflection exceeds it ends with a `SmallDeflectionWarning` that says so and points to",
        "  `exact`. (The earlier default, 0.1 L, was a guess; at 0.1 L the paper model is off",
        f"  by about {100 * coefficient * 0.01:.2g} %.)",
        "* In this family (the paper's beam with its height changed: the area, and so the mass",
        "  ratios, stay the same) the error depends on the rate θ̇_max/ω₁ alone: it passes "
        f"{100 * LEVEL:g} % at θ̇_max/ω₁ ≈ {crossing(rows):.2g} for every slenderness. What",
        "  slenderness changes is ω₁ (∝ h): the slender beam of the paper's captions",
        "  (h/L = 0.01, ω₁ = 30 rad/s) leaves the paper model's range at a peak hub rate of",
        f"  about {crossing(rows) * 30.0:.2g} rad/s, a tenth of the rate the paper's stiffer beam",
        "  (h/L = 0.1, ω₁ = 299 rad/s) can take.",
        "",
        *two_drives(),
        "Regenerate with `python docs/large_deflection.py` (about two minutes; "
        "`--two-drives` recomputes the second map).",
        "",
    ]
    return "\n".join(lines)


def two_drives() -> list[str]:
    """The page's section on the two-drive map: the command, its figure and its table,
    from the files the command wrote (docs/large-deflection/two-drives/)."""
    import xarray as xr

    text = (FULL / "stiffening.txt").read_text(encoding="utf-8").rstrip("\n").splitlines()
    head = next(i for i, line in enumerate(text) if line.startswith("drive "))
    summary = [line for line in text[:head] if line.strip()]
    data = xr.open_dataset(FULL / "stiffening.nc")
    status = data["status"].sel(drive="torque")
    diverged = np.asarray(status.values) == "paper: diverged"
    w1tc = np.asarray(data["omega1_tc"].values, dtype=float)
    slowest = float(w1tc[np.any(diverged, axis=0)].max()) if diverged.any() else math.nan
    exact_diverged = int(np.count_nonzero(np.char.find(np.asarray(data["status"].values, str),
                                                       "exact") >= 0))  # fmt: skip
    data.close()
    return [
        "## Both drives, every maneuver time, from one command",
        "",
        "The map above holds the maneuver to one family. `spinbeam stiffening-map` with",
        "`--variants paper,exact` maps the same error over the rate θ̇_max/ω₁ and the",
        "maneuver time ω₁t_c, for both drives, on any beam. On the paper's beam (h/L = 0.1,",
        "8 terms) over a 20 × 20 grid:",
        "",
        f"`{TWO_DRIVES}`",
        "",
        "![paper vs exact, both drives](large-deflection/two-drives/stiffening.png)",
        "",
        "What it printed (the rate ratio at which the paper model's peak |w(L)| is first off "
        "by 1 % and 5 %, for each drive, window and maneuver time; `—`: not on the grid):",
        "",
        "```text",
        *summary,
        "",
        *text[head:],
        "```",
        "",
        "What it says:",
        "",
        "* Under the velocity drive the map adds the maneuver time to the first map: the",
        "  paper model leaves 1 % at the lowest rates for maneuvers of a few first periods",
        "  (the lines above), where the beam deflects most for a given peak rate.",
        f"* Under the torque drive `paper` diverges in {int(diverged.sum())} of "
        f"{diverged.size} cases,",
        f"  the fastest maneuvers (ω₁t_c up to {slowest:.3g}: the crosses), where `exact`",
        f"  stays bounded ({exact_diverged} of its cases diverged): there the",
        "  small-deflection model of the free hub is no model of the beam at all.",
        "* After the maneuver the differences are large even at small rates: they are",
        "  differences of the residual vibration, which is small after a rest-to-rest",
        "  maneuver, so that a small absolute difference is a large relative one (as in",
        "  [stiffening.md](stiffening.md)); grey cells are those the map could not",
        "  resolve within its stated uncertainty.",
        "* Read the torque drive's small differences with care: under the open-loop torque",
        "  the two models differ by about 1.5e-3 of the peak even at 1 % of L of deflection",
        "  (converged in terms and tolerance, and growing like the square of the slew angle),",
        "  where the velocity drive and a PD law give 1e-4. That second-order difference of",
        "  the two free-hub models is not yet explained; differences at that level in the",
        "  torque panels are not evidence against either model.",
        "",
        "A worked control case, `examples/gravity_arm.py` (in the gallery): a slender arm",
        "raised against gravity by a PD law in 0.2 s, its tip swinging out to half its",
        "length, on both models; it prints how much the small-deflection model overestimates",
        "the peak deflection and the torque.",
        "",
        "To design a controller about a state such a run passes through (the arm held",
        "vertical under gravity and its loads, or the spin a maneuver reaches), linearise",
        "the exact beam there: `spinbeam.linearize(result, time=t)` or `spinbeam linearize",
        "--result run.npz --time T` ([control.md](control.md), about the state of a run).",
        "",
        "A smaller grid of your own beam runs in seconds:",
        "",
        "```bash",
        "spinbeam stiffening-map --preset paper-hL0.05 --variants paper,exact \\",
        "    --rate-ratio 0.1:0.4:2 --omega1-tc 2:5:2 --terms 8 --out my-map",
        "```",
        "",
    ]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--page", action="store_true", help="rewrite the page from stored data")
    parser.add_argument(
        "--two-drives", action="store_true", help="recompute the two-drive map, then the page"
    )
    args = parser.parse_args(argv)
    if args.two_drives:
        import shlex
        import subprocess

        subprocess.run(shlex.split(TWO_DRIVES), check=True, cwd=HERE.parent)
        args.page = True
    rows = load() if args.page else compute()
    figure(rows)
    PAGE.write_text(page(rows), encoding="utf-8")
    print(f"wrote {PAGE}; threshold {fit(rows)[1]:.4g} L")
    return 0


if __name__ == "__main__":
    sys.exit(main())

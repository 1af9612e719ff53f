"""Regenerate docs/stiffening.md: the stiffening maps of three beams and what they say.

    python docs/stiffening.py           # compute the maps (minutes on 2 cores), write the page
    python docs/stiffening.py --page    # rewrite the page from the stored maps (seconds)

The maps are stored in docs/stiffening/ (netCDF, with their figures); the page is written from
them, so that ``tests/test_stiffening.py`` can check that the page matches the data and that
points of the stored maps are what spinbeam computes today.
"""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DATA = HERE / "stiffening"
PAGE = HERE / "stiffening.md"

#: name, config, description
BEAMS = [
    (
        "paper-hL0.10",
        {"preset": "paper-hL0.10"},
        "the paper's stiffer beam (Table 1, h = 0.0725 m, h/L = 0.10)",
    ),
    (
        "paper-hL0.05",
        {"preset": "paper-hL0.05"},
        "the paper's slender beam (Table 1, h = 0.03625 m, h/L = 0.05)",
    ),
    (
        "slender-hL0.01",
        {"preset": "paper-hL0.10", "beam": {"height": 0.00725}},
        "a slender beam (h = 0.00725 m, h/L = 0.01, the ratio the paper's captions print; "
        "same tip body and hub)",
    ),
]
#: ω₁t_c columns of the threshold tables
COLUMNS = (3.0, 10.0, 30.0, 100.0)
#: |w(L)|/L beyond which the paper's model is off by more than 1 % (docs/large-deflection.md)
LIMIT = 0.15
LEVELS = (0.01, 0.05)
DRIVES = ("velocity", "torque")
WINDOWS = ("during", "after")


def compute() -> None:
    from spinbeam.studies.stiffening import stiffening_map

    DATA.mkdir(exist_ok=True)
    for name, config, _ in BEAMS:
        print(f"computing the map of {name} ...", flush=True)
        result = stiffening_map(config)
        result.dataset.attrs["case"] = name
        data = result.dataset.load()
        from spinbeam.outputs.io import atomic_write

        atomic_write(
            DATA / f"{name}.nc",
            lambda tmp, data=data: data.to_netcdf(tmp, engine="h5netcdf"),
        )
        result.plot(DATA / f"{name}.png")


def load(name: str):  # -> StiffeningMap
    import xarray as xr

    from spinbeam.inputs.config import load_config
    from spinbeam.studies.stiffening import StiffeningMap

    config = next(c for n, c, _ in BEAMS if n == name)
    with xr.open_dataset(DATA / f"{name}.nc", engine="h5netcdf") as ds:
        dataset = ds.load()
    return StiffeningMap(
        dataset=dataset, omega1=float(dataset.attrs["omega1_rad_s"]), case=load_config(config)
    )


def _fmt(value: float) -> str:
    return "—" if not math.isfinite(value) else f"{value:.2g}"


def _nearest(values: np.ndarray, target: float) -> int:
    return int(np.argmin(np.abs(np.log(values) - math.log(target))))


def _southwell(name: str) -> float:
    from spinbeam.analyses.modal import southwell

    config = next(c for n, c, _ in BEAMS if n == name)
    return float(southwell(config, count=1)[0])


def _frequency_rise_ratio(phi: float, rise: float) -> float:
    """Ω/ω₀ at which ω₁ = (1 + rise) ω₀ by ω₁² = ω₀² + φΩ²."""
    return math.sqrt(((1.0 + rise) ** 2 - 1.0) / phi)


def _lowest(rows: list[dict], drive: str, window: str, level: float, least: float) -> float:
    """The lowest threshold rate ratio over ω₁t_c ≥ ``least``."""
    values = [
        r[f"rate_ratio_{level:g}"]
        for r in rows
        if r["drive"] == drive
        and r["window"] == window
        and r["omega1_tc"] >= least
        and math.isfinite(r[f"rate_ratio_{level:g}"])
    ]
    return min(values) if values else math.nan


def _overshoot(name: str, ratio: float, w1tc: float, omega1: float) -> float:
    """Peak |θ̇| of the torque drive's free hub over the reference peak rate."""
    import spinbeam
    from spinbeam.inputs.config import case_to_dict, load_config
    from spinbeam.studies.stiffening import _case_config

    config = next(c for n, c, _ in BEAMS if n == name)
    base = case_to_dict(load_config(config))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", spinbeam.SmallDeflectionWarning)
        result = spinbeam.run(_case_config(base, "torque", "paper", omega1, ratio, w1tc))
    return float(np.max(np.abs(result.theta_dot)) / (ratio * omega1))


def paper_point(omega1: float) -> tuple[float, float]:
    from spinbeam.studies.stiffening import paper_point as point

    return point(omega1)


def _beam_section(name: str, description: str) -> tuple[list[str], dict]:
    m = load(name)
    ds = m.dataset
    w1tc = np.asarray(ds["omega1_tc"].values, dtype=float)
    rows = m.thresholds(LEVELS)
    lines = [
        f"### {name}: {description}",
        "",
        f"ω₁ = {m.omega1:.4g} rad/s. The paper's maneuver (π/2 in 0.1 s) sits at "
        f"θ̇_max/ω₁ = {1.875 * math.pi / 2 / 0.1 / m.omega1:.3g}, ω₁t_c = "
        f"{m.omega1 * 0.1:.3g}.",
        "",
        f"![stiffening map of {name}](stiffening/{name}.png)",
        "",
        "Rate ratio θ̇_max/ω₁ at which |linear − paper|/paper first exceeds 1 % / 5 % "
        "(— : not within the map, which stops at 1.5), at a few maneuver times:",
        "",
        "| drive | window | "
        + " | ".join(f"ω₁t_c ≈ {w1tc[_nearest(w1tc, c)]:.3g}" for c in COLUMNS)
        + " | lowest, ω₁t_c ≥ 3 |",
        "|---|---|" + "---|" * (len(COLUMNS) + 1),
    ]
    facts: dict = {"omega1": m.omega1}
    for drive in DRIVES:
        for window in WINDOWS:
            mine = [r for r in rows if r["drive"] == drive and r["window"] == window]
            cells = []
            for c in COLUMNS:
                r = mine[_nearest(w1tc, c)]
                cells.append(" / ".join(_fmt(r[f"rate_ratio_{lv:g}"]) for lv in LEVELS))
            lowest = [_lowest(rows, drive, window, lv, 3.0) for lv in LEVELS]
            facts[(drive, window)] = lowest
            facts[(drive, window, "long")] = [
                _lowest(rows, drive, window, lv, 30.0) for lv in LEVELS
            ]
            lines.append(
                f"| {drive} | {window} | "
                + " | ".join(cells)
                + f" | {' / '.join(_fmt(v) for v in lowest)} |"
            )
    # where the torque drive's lowest threshold during the maneuver lies, and the hub's rate there
    torque = [r for r in rows if r["drive"] == "torque" and r["window"] == "during"]
    first = min(
        (r for r in torque if r["omega1_tc"] >= 3.0 and math.isfinite(r["rate_ratio_0.01"])),
        key=lambda r: r["rate_ratio_0.01"],
    )
    facts["torque_low"] = (first["rate_ratio_0.01"], first["omega1_tc"])
    facts["overshoot"] = _overshoot(name, first["rate_ratio_0.01"], first["omega1_tc"], m.omega1)
    facts["paper_ratio"] = paper_point(m.omega1)[0]
    # the lowest rate ratio at which a short maneuver (ω₁t_c ≤ 10) leaves small deflection
    ratios = np.asarray(ds["rate_ratio"].values, dtype=float)
    big = np.asarray(ds["max_tip_over_length"].values, dtype=float)[:, :, w1tc <= 10.0] > LIMIT
    rows_big = np.flatnonzero(np.any(big, axis=(0, 2)))
    facts["large_from"] = float(ratios[rows_big[0]]) if rows_big.size else math.nan
    status = np.asarray(ds["status"].values)
    bad = {d: sum(str(v) != "ok" for v in status[i].ravel()) for i, d in enumerate(DRIVES)}
    large = np.asarray(ds["max_tip_over_length"].values, dtype=float)
    per_drive = ", ".join(f"{bad[d]} under the {d} drive" for d in DRIVES)
    lines += [
        "",
        f"Points of the {status[0].size} per drive where the `paper` variant diverged: "
        f"{per_drive}. Points beyond small-deflection theory (|w(L)| > {LIMIT:g} L, "
        f"hatched): {int(np.sum(large[0] > LIMIT))} under the velocity drive, "
        f"{int(np.sum(large[1] > LIMIT))} under the torque drive.",
        "",
    ]
    return lines, facts


def page() -> str:
    sections: list[str] = []
    facts = {}
    for name, _config, description in BEAMS:
        lines, f = _beam_section(name, description)
        sections += lines
        facts[name] = f
    phis = {name: _southwell(name) for name, _c, _d in BEAMS}
    southwell = []
    for name, _config, _description in BEAMS:
        phi = phis[name]
        vd = facts[name][("velocity", "during")]
        southwell.append(
            f"| {name} | {phi:.3f} | {_frequency_rise_ratio(phi, 0.01):.2f} | "
            f"{math.sqrt(0.01 / phi):.2f} / {math.sqrt(0.05 / phi):.2f} | "
            f"{_fmt(vd[0])} / {_fmt(vd[1])} |"
        )
    head = [
        "# How fast must it spin before stiffening matters?",
        "",
        "<!-- generated by docs/stiffening.py from the maps in docs/stiffening/; "
        "do not edit by hand -->",
        "",
        "The source paper (a study of the centrifugal stiffening of a rotating Timoshenko "
        "beam with a tip mass, *Structures in Space*, WIT Transactions on the Built "
        "Environment vol. 19, WIT Press, 1996) compares a *linear* model of a beam on a "
        "spinning hub with a *nonlinear* one that keeps the geometric stiffening from the "
        "centripetal tension, on two maneuvers, and leaves open how fast the hub must turn "
        "before the difference matters. One case at a time cannot answer that; a map over "
        "the two dimensionless numbers of a rest-to-rest maneuver can.",
        "",
        "## The answer",
        "",
    ]
    answer = _answer(facts, phis)
    method = [
        "",
        "## The map",
        "",
        "For a beam with first clamped (non-rotating) frequency ω₁, a quintic rest-to-rest "
        "maneuver is fixed by",
        "",
        "- the **rate ratio** θ̇_max/ω₁, the peak spin rate of the reference profile over "
        "the first frequency (0.01 to 1.5, 30 points, log spaced), and",
        "- the **maneuver time** ω₁t_c (1 to 100, 30 points, log spaced),",
        "",
        "with t_c = (ω₁t_c)/ω₁ and θ_f = (θ̇_max/ω₁)·ω₁t_c/1.875. Each point is simulated "
        "with the `linear` and `paper` variants, under both drives (the torque drive with "
        "M = μθ̈_ref, as in the paper), and the map shows the relative difference of the peak "
        "|w(L)|, (linear − paper)/paper, *during* the maneuver (t ≤ t_c) and *after* it "
        "(t_c < t ≤ t_c + 10 periods). Contours mark 1 %, 5 % and 10 %; hatching marks where "
        f"|w(L)| exceeds {LIMIT:g} L (beyond small-deflection theory: neither model is to be "
        "trusted there); × marks a point where a variant diverged.",
        "",
        "The differences are differences between two models, so the peaks must be far more "
        "accurate than they are. Every stored peak is the case's own summary, the number "
        "`spinbeam.run` gives: sampled finely enough for the modes that ring and refined "
        "between samples by the quintic Hermite interpolant of w(L), ẇ(L) and ẅ(L), it equals "
        "the peak of a run sampled 4000 times per first period to 1e-4 "
        "(`tests/test_stiffening.py`). Each difference carries its uncertainty (the "
        "sampling's budget of 1e-5 of each peak and the integration's error, twice rtol of the "
        "run's largest deflection); a difference whose uncertainty exceeds a tenth of it "
        "(or 1e-3) is left out, grey on the maps: below the numbers' accuracy, not a value "
        "to draw a contour through.",
        "",
        "Map a beam of your own on a coarse grid in seconds (a config file of the beam, "
        "here the paper's with another tip mass), or compare other variants:",
        "",
        "```bash",
        """printf 'preset = "paper-hL0.10"\\n[tip]\\nmass = 0.5\\n' > beam.toml""",
        "spinbeam stiffening-map --config beam.toml --rate-ratio 0.05:1:4 --omega1-tc 3:100:4 "
        "--out coarse-map",
        "```",
        "",
        "The maps above take the default grid (30 × 30 points, 3600 runs; the time is in the "
        "[benchmark table](../benchmarks/results.md)), and this page is written from them:",
        "",
        "```text",
        "spinbeam stiffening-map --preset paper-hL0.10 --out map",
        "python docs/stiffening.py",
        "```",
        "",
        "The folder receives `stiffening.nc` (the dataset: differences and their "
        "uncertainties, both variants' peaks, statuses), `stiffening.png` and `stiffening.txt` "
        "(the headline thresholds and the table for every ω₁t_c of the grid). An existing "
        "map folder is replaced only with `--force`.",
        "",
        "## The three beams",
        "",
    ]
    relation = [
        "## Relation to the Southwell coefficients",
        "",
        "[paper-results.md](paper-results.md) answers the question for the *frequency*: with "
        "the hub held at a constant rate Ω, ω₁² = ω₀² + φ₁Ω², so ω₁ has risen by 1 % at "
        "Ω/ω₀ = √(0.0201/φ₁). For the *peak deflection* during a maneuver the same "
        "coefficient gives the answer directly. The peak is an inertial load θ̈ on a beam of "
        "squared frequency ω₀² + φ₁θ̇², so stiffening lowers it by about φ₁(θ̇/ω₀)²: 1 % at "
        "θ̇/ω₀ = √(0.01/φ₁), 5 % at √(0.05/φ₁). The map reaches these values where the peak "
        "deflection occurs near the peak rate, and needs higher rates elsewhere:",
        "",
        "| beam | φ₁ (in-plane, clamped) | Ω/ω₀ for ω₁ +1 % | φ₁(θ̇/ω₀)² = 1 % / 5 % at θ̇/ω₀ | "
        "map, velocity, during: lowest 1 % / 5 % |",
        "|---|---|---|---|---|",
        *southwell,
        "",
        "After the maneuver the estimate does not apply: there the difference is in the state "
        "each model reaches at t_c, and the residual amplitude of a quintic maneuver has "
        "near-zeros at particular ω₁t_c, where a small absolute difference is a large "
        "relative one; those are the vertical stripes of the *after* panels.",
        "",
    ]
    return "\n".join(head + answer + method + sections + relation)


def _span_scalar(facts: dict, names: list[str], key: str) -> str:
    values = sorted(facts[n][key] for n in names if math.isfinite(facts[n][key]))
    if not values:
        return "—"
    low, high = _fmt(values[0]), _fmt(values[-1])
    return low if low == high else f"{low} to {high}"


def _spread(facts: dict, names: list[str], key: tuple) -> float:
    """How far apart the beams' lowest 1 % thresholds are (per cent of the smallest)."""
    values = [facts[n][key][0] for n in names if math.isfinite(facts[n][key][0])]
    return 100.0 * (max(values) / min(values) - 1.0) if values else math.nan


def _answer(facts: dict, phis: dict) -> list[str]:
    names = [n for n, _c, _d in BEAMS]

    def span(key: tuple, level: int) -> str:
        values = sorted({_fmt(facts[n][key][level]) for n in names}, key=float)
        return values[0] if len(values) == 1 else f"{values[0]} to {values[-1]}"

    phi = sorted(phis.values())
    low, ratio = facts[names[0]]["torque_low"]
    over = facts[names[0]]["overshoot"]
    return [
        "- **The peak deflection during the maneuver** (what the paper's figures compare) "
        "changes by about φ₁(θ̇_max/ω₁)², with φ₁ ≈ "
        f"{phi[0]:.2f} the in-plane Southwell coefficient. With the hub following the profile "
        "(velocity drive) the stiffened and linear models differ by 1 % from "
        f"θ̇_max/ω₁ = {span(('velocity', 'during'), 0)} and by 5 % from "
        f"{span(('velocity', 'during'), 1)}, at the least favourable maneuver times "
        "(ω₁t_c ≥ 3), and only at higher rates otherwise. **In the plane of rotation, "
        "stiffening starts to matter (1 %) when the hub's peak rate reaches "
        f"{span(('velocity', 'during'), 0)} of the beam's first frequency**, and it is a 5 % "
        f"effect from {span(('velocity', 'during'), 1)}. The paper's maneuvers, at "
        + " and ".join(f"{facts[n]['paper_ratio']:.2g}" for n in names[:2])
        + " of ω₁ on its two beams, are below that: its linear and nonlinear curves nearly "
        "coincide during the maneuver.",
        "- **The torque drive** (prescribed torque, free hub) gives similar thresholds for "
        f"long maneuvers (1 % from {span(('torque', 'during', 'long'), 0)} at ω₁t_c ≥ 30; "
        f"velocity drive: {span(('velocity', 'during', 'long'), 0)}). For short ones the "
        "light hub (the paper's I_h is 0.3 % of the beam's μ) overshoots the reference: at "
        f"ω₁t_c = {ratio:.3g} the 1 % difference appears at a reference rate ratio of "
        f"{low:.2g}, where the hub's actual peak rate is {over:.2g} times the reference's, "
        f"i.e. {low * over:.2g} of ω₁: the same rule, read with the rate the hub reaches.",
        "- **The residual vibration after the maneuver** is far more sensitive: 1 % "
        f"differences from θ̇_max/ω₁ = {span(('velocity', 'after'), 0)} (velocity drive) and "
        f"{span(('torque', 'after'), 0)} (torque drive), at the maneuver times where the "
        "residual is small. Both models ring alike after a rest-to-rest maneuver; they differ "
        "in the state each reaches at t_c, and a small residual is a small difference of "
        "large quantities. The paper's 'reversal in amplitude when the torque is removed' is "
        "this effect ([paper-results.md](paper-results.md)).",
        "- **Short, fast maneuvers** (ω₁t_c ≤ 10, from θ̇_max/ω₁ = "
        f"{_span_scalar(facts, names, 'large_from')}) "
        f"leave small-deflection theory (|w(L)| > {LIMIT:g} L, hatched) before stiffening "
        "changes the peak: there the question must be put to a geometrically exact model "
        "(`spinbeam stiffening-map --variants paper,exact`, [large-deflection.md]"
        "(large-deflection.md)).",
        "- **In these dimensionless terms the three beams agree** under the velocity drive, "
        "slender or not (their lowest 1 % thresholds during the maneuver differ by "
        f"{_spread(facts, names, ('velocity', 'during')):.0f} %); under the torque drive their "
        "hub-to-beam inertia ratios differ and the *after* thresholds move more.",
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--page", action="store_true", help="only rewrite the page")
    args = parser.parse_args()
    sys.path.insert(0, str(HERE.parent))
    if not args.page:
        compute()
    else:  # the figures too, from the stored maps
        for name, _config, _ in BEAMS:
            load(name).plot(DATA / f"{name}.png")
    PAGE.write_text(page() + "\n", encoding="utf-8")
    print(f"wrote {PAGE}")


if __name__ == "__main__":
    main()

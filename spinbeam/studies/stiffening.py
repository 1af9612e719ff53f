"""The stiffening map: how fast must the hub turn before geometric stiffening matters?

For a beam (any case: a preset, a config file or a dict), over a grid of the two
dimensionless parameters of a rest-to-rest maneuver,

* ``rate_ratio = θ̇_max / ω₁``, the peak spin rate over the first non-rotating frequency
  (hub clamped), and
* ``omega1_tc = ω₁ t_c``, the maneuver time in units of ``1/ω₁``,

the quintic maneuver with ``t_c = omega1_tc / ω₁`` and ``θ_f = rate_ratio · ω₁ t_c / 1.875``
(whose peak rate is ``rate_ratio · ω₁``) is simulated with two variants (``linear`` and
``paper`` by default; ``paper`` and ``exact`` map where small-deflection theory fails) under
both drives (the torque drive with ``M = μ θ̈_ref``, as in the paper). The map reports the
relative difference of the peak ``|w_L|``, ``(A − B)/B`` for the variants ``(A, B)``, during
the maneuver (``t ≤ t_c``) and after it (``t_c < t ≤ t_c + 10·2π/ω₁``).

Each peak is the case's own summary (:meth:`spinbeam.SimulationResult.summary`): the same
number :func:`spinbeam.run` gives for the same case, from a sampling chosen from the modes
that ring (not from the first period). Each difference has an uncertainty (from those of its
peaks: the sampling's budget and the integration's error, :data:`SAMPLING_UNCERTAINTY`,
:data:`INTEGRATION_UNCERTAINTY`); one whose uncertainty exceeds 10 % of it or 1e-3 is stored
as NaN (``resolved_*`` false) and drawn as unresolved. A point where a variant diverges or
fails is kept, with its status.

Sections of the base case that change what the map measures are left out, each with a note
(:attr:`StiffeningMap.notes`): ``[control]`` (the maneuver would become a reference),
``[loads]`` and ``[initial]``, and ``[damping]`` unless ``damping=True``.

Examples
--------
>>> from spinbeam.studies.stiffening import stiffening_map
>>> m = stiffening_map("paper-hL0.10", rate_ratios=[0.05, 1.0], omega1_tc=[10.0], workers=0)
>>> d = m.dataset["relative_difference_during"].sel(drive="velocity").values[:, 0]
>>> bool(abs(d[1]) > 0.01), bool(m.dataset["resolved_during"].sel(drive="velocity")[0, 0])
(True, True)
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from spinbeam.analyses.modal import natural_frequencies
from spinbeam.core.errors import ConfigError
from spinbeam.core.progress import Progress
from spinbeam.core.registry import VARIANTS
from spinbeam.core.version import __version__
from spinbeam.inputs.case import Case, SimulationOptions
from spinbeam.inputs.config import case_to_dict, load_config
from spinbeam.outputs.io import atomic_folder
from spinbeam.outputs.plotting import figure, save_figure
from spinbeam.outputs.provenance import record, to_json
from spinbeam.outputs.summary import PEAK_TOLERANCE
from spinbeam.studies.engine import check_scheduler, check_workers, map_batches
from spinbeam.studies.store import to_netcdf
from spinbeam.studies.study import MAX_CASES

if TYPE_CHECKING:
    import xarray

__all__ = [
    "DEFAULT_OMEGA1_TC",
    "DEFAULT_RATE_RATIOS",
    "DEFAULT_VARIANTS",
    "StiffeningMap",
    "paper_point",
    "stiffening_map",
]

DEFAULT_RATE_RATIOS = tuple(float(v) for v in np.geomspace(0.01, 1.5, 30))
DEFAULT_OMEGA1_TC = tuple(float(v) for v in np.geomspace(1.0, 100.0, 30))
DRIVES = ("velocity", "torque")
#: The variants compared by default: (A, B) for the difference (A − B)/B.
DEFAULT_VARIANTS = ("linear", "paper")
#: The uncertainty of a stored peak ``p`` of a run whose largest |w(L)| is ``P``:
#: ``SAMPLING_UNCERTAINTY · p`` from the sampling (the budget its step is chosen for, see
#: :func:`spinbeam.outputs.summary.peak_step`) and ``INTEGRATION_UNCERTAINTY · rtol · P`` from the
#: integration (its global error is of the order of rtol times the response's size: a small
#: residual after a large maneuver is known to that absolute accuracy, not to rtol of itself;
#: measured on map points against runs at rtol = 1e-11, tests/test_stiffening.py).
SAMPLING_UNCERTAINTY = 0.5 * PEAK_TOLERANCE
INTEGRATION_UNCERTAINTY = 2.0
#: A difference is unresolved when its uncertainty exceeds this share of it ...
RESOLVED_SHARE = 0.1
#: ... or this much in absolute terms.
RESOLVED_ABSOLUTE = 1e-3
#: Sections of a base case that change what the map measures: left out, with a note.
NEUTRALISED = {
    "control": "the map prescribes open-loop maneuvers (a feedback law would turn them into "
    "references)",
    "loads": "the map measures the response to the maneuver alone",
    "initial": "the map's maneuvers start at rest",
    "damping": "the map compares undamped responses unless asked (damping=True, --damping)",
}
#: Beyond this |w(L)|/L the small-deflection variants are off by more than 1 % (the default
#: ``simulation.small_deflection_limit``, measured in docs/large-deflection.md): hatched.
SMALL_DEFLECTION = float(SimulationOptions().small_deflection_limit)
#: The paper's maneuver: θ_f = π/2 in t_c = 0.1 s (peak rate 1.875 θ_f / t_c).
PAPER_ANGLE, PAPER_DURATION = math.pi / 2, 0.1
#: Output points per first period, or per maneuver time if that is shorter (the summaries'
#: peaks sample finer where the response rings in higher modes).
SAMPLES_PER_PERIOD = 16


def _base(config: str | Path | Mapping[str, Any] | Case) -> Case:
    return load_config(config)


def _grid(given: Any, key: str) -> np.ndarray:
    """``given`` as an increasing 1-D array of positive numbers, or a ConfigError on ``key``."""
    try:
        values = np.asarray(given, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(key, "one or more positive numbers", given) from None
    if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values) & (values > 0)):
        raise ConfigError(key, "one or more positive numbers", values.tolist())
    if np.any(np.diff(values) <= 0):
        raise ConfigError(key, "increasing values", values.tolist())
    return values


def _case_config(
    base: dict[str, Any], drive: str, variant: str, omega1: float, ratio: float, w1tc: float
) -> dict[str, Any]:
    tc = w1tc / omega1
    angle = ratio * omega1 * tc / 1.875
    period = 2.0 * math.pi / omega1
    config = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    config["model"] = {**base["model"], "drive": drive, "variant": variant}
    config["maneuver"] = {"profile": "quintic", "angle": angle, "duration": tc}
    t_end = tc + 10.0 * period
    config["simulation"] = {
        **base["simulation"],
        "t_end": t_end,
        "dt": min(period, tc) / SAMPLES_PER_PERIOD,
    }
    return config


@dataclass
class StiffeningMap:
    """The map (an xarray Dataset with dims drive, rate_ratio, omega1_tc), its beam, the
    variants compared and the notes on what was left out of the base case."""

    dataset: xarray.Dataset
    omega1: float
    case: Case
    variants: tuple[str, str] = DEFAULT_VARIANTS
    notes: list[str] = dataclasses.field(default_factory=list)

    def thresholds(self, levels: Sequence[float] = (0.01, 0.05)) -> list[dict[str, Any]]:
        """For each drive, window and ω₁t_c: the rate ratio at which ``|difference|`` first
        exceeds each level (log-interpolated between grid points; NaN if never). A value at
        the grid's lowest rate ratio means "at or below it" (``at_floor_{level}`` says so)."""
        rows = []
        ratios = np.asarray(self.dataset["rate_ratio"].values, dtype=float)
        for drive in DRIVES:
            for window in ("during", "after"):
                diff = self.dataset[f"relative_difference_{window}"].sel(drive=drive)
                for j, w1tc in enumerate(np.asarray(self.dataset["omega1_tc"].values, dtype=float)):
                    column = np.abs(np.asarray(diff.values[:, j], dtype=float))
                    row: dict[str, Any] = {
                        "drive": drive,
                        "window": window,
                        "omega1_tc": float(w1tc),
                    }
                    for level in levels:
                        value = _first_crossing(ratios, column, level)
                        row[f"rate_ratio_{level:g}"] = value
                        row[f"at_floor_{level:g}"] = bool(value == ratios[0])
                    rows.append(row)
        return rows

    def table(self, levels: Sequence[float] = (0.01, 0.05)) -> str:
        """The thresholds as an aligned text table (``≤ x``: at or below the grid's floor,
        ``—``: not reached on the grid)."""
        head = f"{'drive':<9} {'window':<7} {'ω₁t_c':>8}" + "".join(
            f" {'ratio @ ' + format(100 * lv, 'g') + ' %':>14}" for lv in levels
        )
        lines = [head]
        for r in self.thresholds(levels):
            line = f"{r['drive']:<9} {r['window']:<7} {r['omega1_tc']:>8.3g}"
            for lv in levels:
                line += f" {_threshold_text(r[f'rate_ratio_{lv:g}'], r[f'at_floor_{lv:g}']):>14}"
            lines.append(line)
        return "\n".join(lines)

    def headline(self, level: float = 0.01) -> str:
        """The answer in one line per drive and window: the lowest rate ratio over the grid's
        maneuver times at which the difference exceeds ``level``."""
        a, b = self.variants
        lines = [
            f"{self.case.name or 'case'}: ω₁ = {self.omega1:.6g} rad/s; {a} against {b}, "
            f"{self.dataset['status'].size} points per variant; |({a} − {b})/{b}| of the peak "
            f"|w(L)| exceeds {100 * level:g} % from θ̇_max/ω₁ ="
        ]
        rows = self.thresholds((level,))
        for drive in DRIVES:
            for window in ("during", "after"):
                values = [
                    (r[f"rate_ratio_{level:g}"], r[f"at_floor_{level:g}"], r["omega1_tc"])
                    for r in rows
                    if r["drive"] == drive and r["window"] == window
                ]
                found = [v for v in values if math.isfinite(v[0])]
                if not found:
                    text = "— (not on the grid)"
                else:
                    lowest = min(found, key=lambda v: v[0])
                    text = f"{_threshold_text(lowest[0], lowest[1])} (at ω₁t_c = {lowest[2]:.3g})"
                lines.append(f"  {drive} drive, {window} the maneuver: {text}")
        return "\n".join(lines)

    def plot(self, path: str | Path | None = None) -> Any:
        """One panel per drive and window: ``|difference|`` with contours at 1, 5 and 10 %, the
        unresolved points shaded, and the paper's maneuver (π/2 in 0.1 s) on this beam
        marked; a grid with one value along an axis is drawn as curves along the other.
        Returns the figure (saved if ``path``)."""
        ratios = np.asarray(self.dataset["rate_ratio"].values, dtype=float)
        w1tc = np.asarray(self.dataset["omega1_tc"].values, dtype=float)
        fig, _ = figure(10.0, 7.6)
        fig.clear()
        axes = fig.subplots(2, 2, sharex=True, sharey=ratios.size > 1 and w1tc.size > 1)
        a, b = self.variants
        if ratios.size == 1 or w1tc.size == 1:
            self._plot_lines(axes, ratios, w1tc)
        else:
            self._plot_maps(fig, axes, ratios, w1tc)
        name = self.case.name or "case"
        fig.suptitle(
            f"Where {a} and {b} part ways: {name}, ω₁ = {self.omega1:.4g} rad/s "
            f"(hatched: |w(L)| > {SMALL_DEFLECTION:g} L, beyond small-deflection theory; "
            "×: diverged; grey: unresolved)",
            fontsize="medium",
        )
        if path is not None:
            save_figure(fig, path, provenance=record(self.case, what="spinbeam stiffening map"))
        return fig

    def _panels(self) -> Iterator[tuple[int, int, str, str]]:
        for i, drive in enumerate(DRIVES):
            for j, window in enumerate(("during", "after")):
                yield i, j, drive, window

    def _plot_lines(self, axes: Any, ratios: np.ndarray, w1tc: np.ndarray) -> None:
        along_ratio = ratios.size > 1
        x = ratios if along_ratio else w1tc
        a, b = self.variants
        for i, j, drive, window in self._panels():
            ax = axes[i, j]
            diff = np.asarray(
                self.dataset[f"relative_difference_{window}"].sel(drive=drive).values, dtype=float
            )
            y = np.abs(diff[:, 0] if along_ratio else diff[0, :])
            ax.plot(x, y, "o-", color="C0", ms=3)
            for level, colour in ((0.01, "0.5"), (0.05, "orange"), (0.1, "red")):
                ax.axhline(level, color=colour, lw=0.8, ls=":")
            ax.set_xscale("log")
            if np.any(np.isfinite(y) & (y > 0)):
                ax.set_yscale("log")
            fixed = (f"ω₁t_c = {w1tc[0]:.3g}" if along_ratio
                     else f"θ̇_max/ω₁ = {ratios[0]:.3g}")  # fmt: skip
            ax.set_title(f"{drive} drive, {window} the maneuver ({fixed})", fontsize="small")
            if i == 1:
                ax.set_xlabel("θ̇_max / ω₁" if along_ratio else "ω₁ t_c")
            if j == 0:
                ax.set_ylabel(f"|{a} − {b}| / {b}, peak |w(L)|")
            ax.grid(True, which="both", lw=0.3)

    def _plot_maps(self, fig: Any, axes: Any, ratios: np.ndarray, w1tc: np.ndarray) -> None:
        from matplotlib.colors import LogNorm  # optional

        norm = LogNorm(vmin=1e-5, vmax=1.0)
        mesh = None
        a, b = self.variants
        for i, j, drive, window in self._panels():
            ax = axes[i, j]
            diff = np.abs(
                np.asarray(
                    self.dataset[f"relative_difference_{window}"].sel(drive=drive).values,
                    dtype=float,
                )
            )
            resolved = np.asarray(self.dataset[f"resolved_{window}"].sel(drive=drive).values)
            status = np.asarray(self.dataset["status"].sel(drive=drive).values)
            bad = np.array([[str(v) != "ok" for v in row] for row in status])
            shown = np.clip(np.where(np.isfinite(diff), diff, np.nan), 1e-5, 1.0)
            mesh = ax.pcolormesh(w1tc, ratios, shown, norm=norm, shading="nearest", cmap="viridis")
            unresolved = ~resolved & ~bad
            if np.any(unresolved):
                ax.pcolormesh(
                    w1tc, ratios, np.where(unresolved, 1.0, np.nan), shading="nearest",
                    cmap="Greys", vmin=0.0, vmax=4.0,
                )  # fmt: skip
            if np.any(np.isfinite(diff)):
                # contours of the resolved values only: unresolved points are below them
                field = np.where(np.isfinite(diff), diff, 0.0)
                field = np.where(bad, 1.0, field)
                contour = ax.contour(
                    w1tc, ratios, field, levels=[0.01, 0.05, 0.1],
                    colors=["w", "orange", "red"], linewidths=1.0,
                )  # fmt: skip
                ax.clabel(contour, fmt={0.01: "1 %", 0.05: "5 %", 0.1: "10 %"}, fontsize="small")
            large = np.asarray(
                self.dataset["max_tip_over_length"].sel(drive=drive).values, dtype=float
            )
            if np.any(large > SMALL_DEFLECTION):
                ax.contourf(
                    w1tc, ratios, large, levels=[SMALL_DEFLECTION, np.inf], colors="none",
                    hatches=["///"],
                )  # fmt: skip
                ax.contour(
                    w1tc, ratios, large, levels=[SMALL_DEFLECTION], colors="0.5", linewidths=0.6
                )
            if np.any(bad):
                yy, xx = np.nonzero(bad)
                ax.plot(w1tc[xx], ratios[yy], "x", color="0.3", ms=3, label="diverged or failed")
            rr, wt = paper_point(self.omega1)
            ax.plot(wt, rr, "*", color="magenta", ms=10)
            ax.annotate(
                "the paper's maneuver", (wt, rr), textcoords="offset points", xytext=(5, 5),
                fontsize="x-small", color="magenta",
            )  # fmt: skip
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_title(f"{drive} drive, {window} the maneuver", fontsize="small")
            if i == 1:
                ax.set_xlabel("ω₁ t_c (maneuver time × first frequency)")
            if j == 0:
                ax.set_ylabel("θ̇_max / ω₁ (peak rate / first frequency)")
        assert mesh is not None
        fig.colorbar(mesh, ax=axes, label=f"|{a} − {b}| / {b}, peak |w(L)|", shrink=0.8)

    def save(self, folder: str | Path, *, force: bool = False) -> list[Path]:
        """Write ``stiffening.nc``, ``stiffening.png`` and ``stiffening.txt`` to ``folder``
        (replaced as a whole: see :func:`spinbeam.outputs.io.atomic_folder`; ``force`` replaces a
        folder that holds other files too)."""
        out = Path(folder)
        data = self.dataset.load()
        names = ["stiffening.nc", "stiffening.png", "stiffening.txt"]

        info = record(self.case, what="spinbeam stiffening map")
        data.attrs["spinbeam_version"] = info["spinbeam_version"]
        data.attrs["config"] = to_json(info.get("config", {}))
        text = "\n".join([*self.notes, self.headline(), "", self.table()]) + "\n"

        def write(tmp: Path) -> None:
            to_netcdf(data, tmp / names[0])
            self.plot(tmp / names[1])
            (tmp / names[2]).write_text(text, encoding="utf-8")

        atomic_folder(out, write, force=force)
        return [out / name for name in names]


def _threshold_text(value: float, at_floor: bool) -> str:
    if not math.isfinite(value):
        return "—"
    return f"≤ {value:.3g}" if at_floor else f"{value:.3g}"


def paper_point(omega1: float) -> tuple[float, float]:
    """(rate_ratio, ω₁t_c) of the paper's maneuver (θ_f = π/2 in t_c = 0.1 s) on a beam
    whose first clamped frequency is ``omega1``."""
    rate = 1.875 * PAPER_ANGLE / PAPER_DURATION
    return rate / omega1, omega1 * PAPER_DURATION


def _first_crossing(x: np.ndarray, y: np.ndarray, level: float) -> float:
    above = np.flatnonzero(np.isfinite(y) & (y > level))
    if above.size == 0:
        return math.nan
    k = int(above[0])
    if k == 0 or not np.isfinite(y[k - 1]):
        return float(x[k])
    y0, y1 = max(y[k - 1], 1e-300), y[k]
    f = (math.log(level) - math.log(y0)) / (math.log(y1) - math.log(y0))
    return float(math.exp(math.log(x[k - 1]) + f * (math.log(x[k]) - math.log(x[k - 1]))))


def _neutralised(case: Case, damping: bool) -> tuple[Case, list[str]]:
    """``case`` without the sections that change what the map measures, and a note each."""
    notes = []
    drop: dict[str, Any] = {}
    for section, why in NEUTRALISED.items():
        if getattr(case, section) is not None and not (section == "damping" and damping):
            drop[section] = None
            notes.append(f"[{section}] of the base case is left out: {why}")
    return (dataclasses.replace(case, **drop) if drop else case), notes


def stiffening_map(
    config: str | Path | Mapping[str, Any] | Case,
    *,
    rate_ratios: Sequence[float] = DEFAULT_RATE_RATIOS,
    omega1_tc: Sequence[float] = DEFAULT_OMEGA1_TC,
    variants: Sequence[str] = DEFAULT_VARIANTS,
    damping: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    batch: int = 32,
    max_cases: int = MAX_CASES,
    quiet: bool = True,
    progress: Callable[[int, int], Any] | None = None,
    oversubscribe: bool = False,
) -> StiffeningMap:
    """Compute the stiffening map of a beam (see the module docstring).

    Parameters
    ----------
    config
        The beam: a :class:`~spinbeam.Case`, a preset name, a TOML path or a config dict
        (its maneuver, drive and variant are the map's own).
    rate_ratios, omega1_tc
        The grid: increasing positive values of ``θ̇_max/ω₁`` and ``ω₁ t_c``.
    variants
        ``(A, B)``: the map holds ``(A − B)/B`` of the peaks (default ``linear`` against
        ``paper``; ``("paper", "exact")`` maps the error of small-deflection theory).
    damping
        Keep the base case's ``[damping]`` (left out by default).
    workers, scheduler, oversubscribe
        Where the cases run, as for :func:`spinbeam.sweep`.
    batch
        Cases per task.
    max_cases
        Refuse a map of more cases than this (every point is two variants × two drives).
    quiet, progress
        Progress on stderr unless ``quiet``; or ``progress(done, total)`` instead.

    Returns
    -------
    StiffeningMap
        The map (an xarray Dataset), the beam's ω₁, the case and the notes.
    """
    import xarray as xr  # optional

    workers = check_workers(workers, oversubscribe=oversubscribe)
    check_scheduler(scheduler)
    if isinstance(batch, bool) or not isinstance(batch, int) or batch < 1:
        raise ConfigError("batch", "a whole number of cases of at least 1", batch)
    for name, flag in (("damping", damping), ("quiet", quiet)):
        if not isinstance(flag, bool):
            raise ConfigError(name, "True or False", flag)
    if progress is not None and not callable(progress):
        raise ConfigError("progress", "a function progress(done, total), or None", progress)
    pair = _variants(variants)
    ratios = _grid(rate_ratios, "--rate-ratio")
    times = _grid(omega1_tc, "--omega1-tc")
    total = len(DRIVES) * len(pair) * ratios.size * times.size
    if isinstance(max_cases, bool) or not isinstance(max_cases, int) or max_cases < 1:
        raise ConfigError("max_cases", "a whole number of at least 1", max_cases)
    if total > max_cases:
        raise ConfigError(
            "--rate-ratio",
            f"a map of at most {max_cases} cases (2 drives × 2 variants × the grid; raise the "
            "limit with --max-cases)",
            f"{total} cases",
        )
    case, notes = _neutralised(load_config(config), damping)
    if case.model.bending != "in-plane":
        raise ConfigError(
            "model.bending",
            "'in-plane' for a stiffening map (the hub's rotation does not excite out-of-plane "
            "bending: every peak would be zero)",
            case.model.bending,
        )
    omega1 = float(natural_frequencies(case, count=1).frequencies[0])
    base = case_to_dict(case)
    rtol = case.simulation.rtol
    grid = [
        (d, v, i, j)
        for d in DRIVES
        for v in pair
        for i in range(ratios.size)
        for j in range(times.size)
    ]
    configs = [_case_config(base, d, v, omega1, ratios[i], times[j]) for d, v, i, j in grid]
    shape = (len(DRIVES), ratios.size, times.size)
    peaks = {(w, v): np.full(shape, np.nan) for w in ("during", "after") for v in pair}
    errors = {(w, v): np.full(shape, np.nan) for w in ("during", "after") for v in pair}
    largest = np.zeros(shape)
    status = np.full(shape, "ok", dtype=object)
    batches = [configs[k : k + batch] for k in range(0, len(configs), batch)]
    counter = Progress("spinbeam stiffening-map", total, quiet=quiet, callback=progress)

    def done(index: int, outcomes: list[Any]) -> None:
        for offset, outcome in enumerate(outcomes):
            d, v, i, j = grid[index * batch + offset]
            di = DRIVES.index(d)
            if outcome.status == "ok":
                values = outcome.values
                floor = INTEGRATION_UNCERTAINTY * rtol * values["peak_tip_deflection"]
                for window in ("during", "after"):
                    p = values[f"peak_tip_deflection_{window}"]
                    peaks[(window, v)][di, i, j] = p
                    errors[(window, v)][di, i, j] = SAMPLING_UNCERTAINTY * p + floor
                largest[di, i, j] = max(largest[di, i, j], values["max_tip_over_length"])
            else:
                previous = status[di, i, j]
                note = f"{v}: {outcome.status}"
                status[di, i, j] = note if previous == "ok" else f"{previous}; {note}"
        counter.update(len(outcomes))

    try:
        map_batches(
            batches,
            done,
            workers=workers,
            scheduler=scheduler,
        )
    finally:
        counter.close()
    dims = ("drive", "rate_ratio", "omega1_tc")
    data: dict[str, Any] = {}
    other, reference = pair
    for window in ("during", "after"):
        a, b = peaks[(window, other)], peaks[(window, reference)]
        da, db = errors[(window, other)], errors[(window, reference)]
        with np.errstate(invalid="ignore", divide="ignore"):
            difference = (a - b) / b
            uncertainty = (da + np.abs(a / b) * db) / np.abs(b)
        unresolved = np.isfinite(difference) & (
            (uncertainty > RESOLVED_SHARE * np.abs(difference)) | (uncertainty > RESOLVED_ABSOLUTE)
        )
        data[f"relative_difference_{window}"] = (
            dims,
            np.where(unresolved, np.nan, difference),
            {"units": "1", "long_name": f"({other} − {reference})/{reference}, peak |w(L)| "
             f"{window} the maneuver (NaN: unresolved or not computed)"},
        )  # fmt: skip
        data[f"uncertainty_{window}"] = (dims, uncertainty, {"units": "1"})
        data[f"resolved_{window}"] = (dims, np.isfinite(difference) & ~unresolved)
        for variant in pair:
            data[f"peak_{window}_{variant}"] = (dims, peaks[(window, variant)], {"units": "m"})
    data["max_tip_over_length"] = (
        dims,
        largest,
        {"units": "1", "long_name": "largest |w(L)|/L of the two variants"},
    )
    data["status"] = (dims, status)
    dataset = xr.Dataset(
        data,
        coords={
            "drive": ("drive", np.array(DRIVES, dtype=object)),
            "rate_ratio": ("rate_ratio", ratios, {"long_name": "θ̇_max / ω₁", "units": "1"}),
            "omega1_tc": ("omega1_tc", times, {"long_name": "ω₁ t_c", "units": "1"}),
        },
        attrs={
            "title": "spinbeam stiffening map",
            "spinbeam_version": __version__,
            "omega1_rad_s": omega1,
            "case": case.name,
            "variants": f"{other},{reference}",
            "definition": f"relative difference ({other} − {reference})/{reference} of the "
            "peak |w(L)|; during: t ≤ t_c; after: t_c < t ≤ t_c + 10·2π/ω₁; NaN where the "
            "difference is unresolved (its uncertainty over "
            f"{RESOLVED_SHARE:g} of it or over {RESOLVED_ABSOLUTE:g}) or not computed",
            "notes": "; ".join(notes),
        },
    )
    return StiffeningMap(
        dataset=dataset, omega1=omega1, case=case, variants=(other, reference), notes=notes
    )


def _variants(given: Any) -> tuple[str, str]:
    """Two different registered variant names, or a ConfigError on ``variants``."""
    if isinstance(given, str) or not isinstance(given, Sequence) or len(given) != 2:
        raise ConfigError("variants", "two variant names (A, B)", given)
    a, b = (VARIANTS.get(v) and v for v in given)
    if a == b:
        raise ConfigError("variants", "two different variants", list(given))
    return str(a), str(b)

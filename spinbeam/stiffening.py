"""The stiffening map: how fast must the hub turn before geometric stiffening matters?

For a beam (any case: a preset, a config file or a dict), over a grid of the two
dimensionless parameters of a rest-to-rest maneuver,

* ``rate_ratio = θ̇_max / ω₁``, the peak spin rate over the first non-rotating frequency
  (hub clamped), and
* ``omega1_tc = ω₁ t_c``, the maneuver time in units of ``1/ω₁``,

the quintic maneuver with ``t_c = omega1_tc / ω₁`` and ``θ_f = rate_ratio · ω₁ t_c / 1.875``
(whose peak rate is ``rate_ratio · ω₁``) is simulated with the ``linear`` and the ``paper``
variants under both drives (the torque drive with ``M = μ θ̈_ref``, as in the paper). The map
reports the relative difference of the peak ``|w_L|``, ``(linear − paper)/paper``, during the
maneuver (``t ≤ t_c``) and after it (``t_c < t ≤ t_c + 10·2π/ω₁``). A point where a variant
diverges or fails is kept, with its status.

Examples
--------
>>> from spinbeam.stiffening import stiffening_map
>>> m = stiffening_map("paper-hL0.10", rate_ratios=[0.05, 1.0], omega1_tc=[30.0], workers=0)
>>> bool(abs(m.dataset["relative_difference_during"].sel(drive="velocity").values[0, 0]) < 0.01)
True
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from spinbeam.config import case_to_dict, load_config
from spinbeam.errors import ConfigError
from spinbeam.inputs import Case, SimulationOptions
from spinbeam.io import atomic_folder
from spinbeam.modal import natural_frequencies
from spinbeam.plotting import figure, save_figure
from spinbeam.presets import preset_names
from spinbeam.provenance import record, to_json
from spinbeam.studies.engine import check_workers, default_workers, map_batches
from spinbeam.studies.store import to_netcdf
from spinbeam.summary import peak
from spinbeam.version import __version__

if TYPE_CHECKING:
    import xarray

__all__ = [
    "DEFAULT_OMEGA1_TC",
    "DEFAULT_RATE_RATIOS",
    "StiffeningMap",
    "paper_point",
    "stiffening_map",
]

DEFAULT_RATE_RATIOS = tuple(float(v) for v in np.geomspace(0.01, 1.5, 30))
DEFAULT_OMEGA1_TC = tuple(float(v) for v in np.geomspace(1.0, 100.0, 30))
DRIVES = ("velocity", "torque")
VARIANTS = ("linear", "paper")
#: Beyond this |w(L)|/L the small-deflection variants are off by more than 1 % (the default
#: ``simulation.small_deflection_limit``, measured in docs/large-deflection.md): hatched.
SMALL_DEFLECTION = float(SimulationOptions().small_deflection_limit)
#: The paper's maneuver: θ_f = π/2 in t_c = 0.1 s (peak rate 1.875 θ_f / t_c).
PAPER_ANGLE, PAPER_DURATION = math.pi / 2, 0.1
SAMPLES_PER_PERIOD = 64


def _base(config: str | Path | Mapping[str, Any] | Case) -> Case:
    if isinstance(config, Case):
        return config
    if isinstance(config, str) and config in preset_names():
        return load_config({"preset": config})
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
        "dt": period / SAMPLES_PER_PERIOD,
    }
    return config


@dataclass
class StiffeningMap:
    """The map (an xarray Dataset with dims drive, rate_ratio, omega1_tc) and its beam."""

    dataset: xarray.Dataset
    omega1: float
    case: Case

    def thresholds(self, levels: Sequence[float] = (0.01, 0.05)) -> list[dict[str, Any]]:
        """For each drive, window and ω₁t_c: the rate ratio at which |difference| first
        exceeds each level (log-interpolated between grid points; NaN if never)."""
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
                        row[f"rate_ratio_{level:g}"] = _first_crossing(ratios, column, level)
                    rows.append(row)
        return rows

    def table(self, levels: Sequence[float] = (0.01, 0.05)) -> str:
        """The thresholds as an aligned text table."""
        head = f"{'drive':<9} {'window':<7} {'ω₁t_c':>8}" + "".join(
            f" {'ratio @ ' + format(100 * lv, 'g') + ' %':>14}" for lv in levels
        )
        lines = [head]
        for r in self.thresholds(levels):
            line = f"{r['drive']:<9} {r['window']:<7} {r['omega1_tc']:>8.3g}"
            for lv in levels:
                value = r[f"rate_ratio_{lv:g}"]
                line += f" {'—' if not math.isfinite(value) else format(value, '.3g'):>14}"
            lines.append(line)
        return "\n".join(lines)

    def plot(self, path: str | Path | None = None) -> Any:
        """One panel per drive and window: |difference| with contours at 1, 5 and 10 %, and
        the paper's maneuver (π/2 in 0.1 s) on this beam marked. Returns the figure (saved
        if ``path``)."""
        fig, _ = figure(10.0, 7.6)
        fig.clear()
        axes = fig.subplots(2, 2, sharex=True, sharey=True)
        ratios = np.asarray(self.dataset["rate_ratio"].values, dtype=float)
        w1tc = np.asarray(self.dataset["omega1_tc"].values, dtype=float)
        from matplotlib.colors import LogNorm  # optional

        norm = LogNorm(vmin=1e-5, vmax=1.0)
        mesh = None
        for i, drive in enumerate(DRIVES):
            for j, window in enumerate(("during", "after")):
                ax = axes[i, j]
                diff = np.abs(
                    np.asarray(
                        self.dataset[f"relative_difference_{window}"].sel(drive=drive).values,
                        dtype=float,
                    )
                )
                shown = np.clip(np.where(np.isfinite(diff), diff, np.nan), 1e-5, 1.0)
                mesh = ax.pcolormesh(
                    w1tc, ratios, shown, norm=norm, shading="nearest", cmap="viridis"
                )
                contour = ax.contour(
                    w1tc,
                    ratios,
                    np.nan_to_num(diff, nan=1.0),
                    levels=[0.01, 0.05, 0.1],
                    colors=["w", "orange", "red"],
                    linewidths=1.0,
                )
                ax.clabel(contour, fmt={0.01: "1 %", 0.05: "5 %", 0.1: "10 %"}, fontsize="small")
                large = np.asarray(
                    self.dataset["max_tip_over_length"].sel(drive=drive).values, dtype=float
                )
                if np.any(large > SMALL_DEFLECTION):
                    ax.contourf(
                        w1tc,
                        ratios,
                        large,
                        levels=[SMALL_DEFLECTION, np.inf],
                        colors="none",
                        hatches=["///"],
                    )
                    ax.contour(
                        w1tc, ratios, large, levels=[SMALL_DEFLECTION], colors="0.5", linewidths=0.6
                    )
                status = np.asarray(self.dataset["status"].sel(drive=drive).values)
                bad = np.array([[str(v) != "ok" for v in row] for row in status])
                if np.any(bad):
                    yy, xx = np.nonzero(bad)
                    ax.plot(
                        w1tc[xx], ratios[yy], "x", color="0.3", ms=3, label="diverged or failed"
                    )
                rr, wt = paper_point(self.omega1)
                ax.plot(wt, rr, "*", color="magenta", ms=10)
                ax.annotate(
                    "the paper's maneuver",
                    (wt, rr),
                    textcoords="offset points",
                    xytext=(5, 5),
                    fontsize="x-small",
                    color="magenta",
                )
                ax.set_xscale("log")
                ax.set_yscale("log")
                ax.set_title(f"{drive} drive, {window} the maneuver", fontsize="small")
                if i == 1:
                    ax.set_xlabel("ω₁ t_c (maneuver time × first frequency)")
                if j == 0:
                    ax.set_ylabel("θ̇_max / ω₁ (peak rate / first frequency)")
        assert mesh is not None
        fig.colorbar(mesh, ax=axes, label="|linear − paper| / paper, peak |w(L)|", shrink=0.8)
        name = self.case.name or "case"
        fig.suptitle(
            f"Where geometric stiffening matters: {name}, ω₁ = {self.omega1:.4g} rad/s "
            f"(hatched: |w(L)| > {SMALL_DEFLECTION:g} L, beyond small-deflection theory; "
            "×: diverged)",
            fontsize="medium",
        )
        if path is not None:
            save_figure(fig, path, provenance=record(self.case, what="spinbeam stiffening map"))
        return fig

    def save(self, folder: str | Path) -> list[Path]:
        """Write ``stiffening.nc``, ``stiffening.png`` and ``stiffening.txt`` to ``folder``
        (replaced as a whole: see :func:`spinbeam.io.atomic_folder`)."""
        out = Path(folder)
        data = self.dataset.load()
        names = ["stiffening.nc", "stiffening.png", "stiffening.txt"]

        info = record(self.case, what="spinbeam stiffening map")
        data.attrs["spinbeam_version"] = info["spinbeam_version"]
        data.attrs["config"] = to_json(info.get("config", {}))

        def write(tmp: Path) -> None:
            to_netcdf(data, tmp / names[0])
            self.plot(tmp / names[1])
            (tmp / names[2]).write_text(self.table() + "\n", encoding="utf-8")

        atomic_folder(out, write)
        return [out / name for name in names]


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


def stiffening_map(
    config: str | Path | Mapping[str, Any] | Case,
    *,
    rate_ratios: Sequence[float] = DEFAULT_RATE_RATIOS,
    omega1_tc: Sequence[float] = DEFAULT_OMEGA1_TC,
    workers: int | None = None,
    scheduler: str | None = None,
    batch: int = 32,
) -> StiffeningMap:
    """Compute the stiffening map of a beam (see the module docstring)."""
    import xarray as xr  # optional

    check_workers(workers)
    if isinstance(batch, bool) or not isinstance(batch, int) or batch < 1:
        raise ConfigError("batch", "a whole number of cases of at least 1", batch)
    ratios = _grid(rate_ratios, "--rate-ratio")
    times = _grid(omega1_tc, "--omega1-tc")
    case = _base(config)
    omega1 = float(natural_frequencies(case, count=1).frequencies[0])
    base = case_to_dict(case)
    grid = [
        (d, v, i, j)
        for d in DRIVES
        for v in VARIANTS
        for i in range(ratios.size)
        for j in range(times.size)
    ]
    configs = [_case_config(base, d, v, omega1, ratios[i], times[j]) for d, v, i, j in grid]
    shape = (len(DRIVES), ratios.size, times.size)
    peaks = {(w, v): np.full(shape, np.nan) for w in ("during", "after") for v in VARIANTS}
    largest = np.zeros(shape)
    status = np.full(shape, "ok", dtype=object)
    batches = [configs[k : k + batch] for k in range(0, len(configs), batch)]

    def done(index: int, outcomes: list[Any]) -> None:
        for offset, outcome in enumerate(outcomes):
            d, v, i, j = grid[index * batch + offset]
            di = DRIVES.index(d)
            t = outcome.t
            w = outcome.histories["tip_deflection"]
            tc = times[j] / omega1
            if outcome.status == "ok" and t is not None:
                w = w[: t.size]
                peaks[("during", v)][di, i, j] = peak(t, w, t <= tc)
                peaks[("after", v)][di, i, j] = peak(t, w, t > tc)
                largest[di, i, j] = max(largest[di, i, j], outcome.values["max_tip_over_length"])
            else:
                previous = status[di, i, j]
                note = f"{v}: {outcome.status}"
                status[di, i, j] = note if previous == "ok" else f"{previous}; {note}"

    map_batches(
        batches,
        done,
        workers=default_workers() if workers is None else workers,
        scheduler=scheduler,
        histories=("tip_deflection",),
    )
    dims = ("drive", "rate_ratio", "omega1_tc")
    data: dict[str, Any] = {}
    for window in ("during", "after"):
        lin, pap = peaks[(window, "linear")], peaks[(window, "paper")]
        with np.errstate(invalid="ignore", divide="ignore"):
            data[f"relative_difference_{window}"] = (dims, (lin - pap) / pap, {"units": "1"})
        data[f"peak_{window}_linear"] = (dims, lin, {"units": "m"})
        data[f"peak_{window}_paper"] = (dims, pap, {"units": "m"})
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
            "definition": "relative difference (linear − paper)/paper of the peak |w(L)|; "
            "during: t ≤ t_c; after: t_c < t ≤ t_c + 10·2π/ω₁",
        },
    )
    return StiffeningMap(dataset=dataset, omega1=omega1, case=case)

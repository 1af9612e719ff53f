"""Reproduction of the paper's Figs. 2–9 (``spinbeam paper --out DIR``).

===========  ===================================  =========================================
figure       content                              case
===========  ===================================  =========================================
Fig. 2       prescribed hub velocity θ̇(t)         quintic, θ_f = π/2, t_c = 0.1 s
Fig. 3       prescribed hub acceleration θ̈(t)     (× μ = the torque profile)
Fig. 4, 5    hub velocity, tip deflection          torque drive,   h = 0.03625 m (h/L 0.05)
Fig. 6       tip deflection                        velocity drive, h = 0.03625 m (h/L 0.05)
Fig. 7, 8    hub velocity, tip deflection          torque drive,   h = 0.0725 m  (h/L 0.10)
Fig. 9       tip deflection                        velocity drive, h = 0.0725 m  (h/L 0.10)
===========  ===================================  =========================================

Each of Figs. 4–9 compares the ``linear`` model with the paper's "nonlinear" model (variant
``paper``). The captions give h and h/L as Table 1 has them, and the ratio the paper's own
caption printed (ten times smaller; see ``docs/interpretations.md``). For every figure a
PNG, a CSV of the plotted data and a table of peak ``|tip deflection|`` during and after the
maneuver and of the dominant residual frequency are written.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from spinbeam.core.errors import ConfigError
from spinbeam.core.spectral import dominant_frequency
from spinbeam.discretisation.matrices import rigid_inertia
from spinbeam.inputs.case import Case
from spinbeam.inputs.maneuvers import Quintic
from spinbeam.inputs.presets import PAPER_HEIGHTS, preset
from spinbeam.outputs.io import write_csv, write_table, write_text
from spinbeam.outputs.plotting import (
    Trace,
    figure,
    mark_maneuver_end,
    plot_comparison_panels,
    plot_profile,
    save_figure,
)
from spinbeam.outputs.provenance import record
from spinbeam.outputs.results import SimulationResult
from spinbeam.simulation.simulate import simulate

__all__ = ["PaperFigure", "reproduce"]

MODELS = {"linear": "linear", "paper": "nonlinear (paper)"}


@dataclass
class PaperFigure:
    """One reproduced figure: files written and the statistics printed."""

    number: int
    title: str
    caption: str
    png: Path
    data: Path
    rows: list[dict[str, Any]] = field(default_factory=list)
    signal: str = "tip_deflection"

    def table(self) -> str:
        """The statistics as aligned text tables (tip deflection; hub rate for Figs. 4, 7)."""
        head = (
            f"{'model':<20} {'peak |w_L| during':>18} {'peak |w_L| after':>17} "
            f"{'residual freq':>14} {'':>9}"
        )
        units = f"{'':<20} {'(mm)':>18} {'(mm)':>17} {'(rad/s)':>14} {'(Hz)':>9}"
        lines = [f"Fig. {self.number}: {self.caption}", head, units]
        for r in self.rows:
            lines.append(
                f"{r['model']:<20} {r['peak_during_mm']:>18.4f} "
                f"{r['peak_after_mm']:>17.4f} {r['residual_rad_s']:>14.2f} "
                f"{r['residual_hz']:>9.2f}"
            )
        lines.append("  residual vibration after t_c, mode by mode (frequency, tip amplitude):")
        for r in self.rows:
            modes = "; ".join(
                f"mode {r[f'residual_mode_{k}']}: {r[f'residual_mode_{k}_rad_s']:.2f} rad/s, "
                f"{r[f'residual_mode_{k}_mm']:.4g} mm"
                for k in (1, 2, 3)
                if f"residual_mode_{k}" in r
            )
            lines.append(f"  {r['model']:<18} {modes}")
        if self.signal == "theta_dot":
            lines += [
                f"{'':<20} {'peak θ̇ during':>18} {'peak |θ̇| after':>17} {'θ̇ residual freq':>14}",
                f"{'':<20} {'(rad/s)':>18} {'(rad/s)':>17} {'(rad/s)':>14}",
            ]
            for r in self.rows:
                lines.append(
                    f"{r['model']:<20} {r['peak_rate_during']:>18.3f} "
                    f"{r['peak_rate_after']:>17.3f} {r['rate_residual_rad_s']:>14.2f}"
                )
        return "\n".join(lines)


def _caption(height: float) -> str:
    ratio = height / 0.725
    printed = PAPER_HEIGHTS.get(height)
    note = f" (the paper's caption: {printed:g})" if printed else ""
    return f"h = {height:g} m, h/L = {ratio:.2f}{note}"


def _row(model: str, result: SimulationResult) -> dict[str, Any]:
    s = result.summary()
    after = result.t > (result.maneuver_end or 0.0)
    rate = result.theta_dot
    modes: dict[str, float] = {}
    for k, mode in enumerate(result.residual(3), start=1):
        modes[f"residual_mode_{k}"] = mode.mode
        modes[f"residual_mode_{k}_rad_s"] = mode.frequency_rad_s
        modes[f"residual_mode_{k}_mm"] = 1e3 * mode.tip_amplitude
    return {
        "model": model,
        "peak_during_mm": 1e3 * s["peak_tip_deflection_during"],
        "peak_after_mm": 1e3 * s["peak_tip_deflection_after"],
        "residual_rad_s": s["residual_frequency_rad_s"],
        "residual_hz": s["residual_frequency_hz"],
        "peak_rate_during": float(np.max(rate[~after])),
        "peak_rate_after": float(np.max(np.abs(rate[after]))),
        "rate_residual_rad_s": dominant_frequency(result.t[after], rate[after]),
    } | modes


def reproduce(
    out_dir: str | Path,
    *,
    terms: int | None = None,
    trial_functions: str | None = None,
    dt: float | None = None,
    log: Callable[[str], None] | None = print,
    image_format: str = "png",
    dpi: int = 150,
    workers: int | None = None,
) -> list[PaperFigure]:
    """Write Figs. 2–9 (image + CSV), ``summary.txt``, ``summary.csv`` and ``captions.md``
    to ``out_dir``.

    Parameters
    ----------
    out_dir
        Output folder (created if needed).
    terms, trial_functions
        Ritz discretisation; default the package defaults (12 integrated-Legendre terms,
        converged to ~1e-5 of the peak). ``terms=2, trial_functions="modes"`` is the
        paper's own two-mode discretisation.
    dt
        Output step (s); default 1e-4.
    log
        Where to print the tables (``None``: silent).
    image_format, dpi
        ``"png"``, ``"pdf"`` or ``"svg"``, and the resolution of raster images.
    workers
        Processes that draw the figures (default: up to two, as the cores allow; ``1``
        draws them in this process). The simulations run in this process.

    Returns
    -------
    list of PaperFigure
        The figures, in order, with the files written and the statistics printed.
    """
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers < 1
    ):
        raise ConfigError("workers", "a whole number of processes of at least 1", workers)
    if image_format not in ("png", "pdf", "svg"):
        raise ConfigError("--format", "one of 'png', 'pdf', 'svg'", image_format)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    figures: list[PaperFigure] = []

    def configure(case: Case, drive: str, variant: str) -> Case:
        changes: dict[str, Any] = {"drive": drive, "variant": variant}
        if terms is not None:
            changes["terms"] = terms
        if trial_functions is not None:
            changes["trial_functions"] = trial_functions
        case = case.with_model(**changes)
        return case.with_simulation(dt=dt) if dt is not None else case

    base = preset("paper-hL0.10")
    maneuver = base.maneuver
    assert isinstance(maneuver, Quintic)
    t = (
        base.simulation.output_times()
        if dt is None
        else base.with_simulation(dt=dt).simulation.output_times()
    )
    discretisation = (
        f"{terms or base.model.terms} "
        f"{trial_functions or base.model.trial_functions} terms per field"
    )

    # Figs. 2 and 3: the profiles
    cases = {0.0725: base, 0.03625: preset("paper-hL0.05")}
    mu = {h: rigid_inertia(c.beam, c.hub, c.tip) for h, c in cases.items()}
    jobs: list[tuple[Callable[..., Path], dict[str, Any]]] = []
    for number, quantity, title in (
        (2, "theta_dot", "Prescribed hub velocity"),
        (3, "theta_ddot", "Prescribed hub acceleration"),
    ):
        mean_rate = maneuver.angle / maneuver.duration
        caption = (
            f"quintic rest-to-rest, θ_f = π/2 in t_c = {maneuver.duration:g} s: "
            f"peak θ̇ = {maneuver.peak_rate:.2f} rad/s, mean {mean_rate:.2f} rad/s, "
            f"peak |θ̈| = {maneuver.peak_acceleration:.1f} rad/s²"
        )
        data: dict[str, Any] = {"t": t, quantity: maneuver.kinematics(t)[1 if number == 2 else 2]}
        if number == 3:
            caption += "; torque M = μ θ̈ with μ = " + ", ".join(
                f"{v:.4f} kg m² (h = {h:g} m)" for h, v in mu.items()
            )
            for h, v in mu.items():
                data[f"torque_h{h:g}"] = v * data[quantity]
        png, data_csv = out / f"fig{number}.{image_format}", out / f"fig{number}.csv"
        info = record(base, what=f"Fig. {number}: {caption}")
        jobs.append(
            (_draw_profile, {"number": number, "title": title, "maneuver": maneuver, "t": t,
                             "quantity": quantity, "torque_inertia": mu[0.0725], "path": png,
                             "dpi": dpi, "provenance": info})
        )  # fmt: skip
        write_csv(data_csv, data, provenance=info)
        figures.append(PaperFigure(number, title, caption, png, data_csv))
        if log:
            log(f"Fig. {number}: {caption}\n")

    # Figs. 4–9: the simulations
    specs = (
        (0.03625, "paper-hL0.05", "torque", (4, 5)),
        (0.03625, "paper-hL0.05", "velocity", (6,)),
        (0.0725, "paper-hL0.10", "torque", (7, 8)),
        (0.0725, "paper-hL0.10", "velocity", (9,)),
    )
    for height, name, drive, numbers in specs:
        results = {
            label: simulate(configure(preset(name), drive, variant))
            for variant, label in MODELS.items()
        }
        rows = [_row(label, r) for label, r in results.items()]
        for number in numbers:
            signal = "theta_dot" if number in (4, 7) else "tip_deflection"
            what = "Hub velocity" if signal == "theta_dot" else "Tip deflection"
            title = f"{what}, prescribed {drive}"
            caption = (
                f"{title}; {_caption(height)}; {discretisation}; variants linear and paper "
                "(the paper's nonlinear model); panels: the signal, the difference paper − "
                "linear, and the residual after t_c on its own scale"
            )
            png, data_csv = out / f"fig{number}.{image_format}", out / f"fig{number}.csv"
            first = next(iter(results.values()))
            info = record(
                first.case,
                what=f"Fig. {number}: {caption}",
                variants=list(MODELS),
                note="the config is that of the first variant; the others differ only in "
                "model.variant",
            )
            jobs.append(
                (_draw_comparison, {
                    "traces": {k: Trace.of(r, signal) for k, r in results.items()},
                    "signal": signal, "path": png, "dpi": dpi, "provenance": info,
                    "title": f"Fig. {number}. {what}, prescribed {drive}; {_caption(height)}",
                })
            )  # fmt: skip
            columns: dict[str, Any] = {"t": first.t}
            for variant, label in MODELS.items():
                columns[f"{signal}_{variant}"] = getattr(results[label], signal)
            write_csv(data_csv, columns, provenance=info)
            entry = PaperFigure(number, title, caption, png, data_csv, rows=rows, signal=signal)
            figures.append(entry)
            if log:
                log(entry.table() + "\n")

    _draw_all(jobs, workers)
    text = (
        "\n\n".join(f.table() if f.rows else f"Fig. {f.number}: {f.caption}" for f in figures)
        + "\n"
    )
    write_text(out / "summary.txt", text)
    captions = ["# Reproduced figures", ""]
    for f in figures:
        captions += [f"## Fig. {f.number}: {f.title}", "", f"![Fig. {f.number}]({f.png.name})", "",
                     f.caption + ".", "", f"Data: `{f.data.name}`.", ""]  # fmt: skip
    write_text(out / "captions.md", "\n".join(captions))
    rows = [{"figure": f.number, **r} for f in figures for r in f.rows]
    info = record(
        None,
        what="the paper's Figs. 4-9: peaks and residual frequencies",
        options={"terms": terms, "trial_functions": trial_functions, "dt": dt},
    )
    write_table(out / "summary.csv", rows, provenance=info)
    return figures


def _draw_profile(
    number: int,
    title: str,
    maneuver: Quintic,
    t: np.ndarray,
    quantity: str,
    torque_inertia: float,
    path: Path,
    dpi: int,
    provenance: dict[str, Any],
) -> Path:
    """Fig. 2 or 3: the prescribed hub velocity or acceleration (with the torque axis)."""
    fig, ax = figure()
    plot_profile(maneuver, t, quantity, ax=ax, color="C0")
    if number == 3:
        torque_axis = ax.twinx()
        low, high = ax.get_ylim()
        torque_axis.set_ylim(low * torque_inertia, high * torque_inertia)
        torque_axis.set_ylabel("torque M = μθ̈ (N m), h = 0.0725 m")
    ax.set_xlim(0.0, float(t[-1]))  # the same time span as every figure
    mark_maneuver_end(ax, maneuver.duration)
    ax.set_title(f"Fig. {number}. {title}", fontsize="medium")
    return save_figure(fig, path, dpi=dpi, provenance=provenance)


def _draw_comparison(
    traces: dict[str, Trace],
    signal: str,
    title: str,
    path: Path,
    dpi: int,
    provenance: dict[str, Any],
) -> Path:
    """Figs. 4-9: the two models' signal, their difference and the residual, in panels."""
    from matplotlib.figure import Figure  # optional

    fig = Figure(figsize=(6.4, 6.6), layout="constrained")
    plot_comparison_panels(traces, signal, fig)
    fig.suptitle(title, fontsize="small")
    return save_figure(fig, path, dpi=dpi, provenance=provenance)


def _draw_all(jobs: list[tuple[Callable[..., Path], dict[str, Any]]], workers: int | None) -> None:
    """Draw the figures, in parallel processes when more than one core is there (drawing
    and encoding an image takes longer than its simulations)."""
    count = min(2, os.cpu_count() or 1, len(jobs)) if workers is None else min(workers, len(jobs))
    if count <= 1:
        for draw, kwargs in jobs:
            draw(**kwargs)
        return
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("fork" if "fork" in methods else None)
    with ProcessPoolExecutor(count, mp_context=context) as pool:
        for done in [pool.submit(draw, **kwargs) for draw, kwargs in jobs]:
            done.result()

"""Convergence in the number of Ritz terms, per trial-function family (``spinbeam converge``).

For each family and each ``n`` it reports the first natural frequencies at a spin rate, and
(if the case has a maneuver) the tip response. Errors are measured against references that
do not come from the family under test:

* frequencies: the closed-form solution (:mod:`spinbeam.discretisation.closed_form`) at
  Ω = 0 (for a variant with axial stretching, ``exact``, its bending and axial frequencies
  together), the Chebyshev collocation of the strong form
  (:mod:`spinbeam.discretisation.collocation`) otherwise (not for a variant with axial
  stretching: refused);
* tip response: a run with eight more Legendre terms than the largest ``n`` asked for and a
  tight tolerance (1e-10; 1e-8 for a variant integrated by its own implicit stepper), as the
  largest difference relative to its peak.

Examples
--------
>>> from spinbeam.analyses.convergence import convergence_study
>>> study = convergence_study({"preset": "paper-hL0.10"}, terms=(2, 8),
...                           families=("legendre",), response=False)
>>> [row["frequency_error_1"] < 1e-9 for row in study.rows]   # 2 terms: 14 % off
[False, True]
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from spinbeam.analyses.modal import natural_frequencies
from spinbeam.core.errors import ConfigError
from spinbeam.core.registry import FAMILIES, VARIANTS
from spinbeam.discretisation.closed_form import axial_frequencies, clamped_frequencies
from spinbeam.discretisation.collocation import rotating_frequencies
from spinbeam.inputs.case import Case
from spinbeam.inputs.config import load_config
from spinbeam.outputs.io import write_table
from spinbeam.outputs.plotting import new_axes
from spinbeam.outputs.provenance import record
from spinbeam.simulation.simulate import simulate

if TYPE_CHECKING:
    import matplotlib.axes

__all__ = ["DEFAULT_TERMS", "ConvergenceStudy", "convergence_study"]

#: The numbers of terms a study compares by default.
DEFAULT_TERMS = (2, 4, 6, 8, 12, 16, 20)


@dataclass
class ConvergenceStudy:
    """Rows with ``family, terms, coordinates, frequency_k, frequency_error_k`` and, with a
    response, ``peak_tip_deflection, response_error, seconds``."""

    rows: list[dict[str, Any]]
    reference_frequencies: np.ndarray
    reference_kind: str
    spin_rate: float
    count: int
    response: bool
    notes: list[str] = field(default_factory=list)
    case: Case | None = None

    def table(self) -> str:
        """An aligned text table of the rows."""
        head = f"{'family':<10} {'n':>3} {'dof':>4}"
        head += "".join(
            f" {'ω' + str(k + 1) + ' (rad/s)':>16} {'error':>8}" for k in range(self.count)
        )
        if self.response:
            head += f" {'peak |w_L| (mm)':>16} {'error':>8} {'time (s)':>9}"
        lines = [head]
        for r in self.rows:
            line = f"{r['family']:<10} {r['terms']:>3} {r['coordinates']:>4}"
            for k in range(self.count):
                line += f" {r[f'frequency_{k + 1}']:>16.6f} {r[f'frequency_error_{k + 1}']:>8.1e}"
            if self.response:
                line += (
                    f" {1e3 * r['peak_tip_deflection']:>16.6f} {r['response_error']:>8.1e}"
                    f" {r['seconds']:>9.3f}"
                )
            lines.append(line)
        ref = ", ".join(f"{f:.9g}" for f in self.reference_frequencies)
        lines.append(
            f"frequency reference ({self.reference_kind}, Ω = {self.spin_rate:g} rad/s): {ref}"
        )
        lines += self.notes
        return "\n".join(lines)

    def to_csv(self, path: str | Path) -> Path:
        """The rows as CSV (written atomically); ``family`` is a text column."""
        info = record(self.case, what="spinbeam convergence study", spin_rate=self.spin_rate)
        return write_table(path, self.rows, provenance=info)

    def plot(self, ax: matplotlib.axes.Axes | None = None) -> matplotlib.axes.Axes:
        """Errors against ``n`` (log scale): first frequency and tip response per family."""
        ax = new_axes(ax)
        for k, family in enumerate(dict.fromkeys(r["family"] for r in self.rows)):
            rows = [r for r in self.rows if r["family"] == family]
            n = [r["terms"] for r in rows]
            ax.semilogy(
                n,
                [max(r["frequency_error_1"], 1e-16) for r in rows],
                "o-",
                color=f"C{k}",
                label=f"{family}: ω₁",
            )
            if self.response:
                ax.semilogy(
                    n,
                    [max(r["response_error"], 1e-16) for r in rows],
                    "s--",
                    color=f"C{k}",
                    label=f"{family}: tip response",
                )
        ax.set_xlabel("Ritz terms per field n")
        ax.set_ylabel("relative error")
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize="small")
        return ax


def _reference_frequencies(case: Case, spin_rate: float, count: int) -> tuple[np.ndarray, str]:
    m = case.model
    axial = VARIANTS.get(m.variant).axial_modes
    if spin_rate == 0.0:
        bending = clamped_frequencies(
            case.beam, case.tip, count, shear=m.shear, rotary_inertia=m.rotary_inertia
        )
        if not axial:
            return bending, "closed form"
        both = np.concatenate([bending, axial_frequencies(case.beam, case.tip, count)])
        return np.sort(both)[:count], "closed form, bending and axial"
    if axial:
        raise ConfigError(
            "spin_rate",
            f"0 for variant '{m.variant}' (its modes include the axial stretching, which the "
            "reference at spin, a collocation of the bending equations, does not have)",
            spin_rate,
        )
    return (
        rotating_frequencies(
            case.beam,
            case.hub,
            case.tip,
            spin_rate=spin_rate,
            count=count,
            bending=m.bending,
            shear=m.shear,
            rotary_inertia=m.rotary_inertia,
        ),
        "collocation",
    )


def convergence_study(
    config: str | Path | Mapping[str, Any] | Case,
    terms: Sequence[int] = DEFAULT_TERMS,
    families: Sequence[str] | None = None,
    *,
    spin_rate: float = 0.0,
    count: int = 3,
    response: bool = True,
) -> ConvergenceStudy:
    """Frequencies and tip response against ``n`` for each family (see the module).

    Parameters
    ----------
    config
        A :class:`~spinbeam.Case`, a preset name, a TOML path or a config dict.
    terms
        The numbers of Ritz terms per field to compare.
    families
        Trial-function families (default: every registered one, :data:`~spinbeam.registry.
        FAMILIES`).
    spin_rate
        Ω (rad/s) of the frequencies.
    count
        How many frequencies.
    response
        Also simulate the case's maneuver with each discretisation.

    Returns
    -------
    ConvergenceStudy
        The rows, the references and the notes (a family that fails at some ``n`` is noted
        there and left out from that ``n`` on).
    """
    case = load_config(config)
    families = FAMILIES.names() if families is None else tuple(families)
    for family in families:
        FAMILIES.get(family)
    if not VARIANTS.get(case.model.variant).rate_terms and spin_rate != 0.0:
        raise ConfigError(
            "spin_rate",
            f"0 for variant '{case.model.variant}' (its frequencies do not change with spin)",
            spin_rate,
        )
    terms = sorted(set(int(n) for n in terms))
    response = response and case.maneuver is not None
    ref, kind = _reference_frequencies(case, float(spin_rate), count)
    notes: list[str] = []
    ref_tip = None
    ref_peak = math.nan
    if response:
        fine = case.with_model(terms=min(max(terms) + 8, 60), trial_functions="legendre")
        # the implicit stepper of a non-modal variant: 1e-8 (1e-10 takes it twice as long,
        # a minute for exact under the torque drive at 28 terms, for no visible change)
        tight = "1e-10" if VARIANTS.get(case.model.variant).modal else "1e-8"
        reference = simulate(fine.with_simulation(rtol=float(tight)))
        notes.append(f"response reference: {fine.model.terms} legendre terms, rtol = {tight}")
        if reference.ok:
            ref_tip = reference.tip_deflection
            ref_peak = float(np.max(np.abs(ref_tip)))
        else:  # nothing to measure the runs against: no response columns
            response = False
            notes.append(f"the response reference {reference.status}: {reference.message}")
    rows: list[dict[str, Any]] = []
    for family in families:
        for n in terms:
            trial = case.with_model(terms=n, trial_functions=family)
            try:
                modal = natural_frequencies(trial, float(spin_rate), count=count)
            except ConfigError as exc:
                notes.append(f"{family}, n = {n}: {exc}")
                break
            freqs = modal.frequencies
            row: dict[str, Any] = {"family": family, "terms": n, "coordinates": modal.matrices.size}
            for k in range(count):
                row[f"frequency_{k + 1}"] = float(freqs[k]) if k < freqs.size else math.nan
                row[f"frequency_error_{k + 1}"] = float(
                    abs(row[f"frequency_{k + 1}"] / ref[k] - 1.0)
                )
            if response and ref_tip is not None:
                start = time.perf_counter()
                result = simulate(trial)
                row["seconds"] = time.perf_counter() - start
                tip = result.tip_deflection
                if result.ok and tip.shape == ref_tip.shape:
                    row["peak_tip_deflection"] = float(np.max(np.abs(tip)))
                    row["response_error"] = float(np.max(np.abs(tip - ref_tip))) / ref_peak
                else:  # no peak of a run that stopped: a note says why
                    row["peak_tip_deflection"] = math.nan
                    row["response_error"] = math.nan
                    notes.append(f"{family}, n = {n}: the run {result.status}: {result.message}")
            rows.append(row)
    return ConvergenceStudy(
        rows=rows,
        reference_frequencies=np.asarray(ref),
        reference_kind=kind,
        spin_rate=float(spin_rate),
        count=count,
        response=response,
        notes=notes,
        case=case,
    )

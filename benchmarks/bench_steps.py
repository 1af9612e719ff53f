"""Where the steps of a paper case go, and what sets them.

    python benchmarks/bench_steps.py            # the paper's four cases (~1 min)

For each of the paper's cases (both beams and drives, `paper` variant, default settings:
12 terms, rtol 1e-6, 0.5 s with the 0.1 s maneuver), integrated by the compiled kernel on
its modal problem:

* ``steps`` — accepted steps during the maneuver and after it (rejected attempts in all);
* ``ω₁ h`` — the median step times the first elastic frequency of the drive's linear model
  (the free-hub modes under the torque drive, whose first frequency is several times the
  clamped one) in each phase;
* ``error`` — the largest tip-deflection difference from the same problem at rtol = 1e-11,
  relative to the peak, with the step cap (``solvers.etd.MAX_STEP_PERIODS``) and without it,
  at rtol 1e-6 and 1e-3;
* ``dropped`` — the same difference when the remainder is set to zero after the maneuver
  (what the steps after it are spent on: under the torque drive the free hub's rate jitters
  with the beam, and the θ̇² terms it carries shift the first mode's frequency with its
  amplitude over the tens of periods that follow).

The table says which targets are a matter of the method and which of the physics: a run
that must stay within 1e-6 of the peak through the coast has to resolve that remainder.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

import spinbeam
from spinbeam.simulation.simulate import equations_of
from spinbeam.solvers import etd, kernel

CASES = [(p, d) for p in ("paper-hL0.10", "paper-hL0.05") for d in ("velocity", "torque")]


def _tip_error(row: Any, states: Any, reference: Any, peak: float) -> float:
    return float(np.max(np.abs(row @ states - reference)) / peak)


def measure(preset: str, drive: str) -> dict[str, Any]:
    """The row of one case (see the module docstring)."""
    case = spinbeam.load_config({"preset": preset, "model": {"drive": drive}})
    eom = equations_of(case)
    t = case.simulation.output_times()
    problem, _modes, osc = eom.modal_problem(float(t[-1]))
    end = float(case.maneuver.active_until)
    omega1 = float(np.min(osc.omega[osc.omega > 0.0]))
    row = problem.monitor[:, 0]

    def solve(rtol: float, problem: Any = problem, cap: bool = True) -> Any:
        kept = etd.MAX_STEP_PERIODS
        if not cap:
            etd.MAX_STEP_PERIODS = math.inf
        try:
            return kernel.integrate_compiled(problem, t, rtol=rtol, max_steps=10**7)
        finally:
            etd.MAX_STEP_PERIODS = kept

    reference = row @ solve(1e-11).states
    peak = float(np.max(np.abs(reference)))
    run = solve(case.simulation.rtol)
    starts = run.step_starts
    during = starts < end
    h = np.diff(np.append(starts, t[-1]))
    out: dict[str, Any] = {
        "case": f"{preset} {drive}",
        "omega1": omega1,
        "steps": (int(np.sum(during)), int(np.sum(~during))),
        "rejected": run.rejected,
        "omega_h": tuple(
            float(omega1 * np.median(h[m])) if np.any(m) else math.nan for m in (during, ~during)
        ),
    }
    for rtol in (case.simulation.rtol, 1e-3):
        for cap in (True, False):
            got = solve(rtol, cap=cap)
            out[f"error {rtol:g} {'capped' if cap else 'uncapped'}"] = (
                _tip_error(row, got.states, reference, peak),
                got.steps,
            )
    if problem.zero_after is not None and problem.zero_after[0] > end:
        dropped = dataclasses.replace(problem, zero_after=np.array([end]))
        out["dropped"] = _tip_error(row, solve(1e-11, dropped).states, reference, peak)
    else:
        out["dropped"] = None  # the remainder vanishes after the maneuver already
    return out


def table(rows: list[dict[str, Any]]) -> str:
    """The rows as a Markdown table."""
    head = (
        "| case | ω₁ (rad/s) | steps: maneuver + after (rejected) | ω₁h: maneuver, after "
        "| error at 1e-6: capped, uncapped (steps) | at 1e-3: capped, uncapped (steps) "
        "| remainder dropped after the maneuver |\n|---|---|---|---|---|---|---|"
    )
    lines = [head]
    for r in rows:

        def pair(key: str, r: dict[str, Any] = r) -> str:
            a, b = r[f"{key} capped"], r[f"{key} uncapped"]
            return f"{a[0]:.1e} ({a[1]}), {b[0]:.1e} ({b[1]})"

        dropped = "vanishes already" if r["dropped"] is None else f"{r['dropped']:.1e}"
        wh = ", ".join("–" if math.isnan(x) else f"{x:.2f}" for x in r["omega_h"])
        lines.append(
            f"| {r['case']} | {r['omega1']:.0f} | {r['steps'][0]} + {r['steps'][1]} "
            f"({r['rejected']}) | {wh} | {pair('error 1e-06')} | {pair('error 0.001')} "
            f"| {dropped} |"
        )
    return "\n".join(lines)


def main() -> None:
    spinbeam.run("paper-hL0.10")  # compiled kernels loaded
    print(table([measure(p, d) for p, d in CASES]))


if __name__ == "__main__":
    main()

"""Reference solutions from an independent geometrically exact code: Exudyn's
``ObjectBeamGeometricallyExact2D`` (Gerstmayr, "Exudyn – a C++-based Python package for
flexible multibody systems", Multibody System Dynamics 60, 2024, doi:10.1007/s11044-023-09937-1).

The hub–beam–tip system of spinbeam's ``exact`` variant, built from Exudyn's parts:

* nodes ``NodeRigidBody2D`` (x, y, rotation) at the element ends; the root node sits on the
  hub axis (hub radius 0 in every case here), its position is held and its rotation *is* the
  hub angle θ (the beam is clamped to the hub);
* 2-node Simo–Reissner elements ``ObjectBeamGeometricallyExact2D`` (EA, κGA, EI, ρA, ρI);
* the hub inertia and the tip body as ``ObjectRigidBody2D`` on the root and tip nodes;
* velocity drive: θ(t) prescribed by a ``CoordinateConstraint`` with an offset function;
  torque drive: the maneuver's open-loop torque as a ``LoadCoordinate`` on θ;
* Exudyn's generalized-α integrator (Newmark limit), fixed step.

Each case is run with several element counts and time steps; the stored CSV holds the
finest run's time history (tip deflection and axial displacement in the hub frame, hub
angle and rate) and ``summary.csv`` the peaks of every run, so the convergence of the
reference itself is on record. CI reads the stored files; it never runs Exudyn.

Regenerate (needs ``pip install exudyn==1.13.6`` and spinbeam on the path; ~10 min)::

    python reference/exudyn/make_exudyn_reference.py            # all cases
    python reference/exudyn/make_exudyn_reference.py --time     # timing for benchmarks/
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
#: generalized-α numerical damping of the highest frequencies (1: none)
SPECTRAL_RADIUS = 0.9

#: name → (spinbeam config overrides, t_end, output step)
CASES = {
    "paper-hL0.01-velocity": ({"preset": "paper-hL0.10", "beam": {"height": 0.00725}}, 0.5),
    "paper-hL0.01-torque": (
        {"preset": "paper-hL0.10", "beam": {"height": 0.00725}, "model": {"drive": "torque"}},
        0.5,
    ),
    "paper-hL0.005-velocity": ({"preset": "paper-hL0.10", "beam": {"height": 0.003625}}, 0.5),
    "paper-hL0.005-torque": (
        {"preset": "paper-hL0.10", "beam": {"height": 0.003625}, "model": {"drive": "torque"}},
        0.5,
    ),
    "spin-up": ({"preset": "spin-up", "model": {"shear": True, "rotary_inertia": True}}, 20.0),
}


def spinbeam_case(name: str):
    import spinbeam

    config, t_end = CASES[name]
    config = {**config, "model": {**config.get("model", {}), "variant": "exact"}}
    config["simulation"] = {"t_end": t_end}
    return spinbeam.load_config(config)


def run_exudyn(
    case, elements: int, step: float, out_step: float, verbose: bool = False
) -> dict[str, np.ndarray]:
    """One Exudyn run of a spinbeam ``case``; histories at multiples of ``out_step``."""
    import exudyn as exu
    from exudyn.itemInterface import (
        CoordinateConstraint,
        LoadCoordinate,
        MarkerNodeCoordinate,
        NodePointGround,
        NodeRigidBody2D,
        ObjectBeamGeometricallyExact2D,
        ObjectRigidBody2D,
        SensorNode,
    )

    beam, hub, tip, maneuver = case.beam, case.hub, case.tip, case.maneuver
    if hub.radius != 0.0:
        raise ValueError("the reference model puts the root on the hub axis (radius 0)")
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    length = beam.length
    le = length / elements
    nodes = [
        mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[i * le, 0.0, 0.0]))
        for i in range(elements + 1)
    ]
    for i in range(elements):
        mbs.AddObject(
            ObjectBeamGeometricallyExact2D(
                nodeNumbers=[nodes[i], nodes[i + 1]],
                length=le,
                massPerLength=beam.mass_per_length,
                crossSectionInertia=beam.rotary_inertia_per_length,
                bendingStiffness=beam.bending_stiffness,
                axialStiffness=beam.axial_stiffness,
                shearStiffness=beam.shear_stiffness,
            )
        )
    ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    root = [
        mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes[0], coordinate=k)) for k in range(3)
    ]
    for k in (0, 1):
        mbs.AddObject(CoordinateConstraint(markerNumbers=[m_ground, root[k]]))
    # the root node's translational mass does nothing (it is held); its inertia is the hub's
    mbs.AddObject(ObjectRigidBody2D(nodeNumber=nodes[0], mass=1.0, inertia=max(hub.inertia, 0.0)))
    if tip.mass > 0.0 or tip.rotary_inertia > 0.0:
        mbs.AddObject(
            ObjectRigidBody2D(nodeNumber=nodes[-1], mass=tip.mass, inertia=tip.rotary_inertia)
        )
    if case.model.drive == "velocity":

        def angle(mbs, t, item, lOffset):
            return float(maneuver.at(t)[0])

        mbs.AddObject(
            CoordinateConstraint(markerNumbers=[m_ground, root[2]], offsetUserFunction=angle)
        )
    else:
        from spinbeam.discretisation.matrices import rigid_inertia

        mu = rigid_inertia(beam, hub, tip)

        def torque(mbs, t, load):
            return float(maneuver.torque_at(t, mu))

        mbs.AddLoad(LoadCoordinate(markerNumber=root[2], load=0.0, loadUserFunction=torque))

    t_end = case.simulation.t_end
    steps = round(t_end / step)
    settings = exu.SimulationSettings()
    settings.timeIntegration.endTime = t_end
    settings.timeIntegration.numberOfSteps = steps
    settings.timeIntegration.verboseMode = 1 if verbose else 0
    settings.timeIntegration.generalizedAlpha.spectralRadius = SPECTRAL_RADIUS
    settings.solutionSettings.writeSolutionToFile = False
    settings.solutionSettings.sensorsWritePeriod = out_step

    kinds = exu.OutputVariableType
    wanted = {
        "tip": (nodes[-1], kinds.Coordinates),
        "root": (nodes[0], kinds.Coordinates),
        "rate": (nodes[0], kinds.Coordinates_t),
    }
    sensors = {
        key: mbs.AddSensor(
            SensorNode(
                nodeNumber=node, outputVariableType=kind, storeInternal=True, writeToFile=False
            )
        )
        for key, (node, kind) in wanted.items()
    }
    mbs.Assemble()
    start = time.perf_counter()
    exu.SolveDynamic(mbs, settings, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    seconds = time.perf_counter() - start
    tipc = mbs.GetSensorStoredData(sensors["tip"])
    rootc = mbs.GetSensorStoredData(sensors["root"])
    ratec = mbs.GetSensorStoredData(sensors["rate"])
    t = tipc[:, 0]
    th = rootc[:, 3]
    x, y = length + tipc[:, 1], tipc[:, 2]
    c, s = np.cos(th), np.sin(th)
    data = np.column_stack(
        [t, th, ratec[:, 3], -s * x + c * y, c * x + s * y - length, tipc[:, 3] - th]
    )
    return {
        "t": data[:, 0],
        "theta": data[:, 1],
        "theta_dot": data[:, 2],
        "tip_deflection": data[:, 3],
        "tip_axial_displacement": data[:, 4],
        "tip_slope": data[:, 5],
        "seconds": np.array(seconds),
    }


def peaks(case, h: dict[str, np.ndarray]) -> tuple[float, float]:
    end = case.maneuver.active_until
    w = np.abs(h["tip_deflection"])
    during = h["t"] <= end
    return float(w[during].max()), float(w[~during].max())


def converged(name: str, window: str) -> tuple[float, float, str]:
    """The peer's best answer for a case's peak |w(L)| (``window`` "during" or "after") from
    summary.csv: its uncertainty and how it was obtained.

    Per mesh the finest time step is taken (the difference to the next coarser step is the
    time-step uncertainty). With two meshes the answer is extrapolated in the element size
    (Richardson, second order: the elements are linear), the extrapolation's size being the
    mesh uncertainty. With one mesh the mesh uncertainty is unknown (``nan``).
    """
    column = {"during": 3, "after": 4}[window]
    with (HERE / "summary.csv").open(newline="") as f:
        rows = [r for r in list(csv.reader(f))[1:] if r[0] == name and r[column] != "nan"]
    meshes: dict[int, list[tuple[float, float]]] = {}
    for r in rows:
        meshes.setdefault(int(r[1]), []).append((float(r[2]), float(r[column])))
    best = {}
    spread = 0.0
    for ne, runs in meshes.items():
        runs.sort()
        best[ne] = runs[0][1]
        if len(runs) > 1:
            spread = max(spread, abs(runs[0][1] - runs[1][1])) if ne == max(meshes) else spread
    fine = max(best)
    if len(best) == 1:
        return best[fine], math.nan, f"{fine} elements (one mesh), Δt spread {spread:.2g} m"
    coarse = max(ne for ne in best if ne != fine)
    ratio = fine / coarse
    extra = (best[fine] - best[coarse]) / (ratio**2 - 1.0)
    how = f"Richardson from {coarse} and {fine} elements, Δt spread {spread:.2g} m"
    return best[fine] + extra, abs(extra) + spread, how


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", nargs="*", default=list(CASES))
    parser.add_argument("--elements", nargs="*", type=int, default=[16, 32])
    parser.add_argument("--steps", nargs="*", type=float, default=None)
    parser.add_argument("--time", action="store_true", help="print timings only")
    parser.add_argument(
        "--no-history", action="store_true", help="add to summary.csv only (keep the CSVs)"
    )
    args = parser.parse_args(argv)
    rows = []
    for name in args.cases:
        case = spinbeam_case(name)
        t_end = case.simulation.t_end
        base = 1e-4 if t_end <= 1.0 else 4e-3
        steps = args.steps or [base, base / 2]
        out_step = 1e-3 if t_end <= 1.0 else 0.02
        finest = None
        for ne in args.elements:
            for dt in steps:
                try:
                    h = run_exudyn(case, ne, dt, out_step)
                except Exception as exc:
                    print(name, ne, dt, "failed:", exc, flush=True)
                    rows.append([name, ne, dt, math.nan, math.nan, math.nan])
                    continue
                during, after = peaks(case, h)
                rows.append([name, ne, dt, during, after, float(h["seconds"])])
                print(
                    name,
                    ne,
                    dt,
                    f"{during:.6f} {after:.6f}  {float(h['seconds']):.2f} s",
                    flush=True,
                )
                finest = h
        if args.time or finest is None or args.no_history:
            continue
        with (HERE / f"{name}.csv").open("w", newline="") as f:
            writer = csv.writer(f)
            keys = [k for k in finest if k != "seconds"]
            writer.writerow(keys)
            for row in zip(*(finest[k] for k in keys), strict=True):
                writer.writerow([f"{v:.10g}" for v in row])
    if not args.time:
        # merge with the runs already on record (same case, elements and step: replaced)
        path = HERE / "summary.csv"
        known: dict[tuple[str, int, float], list] = {}
        if path.exists():
            with path.open(newline="") as f:
                for row in list(csv.reader(f))[1:]:
                    known[(row[0], int(row[1]), float(row[2]))] = row
        for row in rows:
            known[(row[0], int(row[1]), float(row[2]))] = row
        with path.open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["case", "elements", "dt", "peak_during", "peak_after", "seconds"])
            writer.writerows(known[k] for k in sorted(known))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The geometrically exact variant against a geometrically exact multibody code, side by side.

    python benchmarks/bench_exact.py            # needs exudyn (pip install exudyn==1.13.6)

Case: the paper's beam, hub and tip body at h/L = 0.01 (h = 0.00725 m), quintic slew of π/2 in
0.1 s, 0.5 s simulated, 5001 outputs, under both drives. Accuracy target: the peaks of |w(L)|
during and after the maneuver within 1e-3 of the converged answer (spinbeam ``exact`` with 16
terms at rtol = 1e-8, which agrees with the peer's extrapolated answer to 0.04 % under the
velocity drive, docs/validation.md). For each code the cheapest setting that meets the target
is found (Exudyn: 16 elements, as asked, the longest of a ladder of time steps;
spinbeam: the fewest terms and loosest tolerance of a ladder) and timed, best of three, in the
same run; the ratio is what is reported (the machine is shared and noisy).
"""

from __future__ import annotations

import importlib.util
import math
import sys
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import spinbeam  # noqa: E402

CASE = {"preset": "paper-hL0.10", "beam": {"height": 0.00725}}
TARGET = 1e-3
#: spinbeam's settings, cheapest first; the first that meets the target is timed. Under the
#: torque drive the residual after the maneuver needs 11 terms (8: 1.4e-2, 10: 1.4e-3 of
#: the peak, whatever the tolerance; 11: 1.9e-4, 12: 5.2e-4), which 1e-3 then suffices for.
LADDER = (
    (6, 1e-3), (8, 1e-3), (8, 3e-4), (8, 1e-4), (10, 1e-3), (11, 1e-3), (12, 1e-3),
    (10, 1e-5), (12, 1e-4), (12, 1e-6),
)  # fmt: skip


def _peer():
    path = ROOT / "reference" / "exudyn" / "make_exudyn_reference.py"
    spec = importlib.util.spec_from_file_location("make_exudyn_reference", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run(drive: str, terms: int, rtol: float):
    cfg = {
        **CASE,
        "model": {"variant": "exact", "drive": drive, "terms": terms},
        "simulation": {"rtol": rtol},
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return spinbeam.run(cfg)


def peaks(result) -> tuple[float, float]:
    s = result.summary()
    return s["peak_tip_deflection_during"], s["peak_tip_deflection_after"]


def error(pair, reference) -> float:
    """The larger error of the two windows' peaks, relative to the overall peak ("1e-3 of
    peak": the after-maneuver residual of a torque slew can be a hundredth of the peak)."""
    scale = max(reference)
    return max(abs(a - b) for a, b in zip(pair, reference, strict=True)) / scale


def best_of(fn, repeat: int = 3) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> int:
    try:
        import exudyn  # noqa: F401
    except ImportError:
        print("Exudyn is not installed: pip install exudyn==1.13.6 to run the comparison")
        return 0
    peer = _peer()
    print(f"{'drive':9} {'code':34} {'setting':24} {'error':>9} {'time (s)':>9}")
    for drive in ("velocity", "torque"):
        reference = peaks(run(drive, 16, 1e-8))
        ours = None
        for terms, rtol in LADDER:
            err = error(peaks(run(drive, terms, rtol)), reference)
            if err <= TARGET:
                ours = (terms, rtol, err)
                break
        assert ours is not None
        t_ours = best_of(lambda t=ours, d=drive: run(d, t[0], t[1]))
        name = f"paper-hL0.01-{drive}"
        case = peer.spinbeam_case(name)
        theirs, closest = None, math.inf
        for dt in (4e-4, 2e-4, 1e-4, 5e-5):
            try:
                h = peer.run_exudyn(case, 16, dt, 1e-3)
            except Exception:  # the peer's solver gave up at this step
                continue
            err = error(peer.peaks(case, h), reference)
            closest = min(closest, err)
            if err <= TARGET:
                theirs = (dt, err)
                break
        print(
            f"{drive:9} {'spinbeam exact (Radau IIA)':34} "
            f"{f'{ours[0]} terms, rtol {ours[1]:g}':24} {ours[2]:9.1e} {t_ours:9.3f}"
        )
        if theirs is None:
            print(
                f"{drive:9} {'Exudyn 16 elements':34} {'no step met the target':24} {closest:9.1e}"
            )
            continue
        t_peer = best_of(lambda d=theirs[0], c=case: peer.run_exudyn(c, 16, d, 1e-3))
        print(
            f"{drive:9} {'Exudyn 16 elements (generalized-α)':34} "
            f"{f'dt = {theirs[0]:g} s':24} {theirs[1]:9.1e} {t_peer:9.3f}"
        )
        print(f"{drive:9} speed-up: {t_peer / t_ours:.1f}x")
    small_deflection(peer)
    return 0


def small_deflection(peer) -> None:
    """The paper's own beam (h/L = 0.1, |w(L)| = 0.014 L), where the small-deflection model is
    right to 6e-5: the default ``paper`` variant (compiled ETD when numba is installed) against
    Exudyn's geometrically exact beam, both at 1e-3 of the converged peak. Exudyn's linear
    elements need more than 16 on this thick beam (16 elements: 2.9e-3), so 16 and 32 are
    tried at Δt = 1e-4 s."""
    import dataclasses

    print()
    print("paper's beam, h/L = 0.1 (small deflection): `paper` variant vs Exudyn")
    for drive in ("velocity", "torque"):
        cfg = {"preset": "paper-hL0.10", "model": {"drive": drive}}
        exact = {"drive": drive, "variant": "exact", "terms": 16}
        reference = peaks(spinbeam.run({**cfg, "model": exact, "simulation": {"rtol": 1e-8}}))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ours = spinbeam.run(cfg)
            t_ours = best_of(lambda c=cfg: spinbeam.run(c), repeat=5)
        err_ours = error(peaks(ours), reference)
        case = dataclasses.replace(
            spinbeam.load_config(cfg), model=dataclasses.replace(ours.case.model, variant="exact")
        )
        label = "spinbeam paper (" + ours.stats["method"] + ")"
        print(f"{drive:9} {label:34} {'defaults':24} {err_ours:9.1e} {t_ours:9.4f}")
        for elements in (16, 32):
            start = time.perf_counter()
            try:
                h = peer.run_exudyn(case, elements, 1e-4, 1e-3)
            except Exception:  # the peer's solver gave up
                print(f"{drive:9} {f'Exudyn {elements} elements':34} {'failed':24}")
                continue
            seconds = time.perf_counter() - start
            err = error(peer.peaks(case, h), reference)
            print(
                f"{drive:9} {f'Exudyn {elements} elements':34} {'dt = 1e-4 s':24} "
                f"{err:9.1e} {seconds:9.3f}   ({seconds / t_ours:.0f}x spinbeam's time)"
            )
            if err <= TARGET:
                break


if __name__ == "__main__":
    sys.exit(main())

"""The geometrically exact variant against an independent geometrically exact code.

The peer is Exudyn's ``ObjectBeamGeometricallyExact2D`` (Gerstmayr, "Exudyn – a C++-based
Python package for flexible multibody systems", Multibody System Dynamics 60, 2024,
doi:10.1007/s11044-023-09937-1), run by ``reference/exudyn/make_exudyn_reference.py`` on the
same hub, beam and tip body with 16 and 32 elements and several time steps; its results are
stored in ``reference/exudyn/summary.csv`` (this test never runs Exudyn). Cases: the paper's
beam at the captions' slenderness h/L = 0.01 and 0.005 under both drives (the source
paper's maneuver, θ_f = π/2 in 0.1 s) and the spin-up of Kane, Ryan & Banerjee, "Dynamics of a
cantilever beam attached to a moving base", J. Guid. Control Dyn. 10, 1987,
doi:10.2514/3.20195 (6 rad/s in 15 s, 10 m beam).

Criterion: the peak |w(L)| during and after the maneuver within 0.5 % of the peer's converged
answer (plus the peer's own uncertainty), where that answer is converged; the windows where it
is not are named in the gallery section (``docs/validation.py``, ``large_deflection``), which
this test runs.
"""

from __future__ import annotations

import importlib.util
import sys

import pytest
from conftest import ROOT


def _load(name: str, path):
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up while defining
    spec.loader.exec_module(module)
    return module


PEER = _load("make_exudyn_reference", ROOT / "reference" / "exudyn" / "make_exudyn_reference.py")
validation = _load("validation", ROOT / "docs" / "validation.py")


@pytest.mark.slow
def test_every_conclusive_window_agrees_with_the_converged_peer():
    section = validation.large_deflection()
    bad = [r for r in section.rows if not r.ok]
    assert not bad, "\n".join(f"{r.label}: {r.ours} vs {r.reference}" for r in bad)
    # 10 windows (5 cases × during/after); only those where the peer is not converged are left
    # out, and they are named (a change in the stored data cannot quietly drop a comparison)
    assert len(section.rows) == 8
    assert "paper-hL0.005-torque (after), spin-up (after)." in section.notes


def test_the_stored_peer_data_cover_every_case():
    for name in PEER.CASES:
        for window in ("during", "after"):
            reference, _, how = PEER.converged(name, window)
            assert reference > 0.0, how

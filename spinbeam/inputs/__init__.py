"""Layer 1: the inputs — the case's frozen dataclasses (:mod:`.case`), the initial state,
loads, damping and control, maneuvers, profiles and shapers, presets, and the TOML/dict
reader (:mod:`.config`).

The package holds no logic. The names of :mod:`.case` are also reachable here
(``from spinbeam.inputs import Case``, the path of spinbeam 0.x), loaded on first use so
that importing one of this package's modules does not import the rest.
"""

from __future__ import annotations

from typing import Any

_CASE_NAMES = ("BENDING", "DRIVES", "MAX_TERMS", "METHODS", "Beam", "Case", "Hub",
               "ModelOptions", "SimulationOptions", "Tip")  # fmt: skip


def __getattr__(name: str) -> Any:
    if name in _CASE_NAMES:
        from spinbeam.inputs import case  # compat: the 0.x path, on first use

        return getattr(case, name)
    raise AttributeError(f"module 'spinbeam.inputs' has no attribute {name!r}")

"""Where the modules of spinbeam 0.x went when the package was laid out as its layers.

``import spinbeam.modal`` (or ``from spinbeam.matrices import assemble``) keeps working: the
finder below answers an old dotted path, and any module under it, with the module at its
new place (the same module object, so nothing is loaded or registered twice). New code
imports from the new places; docs/architecture.md lists them.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
from types import ModuleType

#: old path under ``spinbeam.`` → new path under ``spinbeam.``
MOVED: dict[str, str] = {
    "errors": "core.errors",
    "checks": "core.checks",
    "registry": "core.registry",
    "signals": "core.signals",
    "piecewise": "core.piecewise",
    "timefunctions": "core.timefunctions",
    "references": "core.references",
    "progress": "core.progress",
    "version": "core.version",
    "spectral": "core.spectral",
    "initial": "inputs.initial",
    "loads": "inputs.loads",
    "damping": "inputs.damping",
    "control": "inputs.control",
    "maneuvers": "inputs.maneuvers",
    "profiles": "inputs.profiles",
    "shapers": "inputs.shapers",
    "presets": "inputs.presets",
    "config": "inputs.config",
    "exact": "discretisation.closed_form",
    "basis": "discretisation.basis",
    "matrices": "discretisation.matrices",
    "collocation": "discretisation.collocation",
    "eigen": "discretisation.eigen",
    "steady": "discretisation.steady",
    "equations": "physics.equations",
    "reissner": "physics.reissner",
    "_exact_compiled": "physics._reissner_compiled",
    "residual": "physics.residual",
    "variants": "physics.variants",
    "io": "outputs.io",
    "provenance": "outputs.provenance",
    "summary": "outputs.summary",
    "_peak_kernel": "outputs._peak_kernel",
    "results": "outputs.results",
    "plotting": "outputs.plotting",
    "animation": "outputs.animation",
    "simulate": "simulation.simulate",
    "batch": "simulation.batch",
    "modal": "analyses.modal",
    "linearize": "analyses.linearize",
    "convergence": "analyses.convergence",
    "paper": "analyses.paper",
    "maneuver_design": "analyses.design",
    "report": "analyses.report",
    "stiffening": "studies.stiffening",
}


def new_name(fullname: str) -> str | None:
    """The new dotted name of the old module ``fullname`` (``None`` if it did not move).

    Examples
    --------
    >>> new_name("spinbeam.modal")
    'spinbeam.analyses.modal'
    >>> new_name("spinbeam.basis.polynomial")
    'spinbeam.discretisation.basis.polynomial'
    >>> new_name("spinbeam.solvers") is None
    True
    """
    if not fullname.startswith("spinbeam."):
        return None
    head, _, rest = fullname[len("spinbeam.") :].partition(".")
    if head not in MOVED:
        return None
    return "spinbeam." + MOVED[head] + (f".{rest}" if rest else "")


class MovedFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """A meta-path finder and loader that maps an old module path to its new module."""

    def find_spec(
        self, fullname: str, path: object = None, target: ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        """A spec for an old path (``None`` for every other name)."""
        if new_name(fullname) is None:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        """The module at the new path, imported there (under its new name)."""
        target = new_name(spec.name)
        assert target is not None
        return importlib.import_module(target)

    def exec_module(self, module: ModuleType) -> None:
        """Nothing: the module was executed under its new name."""


def old_module(name: str) -> ModuleType | None:
    """The module an old attribute of the package names (``spinbeam.matrices`` after a bare
    ``import spinbeam``, as in 0.x), imported on first use; ``None`` if ``name`` is not one."""
    if name not in MOVED:
        return None
    return importlib.import_module("spinbeam." + MOVED[name])


def alias_loaded() -> None:
    """Enter the old paths of the modules already loaded in ``sys.modules``.

    ``spinbeam.simulate`` and ``spinbeam.linearize`` are functions of the package and were
    modules too; an old path loaded later through the finder would rebind the package's
    attribute to the module, so the modules the package loads anyway are entered here.
    """
    for old, new in MOVED.items():
        module = sys.modules.get("spinbeam." + new)
        if module is not None:
            sys.modules.setdefault("spinbeam." + old, module)


def install() -> None:
    """Put the finder on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, MovedFinder) for f in sys.meta_path):
        sys.meta_path.append(MovedFinder())

"""Provenance: what made a file. Every file spinbeam writes records it.

A record is a JSON-able dict: the spinbeam version, the fully resolved configuration of the
case (``spinbeam.case_to_dict``: every key, defaults included, so that it rebuilds the case
exactly; a Python callable appears as ``"<python callable NAME>"``), what the file is, and
when it was written (UTC). Where it goes:

* **CSV**: a JSON sidecar ``FILE.csv.json`` next to ``FILE.csv`` (the CSV itself stays a plain
  table with one header row: ``pandas.read_csv(FILE)``, ``numpy.genfromtxt(FILE,
  delimiter=",", names=True)``);
* **PNG, PDF, SVG**: the image's metadata (PNG text chunks ``Software`` and ``Description``,
  the PDF ``Creator``/``Subject``, the SVG ``Description``), the record as JSON;
* **NPZ**: a ``provenance`` entry (JSON text) in the archive;
* **netCDF/Zarr** (sweeps): dataset attributes (version, the study file's text, settings).

Examples
--------
>>> import spinbeam
>>> from spinbeam.outputs.provenance import record
>>> info = record(spinbeam.preset("paper-hL0.10"), what="example")
>>> info["spinbeam_version"] == spinbeam.__version__, info["config"]["model"]["drive"]
(True, 'velocity')
"""

from __future__ import annotations

import datetime
import json
from typing import TYPE_CHECKING, Any

from spinbeam.core.version import __version__
from spinbeam.inputs.config import case_to_dict

if TYPE_CHECKING:
    from spinbeam.inputs.case import Case

__all__ = ["record", "to_json"]


def _plain(value: Any) -> Any:
    """JSON-able: callables by name, tuples as lists, numpy scalars as numbers."""
    if callable(value):
        return f"<python callable {getattr(value, '__name__', type(value).__name__)}>"
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, str):
        return value.item()
    return value


def record(case: Case | None = None, *, what: str = "", **extra: Any) -> dict[str, Any]:
    """The provenance record of a file made from ``case`` (``what``: one line on its
    content; ``extra``: more fields)."""
    out: dict[str, Any] = {
        "spinbeam_version": __version__,
        "what": what,
        "written_utc": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
    }
    if case is not None:
        out["config"] = _plain(case_to_dict(case))
    out.update({k: _plain(v) for k, v in extra.items()})
    return out


def to_json(info: dict[str, Any]) -> str:
    """The record as compact, sorted JSON text."""
    return json.dumps(info, sort_keys=True, default=str)

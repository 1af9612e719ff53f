"""A self-contained HTML report of one case: inputs, derived quantities, time histories,
summary, validity checks, version and configuration.

The file needs nothing but a browser: the figures are PNG images inlined as ``data:`` URIs,
the styles are inline, and there are no scripts, fonts or links to fetch. Contents:

* the inputs, section by section (the fully resolved configuration);
* derived quantities: the first natural frequencies with the hub clamped and free, the
  rigid inertia μ, each variant's critical spin rate, the maneuver's peak rate over the
  first frequency θ̇_max/ω₁;
* time histories (tip deflection, hub rate, hub torque) and the summary of the run with its
  leading residual modes;
* validity checks: the small-deflection bound, a convergence check against 1.5 n terms and
  half the tolerance (:func:`spinbeam.check`), and the energy balance;
* the spinbeam version and the configuration as TOML (it reproduces the run).

Examples
--------
>>> import spinbeam
>>> from spinbeam.analyses.report import report_html
>>> case = spinbeam.load_config({"preset": "paper-hL0.10", "model": {"terms": 6},
...                              "simulation": {"dt": 1e-3}})
>>> text = report_html(case)
>>> text.startswith("<!DOCTYPE html>"), "http" not in text.replace("http-equiv", "")
(True, True)
"""

from __future__ import annotations

import base64
import html
import io
import math
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from spinbeam.analyses.modal import natural_frequencies
from spinbeam.core.errors import ConfigError, SpinbeamWarning
from spinbeam.core.registry import VARIANTS
from spinbeam.core.version import __version__
from spinbeam.discretisation.matrices import assemble
from spinbeam.inputs.case import Case
from spinbeam.inputs.config import case_to_dict, case_to_toml, dotted_keys, load_config
from spinbeam.outputs.plotting import plot_signal
from spinbeam.outputs.provenance import record, to_json
from spinbeam.simulation.simulate import check, simulate

__all__ = ["report_html"]

STYLE = """
body { font-family: sans-serif; max-width: 60em; margin: 2em auto; color: #222; }
h1 { font-size: 1.5em; }
h2 { font-size: 1.2em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.5em 0; }
td, th { border: 1px solid #ddd; padding: 0.2em 0.6em; text-align: left; font-size: 0.92em; }
th { background: #f4f4f4; } .ok { color: #1a7f37; } .warn { color: #b35900; }
pre { background: #f6f8fa; padding: 0.8em; overflow-x: auto; font-size: 0.85em; }
img { max-width: 100%; }
"""


def _table(rows: list[tuple[str, str]], head: tuple[str, str] | None = None) -> str:
    out = ["<table>"]
    if head:
        out.append(f"<tr><th>{html.escape(head[0])}</th><th>{html.escape(head[1])}</th></tr>")
    for k, v in rows:
        out.append(f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>")
    out.append("</table>")
    return "".join(out)


def _image(fig: Any) -> str:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    data = base64.b64encode(buffer.getvalue()).decode("ascii")
    return f'<img alt="figure" src="data:image/png;base64,{data}">'


def _histories(result: Any) -> str:
    from matplotlib.figure import Figure  # optional

    names = [n for n in ("tip_deflection", "theta_dot", "hub_torque") if n in result.signals]
    fig = Figure(figsize=(7.0, 1.2 + 2.0 * len(names)), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(names), 1, sharex=True))
    for ax, name in zip(axes, names, strict=True):
        plot_signal(result, name, ax=ax, color="C0")
    return _image(fig)


def _format(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_format(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_format(v)}" for k, v in value.items()) + "}"
    return str(value)


def report_html(config: str | Path | Mapping[str, Any] | Case) -> str:
    """The report of a case (simulated here, with its checks) as one HTML document.

    Parameters
    ----------
    config
        A :class:`~spinbeam.Case`, a preset name, a TOML path or a config dict.

    Returns
    -------
    str
        The document: self-contained (figures inline), with a strict content policy.
    """
    case = load_config(config)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SpinbeamWarning)
        result = simulate(case, warn=False)
        report = check(result) if result.ok else None
    notes = [str(w.message) for w in caught] + list(result.warnings)
    name = case.name or "case"
    m = case.model
    info = record(case, what="spinbeam HTML report", status=result.status)
    maneuver = case.maneuver.describe() if case.maneuver is not None else ""
    try:
        toml_text = case_to_toml(case)
    except ConfigError as exc:  # a Python callable in the case
        toml_text = f"# not writable as TOML: {exc}"
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta http-equiv="Content-Security-Policy" content="default-src \'none\'; '
        "img-src data:; style-src 'unsafe-inline'\">",
        f"<title>spinbeam report: {html.escape(name)}</title>",
        f'<meta name="generator" content="spinbeam {__version__}">',
        f'<meta name="spinbeam-provenance" content="{html.escape(to_json(info))}">',
        f"<style>{STYLE}</style></head><body>",
        f"<h1>spinbeam report: {html.escape(name)}</h1>",
        f"<p>Variant <b>{m.variant}</b>, {m.drive} drive, {m.terms} {m.trial_functions} "
        f"terms, {m.bending} bending; {html.escape(maneuver)}. spinbeam {__version__}.</p>",
    ]
    # inputs
    parts.append("<h2>Inputs</h2>")
    units = dotted_keys()
    for section, values in case_to_dict(case).items():
        if isinstance(values, dict) and values:
            rows = []
            for k, v in values.items():
                if v is None:
                    continue
                param = units.get(f"{section}.{k}")
                unit = f" {param.unit}" if param is not None and param.unit else ""
                rows.append((k, _format(v) + unit))
            parts.append(f"<h3>[{html.escape(section)}]</h3>" + _table(rows))
    # derived
    matrices = assemble(case.beam, case.hub, case.tip, case.model)
    clamped = natural_frequencies(case, count=3)
    free = natural_frequencies(case, free_hub=True, count=3)
    omega1 = float(clamped.frequencies[0])
    derived = [
        ("first frequencies, hub clamped (rad/s)",
         ", ".join(f"{w:.6g}" for w in clamped.frequencies)),
        ("first frequencies, hub free (rad/s)",
         ", ".join(f"{w:.6g}" for w in free.frequencies[1:])),
        ("rigid inertia μ (kg m²)", f"{matrices.rigid_inertia:.6g}"),
    ]  # fmt: skip
    for variant in VARIANTS.names():  # every variant's, the geometrically exact one's too
        rate = VARIANTS.get(variant).critical_rate(matrices)
        text = "none (stable at every rate)" if math.isinf(rate) else f"{rate:.6g}"
        derived.append((f"critical spin rate of '{variant}' (rad/s)", text))
    peak_rate = float(np.max(np.abs(result.theta_dot))) if result.t.size else 0.0
    derived.append(("θ̇_max / ω₁", f"{peak_rate / omega1:.4g}"))
    parts.append("<h2>Derived quantities</h2>" + _table(derived))
    # time histories and summary
    parts.append("<h2>Time histories</h2>" + _histories(result))
    s = result.summary()
    summary = [
        ("status", result.status + (f": {result.message}" if result.message else "")),
        ("peak |w(L)| (mm)", f"{1e3 * s['peak_tip_deflection']:.6g}"),
        ("peak |w(L)| during the maneuver (mm)", f"{1e3 * s['peak_tip_deflection_during']:.6g}"),
        ("peak |w(L)| after the maneuver (mm)", f"{1e3 * s['peak_tip_deflection_after']:.6g}"),
        ("peak θ̇ (rad/s)", f"{s['peak_theta_dot']:.6g}"),
    ]
    for mode in result.residual(3):
        summary.append((f"residual mode {mode.mode}",
                        f"{mode.frequency_rad_s:.6g} rad/s ({mode.frequency_hz:.5g} Hz), tip "
                        f"amplitude {1e3 * mode.tip_amplitude:.4g} mm"))  # fmt: skip
    parts.append("<h2>Summary</h2>" + _table(summary))
    # validity
    limit = case.simulation.small_deflection_limit
    ratio = float(np.max(np.abs(result.tip_deflection))) / case.beam.length if result.t.size else 0
    if VARIANTS.get(m.variant).large_deflection:
        verdict = "no limit: the geometrically exact beam"
    else:
        verdict = f"{'within' if ratio <= limit else 'BEYOND'} the limit {limit:g} L"
    checks = [("small-deflection bound", f"max |w(L)|/L = {ratio:.3g} ({verdict})")]
    if report is not None:
        checks.append(("convergence (1.5 n terms, half rtol)",
                       f"largest change of a summary value {report.worst:.2e} "
                       f"({report.terms} → {report.refined_terms} terms)"))  # fmt: skip
        if report.energy_error is not None:
            checks.append(("energy balance", f"{report.energy_error:.2e} of the largest work"))
        else:
            why = (
                f"not a law of variant '{m.variant}' (not derived from a Lagrangian; "
                "'linear', 'full' and 'exact' conserve energy)"
            )
            checks.append(("energy balance", why))
        if report.note:
            checks.append(("note", report.note))
    for note in notes:
        checks.append(("warning", note))
    parts.append("<h2>Validity checks</h2>" + _table(checks))
    # provenance
    parts += [
        "<h2>Version and configuration</h2>",
        f"<p>spinbeam {__version__}; written {info['written_utc']}. The configuration below "
        "(every key, defaults included) reproduces the run: save it as <code>case.toml</code> "
        "and run <code>spinbeam simulate --config case.toml --out run.csv</code>.</p>",
        f"<pre>{html.escape(toml_text)}</pre>",
        "</body></html>",
    ]
    return "\n".join(parts)

"""Free vibration about steady spin: frequencies, mode shapes, Campbell diagrams, Southwell.

At a constant spin rate Ω (``spin_rate``) the linearised free vibration of a variant is

* **hub clamped** (held at constant rate): ``M_e ë + (K + Ω² K_c) e = 0``;
* **hub free** (``free_hub=True``): ``[[μ, cᵀ], [c, M_e]] ÿ + diag(0, K + Ω² K_c) y = 0`` with
  ``y = [θ, e]``, which has one rigid-body mode (ω = 0, reported as ``kind = "rigid"``).

``K_c`` is the variant's centrifugal matrix. ``full`` linearises to the same matrices as
``paper`` (its extra hub terms are quadratic in the deformation), and ``linear`` gives frequencies
independent of Ω. Dense LAPACK solvers are used throughout: deterministic, with no start vectors.

With a ``[damping]`` section the damped system ``M ÿ + C ẏ + (K + Ω² K_c) y = 0`` (``C`` acting
on the deformation only) is solved too: :attr:`ModalResult.damping_ratios` and
:attr:`ModalResult.complex_eigenvalues` (``λ = −ζω ± iω√(1−ζ²)``, the upper one per mode; two
real ones for an overdamped mode) are those of its first-order form, in the undamped modes'
coordinates. The small-deflection model has no gyroscopic (Coriolis) coupling: its axial
motion is not a coordinate, so the spin enters only through ``K_c``.

Mode shapes are returned on points ``x`` as ``w(x)`` and ``ψ(x)``, scaled so that
``max |w| = 1`` and signed so that the largest deflection is positive.

Examples
--------
>>> import spinbeam
>>> from spinbeam.analyses.modal import natural_frequencies
>>> m = natural_frequencies({"preset": "paper-hL0.10"}, spin_rate=0.0, count=3)
>>> [round(float(f), 3) for f in m.frequencies]
[299.087, 2823.002, 7364.963]
>>> free = natural_frequencies({"preset": "paper-hL0.10"}, free_hub=True, count=1)
>>> free.kinds, round(float(free.frequencies[1]), 1)
(('rigid', 'elastic'), 1884.7)
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linear_sum_assignment

from spinbeam.analyses.operating import OperatingPoint, case_of, operating_case
from spinbeam.core.errors import AccuracyWarning, ConfigError
from spinbeam.core.registry import VARIANTS
from spinbeam.discretisation.eigen import (
    Modes,
    check_rounding,
    damping_matrix,
    free_hub_modes,
    generalized_modes,
    gyroscopic_modes,
)
from spinbeam.discretisation.matrices import RitzMatrices, assemble
from spinbeam.discretisation.steady import spin_stiffness
from spinbeam.inputs.case import Case
from spinbeam.outputs.io import write_table
from spinbeam.outputs.plotting import plot_campbell, plot_shapes
from spinbeam.outputs.provenance import record, to_json
from spinbeam.outputs.results import SimulationResult
from spinbeam.solvers.linear import oscillators

if TYPE_CHECKING:
    import matplotlib.axes
    import pandas

__all__ = [
    "CampbellResult",
    "ModalResult",
    "campbell",
    "damped_spectrum",
    "natural_frequencies",
    "southwell",
]

FloatArray = NDArray[np.float64]
HUBS = ("clamped", "free")


def _legacy(free_hub: bool, legacy: dict[str, Any]) -> tuple[bool, dict[str, Any]]:
    """Accept the pre-0.2 keywords ``hub="clamped"|"free"`` (and pass the rest on)."""
    if "hub" in legacy:
        hub = legacy.pop("hub")
        warnings.warn(
            "hub='clamped'/'free' is deprecated; use free_hub=False/True",
            DeprecationWarning,
            stacklevel=3,
        )
        if hub not in HUBS:
            raise ConfigError("hub", "'clamped' or 'free'", hub)
        free_hub = hub == "free"
    if not isinstance(free_hub, bool):
        raise ConfigError("free_hub", "true or false", free_hub)
    return free_hub, legacy


def _system(m: RitzMatrices, variant: str, spin_rate: float, free_hub: bool) -> Modes:
    stiffness = spin_stiffness(m, variant, spin_rate)
    if free_hub:
        return free_hub_modes(stiffness, m.mass, m.coupling, m.rigid_inertia)
    return generalized_modes(stiffness, m.mass)


def _deformed_equations(case: Case, free_hub: bool) -> Any:
    """The equations of a large-deflection variant with the hub free or held (built once
    per analysis: the exact beam's take a quarter of a second)."""
    variant = VARIANTS.get(case.model.variant)
    return variant.equations(case.with_model(drive="torque" if free_hub else "velocity"))


def _deformed(
    eom: Any, case: Case, point: OperatingPoint, free_hub: bool, *, damped: bool = False
) -> tuple[RitzMatrices, Modes, NDArray[np.complex128] | None]:
    """A large-deflection variant linearised about its own steady state at ``point`` (the
    geometrically exact beam about its stretched equilibrium, :meth:`about_spin`, under the
    static ``[loads]`` at the point's time and gravity at its hub angle when the case has
    them): its matrices, its undamped modes with the Coriolis coupling (the skew part of the
    velocity matrix) and, with ``damped`` and ``[damping]``, each mode's eigenvalue with the
    damping too."""
    loads = case.loads if case.loads is not None and case.loads.active else None
    system = eom.about_spin(
        point.spin_rate, loaded=loads is not None, angle=point.hub_angle(case), time=point.time
    )
    d = system.mass.shape[0]
    velocity = np.zeros((d, d)) if system.damping is None else system.damping
    gyroscopic = 0.5 * (velocity - velocity.T)
    modes, _ = gyroscopic_modes(system.stiffness, system.mass, gyroscopic, free_hub=free_hub)
    eigenvalues = None
    if damped and case.damping is not None:
        _, eigenvalues = gyroscopic_modes(
            system.stiffness, system.mass, velocity, free_hub=free_hub
        )
    return system.matrices, modes, eigenvalues


def _kinds(modes: Modes, m: RitzMatrices, free_hub: bool) -> tuple[str, ...]:
    """``rigid``, ``elastic`` or (coordinates ``a…``: the exact beam's axial block holds
    most of its kinetic energy) ``axial``, per mode."""
    axial = np.array([name.startswith("a") for name in m.coordinate_names])
    if free_hub:
        axial = np.concatenate([[False], axial])
    out = []
    for k, rigid in enumerate(modes.rigid):
        v = modes.vectors[:, k]
        share = (
            float(v[axial] @ (modes.mass[np.ix_(axial, axial)] @ v[axial])) if axial.any() else 0.0
        )
        out.append("rigid" if rigid else ("axial" if share > 0.5 else "elastic"))
    return tuple(out)


def _warn_rounding(modes: Modes, case: Case) -> None:
    """An AccuracyWarning (or a ConfigError) when rounding limits the frequencies."""
    b = case.beam
    note = check_rounding(modes, b.length * math.sqrt(b.area / b.area_moment), case.model.shear)
    if note:
        warnings.warn(note, AccuracyWarning, stacklevel=3)


def _check_count(count: Any) -> int | None:
    if count is None:
        return None
    if isinstance(count, bool) or not isinstance(count, int | np.integer) or count < 1:
        raise ConfigError("count", "a whole number of modes of at least 1", count)
    return int(count)


def _frequencies(eigenvalues: FloatArray) -> FloatArray:
    with np.errstate(invalid="ignore"):
        return np.where(eigenvalues >= 0.0, np.sqrt(np.abs(eigenvalues)), np.nan)


class _Spectrum:
    """Shared by the modal results: frequencies from ``eigenvalues`` and the tidy table."""

    eigenvalues: FloatArray

    variant: str

    @property
    def stiffens(self) -> bool:
        """The variant's frequencies change with spin (it has θ̇² terms)."""
        return bool(VARIANTS.get(self.variant).rate_terms)

    @property
    def frequencies(self) -> FloatArray:
        """Natural frequencies (rad/s); NaN for unstable modes (ω² < 0)."""
        return _frequencies(self.eigenvalues)

    @property
    def frequencies_hz(self) -> FloatArray:
        return self.frequencies / (2.0 * math.pi)

    def rows(self) -> list[dict[str, Any]]:  # pragma: no cover - overridden
        raise NotImplementedError

    def provenance(self) -> dict[str, Any]:
        """What made this result (:func:`spinbeam.outputs.provenance.record`)."""
        return record(getattr(self, "case", None), what=f"spinbeam {type(self).__name__}")

    def to_csv(self, path: str | Path) -> Path:
        """The tidy table (:meth:`rows`) as CSV, written atomically, with the provenance
        sidecar ``PATH.json``."""
        return write_table(path, self.rows(), provenance=self.provenance())

    def to_dataframe(self) -> pandas.DataFrame:
        """The tidy table as a :class:`pandas.DataFrame` (needs pandas), with units and
        provenance in ``attrs``."""
        import pandas as pd  # optional

        frame = pd.DataFrame(self.rows())
        frame.attrs["units"] = {
            "spin_rate": "rad/s", "frequency_rad_s": "rad/s", "frequency_hz": "Hz",
            "damped_frequency_rad_s": "rad/s", "damping_ratio": "",
        }  # fmt: skip
        frame.attrs["provenance"] = self.provenance()
        return frame

    def _summary_lines(self) -> list[str]:  # pragma: no cover - overridden
        raise NotImplementedError

    def __repr__(self) -> str:
        lines = self._summary_lines()
        return "\n".join([f"<{type(self).__name__} {lines[0]}>", *(f"  {x}" for x in lines[1:])])

    def _repr_html_(self) -> str:
        import html  # start-up

        lines = self._summary_lines()
        items = "".join(f"<li>{html.escape(x)}</li>" for x in lines[1:])
        return f"<div><b>{type(self).__name__}</b> {html.escape(lines[0])}<ul>{items}</ul></div>"


@dataclass(frozen=True, eq=False, repr=False)
class ModalResult(_Spectrum):
    """Natural frequencies and modes at one spin rate.

    Parameters
    ----------
    spin_rate
        Spin rate Ω (rad/s).
    free_hub
        Whether the hub is free (else held at constant rate).
    variant
        The model variant's name.
    eigenvalues
        ``ω²`` (rad²/s²); negative means the mode diverges (unstable).
    kinds
        ``"rigid"`` or ``"elastic"`` per mode.
    vectors
        Mass-normalised eigenvectors (coordinates ``e``, or ``[θ, e]`` with the hub free).
    matrices
        The Ritz matrices of the model.
    damping_ratios
        ζ of each mode of the damped system (``None`` when undamped; 0 for the rigid mode).
    complex_eigenvalues
        The eigenvalue ``−ζω + ω√(ζ²−1)`` of each mode of the damped system (complex with a
        positive imaginary part, the damped frequency, when underdamped); ``None`` when
        undamped.
    case
        The case the modes are of (``None`` for matrices given directly).
    operating_point
        The steady state the modes are about (``None``: steady spin at ``spin_rate``).
    """

    spin_rate: float
    free_hub: bool
    variant: str
    eigenvalues: FloatArray
    kinds: tuple[str, ...]
    vectors: FloatArray
    matrices: RitzMatrices = field(repr=False)
    damping_ratios: FloatArray | None = None
    complex_eigenvalues: NDArray[np.complex128] | None = None
    case: Case | None = field(default=None, repr=False)
    operating_point: OperatingPoint | None = field(default=None, repr=False)

    @property
    def point(self) -> OperatingPoint:
        """:attr:`operating_point`, or steady spin at :attr:`spin_rate` when not given."""
        return self.operating_point or OperatingPoint(self.spin_rate)

    def _summary_lines(self) -> list[str]:
        hub = "free" if self.free_hub else "clamped"
        head = (
            f"Ω = {self.spin_rate:g} rad/s, variant {self.variant}, hub {hub}: "
            f"{len(self.kinds)} modes"
        )
        if self.point.source != "steady spin":
            head += f" (about the {self.point.source})"
        lines = [head]
        first = 1 if self.free_hub else 0
        for k, (w, kind) in enumerate(zip(self.frequencies[:6], self.kinds, strict=False)):
            number = k - first + 1 if kind == "elastic" else 0
            text = f"{kind} mode {number}: ω = {w:.6g} rad/s ({w / (2 * math.pi):.5g} Hz)"
            if self.damping_ratios is not None:
                text += f", ζ = {self.damping_ratios[k]:.4g}"
            lines.append(text)
        if len(self.kinds) > 6:
            lines.append(f"… {len(self.kinds) - 6} more (see .rows() or .to_dataframe())")
        return lines

    @property
    def damped_frequencies(self) -> FloatArray | None:
        """``ω√(1−ζ²)`` (rad/s; 0 for an overdamped mode); ``None`` when undamped."""
        if self.complex_eigenvalues is None:
            return None
        return np.asarray(np.abs(self.complex_eigenvalues.imag))

    @property
    def stable(self) -> NDArray[np.bool_]:
        """Per mode, whether ``ω² ≥ 0`` (a negative ``ω²`` diverges: beyond the critical
        rate)."""
        return self.eigenvalues >= 0.0

    @property
    def nondimensional(self) -> FloatArray:
        """``ω̄ = ω √(ρAL⁴/EI)``."""
        return self.frequencies / self.matrices.beam.frequency_scale

    @property
    def spin_parameter(self) -> float:
        """``λ = Ω √(ρAL⁴/EI)``."""
        return self.spin_rate / self.matrices.beam.frequency_scale

    def shapes(self, x: ArrayLike | None = None) -> tuple[FloatArray, FloatArray]:
        """``(w, ψ)`` of each mode on ``x`` (default 101 points), shape ``(modes, len(x))``,
        scaled to ``max |w| = 1`` with the largest deflection positive (rigid mode: the
        rigid rotation itself, ``w = 0``, ``ψ = 0`` in the rotating frame).

        Parameters
        ----------
        x
            Stations along the beam (m); default 51 from root to tip.
        """
        m = self.matrices
        xs = np.linspace(0.0, m.beam.length, 101) if x is None else np.asarray(x, float)
        e = self.vectors[1:] if self.free_hub else self.vectors
        w = m.deflection(xs, e.T)
        psi = m.rotation(xs, e.T)
        for k in range(w.shape[0]):
            i = int(np.argmax(np.abs(w[k])))
            scale = w[k, i]
            if abs(scale) > 0.0 and self.kinds[k] == "elastic":
                w[k] /= scale
                psi[k] /= scale
        return w, psi

    def plot_shapes(
        self, ax: matplotlib.axes.Axes | None = None, count: int = 3
    ) -> matplotlib.axes.Axes:
        """The first ``count`` elastic mode shapes ``w(x)`` (scaled to max ``|w|`` = 1).

        Parameters
        ----------
        ax
            Axes to draw on (default: a new figure's).
        count
            How many modes.
        """
        x = np.linspace(0.0, self.matrices.beam.length, 201)
        w, _ = self.shapes(x)
        elastic = [k for k, kind in enumerate(self.kinds) if kind == "elastic"][:count]
        labels = [f"mode {n + 1}: {self.frequencies[k]:.5g} rad/s" for n, k in enumerate(elastic)]
        return plot_shapes(x, w[elastic], labels, ax=ax)

    def rows(self) -> list[dict[str, Any]]:
        """Tidy rows: ``spin_rate, mode, frequency_rad_s, frequency_hz, kind, stable``, and
        with damping ``damping_ratio, damped_frequency_rad_s``."""
        rows = _rows(self.spin_rate, self.free_hub, self.frequencies, self.kinds, self.eigenvalues)
        if self.damping_ratios is not None and self.damped_frequencies is not None:
            for row, zeta, wd in zip(
                rows, self.damping_ratios, self.damped_frequencies, strict=True
            ):
                row["damping_ratio"] = float(zeta)
                row["damped_frequency_rad_s"] = float(wd)
        return rows


def damped_spectrum(
    modes: Modes, damping: FloatArray, free_hub: bool
) -> tuple[FloatArray, NDArray[np.complex128]]:
    """Damping ratios and eigenvalues (one per mode) of ``M ÿ + C ẏ + K y = 0`` for the
    undamped ``modes`` of ``(K, M)`` and the elastic damping ``C_e`` (on ``e``; the hub row
    of a free hub is undamped). Unstable modes get NaN.

    Parameters
    ----------
    modes
        The undamped modes of ``(K, M)``.
    damping
        The elastic damping matrix ``C_e`` (on ``e``).
    free_hub
        Whether the hub row is a free hub's (undamped).
    """
    n = modes.vectors.shape[0]
    c = np.zeros((n, n))
    c[n - damping.shape[0] :, n - damping.shape[0] :] = damping
    phi = modes.vectors
    stable = modes.eigenvalues >= 0.0
    zeta = np.full(phi.shape[1], np.nan)
    lam = np.full(phi.shape[1], np.nan + 0j)
    keep = np.flatnonzero(stable)
    sub = phi[:, keep]
    osc = oscillators(modes.omega[keep], modes.rigid[keep], sub.T @ c @ sub)
    zeta[keep] = osc.zeta
    w = osc.omega
    lam[keep] = -osc.zeta * w + w * np.sqrt((osc.zeta**2 - 1.0).astype(complex))
    return zeta, lam


def _rows(
    spin_rate: float,
    free_hub: bool,
    frequencies: FloatArray,
    kinds: tuple[str, ...],
    eigenvalues: FloatArray,
) -> list[dict[str, Any]]:
    first_elastic = 1 if free_hub else 0
    out = []
    for k, (f, kind) in enumerate(zip(frequencies, kinds, strict=True)):
        out.append(
            {
                "spin_rate": float(spin_rate),
                "mode": k - first_elastic + 1 if kind != "rigid" else 0,
                "frequency_rad_s": float(f),
                "frequency_hz": float(f) / (2 * math.pi),
                "kind": kind,
                "stable": bool(eigenvalues[k] >= 0.0),
                "omega": float(spin_rate),  # the column's former name, kept for old scripts
            }
        )
    return out


def natural_frequencies(
    config: str | Path | Mapping[str, Any] | Case | SimulationResult,
    spin_rate: float | None = None,
    *,
    free_hub: bool = False,
    count: int | None = None,
    time: float | None = None,
    **model: Any,
) -> ModalResult:
    """Natural frequencies and mode shapes at spin rate ``spin_rate`` (rad/s), or about the
    state a run passes through at ``time``.

    Parameters
    ----------
    config
        A case, a TOML path or a config dict (no maneuver needed); or a run's
        :class:`~spinbeam.SimulationResult`, with ``time``.
    spin_rate
        Spin rate Ω (rad/s; default 0; not with a run). (``omega=`` is accepted as a
        deprecated alias.)
    free_hub
        ``False``: hub held at constant rate; ``True``: hub free (a rigid-body mode first).
        (``hub="clamped"|"free"`` is accepted as a deprecated alias.)
    count
        Number of modes (elastic ones; with the hub free the rigid mode comes first in
        addition). Default: all.
    time
        With a run: the time (s) of its state: the steady state the run passes through there
        (its spin rate; for the exact variant also its hub angle and loads;
        :mod:`spinbeam.analyses.operating`). Recorded as :attr:`ModalResult.operating_point`.
    **model
        Overrides of ``[model]`` keys, e.g. ``bending="out-of-plane"``, ``shear=False``,
        ``terms=16``, ``variant="softening"``.
    """
    if "omega" in model:
        warnings.warn("omega= is deprecated; use spin_rate=", DeprecationWarning, stacklevel=2)
        spin_rate = model.pop("omega")
    free_hub, model = _legacy(free_hub, model)
    count = _check_count(count)
    case, point = operating_case(config, spin_rate, time, model)
    spin_rate = point.spin_rate
    if VARIANTS.get(case.model.variant).large_deflection:
        eom = _deformed_equations(case, free_hub)
        m, modes, clam = _deformed(eom, case, point, free_hub, damped=True)
        zeta = None
        if clam is not None:  # ζ = −Re λ/|λ|; 0 for the rigid mode (λ = 0), as damped_spectrum
            size = np.abs(clam)
            zeta = np.where(size > 0.0, -np.real(clam) / np.where(size > 0.0, size, 1.0), 0.0)
    else:
        m = assemble(case.beam, case.hub, case.tip, case.model)
        modes = _system(m, case.model.variant, spin_rate, free_hub)
        _warn_rounding(modes, case)
        c = damping_matrix(case.damping, m.stiffness, m.mass)
        zeta, clam = damped_spectrum(modes, c, free_hub) if c is not None else (None, None)
    lam, vec = modes.eigenvalues, modes.vectors
    kinds = _kinds(modes, m, free_hub)
    if count is not None:
        keep = count + (1 if free_hub else 0)
        lam, vec, kinds = lam[:keep], vec[:, :keep], kinds[:keep]
        if zeta is not None and clam is not None:
            zeta, clam = zeta[:keep], clam[:keep]
    return ModalResult(
        spin_rate=spin_rate,
        free_hub=free_hub,
        variant=case.model.variant,
        eigenvalues=lam.copy(),
        kinds=kinds,
        vectors=vec.copy(),
        matrices=m,
        damping_ratios=zeta,
        complex_eigenvalues=clam,
        case=case,
        operating_point=point,
    )


def _mac(a: FloatArray, b: FloatArray, mass: FloatArray) -> FloatArray:
    """Mass-weighted modal assurance criterion between the columns of ``a`` and ``b``."""
    cross = a.T @ mass @ b
    na = np.einsum("ij,ij->j", a, mass @ a)
    nb = np.einsum("ij,ij->j", b, mass @ b)
    return cross**2 / np.outer(na, nb)


@dataclass(frozen=True, eq=False, repr=False)
class CampbellResult(_Spectrum):
    """Frequencies against spin rate, branches tracked by the modal assurance criterion.

    ``eigenvalues[i, k]`` is ω² of branch ``k`` (numbered by order at ``spin_rates[0]``) at
    ``spin_rates[i]``; ``mac[i, k]`` how well branch ``k`` at step ``i`` matches step ``i−1``
    (1 = identical shape). With the hub free, branch 0 is the rigid mode.

    Parameters
    ----------
    spin_rates
        The spin rates Ω (rad/s), increasing.
    free_hub
        Whether the hub is free (else held at constant rate).
    variant
        The model variant's name.
    eigenvalues
        ``ω²`` (rad²/s²) per spin rate and branch.
    mac
        The modal assurance criterion of each branch against the previous spin rate.
    kinds
        ``"rigid"`` or ``"elastic"`` per branch.
    matrices
        The Ritz matrices of the model.
    derivatives
        ``dω²/dΩ²`` of each branch at ``spin_rates[0]`` (``φᵀK_cφ``).
    case
        The case the diagram is of (``None`` for matrices given directly).
    """

    spin_rates: FloatArray
    free_hub: bool
    variant: str
    eigenvalues: FloatArray
    mac: FloatArray
    kinds: tuple[str, ...]
    matrices: RitzMatrices = field(repr=False)
    derivatives: FloatArray = field(repr=False)
    case: Case | None = field(default=None, repr=False)

    def _summary_lines(self) -> list[str]:
        hub = "free" if self.free_hub else "clamped"
        rates = self.spin_rates
        lines = [
            f"{rates.size} spin rates from {rates[0]:g} to {rates[-1]:g} rad/s, variant "
            f"{self.variant}, hub {hub}: {len(self.kinds)} branches"
        ]
        offset = 1 if self.free_hub else 0
        for k, kind in enumerate(self.kinds[:6]):
            first, last = self.frequencies[0, k], self.frequencies[-1, k]
            number = k - offset + 1 if kind == "elastic" else 0
            lines.append(f"{kind} mode {number}: ω from {first:.6g} to {last:.6g} rad/s")
        unstable = ~(self.eigenvalues >= 0.0)
        if np.any(unstable):
            i = int(np.argmax(np.any(unstable, axis=1)))
            lines.append(f"unstable from Ω = {rates[i]:g} rad/s")
        return lines

    def to_xarray(self) -> Any:
        """Frequencies over ``spin_rate`` × ``branch`` as an :class:`xarray.Dataset` with
        units and the provenance (needs xarray)."""
        import xarray as xr  # optional

        info = self.provenance()
        return xr.Dataset(
            {
                "frequency": (("spin_rate", "branch"), self.frequencies,
                              {"units": "rad/s", "long_name": "natural frequency"}),
                "mac": (("spin_rate", "branch"), self.mac,
                        {"units": "1", "long_name": "MAC with the spin rate before"}),
            },
            coords={
                "spin_rate": ("spin_rate", self.spin_rates, {"units": "rad/s"}),
                "branch": ("branch", np.arange(len(self.kinds))),
                "kind": ("branch", np.array(self.kinds, dtype=object)),
            },
            attrs={"spinbeam_version": info["spinbeam_version"], "variant": self.variant,
                   "free_hub": int(self.free_hub), "config": to_json(info.get("config", {}))},
        )  # fmt: skip

    def crossings(self, orders: int = 4) -> list[dict[str, Any]]:
        """Where each elastic branch crosses an excitation line ``ω = kΩ`` (k = 1 …
        ``orders``): ``mode``, ``order`` k, ``spin_rate`` and ``frequency`` (rad/s), found by
        linear interpolation between the spin rates computed.

        Parameters
        ----------
        orders
            The highest excitation order k.
        """
        out = []
        offset = 1 if self.free_hub else 0
        for k, kind in enumerate(self.kinds):
            if kind != "elastic":
                continue
            w = self.frequencies[:, k]
            for order in range(1, orders + 1):
                gap = w - order * self.spin_rates
                for i in np.flatnonzero(np.sign(gap[:-1]) * np.sign(gap[1:]) < 0):
                    f = gap[i] / (gap[i] - gap[i + 1])
                    rate = self.spin_rates[i] + f * (self.spin_rates[i + 1] - self.spin_rates[i])
                    out.append(
                        {"mode": k - offset + 1, "order": order, "spin_rate": float(rate),
                         "frequency": float(order * rate)}
                    )  # fmt: skip
        return out

    def southwell(self, fit_max: float | None = None) -> dict[str, FloatArray]:
        """Southwell coefficients ``φ_k`` of ``ω_k² = ω_k0² + φ_k Ω²``.

        Returns ``exact`` (the eigenvalue derivative ``φᵀK_cφ`` at Ω = 0, when the diagram
        starts at 0) and ``fit`` (least squares over the points with ``Ω ≤ fit_max``; default
        the smaller of the largest Ω and a fifth of the first elastic frequency).

        Parameters
        ----------
        fit_max
            The largest spin rate of the fit (rad/s); default as above.
        """
        elastic = [k for k, kind in enumerate(self.kinds) if kind == "elastic"]
        if fit_max is None:
            first = float(self.frequencies[0, elastic[0]])
            fit_max = min(float(self.spin_rates.max()), 0.2 * first)
        sel = np.abs(self.spin_rates) <= fit_max * (1 + 1e-12)
        if sel.sum() >= 2:
            x = self.spin_rates[sel] ** 2
            design = np.column_stack([np.ones_like(x), x])
            coef = np.linalg.lstsq(design, self.eigenvalues[sel][:, elastic], rcond=None)[0]
            out = {"fit": coef[1], "omega0": np.sqrt(np.clip(coef[0], 0.0, None))}
        else:  # one spin rate: nothing to fit
            out = {"fit": np.full(len(elastic), np.nan), "omega0": np.full(len(elastic), np.nan)}
        out["exact"] = (
            self.derivatives[elastic]
            if self.spin_rates[0] == 0.0
            else np.full(len(elastic), np.nan)
        )
        return out

    def rows(self) -> list[dict[str, Any]]:
        """Tidy rows: ``spin_rate, mode, frequency_rad_s, frequency_hz, kind, stable``
        (and ``omega``, the spin rate under its former column name)."""
        out = []
        for i, rate in enumerate(self.spin_rates):
            out += _rows(
                float(rate), self.free_hub, self.frequencies[i], self.kinds, self.eigenvalues[i]
            )
        return out

    def plot(
        self,
        ax: matplotlib.axes.Axes | None = None,
        *,
        hz: bool = False,
        units: str | None = None,
        rigid: bool = False,
        orders: int = 4,
        **kwargs: Any,
    ) -> matplotlib.axes.Axes:
        """Frequencies against spin rate with the labelled ``kΩ`` lines and their crossings
        (:func:`spinbeam.outputs.plotting.plot_campbell`).

        Parameters
        ----------
        ax
            Axes to draw on (default: a new figure's).
        hz
            Frequencies in Hz (the same as ``units="Hz"``).
        units
            ``"rad/s"``, ``"Hz"`` or ``"rpm"`` for both axes.
        rigid
            Draw the rigid branch of a free hub too.
        orders
            The excitation lines ``ω = kΩ`` drawn, k = 1 … ``orders``.
        **kwargs
            Passed to :meth:`matplotlib.axes.Axes.plot` for the branches.
        """
        return plot_campbell(self, ax=ax, hz=hz, units=units, rigid=rigid, orders=orders, **kwargs)


def campbell(
    config: str | Path | Mapping[str, Any] | Case,
    spin_rates: ArrayLike,
    *,
    free_hub: bool = False,
    count: int | None = None,
    **model: Any,
) -> CampbellResult:
    """Frequencies over a range of spin rates with branches tracked by MAC.

    All modes of the Ritz model are tracked from one spin rate to the next (maximum
    total mass-weighted MAC, by the Hungarian algorithm), so branches keep their identity
    through veerings and crossings; the first ``count`` branches (ordered at
    ``omegas[0]``) are reported.

    Parameters
    ----------
    config
        As for :func:`natural_frequencies`.
    spin_rates
        Increasing spin rates (rad/s). Steps small enough that shapes change little between
        neighbours make the tracking reliable; ``mac`` reports how well each step matched.
    free_hub
        As for :func:`natural_frequencies`.
    count
        Number of elastic branches to report (default: all).
    **model
        As for :func:`natural_frequencies`.
    """
    free_hub, model = _legacy(free_hub, model)
    count = _check_count(count)
    try:
        rates = np.asarray(spin_rates, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ConfigError("spin_rates", "a list of finite spin rates (rad/s)", spin_rates) from None
    if rates.size == 0 or not np.all(np.isfinite(rates)):
        raise ConfigError("spin_rates", "one or more finite spin rates (rad/s)", spin_rates)
    if rates.size > 1 and np.any(np.diff(rates) <= 0.0):
        raise ConfigError("spin_rates", "strictly increasing spin rates", spin_rates)
    case = case_of(config, model)
    variant = case.model.variant
    deformed = VARIANTS.get(variant).large_deflection

    if deformed:  # about the stretched equilibrium at each rate, the Coriolis terms included
        eom = _deformed_equations(case, free_hub)
        m, first, _ = _deformed(eom, case, OperatingPoint(float(rates[0])), free_hub)
    else:
        m = assemble(case.beam, case.hub, case.tip, case.model)
        first = _system(m, variant, float(rates[0]), free_hub)

    def system(rate: float) -> Modes:
        return (
            _deformed(eom, case, OperatingPoint(rate), free_hub)[1]
            if deformed
            else _system(m, variant, rate, free_hub)
        )

    if not deformed:
        _warn_rounding(first, case)
    size = first.eigenvalues.size
    lam = np.empty((rates.size, size))
    mac = np.ones((rates.size, size))
    lam[0] = first.eigenvalues
    tracked = first.vectors
    kinds = _kinds(first, m, free_hub)

    def matched(modes: Modes, previous: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        score = _mac(previous, modes.vectors, first.mass)
        rows, cols = linear_sum_assignment(-score)
        order = cols[np.argsort(rows)]
        return modes.eigenvalues[order], score[np.arange(size), order], modes.vectors[:, order]

    if deformed:  # dω²/dΩ² at the first rate, by a difference over a small step in Ω²
        positive = first.eigenvalues[first.eigenvalues > 0.0]
        step = 1e-2 * math.sqrt(float(positive.min())) if positive.size else 1.0  # rad/s
        near = math.sqrt(float(rates[0]) ** 2 + step**2)
        derivatives = (matched(system(near), tracked)[0] - first.eigenvalues) / step**2
    else:
        kc = VARIANTS.get(variant).centrifugal(m)
        kc_full = np.pad(kc, ((1, 0), (1, 0))) if free_hub else kc
        derivatives = np.einsum("ij,ij->j", tracked, kc_full @ tracked)
    for i in range(1, rates.size):
        lam[i], mac[i], tracked = matched(system(float(rates[i])), tracked)
    keep = size if count is None else count + (1 if free_hub else 0)
    return CampbellResult(
        spin_rates=rates,
        free_hub=free_hub,
        variant=variant,
        eigenvalues=lam[:, :keep],
        mac=mac[:, :keep],
        kinds=kinds[:keep],
        matrices=m,
        derivatives=derivatives[:keep],
        case=case,
    )


def southwell(
    config: str | Path | Mapping[str, Any] | Case,
    *,
    free_hub: bool = False,
    count: int = 3,
    **model: Any,
) -> FloatArray:
    """Southwell coefficients ``φ_k = dω_k²/dΩ²`` at Ω = 0 (eigenvalue perturbation),
    for the first ``count`` elastic modes.

    Parameters
    ----------
    config
        As for :func:`natural_frequencies`.
    free_hub
        As for :func:`natural_frequencies`.
    count
        How many elastic modes.
    **model
        As for :func:`natural_frequencies`.

    Examples
    --------
    >>> from spinbeam.analyses.modal import southwell
    >>> beam = {"length": 1.0, "youngs_modulus": 1.0, "density": 1.0, "area": 1.0,
    ...         "area_moment": 1.0}
    >>> phi = southwell({"beam": beam}, bending="out-of-plane", shear=False,
    ...                 rotary_inertia=False, terms=16)
    >>> [round(float(p), 4) for p in phi]   # exact perturbation: 1.1933, 6.4782, 17.8595
    [1.1933, 6.4782, 17.8595]
    """
    result = campbell(config, [0.0], free_hub=free_hub, count=count, **model)
    return result.southwell(fit_max=0.0)["exact"]

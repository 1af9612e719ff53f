"""Result objects: named signals, tables, plots and files.

:class:`SimulationResult` holds every output of spec §6 as a numpy array named as the spec
names it (``result.tip_deflection``, not ``y[3]``), the elastic coordinates for the deformed
shape, and how the run ended (``status``, ``message``, ``warnings``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from spinbeam.errors import SpinbeamError
from spinbeam.io import atomic_write, write_csv
from spinbeam.spectral import dominant_frequency

if TYPE_CHECKING:
    import matplotlib.axes
    import pandas

    from spinbeam.inputs import Case
    from spinbeam.matrices import RitzMatrices

__all__ = ["COLUMNS", "UNITS", "SimulationResult"]

FloatArray = NDArray[np.float64]

#: Columns of :meth:`SimulationResult.to_csv`, in order: the outputs of spec §6.
COLUMNS = (
    "t",
    "theta",
    "theta_dot",
    "theta_ddot",
    "hub_torque",
    "tip_deflection",
    "tip_slope",
    "root_moment",
    "root_shear",
    "energy",
    "work",
)

#: SI unit of each column.
UNITS = {
    "t": "s",
    "theta": "rad",
    "theta_dot": "rad/s",
    "theta_ddot": "rad/s^2",
    "hub_torque": "N m",
    "tip_deflection": "m",
    "tip_slope": "rad",
    "root_moment": "N m",
    "root_shear": "N",
    "energy": "J",
    "work": "J",
}

LABELS = {
    "t": "time",
    "theta": "hub angle θ",
    "theta_dot": "hub rate θ̇",
    "theta_ddot": "hub acceleration θ̈",
    "hub_torque": "hub torque M",
    "tip_deflection": "tip deflection w(L)",
    "tip_slope": "tip section rotation ψ(L)",
    "root_moment": "root bending moment EIψ'(0)",
    "root_shear": "root shear force κGA(w'(0) − ψ(0))",
    "energy": "Jacobi integral h",
    "work": "hub work ∫M θ̇ dt",
}


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """The outcome of :func:`spinbeam.run`.

    Attributes
    ----------
    t, theta, theta_dot, theta_ddot, hub_torque, tip_deflection, tip_slope, root_moment, \
root_shear
        The outputs of spec §6 at the output times (SI units; see :data:`UNITS`).
    energy
        The Jacobi integral ``h`` (J); ``energy − energy[0] − work`` vanishes for the
        ``linear`` and ``full`` variants.
    work
        ``∫₀ᵗ M θ̇ dt`` (J), by cumulative Simpson's rule on the output grid.
    coordinates, coordinate_rates
        Elastic coordinates ``e(t)`` and ``ė(t)``, shape ``(len(t), N)``.
    status
        ``"ok"``, ``"diverged"`` or ``"failed"``; if not ``"ok"`` the arrays stop where the
        integration stopped and ``message`` says when and why.
    warnings
        Messages about the validity of the result (e.g. small-deflection range exceeded).
    stats
        Integrator statistics (steps, force evaluations, wall time, …).
    """

    t: FloatArray
    theta: FloatArray
    theta_dot: FloatArray
    theta_ddot: FloatArray
    hub_torque: FloatArray
    tip_deflection: FloatArray
    tip_slope: FloatArray
    root_moment: FloatArray
    root_shear: FloatArray
    energy: FloatArray
    work: FloatArray
    coordinates: FloatArray
    coordinate_rates: FloatArray
    case: Case | None = None
    matrices: RitzMatrices | None = field(default=None, repr=False)
    status: str = "ok"
    message: str = ""
    warnings: tuple[str, ...] = ()
    stats: dict[str, Any] = field(default_factory=dict)

    # ------------------------------------------------------------------ access
    @property
    def ok(self) -> bool:
        """True when the integration reached ``t_end``."""
        return self.status == "ok"

    def columns(self) -> dict[str, FloatArray]:
        """The named output arrays of :data:`COLUMNS`, in order."""
        return {name: getattr(self, name) for name in COLUMNS}

    def deflection(self, x: ArrayLike | None = None) -> FloatArray:
        """Deformed shape ``w(x, t)``, shape ``(len(t), len(x))``; ``x`` defaults to 51
        points from root to tip."""
        if self.matrices is None:
            raise ValueError("this result has no Ritz matrices (loaded from a file?)")
        xs = np.linspace(0.0, self.matrices.beam.length, 51) if x is None else np.asarray(x)
        return self.matrices.deflection(xs, self.coordinates)

    def section_rotation(self, x: ArrayLike | None = None) -> FloatArray:
        """Section rotation ``ψ(x, t)``, shape ``(len(t), len(x))``."""
        if self.matrices is None:
            raise ValueError("this result has no Ritz matrices (loaded from a file?)")
        xs = np.linspace(0.0, self.matrices.beam.length, 51) if x is None else np.asarray(x)
        return self.matrices.rotation(xs, self.coordinates)

    # ------------------------------------------------------------------ summaries
    @property
    def maneuver_end(self) -> float | None:
        """End of the forced phase of the maneuver (s), if it has one."""
        if self.case is None or self.case.maneuver is None:
            return None
        return self.case.maneuver.active_until

    def summary(self) -> dict[str, float]:
        """Peak ``|w_L|`` during and after the maneuver, the residual vibration frequency
        (rad/s and Hz) and the peak hub rate."""
        end = self.maneuver_end
        w = self.tip_deflection
        during = self.t <= end if end is not None else np.ones_like(self.t, dtype=bool)
        after = ~during
        out = {
            "peak_tip_deflection": float(np.max(np.abs(w))) if w.size else math.nan,
            "peak_tip_deflection_during": float(np.max(np.abs(w[during])))
            if np.any(during)
            else math.nan,
            "peak_tip_deflection_after": float(np.max(np.abs(w[after])))
            if np.any(after)
            else math.nan,
            "peak_theta_dot": float(np.max(np.abs(self.theta_dot))) if w.size else math.nan,
        }
        freq = dominant_frequency(self.t[after], w[after]) if np.sum(after) >= 8 else math.nan
        out["residual_frequency_rad_s"] = freq
        out["residual_frequency_hz"] = freq / (2.0 * math.pi)
        return out

    # ------------------------------------------------------------------ output
    def to_csv(self, path: str | Path) -> Path:
        """Write :data:`COLUMNS` with a header row; the file appears only when complete."""
        return write_csv(path, self.columns())

    def to_dataframe(self) -> pandas.DataFrame:
        """The columns as a :class:`pandas.DataFrame` indexed by ``t`` (needs pandas)."""
        try:
            import pandas as pd
        except ImportError:  # pragma: no cover - depends on the environment
            raise ImportError("to_dataframe needs pandas: pip install 'spinbeam[pandas]'") from None
        frame = pd.DataFrame(self.columns())
        return frame.set_index("t")

    def plot(
        self, signal: str = "tip_deflection", ax: matplotlib.axes.Axes | None = None, **kwargs: Any
    ) -> matplotlib.axes.Axes:
        """Plot one named signal against time; returns the axes."""
        from spinbeam.plotting import plot_signal

        return plot_signal(self, signal, ax=ax, **kwargs)

    def save(self, path: str | Path) -> Path:
        """Save arrays and metadata to a ``.npz`` archive (see :func:`load_result`)."""
        from spinbeam.config import case_to_dict

        meta = {
            "status": self.status,
            "message": self.message,
            "warnings": list(self.warnings),
            "stats": self.stats,
            "case": case_to_dict(self.case) if self.case is not None else None,
        }
        arrays = {name: getattr(self, name) for name in COLUMNS}
        arrays["coordinates"] = self.coordinates
        arrays["coordinate_rates"] = self.coordinate_rates

        def write(target: Path) -> None:
            with open(target, "wb") as handle:
                np.savez_compressed(
                    handle, metadata=np.array(json.dumps(meta, default=str)), **arrays
                )

        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_suffix(".npz")
        return atomic_write(path, write)


def load_result(path: str | Path) -> SimulationResult:
    """Read a result written by :meth:`SimulationResult.save`.

    The case is rebuilt from the stored config when possible (a Python-callable maneuver
    cannot be stored), and the Ritz matrices are re-assembled so that
    :meth:`~SimulationResult.deflection` works.
    """
    with np.load(Path(path), allow_pickle=False) as data:
        meta = json.loads(str(data["metadata"]))
        arrays = {name: data[name] for name in (*COLUMNS, "coordinates", "coordinate_rates")}
    case = matrices = None
    if meta.get("case"):
        from spinbeam.config import load_config
        from spinbeam.matrices import assemble

        try:
            case = load_config(meta["case"])
            matrices = assemble(case.beam, case.hub, case.tip, case.model)
        except SpinbeamError:  # e.g. a callable maneuver or a moved table file
            case = matrices = None
    return SimulationResult(
        **arrays,
        case=case,
        matrices=matrices,
        status=meta["status"],
        message=meta["message"],
        warnings=tuple(meta["warnings"]),
        stats=meta["stats"],
    )

"""State-space models of the hub–beam plant about steady spin, for control design.

:func:`linearize` returns ``ẋ = A x + B u``, ``y = C x + D u`` of a case linearised about
steady spin at ``Ω`` (``spin_rate``), with named states, inputs and outputs, and
:meth:`LinearModel.to_control` hands it to python-control.

**The plant.** With ``y = [θ; e]`` the small-deflection equations about ``θ̇ = Ω`` are

* torque drive: ``M₀ ÿ + C₀ ẏ + diag(0, K + Ω² K_c) y = b_M M + b_F F + b_T T``;
* velocity drive: ``θ̈ = a`` (the input ``hub_acceleration``) and
  ``M_e ë + C_e ė + (K + Ω² K_c) e = −c a + F Φ_w(L) + T Ψ(L)``,

with ``M₀ = [[μ, cᵀ], [c, M_e]]``, ``C₀ = diag(0, C_e)`` (the ``[damping]`` section), ``K_c``
the variant's centrifugal matrix, ``F`` the tip force and ``T`` the tip moment (their hub rows
``b = [R + L; Φ_w(L)]`` and ``[1; Ψ(L)]`` in-plane). The θ̇² terms linearise to ``Ω² K_c e``
(``δ(θ̇²) K_c e`` is of second order about the undeformed state) and the ``full`` variant's
hub inertia terms are quadratic in ``e``: every variant linearises to ``K + Ω² K_c`` and the
``linear`` variant at ``Ω = 0`` is exact. ``[loads]``, ``[initial]`` and ``[control]`` are not
part of the plant (the loads you want to design against are inputs; the loop is yours to
close).

**Coordinates.** The states are modal: ``y = Φ q`` with the mass-normalised modes of the
undamped plant (the rigid mode first under the torque drive; under the velocity drive θ itself
comes first), ordered positions then rates: ``x = [q; q̇]``, named ``rigid``/``theta``,
``mode1``, …, then ``…_rate``. Damping enters as the full modal matrix ``Φᵀ C Φ``.

**Modal truncation** (``modes=k``) keeps the ``k`` lowest elastic modes (and the rigid mode).
The dropped modes' static response is kept as a feed-through (the *static correction*):
``D += C_y Φ_d Λ_d⁻¹ Φ_dᵀ B_y`` for the outputs that are positions (θ, deflection, slope, root
moment and shear), so that the truncated model's static gain is exact. Rate outputs and the
velocity drive's hub torque get no correction.

Examples
--------
>>> import numpy as np
>>> import spinbeam
>>> model = spinbeam.linearize(
...     "paper-hL0.10", drive="torque", variant="linear", modes=2, inputs=["hub_torque"]
... )
>>> model.A.shape, model.input_names, model.state_names[:3]
((6, 6), ('hub_torque',), ('rigid', 'mode1', 'mode2'))
>>> [round(float(w), 1) for w in model.frequencies()[:3]]
[0.0, 1884.7, 5645.0]
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from spinbeam.analyses.operating import OperatingPoint, operating_case
from spinbeam.core.errors import ConfigError
from spinbeam.core.registry import LOAD_TYPES, VARIANTS
from spinbeam.core.signals import SIGNALS
from spinbeam.core.version import __version__
from spinbeam.discretisation.eigen import Modes, damping_matrix, free_hub_modes, generalized_modes
from spinbeam.discretisation.matrices import RitzMatrices
from spinbeam.discretisation.steady import spin_stiffness
from spinbeam.inputs.case import Case
from spinbeam.outputs.io import atomic_write
from spinbeam.outputs.provenance import record, to_json
from spinbeam.outputs.results import SimulationResult
from spinbeam.physics.loads import load_inputs
from spinbeam.simulation.simulate import equations_of

__all__ = ["INPUTS", "OUTPUTS", "LinearModel", "linearize"]

FloatArray = NDArray[np.float64]

_DRIVE_INPUTS = {"torque": "hub_torque", "velocity": "hub_acceleration"}
_DRIVE_UNITS = {"hub_torque": "N m", "hub_acceleration": "rad/s^2"}


class _Inputs(Mapping[str, tuple[str, ...]]):
    """drive → its inputs: the drive's own, then the load types offered as inputs
    (:func:`spinbeam.physics.loads.load_inputs`, a plug-in's included), read when asked."""

    def __getitem__(self, drive: str) -> tuple[str, ...]:
        return (_DRIVE_INPUTS[drive], *load_inputs())

    def __iter__(self) -> Iterator[str]:
        return iter(_DRIVE_INPUTS)

    def __len__(self) -> int:
        return len(_DRIVE_INPUTS)


class _Units(Mapping[str, str]):
    """input → unit: the drives' inputs, then every load type's (its declaration)."""

    def __getitem__(self, name: str) -> str:
        if name in _DRIVE_UNITS:
            return _DRIVE_UNITS[name]
        if name in LOAD_TYPES:
            return str(LOAD_TYPES.get(name).unit)
        raise KeyError(name)

    def __iter__(self) -> Iterator[str]:
        return iter([*_DRIVE_UNITS, *LOAD_TYPES.names()])

    def __len__(self) -> int:
        return len(_DRIVE_UNITS) + len(LOAD_TYPES)


#: The inputs of each drive.
INPUTS: Mapping[str, tuple[str, ...]] = _Inputs()
#: The outputs of each drive (the simulator's signals that are linear in the state).
OUTPUTS = {
    "torque": ("theta", "theta_dot", "tip_deflection", "tip_slope", "root_moment", "root_shear"),
    "velocity": (
        "theta",
        "theta_dot",
        "tip_deflection",
        "tip_slope",
        "root_moment",
        "root_shear",
        "hub_torque",
    ),
}
#: Outputs that are positions (linear in y): they get the static correction under truncation.
POSITIONS = ("theta", "tip_deflection", "tip_slope", "root_moment", "root_shear")
#: The unit of each input.
UNITS: Mapping[str, str] = _Units()


@dataclass(frozen=True, eq=False)
class LinearModel:
    """``ẋ = A x + B u``, ``y = C x + D u`` with named signals (SI units, rad/s).

    Parameters
    ----------
    A, B, C, D
        The state-space matrices (numpy arrays).
    state_names, input_names, output_names
        Names of the states (modal: ``rigid`` or ``theta``, ``mode1``…, then their rates),
        inputs and outputs (the simulator's signal names).
    spin_rate, drive, variant
        The linearisation point and model.
    modes
        The number of elastic modes kept.
    case
        The case linearised.
    vectors
        The mode shapes the modal states are of (columns on ``y``), for :meth:`state`.
    mass
        The mass matrix they are normalised with.
    physical
        ``True`` when the states are the coordinates ``[θ; e]`` and their rates (the
        geometrically exact variant, about its deformed equilibrium).
    operating_point
        The steady state linearised about (:class:`~spinbeam.analyses.operating.OperatingPoint`:
        spin rate, hub angle, time of the loads, source); ``None``: steady spin at
        ``spin_rate``.
    """

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    spin_rate: float
    drive: str
    variant: str
    modes: int
    case: Case = field(repr=False)
    vectors: FloatArray = field(repr=False, default_factory=lambda: np.zeros((0, 0)))
    mass: FloatArray = field(repr=False, default_factory=lambda: np.zeros((0, 0)))
    #: the states are the physical coordinates ``[θ; e; θ̇; ė]`` (the geometrically exact
    #: variant, linearised about its deformed equilibrium), not modal ones
    physical: bool = False
    #: the steady state linearised about (spin rate, hub angle, time of the loads, source)
    operating_point: OperatingPoint | None = field(repr=False, default=None)

    def state(
        self,
        theta: float = 0.0,
        theta_dot: float = 0.0,
        e: ArrayLike | None = None,
        e_dot: ArrayLike | None = None,
    ) -> FloatArray:
        """The state ``x`` of physical values: hub angle and rate, Ritz coordinates ``e``
        and ``ė`` (default 0), projected on the modes kept (``q = Φᵀ M y``).

        Parameters
        ----------
        theta, theta_dot
            Hub angle (rad) and rate (rad/s).
        e, e_dot
            Ritz coordinates and their rates (default 0).

        Returns
        -------
        numpy.ndarray
            The state vector.

        Examples
        --------
        >>> import numpy as np, spinbeam
        >>> model = spinbeam.linearize("paper-hL0.10", drive="torque", modes=2)
        >>> x0 = model.state(theta=0.1)
        >>> float(np.round(model.C[model.output_names.index("theta")] @ x0, 12))
        0.1
        """
        n = self.mass.shape[0] - 1
        y = np.zeros(n + 1)
        yd = np.zeros(n + 1)
        y[0], yd[0] = theta, theta_dot
        if e is not None:
            y[1:] = np.asarray(e, dtype=float)
        if e_dot is not None:
            yd[1:] = np.asarray(e_dot, dtype=float)
        project = self.vectors.T @ self.mass
        return np.concatenate([project @ y, project @ yd])

    @property
    def point(self) -> OperatingPoint:
        """:attr:`operating_point`, or steady spin at :attr:`spin_rate` when not given."""
        return self.operating_point or OperatingPoint(self.spin_rate)

    @property
    def state_units(self) -> tuple[str, ...]:
        """Unit of every state: modal coordinates are ``√(kg) m`` (mass-normalised modes),
        the velocity drive's hub angle ``rad``, and their rates per second."""
        n = len(self.state_names) // 2
        if self.physical:  # θ, then the exact beam's p (m), q (rad) and a (m) coordinates
            positions = tuple(
                "rad" if name == "theta" or name.startswith("q") else "m"
                for name in self.state_names[:n]
            )
            return positions + tuple(f"{u}/s" for u in positions)
        positions = tuple("rad" if name == "theta" else "kg^0.5 m" for name in self.state_names[:n])
        return positions + tuple(f"{u}/s" for u in positions)

    @property
    def units(self) -> dict[str, str]:
        """Unit of every input and output."""
        out = {name: UNITS.get(name, "") for name in self.input_names}
        out.update({name: SIGNALS[name].unit for name in self.output_names})
        return out

    def poles(self) -> NDArray[np.complex128]:
        """Eigenvalues of ``A``."""
        return np.asarray(np.linalg.eigvals(self.A))

    def frequencies(self) -> FloatArray:
        """The undamped natural frequencies of the modes kept (rad/s; 0 for the rigid mode
        and the velocity drive's hub angle), lowest first; for a :attr:`physical` model,
        the magnitudes of the poles (its gyroscopic and damping terms included)."""
        n = self.A.shape[0] // 2
        if self.physical:  # |λ| of the eigenvalues of A, one of each pair (equal |λ|)
            return np.asarray(np.sort(np.abs(np.linalg.eigvals(self.A)))[::2])
        stiffness = -np.diag(self.A[n:, :n])
        return np.asarray(np.sqrt(np.maximum(stiffness, 0.0)))

    def frequency_response(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """``G(iω) = C (iωI − A)⁻¹ B + D`` at the frequencies ``omega`` (rad/s): an array of
        shape (outputs, inputs, frequencies).

        Parameters
        ----------
        omega
            Angular frequencies (rad/s).
        """
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        n = self.A.shape[0]
        out = np.empty((self.C.shape[0], self.B.shape[1], w.size), dtype=complex)
        for k, wk in enumerate(w):
            out[:, :, k] = self.C @ np.linalg.solve(1j * wk * np.eye(n) - self.A, self.B) + self.D
        return out

    def to_control(self) -> Any:
        """A ``control.StateSpace`` with the state, input and output names (needs
        python-control: ``pip install spinbeam[control]``)."""
        try:
            import control  # optional
        except ImportError:
            raise ConfigError(
                "to_control",
                "python-control installed (pip install 'spinbeam[control]' or pip install control)",
            ) from None
        return control.ss(
            self.A,
            self.B,
            self.C,
            self.D,
            states=list(self.state_names),
            inputs=list(self.input_names),
            outputs=list(self.output_names),
        )

    def arrays(self) -> dict[str, Any]:
        """Everything :meth:`save` writes, as arrays and strings."""
        return {
            "A": self.A,
            "B": self.B,
            "C": self.C,
            "D": self.D,
            "state_names": np.array(self.state_names),
            "input_names": np.array(self.input_names),
            "output_names": np.array(self.output_names),
            "input_units": np.array([self.units[n] for n in self.input_names]),
            "output_units": np.array([self.units[n] for n in self.output_names]),
            "state_units": np.array(self.state_units),
            "spin_rate": np.array(self.spin_rate),
            "drive": np.array(self.drive),
            "variant": np.array(self.variant),
            "operating_point": np.array(json.dumps(self.point.as_dict())),
            "spinbeam_version": np.array(__version__),
            "provenance": np.array(
                to_json(record(self.case, what="spinbeam linearised plant", modes=self.modes))
            ),
        }

    def save(self, path: str | Path) -> Path:
        """Write the model to ``.npz`` (numpy) or ``.mat`` (MATLAB, via scipy.io), atomically.

        Parameters
        ----------
        path
            A ``.npz`` or ``.mat`` file.
        """
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix not in (".npz", ".mat"):
            raise ConfigError("--out", "a file name ending in .npz or .mat", str(path))
        data = self.arrays()
        if suffix == ".npz":

            def write(tmp: Path) -> None:
                with open(tmp, "wb") as handle:
                    np.savez(handle, **data)

        else:
            import scipy.io  # start-up

            def write(tmp: Path) -> None:
                # names and units as cell arrays of strings (a char matrix pads them with
                # blanks); scalars and text as they are
                mat = {
                    k: (np.array(list(v), dtype=object) if v.dtype.kind == "U" and v.ndim else v)
                    for k, v in data.items()
                }
                scipy.io.savemat(tmp, mat, do_compression=True)

        return atomic_write(path, write)

    def __repr__(self) -> str:
        n = self.A.shape[0]
        return (
            f"<LinearModel {self.drive} drive, variant {self.variant!r}, Ω = {self.spin_rate:g} "
            f"rad/s: {n} states ({self.modes} elastic modes), inputs "
            f"{', '.join(self.input_names)}; outputs {', '.join(self.output_names)}>"
        )


def _names(key: str, given: Sequence[str] | None, allowed: Sequence[str]) -> tuple[str, ...]:
    if given is None:
        return tuple(allowed)
    if isinstance(given, str):
        given = [s.strip() for s in given.split(",") if s.strip()]
    out = []
    for name in given:
        if name not in allowed:
            import difflib  # start-up

            close = difflib.get_close_matches(str(name), list(allowed), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError(key, "names among " + ", ".join(allowed) + hint, name)
        out.append(str(name))
    if not out:
        raise ConfigError(key, "at least one of " + ", ".join(allowed), list(given))
    return tuple(out)


def _input_vectors(eom: Any, e: FloatArray | None = None) -> dict[str, FloatArray]:
    """Each input's generalised force on ``y = [θ; e]`` (for both drives here), from the
    load types' declarations (:meth:`~spinbeam.physics.equations.BeamEquations.load_input`,
    about the state ``e``)."""
    hub = np.zeros(eom.matrices.size + 1)
    hub[0] = 1.0
    out = {"hub_torque": hub, "hub_acceleration": hub}  # the latter prescribes θ̈: apart
    for name in load_inputs():
        out[name] = eom.load_input(name, e)
    return out


def linearize(
    config: str | Path | Mapping[str, Any] | Case | SimulationResult,
    spin_rate: float | None = None,
    *,
    time: float | None = None,
    drive: str | None = None,
    inputs: Sequence[str] | str | None = None,
    outputs: Sequence[str] | str | None = None,
    modes: int | None = None,
    **model: Any,
) -> LinearModel:
    """The state-space model of a case about steady spin at ``spin_rate`` (rad/s), or
    about the state a run passes through at ``time``.

    Parameters
    ----------
    config
        A :class:`~spinbeam.Case`, a preset name, a TOML path or a config dict; or a run's
        :class:`~spinbeam.SimulationResult`, with ``time``.
    spin_rate
        Ω (rad/s) of the steady spin linearised about (default 0; not with a run).
    time
        With a run: the time (s) of its state to linearise about: the steady state the run
        passes through there (its spin rate, hub angle and loads;
        :mod:`spinbeam.analyses.operating`). Recorded as :attr:`LinearModel.operating_point`.
    drive
        ``"torque"`` (input ``hub_torque``; the hub is free) or ``"velocity"`` (input
        ``hub_acceleration``); default: the config's ``model.drive``.
    inputs, outputs
        Names (a list or a comma-separated string); default: all of the drive's
        (:data:`INPUTS`, :data:`OUTPUTS`).
    modes
        Keep this many elastic modes (with the static correction; see the module docstring);
        default: all.
    **model
        Overrides of ``[model]`` keys (``variant="linear"``, ``terms=8``, ...).
    """
    if drive is not None:
        model = {**model, "drive": drive}
    case, point = operating_case(config, spin_rate, time, model)
    spin_rate = point.spin_rate
    drive = case.model.drive
    if not VARIANTS.get(case.model.variant).linearisable:
        raise ConfigError(
            "model.variant",
            "a variant that linearises about steady spin (not this plug-in's)",
            case.model.variant,
        )
    if not VARIANTS.get(case.model.variant).modal:  # the exact beam, about its deformed state
        allowed = tuple(n for n in OUTPUTS[drive] if n not in EXACT_NONLINEAR)
        output_names = _names("outputs", outputs, allowed)
        return _linearize_deformed(
            case, point, _names("inputs", inputs, INPUTS[drive]), output_names, modes
        )
    input_names = _names("inputs", inputs, INPUTS[drive])
    output_names = _names("outputs", outputs, OUTPUTS[drive])
    eom: Any = equations_of(case)  # its matrices, and its loads' declaration
    m: RitzMatrices = eom.matrices
    stiffness = spin_stiffness(m, case.model.variant, spin_rate)
    damping = damping_matrix(case.damping, m.stiffness, m.mass)
    free_hub = drive == "torque"
    if free_hub:
        plant: Modes = free_hub_modes(stiffness, m.mass, m.coupling, m.rigid_inertia)
        phi = plant.vectors  # on y = [θ; e]
        names = ["rigid"]
    else:
        elastic = generalized_modes(stiffness, m.mass)
        n = m.size
        phi = np.zeros((n + 1, n + 1))  # θ is its own coordinate: y = [θ; e] = Φ [θ; q]
        phi[0, 0] = 1.0
        phi[1:, 1:] = elastic.vectors
        plant = Modes(
            eigenvalues=np.concatenate([[0.0], elastic.eigenvalues]),
            vectors=phi,
            mass=m.mass,
        )
        names = ["theta"]
    if np.any(plant.eigenvalues < 0.0):
        raise ConfigError(
            "spin_rate",
            f"a spin rate below the '{case.model.variant}' variant's critical rate "
            f"{m.critical_rate(case.model.variant):.4g} rad/s (the steady spin is unstable)",
            spin_rate,
        )
    total = phi.shape[1] - 1
    if modes is not None:
        if isinstance(modes, bool) or not isinstance(modes, int | np.integer) or modes < 1:
            raise ConfigError("modes", f"a whole number of modes from 1 to {total}", modes)
        if modes > total:
            raise ConfigError("modes", f"at most {total} modes (the model has {total})", modes)
    kept = total if modes is None else int(modes)
    keep = np.arange(kept + 1)
    dropped = np.arange(kept + 1, total + 1)
    lam = plant.eigenvalues.copy()
    lam[0] = 0.0
    size = total + 1
    c_y = np.zeros((size, size))
    if damping is not None:
        c_y[1:, 1:] = damping
    c_modal = phi.T @ c_y @ phi
    forces = _input_vectors(eom)
    # modal forcing of each input (per unit input)
    b_modal = np.zeros((size, len(input_names)))
    for j, name in enumerate(input_names):
        if name == "hub_acceleration":
            b_modal[0, j] = 1.0  # θ̈ = a
            b_modal[1:, j] = elastic.vectors.T @ (-m.coupling)
        elif free_hub:
            b_modal[:, j] = phi.T @ forces[name]
        else:
            b_modal[1:, j] = elastic.vectors.T @ forces[name][1:]
    k = keep.size
    a = np.zeros((2 * k, 2 * k))
    a[:k, k:] = np.eye(k)
    a[k:, :k] = -np.diag(lam[keep])
    a[k:, k:] = -c_modal[np.ix_(keep, keep)]
    b = np.zeros((2 * k, len(input_names)))
    b[k:] = b_modal[keep]
    # output rows on y and on ẏ
    rows = {name: np.concatenate([[0.0], m.rows[name]]) for name in m.rows}
    theta_row = np.zeros(size)
    theta_row[0] = 1.0
    c = np.zeros((len(output_names), 2 * k))
    d = np.zeros((len(output_names), len(input_names)))
    for i, name in enumerate(output_names):
        if name == "theta":
            c[i, :k] = (theta_row @ phi)[keep]
        elif name == "theta_dot":
            c[i, k:] = (theta_row @ phi)[keep]
        elif name == "hub_torque":  # velocity drive: μ a + cᵀë − (moment of the tip loads)
            coupling = m.coupling @ elastic.vectors  # cᵀΦ_e
            ce = np.concatenate([[0.0], coupling])[keep]
            c[i] = ce @ a[k:]
            d[i] = ce @ b[k:]
            for j, inp in enumerate(input_names):
                if inp == "hub_acceleration":
                    d[i, j] += m.rigid_inertia
                else:
                    d[i, j] -= forces[inp][0]
        else:
            c[i, :k] = (rows[name] @ phi)[keep]
        if dropped.size and name in POSITIONS:
            row = (theta_row if name == "theta" else rows[name]) @ phi
            d[i] += (row[dropped] / lam[dropped]) @ b_modal[dropped]
    state_names = tuple(names + [f"mode{j}" for j in range(1, kept + 1)])
    state_names = state_names + tuple(f"{s}_rate" for s in state_names)
    mass = np.zeros((size, size))  # Φᵀ M Φ = I on y = [θ; e]
    if free_hub:
        mass = plant.mass
    else:
        mass[0, 0] = 1.0
        mass[1:, 1:] = m.mass
    return LinearModel(
        vectors=phi[:, keep],
        mass=mass,
        A=a,
        B=b,
        C=c,
        D=d,
        state_names=state_names,
        input_names=input_names,
        output_names=output_names,
        spin_rate=spin_rate,
        drive=drive,
        variant=case.model.variant,
        modes=kept,
        case=case,
        operating_point=point,
    )


#: Outputs that are not linear in the exact beam's coordinates (its shear strain is not)
EXACT_NONLINEAR = ("root_shear",)


def _linearize_deformed(
    case: Case,
    point: OperatingPoint,
    input_names: tuple[str, ...],
    output_names: tuple[str, ...],
    modes: int | None,
) -> LinearModel:
    """The geometrically exact beam linearised about its equilibrium at the operating point
    ``point``: steady spin under the static loads (``[loads]`` at the point's time; gravity at
    its hub angle, at rest only): the state-space model in the coordinates ``[θ; e]`` and
    their rates (module docstring)."""
    if modes is not None:
        raise ConfigError(
            "modes",
            "no modal truncation for variant 'exact' (its model is in the beam's coordinates)",
            modes,
        )
    eom: Any = equations_of(case)
    spin_rate = point.spin_rate
    e_star, mass, damping, stiffness = eom.operating_point(
        spin_rate, point.hub_angle(case), time=point.time
    )
    m = eom.exact
    d = e_star.size + 1
    forces = _input_vectors(eom, e_star)  # the arms about the deformed beam
    hub = forces["hub_torque"]
    rows: dict[str, FloatArray] = {"theta": hub}
    for name in ("tip_deflection", "tip_slope", "root_moment"):
        rows[name] = np.concatenate([[0.0], m.rows[name]])
    free_hub = case.model.drive == "torque"
    if free_hub:
        inverse = np.linalg.inv(mass)
        a = np.zeros((2 * d, 2 * d))
        a[:d, d:] = np.eye(d)
        a[d:, :d] = -inverse @ stiffness
        a[d:, d:] = -inverse @ damping
        b = np.zeros((2 * d, len(input_names)))
        for j, name in enumerate(input_names):
            b[d:, j] = inverse @ forces[name]
        acc_c, acc_d = a[d:], b[d:]  # ÿ = acc_c x + acc_d u
    else:
        e_rows = slice(1, d)
        inverse = np.linalg.inv(mass[e_rows, e_rows])
        a = np.zeros((2 * d, 2 * d))
        a[:d, d:] = np.eye(d)
        # M_ee ë = B_e u − M_eθ a − C_e· ẏ − K_e· y
        a[d + 1 :, :d] = -inverse @ stiffness[e_rows]
        a[d + 1 :, d:] = -inverse @ damping[e_rows]
        b = np.zeros((2 * d, len(input_names)))
        for j, name in enumerate(input_names):
            if name == "hub_acceleration":
                b[d, j] = 1.0
                b[d + 1 :, j] = -inverse @ mass[e_rows, 0]
            else:
                b[d + 1 :, j] = inverse @ forces[name][e_rows]
        acc_c, acc_d = a[d:], b[d:]
    c = np.zeros((len(output_names), 2 * d))
    dd = np.zeros((len(output_names), len(input_names)))
    for i, name in enumerate(output_names):
        if name == "theta_dot":
            c[i, d] = 1.0
        elif name == "hub_torque":  # the hub row: M = m θ̈ + b·ë + C_θ·ẏ + K_θ·y − Q_θ
            c[i] = mass[0] @ acc_c + np.concatenate([stiffness[0], damping[0]])
            dd[i] = mass[0] @ acc_d
            for j, inp in enumerate(input_names):
                if inp != "hub_acceleration":
                    dd[i, j] -= forces[inp][0]
        else:
            c[i, :d] = rows[name]
    names = ("theta", *m.coordinate_names)
    state_names = names + tuple(f"{n}_rate" for n in names)
    return LinearModel(
        vectors=np.eye(d),
        mass=np.eye(d),
        A=a,
        B=b,
        C=c,
        D=dd,
        state_names=state_names,
        input_names=input_names,
        output_names=output_names,
        spin_rate=spin_rate,
        drive=case.model.drive,
        variant=case.model.variant,
        modes=d - 1,
        case=case,
        physical=True,
        operating_point=point,
    )

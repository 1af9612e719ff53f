"""Layer 8: parameter studies — a study file (:mod:`.study`) run in chunks (:mod:`.engine`)
into a resumable Zarr store (:mod:`.store`) by :func:`~spinbeam.studies.sweeps.sweep`, and
the stiffening map built on it (:mod:`.stiffening`).

The package holds no logic; its public names are those of :mod:`.sweeps`.
"""

from spinbeam.studies.sweeps import SweepResult, load_study, open_sweep, study_inputs, sweep

__all__ = ["SweepResult", "load_study", "open_sweep", "study_inputs", "sweep"]

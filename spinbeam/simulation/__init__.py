"""Layer 6: the pipeline — one case (:func:`~spinbeam.simulation.simulate.run`) and many
(:func:`~spinbeam.simulation.batch.run_batch`).

The package holds no logic: import from its modules.
"""

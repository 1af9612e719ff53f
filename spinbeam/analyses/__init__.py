"""Layer 7: analyses built on the pipeline — modal analysis, linearisation, convergence, the
paper's figures, maneuver design and the HTML report.

The package holds no logic: import from its modules.
"""

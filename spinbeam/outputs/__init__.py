"""Layer 5: what a run hands back and writes — atomic files, provenance, summaries, the result
object, plots and animations.

The package holds no logic: import from its modules.
"""

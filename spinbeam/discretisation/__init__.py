"""Layer 2: the discretisation — trial-function families, the Ritz matrices, the closed-form
(non-Ritz) frequency equation, Chebyshev collocation, generalised eigenproblems and the
linear system at steady spin.

The package holds no logic: import from its modules.
"""

"""The measured table behind ``simulation.accuracy`` (generated; do not edit).

Made by ``python reference/accuracy/make_accuracy_table.py`` from the runs of
spinbeam 0.2.0 on 2026-12-18 (reference/accuracy/measurements.json);
that script's docstring says how each entry was measured. Per (variant, drive): rows
of ``(accuracy, terms, rtol, measured error)``, loosest first.
"""

TABLE: dict[tuple[str, str], tuple[tuple[float, int, float, float], ...]] = {
    ("linear", "velocity"): (
        (1e-02, 4, 1e-04, 4.92e-04),
        (1e-03, 4, 1e-04, 4.92e-04),
        (1e-04, 8, 1e-03, 1.38e-05),
        (1e-05, 10, 1e-03, 4.99e-06),
        (1e-06, 12, 1e-03, 6.09e-07),
    ),
    ("linear", "torque"): (
        (1e-02, 6, 1e-04, 8.30e-03),
        (1e-03, 8, 1e-04, 7.29e-04),
        (1e-04, 12, 1e-02, 3.33e-05),
        (1e-05, 16, 1e-02, 8.96e-07),
        (1e-06, 16, 1e-02, 8.96e-07),
    ),
    ("softening", "velocity"): (
        (1e-02, 4, 1e-05, 5.23e-05),
        (1e-03, 4, 1e-05, 5.23e-05),
        (1e-04, 4, 1e-05, 5.23e-05),
        (1e-05, 8, 1e-04, 8.04e-06),
        (1e-06, 12, 1e-05, 6.68e-07),
    ),
    ("softening", "torque"): (
        (1e-02, 8, 1e-02, 6.63e-03),
        (1e-03, 10, 1e-04, 7.05e-04),
        (1e-04, 12, 1e-05, 3.87e-05),
        (1e-05, 12, 1e-06, 8.47e-06),
        (1e-06, 16, 1e-07, 6.48e-07),
    ),
    ("paper", "velocity"): (
        (1e-02, 4, 1e-06, 1.55e-04),
        (1e-03, 4, 1e-06, 1.55e-04),
        (1e-04, 6, 1e-03, 8.75e-05),
        (1e-05, 10, 1e-05, 4.56e-06),
        (1e-06, 12, 1e-06, 2.51e-07),
    ),
    ("paper", "torque"): (
        (1e-02, 6, 1e-03, 8.32e-03),
        (1e-03, 8, 1e-02, 6.38e-04),
        (1e-04, 10, 1e-03, 4.53e-05),
        (1e-05, 16, 1e-05, 9.86e-06),
        (1e-06, 20, 1e-07, 8.14e-08),
    ),
    ("full", "velocity"): (
        (1e-02, 4, 1e-03, 1.25e-04),
        (1e-03, 4, 1e-03, 1.25e-04),
        (1e-04, 6, 1e-03, 8.75e-05),
        (1e-05, 10, 1e-05, 4.56e-06),
        (1e-06, 12, 1e-06, 2.51e-07),
    ),
    ("full", "torque"): (
        (1e-02, 4, 1e-02, 7.74e-03),
        (1e-03, 8, 1e-02, 8.10e-04),
        (1e-04, 12, 1e-04, 9.23e-05),
        (1e-05, 12, 1e-05, 4.82e-06),
        (1e-06, 16, 1e-06, 8.24e-07),
    ),
    ("exact", "velocity"): (
        (1e-02, 8, 1e-02, 2.36e-03),
        (1e-03, 8, 1e-03, 6.48e-04),
        (1e-04, 10, 1e-06, 8.11e-05),
    ),
    ("exact", "torque"): ((1e-02, 12, 1e-05, 5.62e-03),),
}

#: the cases each entry was measured on
MEASURED_ON: dict[tuple[str, str], tuple[str, ...]] = {
    ("linear", "velocity"): ("h/L = 0.1", "h/L = 0.05", "h/L = 0.01"),
    ("linear", "torque"): ("h/L = 0.1", "h/L = 0.05", "h/L = 0.01"),
    ("softening", "velocity"): ("h/L = 0.1", "h/L = 0.05", "h/L = 0.01"),
    ("softening", "torque"): ("h/L = 0.1", "h/L = 0.05"),
    ("paper", "velocity"): ("h/L = 0.1", "h/L = 0.05", "h/L = 0.01"),
    ("paper", "torque"): ("h/L = 0.1", "h/L = 0.05"),
    ("full", "velocity"): ("h/L = 0.1", "h/L = 0.05", "h/L = 0.01"),
    ("full", "torque"): ("h/L = 0.1", "h/L = 0.05"),
    ("exact", "velocity"): ("h/L = 0.1", "h/L = 0.05", "h/L = 0.01"),
    ("exact", "torque"): ("h/L = 0.1", "h/L = 0.05", "h/L = 0.01"),
}

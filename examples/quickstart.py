"""Quick start: both models on the paper's maneuver
================================================

Simulate the paper's velocity maneuver on the h/L = 0.10 beam and compare the models.

Run: ``python examples/quickstart.py`` (writes quickstart.png next to where you run it).
"""

from pathlib import Path

import spinbeam


def main(out_dir: Path = Path(".")) -> dict[str, float]:
    peaks = {}
    results = {}
    for variant in ("linear", "paper"):
        result = spinbeam.run({"preset": "paper-hL0.10", "model": {"variant": variant}})
        results[variant] = result
        peaks[variant] = float(abs(result.tip_deflection).max())
        print(
            f"{variant:>7}: peak |w(L)| = {1e3 * peaks[variant]:.4f} mm, "
            f"residual {result.summary()['residual_frequency_rad_s']:.1f} rad/s"
        )

    from spinbeam.outputs.plotting import figure, plot_comparison, save_figure

    fig, ax = figure()
    plot_comparison(results, "tip_deflection", ax=ax)
    save_figure(fig, out_dir / "quickstart.png")
    return peaks


if __name__ == "__main__":
    main()

"""A parameter study, opened in xarray
====================================

Twelve cases (maneuver time × beam height × model) run into a Zarr store and read back as an
``xarray.Dataset``: one dimension per axis, the summaries as data variables with units.

Run: ``python examples/sweep_in_xarray.py`` (writes study.zarr and sweep.png where you run it).
"""

from pathlib import Path

import spinbeam
from spinbeam.outputs.plotting import figure, save_figure


def main(out_dir: Path = Path(".")) -> dict[str, float]:
    study = spinbeam.sweep(
        base="paper-hL0.10",
        axes={
            "maneuver.duration": {"start": 0.05, "stop": 0.3, "num": 3, "scale": "log"},
            "beam.height": [0.0725, 0.03625],
            "model.variant": ["linear", "paper"],
        },
        simulation={"t_end": 0.5, "dt": 1e-3},
        out=out_dir / "study.zarr",
        workers=0,
        force=True,
    )
    ds = study.dataset
    print(ds["peak_tip_deflection_during"].attrs["units"], dict(ds.sizes))
    peaks = ds["peak_tip_deflection_during"].sel({"beam.height": 0.03625})
    print((1e3 * peaks).to_pandas().round(3))
    fig, ax = figure()
    study.plot(x="maneuver.duration", var="peak_tip_deflection_during", ax=ax,
               **{"beam.height": 0.03625, "model.variant": "paper"})  # fmt: skip
    save_figure(fig, out_dir / "sweep.png")
    return {"cases": float(study.counts().get("ok", 0))}


if __name__ == "__main__":
    main()

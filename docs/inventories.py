"""Write the intersphinx inventories the documentation site cross-references, so that the
build needs no network.

    python docs/inventories.py

``python.inv``, ``scipy.inv`` and ``xarray.inv`` are the projects' own inventories, copied
from Debian's documentation packages (python3.11-doc, python-scipy-doc, python-xarray-doc:
``/usr/share/doc/<package>/html/objects.inv``) when those are installed. NumPy, matplotlib
and python-control publish no Debian documentation package: their inventories are written
here for the objects spinbeam's documentation names, at the URLs of those projects' sites.
"""

from __future__ import annotations

import shutil
import zlib
from pathlib import Path

HERE = Path(__file__).resolve().parent / "_inventories"

DEBIAN = {
    "python": "/usr/share/doc/python3.11/html/objects.inv",
    "scipy": "/usr/share/doc/python-scipy-doc/html/objects.inv",
    "xarray": "/usr/share/doc/python-xarray-doc/html/objects.inv",
}

#: (project, version, {name: (role, path under the site)})
WRITTEN = {
    "numpy": ("2", {
        "numpy.ndarray": ("py:class", "reference/generated/numpy.ndarray.html"),
        "numpy.linspace": ("py:function", "reference/generated/numpy.linspace.html"),
        "numpy.savez": ("py:function", "reference/generated/numpy.savez.html"),
        "numpy.load": ("py:function", "reference/generated/numpy.load.html"),
    }),
    "matplotlib": ("3", {
        "matplotlib.axes.Axes": ("py:class", "api/_as_gen/matplotlib.axes.Axes.html"),
        "matplotlib.figure.Figure": ("py:class", "api/_as_gen/matplotlib.figure.Figure.html"),
    }),
    "control": ("0.10", {
        "control.StateSpace": ("py:class", "generated/control.StateSpace.html"),
        "control.ss": ("py:function", "generated/control.ss.html"),
        "control.lqr": ("py:function", "generated/control.lqr.html"),
    }),
}  # fmt: skip


def write(project: str, version: str, entries: dict[str, tuple[str, str]]) -> Path:
    """A Sphinx inventory (version 2) of ``entries``."""
    header = (
        "# Sphinx inventory version 2\n"
        f"# Project: {project}\n# Version: {version}\n"
        "# The remainder of this file is compressed using zlib.\n"
    )
    body = "".join(
        f"{name} {role} 1 {path}#$ -\n" for name, (role, path) in sorted(entries.items())
    )
    path = HERE / f"{project}.inv"
    path.write_bytes(header.encode() + zlib.compress(body.encode()))
    return path


def main() -> int:
    HERE.mkdir(exist_ok=True)
    for name, source in DEBIAN.items():
        if Path(source).is_file():
            shutil.copyfile(source, HERE / f"{name}.inv")
            print(f"copied {source}")
        else:
            print(f"kept the stored {name}.inv ({source} is not installed)")
    for project, (version, entries) in WRITTEN.items():
        print(f"wrote {write(project, version, entries)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Sphinx configuration of spinbeam's documentation site.

Build it (warnings are errors) with::

    python -m pip install ".[docs]"
    python -m sphinx -W --keep-going docs docs/_build/html

The Markdown pages are read by MyST, the API reference is generated from the docstrings
(autosummary + numpydoc), and the scripts in ``examples/`` are executed by sphinx-gallery,
their figures and printed output shown on the gallery pages. The intersphinx inventories of
Python, NumPy, SciPy, xarray, matplotlib and python-control are kept in ``docs/_inventories``
(``python docs/inventories.py`` refreshes them), so the build needs no network.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(HERE))

import spinbeam  # noqa: E402

project = "spinbeam"
author = "the spinbeam developers"
copyright = f"2026, {author}"
release = spinbeam.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.intersphinx",
    "sphinx.ext.mathjax",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = [
    "_build",
    "_inventories",
    "**/README.md",
    "gallery/**",
    "validation/**",
    "stiffening/**",
    "large-deflection/**",
    "maneuver-design/**",
    "auto_examples/*.ipynb",
    "auto_examples/*.py",
    "auto_examples/*.zip",
    "auto_examples/*.md5",
    "auto_examples/*.json",
]
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
# the pages link to files of the repository outside the docs (scripts, benchmarks): those
# links are kept as plain links rather than cross-references
myst_url_schemes = ("http", "https", "mailto")

autosummary_generate = True
autosummary_imported_members = True
autodoc_typehints = "none"
autodoc_default_options = {"members": False}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()

intersphinx_mapping = {
    name: (url, str(HERE / "_inventories" / f"{name}.inv"))
    for name, url in {
        "python": "https://docs.python.org/3",
        "numpy": "https://numpy.org/doc/stable",
        "scipy": "https://docs.scipy.org/doc/scipy",
        "xarray": "https://docs.xarray.dev/en/stable",
        "matplotlib": "https://matplotlib.org/stable",
        "control": "https://python-control.readthedocs.io/en/latest",
    }.items()
}
intersphinx_timeout = 1

#: Pages of the site that are files outside docs/ (their text is read at build time) ...
OUTSIDE = {
    "benchmark-results": ROOT / "benchmarks" / "results.md",
    "benchmarks-readme": ROOT / "benchmarks" / "README.md",
}
#: ... and the links to them, as the repository's pages write them, with what the site has
LINKS = {
    "../benchmarks/results.md": "benchmark-results.md",
    "../benchmarks/README.md": "benchmarks-readme.md",
    "results.md": "benchmark-results.md",
    "README.md": "benchmarks-readme.md",
}


def _outside_pages(app, docname, source):  # type: ignore[no-untyped-def]
    """Read the outside pages into their placeholders, and point the links to them at the
    site's pages (the repository's files keep links that work where they are read)."""
    if docname in OUTSIDE:
        text = OUTSIDE[docname].read_text(encoding="utf-8")
        links = LINKS
    else:
        text = source[0]
        links = {k: v for k, v in LINKS.items() if k.startswith("../")}
    for link, page in links.items():
        text = text.replace(f"]({link}", f"]({page}")
    source[0] = text


def _clean_examples(app, exception):  # type: ignore[no-untyped-def]
    """The gallery runs the examples in examples/, where they write what they make (a
    study's store): remove it after the build, so that the build leaves the sources alone."""
    for leftover in (ROOT / "examples").glob("*.zarr"):
        shutil.rmtree(leftover, ignore_errors=True)
    for lock in (ROOT / "examples").glob(".*.lock"):
        lock.unlink(missing_ok=True)


def setup(app):  # type: ignore[no-untyped-def]
    app.connect("source-read", _outside_pages)
    app.connect("build-finished", _clean_examples)


sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": str(HERE / "auto_examples"),
    "filename_pattern": r".*\.py",
    "image_scrapers": ("gallery_scraper",),
    "download_all_examples": False,
    "remove_config_comments": True,
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "within_subsection_order": "FileNameSortKey",
    "plot_gallery": "True",
}

html_theme = "pydata_sphinx_theme"
html_title = f"spinbeam {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
}
html_context = {"default_mode": "auto"}
html_static_path = ["_static"]
html_favicon = "_static/spinbeam.svg"
html_logo = "_static/spinbeam.svg"
html_show_sourcelink = False

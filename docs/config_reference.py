"""Regenerate the reference blocks embedded in the docs (between their markers): the key
reference of docs/config.md, the variants and signals of docs/model.md, the summary values of
docs/sweeps.md and the measured table of ``simulation.accuracy`` in docs/numerics.md.

    python docs/config_reference.py

They are generated from the input dataclasses' field metadata and the registries;
``tests/test_config.py`` and ``tests/test_accuracy.py`` fail when an embedded copy is out of
date.
"""

from __future__ import annotations

from pathlib import Path

import spinbeam.physics.variants  # noqa: F401  (registers the variants)
from spinbeam.core.signals import signal_table
from spinbeam.inputs.accuracy import table_markdown
from spinbeam.inputs.config import config_reference
from spinbeam.outputs.io import write_text
from spinbeam.outputs.summary import summary_table
from spinbeam.physics.variants.base import variant_table

BEGIN, END = "<!-- begin reference -->\n", "<!-- end reference -->"
#: (page, its markers, what goes between them)
BLOCKS = (
    ("config.md", (BEGIN, END), config_reference),
    ("model.md", ("<!-- begin variants -->\n", "<!-- end variants -->"), variant_table),
    ("model.md", ("<!-- begin signals -->\n", "<!-- end signals -->"), signal_table),
    ("sweeps.md", ("<!-- begin summaries -->\n", "<!-- end summaries -->"), summary_table),
    ("numerics.md", ("<!-- begin accuracy -->\n", "<!-- end accuracy -->"), table_markdown),
)


def main() -> int:
    for name, (begin, end), make in BLOCKS:
        path = Path(__file__).with_name(name)
        text = path.read_text(encoding="utf-8")
        head, rest = text.split(begin, 1)
        _old, tail = rest.split(end, 1)
        write_text(path, head + begin + make().strip() + "\n" + end + tail)
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

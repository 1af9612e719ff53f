"""File output that never leaves a partial or clobbered file behind.

Everything is written to a temporary file in the target's directory and renamed over the
target only when complete (an atomic rename on POSIX and Windows).
"""

from __future__ import annotations

import io
import os
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["atomic_write", "csv_text", "write_csv", "write_text"]


def atomic_write(path: str | Path, writer: Callable[[Path], object]) -> Path:
    """Call ``writer(tmp_path)`` and move the temporary file to ``path`` if it succeeds."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        writer(Path(tmp))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def csv_text(columns: Mapping[str, ArrayLike]) -> str:
    """CSV with a header row; numbers in full double precision (``repr`` round-trips)."""
    names = list(columns)
    data = (
        np.column_stack([np.asarray(columns[n], dtype=float).ravel() for n in names])
        if names
        else np.empty((0, 0))
    )
    buffer = io.StringIO()
    buffer.write(",".join(names) + "\n")
    np.savetxt(buffer, data, delimiter=",", fmt="%.17g")
    return buffer.getvalue()


def write_csv(path: str | Path, columns: Mapping[str, ArrayLike]) -> Path:
    """Write ``columns`` (name → 1-D array, equal lengths) to ``path`` atomically."""
    return write_text(path, csv_text(columns))


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))

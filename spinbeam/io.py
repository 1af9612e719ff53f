"""File output that never leaves a partial or clobbered file behind, and one table writer.

Everything is written to a temporary file in the target's directory and renamed over the
target only when complete (an atomic rename on POSIX and Windows). The file then gets the
permissions a plain ``open()`` would have given it (``0666`` less the user's umask), not the
``0600`` of a temporary file.

Tables (CSV) are written by one function, :func:`write_table`, for every kind of output:
numbers in full double precision (``repr`` round-trips), strings and booleans as they are.

Outputs are checked before the work that produces them (:func:`check_output`): a folder that
cannot be written, a parent that is a file, a name too long for the file system, or an output
that would overwrite an input is a one-line :class:`~spinbeam.errors.ConfigError` before
anything is computed. A folder of results is written as a whole (:func:`atomic_folder`): it
appears complete or not at all.
"""

from __future__ import annotations

import csv
import io
import json
import os
import tempfile
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from spinbeam.errors import ConfigError

__all__ = [
    "FOLDER_MARK",
    "atomic_folder",
    "atomic_write",
    "check_output",
    "check_replaceable",
    "csv_text",
    "table_text",
    "write_csv",
    "write_table",
    "write_text",
]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _name_max(folder: Path) -> int:
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError, AttributeError):  # not POSIX, or not answered
        return 255


def check_output(
    path: str | Path,
    argument: str,
    *,
    suffixes: tuple[str, ...] | None = None,
    folder: bool = False,
    inputs: Iterable[str | Path | None] = (),
) -> Path:
    """Check, before any work, that ``path`` can be written; return it as a Path.

    ``argument`` names it in errors (``--out``); ``suffixes`` are the accepted file endings;
    ``folder`` says the output is a folder of files; ``inputs`` are files it must not
    overwrite. The nearest existing ancestor must be a writable folder (missing folders are
    created at write time), every name must fit the file system, and an existing path must be
    of the right kind.
    """
    out = Path(path)
    text = str(path)
    if not text or text.strip() != text or "\0" in text:
        raise ConfigError(argument, "a file name without leading or trailing blanks", text)
    if suffixes is not None and out.suffix.lower() not in suffixes:
        raise ConfigError(argument, "a file name ending in " + " or ".join(suffixes), text)
    ancestor = out.parent
    missing: list[str] = [out.name]
    try:
        while not ancestor.exists() and ancestor != ancestor.parent:
            missing.append(ancestor.name)
            ancestor = ancestor.parent
    except OSError as exc:  # a name too long, a loop of links
        raise ConfigError(argument, "a usable path", f"{text} ({exc.strerror})") from None
    if not ancestor.is_dir():
        raise ConfigError(
            argument, "a path whose parent is a folder", f"{text} ({ancestor} is a file)"
        )
    limit = _name_max(ancestor)
    for name in missing:
        if len(os.fsencode(name)) > limit - 16:  # room for the temporary file's affixes
            raise ConfigError(
                argument, f"names of at most {limit - 16} bytes in the path", f"{name[:40]}…"
            )
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise ConfigError(argument, "a path in a folder you can write to", text)
    try:
        is_dir = out.is_dir()
        exists = out.exists()
    except OSError as exc:
        raise ConfigError(argument, "a usable path", f"{text} ({exc.strerror})") from None
    if folder and exists and not is_dir:
        raise ConfigError(argument, "a folder (it exists as a file)", text)
    if not folder and is_dir:
        raise ConfigError(argument, "a file path, not a folder", text)
    target = out.resolve()
    for item in inputs:
        if item is not None and Path(item).exists() and Path(item).resolve() == target:
            raise ConfigError(argument, "an output that is not also an input", text)
    return out


#: The file that marks a folder of results written by :func:`atomic_folder`.
FOLDER_MARK = ".spinbeam-output"


def check_replaceable(path: str | Path, argument: str) -> None:
    """A folder :func:`atomic_folder` may replace: absent, empty, or written by it before."""
    folder = Path(path)
    if folder.is_dir() and any(folder.iterdir()) and not (folder / FOLDER_MARK).is_file():
        raise ConfigError(
            argument,
            "a new or empty folder, or one spinbeam wrote (this one holds other files; "
            "spinbeam replaces its output folders whole)",
            str(path),
        )


def atomic_folder(path: str | Path, writer: Callable[[Path], object]) -> Path:
    """Call ``writer(tmp_folder)`` and put the folder at ``path`` only if it succeeds.

    An existing folder at ``path`` (see :func:`check_replaceable`) is replaced as a whole
    (moved aside, then removed), so readers see either the old set of files or the new one.
    """
    import shutil  # start-up

    check_replaceable(path, "--out")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent))
    old: Path | None = None
    try:
        writer(tmp)
        (tmp / FOLDER_MARK).write_text("written by spinbeam; replaced whole by the next run\n")
        os.chmod(tmp, 0o777 & ~_umask())
        if path.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".old", dir=path.parent))
            os.rmdir(old)
            os.replace(path, old)
        os.replace(tmp, path)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        if old is not None and not path.exists():
            os.replace(old, path)
            old = None
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
    return path


def atomic_write(path: str | Path, writer: Callable[[Path], object]) -> Path:
    """Call ``writer(tmp_path)`` and move the temporary file to ``path`` if it succeeds."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        writer(Path(tmp))
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _cell(value: Any) -> str:
    if isinstance(value, bool | np.bool_):
        return str(bool(value))
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        return repr(float(value))
    return "" if value is None else str(value)


def table_text(columns: Mapping[str, Iterable[Any]]) -> str:
    """CSV text of ``columns`` (name → equal-length sequence of numbers or strings)."""
    names = list(columns)
    data = [list(np.asarray(columns[n], dtype=object).ravel()) for n in names]
    lengths = {len(d) for d in data}
    if len(lengths) > 1:
        raise ValueError("columns of different lengths")
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(names)
    for row in zip(*data, strict=True):
        writer.writerow([_cell(v) for v in row])
    return buffer.getvalue()


def csv_text(columns: Mapping[str, ArrayLike]) -> str:
    """CSV with a header row for numeric columns (fast path of :func:`table_text`)."""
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


def write_table(
    path: str | Path,
    rows: Iterable[Mapping[str, Any]] | Mapping[str, Any],
    provenance: Mapping[str, Any] | None = None,
) -> Path:
    """Write a table atomically: a list of row dicts, or a mapping of columns.

    Numeric columns are written with ``%.17g`` (exact round trip); columns holding strings
    or booleans are written as text. ``provenance`` (a :func:`spinbeam.provenance.record`)
    goes to the JSON sidecar ``PATH.json``, written first, so that a table never lacks it.
    """
    if isinstance(rows, Mapping):
        columns = dict(rows)
    else:
        items = list(rows)
        names = list(items[0]) if items else []
        columns = {n: [r[n] for r in items] for n in names}
    numeric = all(
        np.asarray(v).dtype.kind in "fiu" and np.asarray(v).dtype.kind != "b"
        for v in columns.values()
    )
    text = csv_text(columns) if numeric and columns else table_text(columns)
    if provenance is not None:
        sidecar = Path(str(path) + ".json")
        write_text(sidecar, json.dumps(dict(provenance), sort_keys=True, indent=1, default=str))
    return write_text(path, text)


def write_csv(
    path: str | Path,
    columns: Mapping[str, ArrayLike],
    provenance: Mapping[str, Any] | None = None,
) -> Path:
    """Write ``columns`` (name → 1-D array, equal lengths) to ``path`` atomically (and the
    provenance sidecar ``PATH.json``)."""
    return write_table(path, columns, provenance)


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))

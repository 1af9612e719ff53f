"""File output that never leaves a partial or clobbered file behind, and one table writer.

Everything is written to a temporary file in the target's directory and renamed over the
target only when complete (an atomic rename on POSIX and Windows). The file then gets the
permissions a plain ``open()`` would have given it (``0666`` less the user's umask), not the
``0600`` of a temporary file.

Tables (CSV) are written by one function, :func:`write_table`, for every kind of output:
numbers in full double precision (``repr`` round-trips), strings and booleans as they are.

Outputs are checked before the work that produces them (:func:`check_output`): a folder that
cannot be written, a parent that is a file, a name too long for the file system, or an output
that would overwrite an input is a one-line :class:`~spinbeam.core.errors.ConfigError` before
anything is computed. :func:`check_clashes` compares every file a run reads with every file
and folder it writes, by identity (device and inode, so symbolic and hard links are seen
through) and by place (an input inside a folder that is replaced). A folder of results is
written as a whole (:func:`atomic_folder`): it appears complete or not at all, and it keeps a
manifest of what it holds, so that a later run replaces it only if nothing else was put
there.
"""

from __future__ import annotations

import csv
import glob
import io
import json
import os
import tempfile
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from spinbeam.core.errors import ConfigError

__all__ = [
    "FOLDER_MARK",
    "Output",
    "atomic_folder",
    "atomic_write",
    "atomic_writes",
    "check_clashes",
    "check_output",
    "check_replaceable",
    "csv_text",
    "remove_stale",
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
    if "://" in text:  # Path() would make a local 's3:/…' of it
        raise ConfigError(
            argument,
            "a local path (of the outputs, only a sweep's store may be an fsspec URL)",
            text,
        )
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
        if len(os.fsencode(name)) > limit - 32:  # room for the temporary file's affixes
            raise ConfigError(
                argument, f"names of at most {limit - 32} bytes in the path", f"{name[:40]}…"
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


#: The file that marks a folder of results written by :func:`atomic_folder`: its manifest,
#: one line per file it wrote (relative paths), after a line of explanation.
FOLDER_MARK = ".spinbeam-output"
_MARK_HEAD = "written by spinbeam; replaced whole by the next run; it wrote:"


def _manifest(folder: Path) -> set[str] | None:
    """The files spinbeam wrote in ``folder`` (relative paths), or ``None`` if it did not
    write the folder."""
    try:
        lines = (folder / FOLDER_MARK).read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError):
        return None
    if not lines or not lines[0].startswith("written by spinbeam"):
        return None
    return set(lines[1:])


def _contents(folder: Path) -> list[str]:
    """Every file and link under ``folder`` (relative paths, sorted), not following links."""
    found = []
    for root, dirs, files in os.walk(folder):
        base = Path(root).relative_to(folder)
        for name in [*files, *(d for d in dirs if (Path(root) / d).is_symlink())]:
            found.append((base / name).as_posix())
    return sorted(found)


def check_replaceable(path: str | Path, argument: str, *, force: bool = False) -> None:
    """A folder :func:`atomic_folder` may replace: absent, empty, or written by it and
    holding nothing but what it wrote (its manifest). ``force`` allows any folder."""
    folder = Path(path)
    if force or not folder.is_dir() or not any(folder.iterdir()):
        return
    written = _manifest(folder)
    if written is None:
        raise ConfigError(
            argument,
            "a new or empty folder, or one spinbeam wrote (this one holds other files; "
            "spinbeam replaces its output folders whole; --force replaces it anyway)",
            str(path),
        )
    foreign = [name for name in _contents(folder) if name != FOLDER_MARK and name not in written]
    if foreign:
        raise ConfigError(
            argument,
            f"a folder holding only what spinbeam wrote there ({foreign[0]!r} is not among "
            "its files, and the folder is replaced whole; move it, or --force)",
            str(path),
        )


@dataclass(frozen=True)
class Output:
    """A path a run will write: a file (with the files that go with it, e.g. its sidecar),
    or a folder that is replaced whole. ``argument`` names it in errors."""

    argument: str
    path: Path
    folder: bool = False
    companions: tuple[Path, ...] = ()

    def paths(self) -> tuple[Path, ...]:
        return (self.path, *self.companions)


def _identity(path: Path) -> tuple[int, int] | None:
    try:
        info = os.stat(path)
    except (OSError, ValueError):
        return None
    return info.st_dev, info.st_ino


def _absolute(path: Path) -> Path:
    try:
        return path.resolve()
    except (OSError, RuntimeError):
        return Path(os.path.abspath(path))


def _inside(path: Path, folder: Path) -> bool:
    return path == folder or folder in path.parents


def check_clashes(reads: Iterable[tuple[str, str | Path]], writes: Iterable[Output]) -> None:
    """Refuse, before any work, a run that would write over or delete one of its inputs.

    ``reads`` are (what, path) of every file the run reads (config, tables, base files, a
    result); ``writes`` every :class:`Output`. An output file clashes with an input that is
    the same file (same device and inode: a symbolic or hard link to it included) or the
    same path; a folder that is replaced whole clashes with every input inside it (as given
    or with its links resolved). The ConfigError names the output's argument and the input.
    """
    inputs = []
    for what, given in reads:
        path = Path(given)
        inputs.append((what, path, _identity(path), _absolute(path), Path(os.path.abspath(path))))
    for out in writes:
        for target in out.paths():
            identity, resolved = _identity(target), _absolute(target)
            for what, path, their_identity, their_resolved, their_absolute in inputs:
                if out.folder and target == out.path:
                    clash = _inside(their_resolved, resolved) or _inside(
                        their_absolute, Path(os.path.abspath(target))
                    )
                else:
                    clash = resolved == their_resolved or (
                        identity is not None and identity == their_identity
                    )
                if clash:
                    where = "holds" if out.folder and target == out.path else "is"
                    raise ConfigError(
                        out.argument,
                        f"an output that does not replace an input of the run ({target} "
                        f"{where} {what} {str(path)!r})",
                        str(out.path),
                    )


def atomic_folder(
    path: str | Path, writer: Callable[[Path], object], *, force: bool = False
) -> Path:
    """Call ``writer(tmp_folder)`` and put the folder at ``path`` only if it succeeds.

    An existing folder at ``path`` (see :func:`check_replaceable`; ``force`` replaces any
    folder) is replaced as a whole (moved aside, then removed), so readers see either the
    old set of files or the new one. The folder's :data:`FOLDER_MARK` lists what it holds.
    """
    import shutil  # start-up

    check_replaceable(path, "--out", force=force)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale(path)
    old: Path | None = None
    try:
        tmp = Path(tempfile.mkdtemp(prefix=_prefix(path), suffix=".tmp", dir=path.parent))
        writer(tmp)
        manifest = [_MARK_HEAD, *(n for n in _contents(tmp) if n != FOLDER_MARK)]
        (tmp / FOLDER_MARK).write_text("\n".join(manifest) + "\n", encoding="utf-8")
        os.chmod(tmp, 0o777 & ~_umask())
        if path.exists():
            old = Path(tempfile.mkdtemp(prefix=_prefix(path), suffix=".old", dir=path.parent))
            os.rmdir(old)
            os.replace(path, old)
        os.replace(tmp, path)
    except BaseException:
        _discard_own(path)  # the temporary folder (a signal may land inside mkdtemp)
        if old is not None and not path.exists():
            os.replace(old, path)
            old = None
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
    return path


def _discard_own(path: Path) -> None:
    """Remove this process's temporaries beside ``path`` (``.NAME.PID.XXXX.tmp``): also one
    that a signal left between its creation and the code that would have named it."""
    import shutil  # start-up

    for item in path.parent.glob(glob.escape(_prefix(path)) + "*.tmp"):
        if item.is_dir() and not item.is_symlink():
            shutil.rmtree(item, ignore_errors=True)
        else:
            item.unlink(missing_ok=True)


def _prefix(path: Path) -> str:
    """Temporary files beside ``path`` are named ``.NAME.PID.XXXX.tmp`` (or ``.old``): the
    process that made one can be told."""
    return f".{path.name}.{os.getpid()}."


def remove_stale(path: str | Path) -> list[Path]:
    """Remove the temporaries beside ``path`` that a killed process left (its pid no longer
    runs, and the temporary is over a minute old: a run on another host sharing the
    folder is not killed by its own pid number); the paths removed."""
    import re  # start-up
    import shutil  # start-up
    import time  # start-up

    path = Path(path)
    pattern = re.compile(rf"^\.{re.escape(path.name)}\.(\d+)\.[^./]+\.(tmp|old)$")
    removed: list[Path] = []
    try:
        siblings = list(path.parent.iterdir())
    except OSError:
        return removed
    now = time.time()
    for item in siblings:
        match = pattern.match(item.name)
        if match is None or int(match[1]) == os.getpid() or _running(int(match[1])):
            continue
        try:
            if now - item.lstat().st_mtime < 60.0:
                continue
            if item.is_dir() and not item.is_symlink():
                shutil.rmtree(item)
            else:
                item.unlink()
        except OSError:
            continue
        removed.append(item)
    return removed


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError, OverflowError):
        return True
    return True


def atomic_write(path: str | Path, writer: Callable[[Path], object]) -> Path:
    """Call ``writer(tmp_path)`` and move the temporary file to ``path`` if it succeeds."""
    return atomic_writes([(Path(path), writer)])[0]


def atomic_writes(items: Iterable[tuple[Path, Callable[[Path], object]]]) -> list[Path]:
    """Write several files that belong together (a table and its provenance sidecar): each
    ``writer(tmp_path)`` writes a temporary file beside its target, and only when all have
    succeeded are they moved into place, in the order given (a file before its sidecar, so
    that a sidecar never exists without its file). A failure removes every temporary file
    and leaves the targets as they were."""
    pending: list[tuple[Path, Path]] = []
    targets: list[Path] = []
    try:
        for path, writer in items:
            path = Path(path)
            targets.append(path)
            path.parent.mkdir(parents=True, exist_ok=True)
            remove_stale(path)
            fd, name = tempfile.mkstemp(prefix=_prefix(path), suffix=".tmp", dir=path.parent)
            os.close(fd)
            pending.append((Path(name), path))
            writer(Path(name))
            os.chmod(name, 0o666 & ~_umask())
        for tmp, path in pending:
            os.replace(tmp, path)
    except BaseException:
        for path in targets:  # the temporary files (a signal may land inside mkstemp)
            _discard_own(path)
        raise
    return [path for _tmp, path in pending]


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
    or booleans are written as text. ``provenance`` (a :func:`spinbeam.outputs.provenance.record`)
    goes to the JSON sidecar ``PATH.json``; both are written in full before either is moved
    into place (:func:`atomic_writes`), the table first.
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
    files: list[tuple[Path, Callable[[Path], object]]] = [(Path(path), _text_writer(text))]
    if provenance is not None:
        sidecar = json.dumps(dict(provenance), sort_keys=True, indent=1, default=str)
        files.append((Path(str(path) + ".json"), _text_writer(sidecar)))
    return atomic_writes(files)[0]


def _text_writer(text: str) -> Callable[[Path], object]:
    return lambda tmp: tmp.write_text(text, encoding="utf-8")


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

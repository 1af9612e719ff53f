"""Where a sweep store lives: a local folder, or a path on any fsspec filesystem.

A store path is either a local path (``study.zarr``, ``/scratch/me/study.zarr``,
``file:///scratch/me/study.zarr``) or a URL of an fsspec filesystem (``s3://bucket/study.zarr``,
``gcs://…``, ``abfs://…``, ``memory://…``; the filesystem's package, e.g. ``s3fs``, must be
installed, and its credentials are found as that package finds them: environment variables,
its configuration files). :func:`location` gives the one or the other behind the same
methods, which are all :class:`~spinbeam.studies.store.StoreWriter` needs.

What differs:

* **Creating** a local store writes it into a temporary folder beside the path and renames it
  into place (atomic). An object store has no rename: the store is written in place and its
  ``.spinbeam-done/.created`` object, written last, says it is whole; a store of spinbeam's
  without it (a run killed while creating it) is created again.
* **Done markers** are renamed into place locally; on an object store a single object's
  write is atomic already.
* **One writer**: locally a lock file beside the store; for a URL the lock file lives in this
  user's cache folder (``$XDG_CACHE_HOME/spinbeam/locks``), named after the URL, so two
  sweeps on one machine cannot write the same store. Sweeps on different machines writing
  one object store are not detected: run one sweep per store.
"""

from __future__ import annotations

import glob
import hashlib
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

from spinbeam.core.errors import ConfigError

__all__ = ["CREATED", "FsspecLocation", "LocalLocation", "is_url", "location", "store_path"]

#: The object a whole store holds in its done folder (written last when it is created).
CREATED = ".created"


def is_url(path: str | Path) -> bool:
    """Whether ``path`` names an fsspec filesystem other than the local one."""
    text = str(path)
    return "://" in text and not text.startswith("file://")


def store_path(path: str | Path) -> Path | str:
    """``path`` as a local :class:`~pathlib.Path` (a ``file://`` URL's path), or the URL of
    another fsspec filesystem as it is."""
    text = str(path)
    if is_url(text):
        return text
    return Path(text[len("file://") :]) if text.startswith("file://") else Path(path)


def location(path: str | Path) -> LocalLocation | FsspecLocation:
    """The local folder or the fsspec path that ``path`` names."""
    where = store_path(path)
    return LocalLocation(where) if isinstance(where, Path) else FsspecLocation(where)


class LocalLocation:
    """A store in a local folder (see the module docstring)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.name = path.name

    def __str__(self) -> str:
        return str(self.path)

    @property
    def zarr_path(self) -> str:
        """What zarr and xarray open."""
        return str(self.path)

    def lock_file(self) -> Path:
        """The lock file beside the store (not inside: ``--force`` replaces the store)."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        return self.path.with_name(f".{self.path.name}.lock")

    def exists(self, *parts: str) -> bool:
        return self.path.joinpath(*parts).exists()

    def is_folder(self, *parts: str) -> bool:
        return self.path.joinpath(*parts).is_dir()

    def is_empty_folder(self) -> bool:
        return self.path.is_dir() and not any(self.path.iterdir())

    def read_text(self, *parts: str) -> str:
        return self.path.joinpath(*parts).read_text(encoding="utf-8")

    def read_bytes(self, *parts: str) -> bytes:
        return self.path.joinpath(*parts).read_bytes()

    def names(self, *parts: str) -> list[str]:
        folder = self.path.joinpath(*parts)
        return [p.name for p in folder.iterdir()] if folder.is_dir() else []

    def remove(self, *parts: str) -> None:
        self.path.joinpath(*parts).unlink(missing_ok=True)

    def remove_all(self) -> None:
        shutil.rmtree(self.path, ignore_errors=True)

    def write_atomic(self, text: str, *parts: str) -> None:
        """Write a small file under a temporary name, then rename it into place."""
        target = self.path.joinpath(*parts)
        tmp = target.with_name(f".{target.name}.tmp")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, target)

    def remove_leftovers(self) -> None:
        """Temporary folders of runs killed while creating this store (hold the lock)."""
        for item in self.path.parent.glob(f".{self.path.name}.*.tmp"):
            shutil.rmtree(item, ignore_errors=True)

    def create(self, write: Callable[[str], None], done: str) -> None:
        """Write a new store with ``write(zarr path)`` into a temporary folder, add the done
        folder ``done`` and rename the whole into place."""
        prefix = f".{self.path.name}.{os.getpid()}."
        try:
            tmp = Path(tempfile.mkdtemp(prefix=prefix, suffix=".tmp", dir=self.path.parent))
            write(str(tmp))
            (tmp / done).mkdir()
            (tmp / done / CREATED).touch()
            os.replace(tmp, self.path)
        except BaseException:  # this process's temporaries (a signal may land inside mkdtemp)
            for item in self.path.parent.glob(glob.escape(prefix) + "*.tmp"):
                shutil.rmtree(item, ignore_errors=True)
            raise


class FsspecLocation:
    """A store on an fsspec filesystem named by a URL (see the module docstring)."""

    def __init__(self, url: str) -> None:
        import fsspec  # optional (with zarr)

        self.url = url.rstrip("/")
        try:
            self.fs, self.root = fsspec.core.url_to_fs(self.url)
        except (ImportError, ValueError) as exc:  # an unknown protocol, its package missing
            raise ConfigError(
                "--out", f"a store path or an fsspec URL whose filesystem is installed ({exc})",
                url,
            ) from None  # fmt: skip
        self.root = self.root.rstrip("/")
        self.name = self.root.rsplit("/", 1)[-1]

    def __str__(self) -> str:
        return self.url

    @property
    def zarr_path(self) -> str:
        return self.url

    def _key(self, *parts: str) -> str:
        return "/".join([self.root, *parts])

    def lock_file(self) -> Path:
        """This user's lock file for the URL (the temporary folder's if the cache folder
        cannot be made)."""
        cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
        folder = cache / "spinbeam" / "locks"
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError:
            folder = Path(tempfile.gettempdir())
        digest = hashlib.sha256(self.url.encode()).hexdigest()[:32]
        return folder / f"{digest}.lock"

    def exists(self, *parts: str) -> bool:
        return bool(self.fs.exists(self._key(*parts)))

    def is_folder(self, *parts: str) -> bool:
        return bool(self.fs.isdir(self._key(*parts)))

    def is_empty_folder(self) -> bool:
        return self.is_folder() and not self.fs.ls(self.root, detail=False)

    def read_text(self, *parts: str) -> str:
        return self.read_bytes(*parts).decode("utf-8")

    def read_bytes(self, *parts: str) -> bytes:
        return bytes(self.fs.cat_file(self._key(*parts)))

    def names(self, *parts: str) -> list[str]:
        key = self._key(*parts)
        if not self.fs.isdir(key):
            return []
        return [str(p).rstrip("/").rsplit("/", 1)[-1] for p in self.fs.ls(key, detail=False)]

    def remove(self, *parts: str) -> None:
        key = self._key(*parts)
        if self.fs.exists(key):
            self.fs.rm(key)

    def remove_all(self) -> None:
        if self.fs.exists(self.root):
            self.fs.rm(self.root, recursive=True)

    def write_atomic(self, text: str, *parts: str) -> None:
        """One object, written whole (an object store's writes are atomic per object)."""
        self.fs.pipe_file(self._key(*parts), text.encode("utf-8"))

    def remove_leftovers(self) -> None:
        """Nothing: a store is created in place (module docstring)."""

    def create(self, write: Callable[[str], None], done: str) -> None:
        """Write a new store in place; its done folder's :data:`CREATED` object last."""
        self.remove_all()
        self.fs.makedirs(self.root, exist_ok=True)
        write(self.url)
        self.fs.pipe_file(self._key(done, CREATED), b"")

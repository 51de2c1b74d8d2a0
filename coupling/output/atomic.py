"""What cavein's output writers share: atomic file replacement, name rules, metadata attributes.

A file written through :func:`atomic_path` is either the complete new version or (if the
process dies first) the previous version: readers never see a half-written file. A write
that fails because the file system is full raises :class:`DiskFull`, naming the file and
the free space left.
"""
from __future__ import annotations

import contextlib
import errno
import json
import os
import pathlib
import re
import shutil
import tempfile
from typing import Any, Iterator

import numpy as np

from cavein.coupling.output.manifest import note

# Names become HDF5 dataset names, CSV headers and VTK array names; the legacy VTK format
# splits its keyword lines on whitespace, so names are kept to identifier characters.
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def check_name(kind: str, name: str) -> str:
    """Return ``name`` if it is an identifier, else raise a ValueError naming it.

    Examples
    --------
    >>> check_name("column", "time_s")
    'time_s'
    >>> check_name("column", "head m")
    Traceback (most recent call last):
    ...
    ValueError: column name 'head m' must be letters, digits and _ (not starting with a digit)
    """
    if not isinstance(name, str) or not _NAME.match(name):
        raise ValueError(f"{kind} name {name!r} must be letters, digits and _ (not starting with a digit)")
    return name


class DiskFull(OSError):
    """A write failed for want of space: ``path`` is the file, ``free_bytes`` what was left."""

    def __init__(self, path: str | os.PathLike, free_bytes: int | None):
        self.path = pathlib.Path(path)
        self.free_bytes = free_bytes
        free = "unknown" if free_bytes is None else f"{free_bytes / 2**20:.1f} MiB"
        super().__init__(errno.ENOSPC, f"no space left on the device writing {self.path} "
                                       f"(free space on that file system: {free})")

    def __str__(self) -> str:
        return self.strerror


def free_bytes(path: str | os.PathLike) -> int | None:
    """Free space (bytes, for an unprivileged user) on the file system of ``path`` or of its
    nearest existing parent; None if it cannot be measured."""
    path = pathlib.Path(path).absolute()
    for folder in (path, *path.parents):
        if folder.exists():
            try:
                return shutil.disk_usage(folder).free
            except OSError:
                return None
    return None


def is_disk_full(error: BaseException) -> bool:
    """True if ``error`` or an exception it was raised from is ENOSPC (also HDF5's text of it)."""
    seen = set()
    while error is not None and id(error) not in seen:
        seen.add(id(error))
        if isinstance(error, OSError) and error.errno in (errno.ENOSPC, errno.EDQUOT):
            return True
        # h5py reports a failed HDF5 write with the C library's text, not always the errno.
        if "No space left on device" in str(error) or "errno = 28" in str(error):
            return True
        error = error.__cause__ or error.__context__
    return False


@contextlib.contextmanager
def disk_full_names(path: str | os.PathLike) -> Iterator[None]:
    """Turn an ENOSPC raised inside the block into :class:`DiskFull` naming ``path``.

    Examples
    --------
    >>> try:
    ...     with disk_full_names("/runs/a/series.csv"):
    ...         raise OSError(errno.ENOSPC, "No space left on device")
    ... except DiskFull as error:
    ...     print(error)
    no space left on the device writing /runs/a/series.csv (free space on that file system: ... MiB)
    """
    try:
        yield
    except DiskFull:
        raise
    except Exception as error:
        if is_disk_full(error):
            raise DiskFull(path, free_bytes(path)) from error
        raise


def sync_folder(folder: str | os.PathLike) -> None:
    """fsync a folder, so that a rename in it survives a crash of the machine (best effort:
    some file systems refuse to sync a directory)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def commit_file(partial: str | os.PathLike, path: str | os.PathLike) -> pathlib.Path:
    """Sync the complete file ``partial`` to disk and rename it to ``path`` (one step on POSIX).

    For files another program writes under a temporary name (LAMMPS's restart files).
    """
    partial, path = pathlib.Path(partial), pathlib.Path(path)
    with disk_full_names(path):
        with open(partial, "rb") as stream:
            os.fsync(stream.fileno())
        os.replace(partial, path)
        sync_folder(path.parent)
    note(path)
    return path


def restart_failed(path: pathlib.Path, partial: pathlib.Path, error: Exception) -> Exception:
    """What to raise when another program failed writing ``partial`` (to become ``path``):
    the partial file is removed; LAMMPS reports a full disk only as "I/O error", so an I/O
    error with less than 1 MiB left is :class:`DiskFull` (the space measured before the
    partial file is removed)."""
    free = free_bytes(path)
    partial.unlink(missing_ok=True)
    if is_disk_full(error) or ("I/O error" in str(error) and free is not None and free < 2**20):
        return DiskFull(path, free)
    if "I/O error" in str(error):
        return OSError(errno.EIO, f"writing {path} failed: {str(error).splitlines()[0]}")
    return error


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[pathlib.Path]:
    """Yield a temporary path next to ``path``; on success it replaces ``path`` in one step.

    The temporary file lives in the same folder so that :func:`os.replace` is a rename on one
    file system (atomic on POSIX). It is synced to disk before the rename so that a crash of
    the machine, not only of the process, cannot leave an empty file under the final name.
    On an exception the temporary file is removed and ``path`` is left untouched; a full
    file system raises :class:`DiskFull` naming ``path``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "note.txt"
    >>> with atomic_path(target) as tmp:
    ...     _ = tmp.write_text("done")
    >>> target.read_text()
    'done'
    """
    path = pathlib.Path(path)
    with disk_full_names(path):
        fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".partial")
    os.close(fd)
    tmp = pathlib.Path(name)
    try:
        with disk_full_names(path):
            yield tmp
            with open(tmp, "rb") as stream:
                os.fsync(stream.fileno())
            os.replace(tmp, path)
            sync_folder(path.parent)
        note(path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def encode_metadata(key: str, value: Any, reserved: tuple[str, ...] = ()) -> Any:
    """``value`` as an HDF5 attribute value; dicts and lists become JSON text.

    Examples
    --------
    >>> encode_metadata("config", {"grid": {"cell": 0.02}})
    '{"grid": {"cell": 0.02}}'
    >>> encode_metadata("lammps", "2025.7.22")
    '2025.7.22'
    """
    check_name("metadata", key)
    if key in reserved:
        raise ValueError(f"metadata key {key!r} is reserved by the file format")
    if isinstance(value, (dict, list, tuple)):
        # Nested settings (the run config) travel as JSON text: any HDF5 tool can show it.
        return json.dumps(value, sort_keys=True, default=str)
    if isinstance(value, (str, bool, int, float, np.number)):
        return value
    raise ValueError(f"metadata {key!r} must be str, number, bool or a JSON-able dict/list, "
                     f"got {type(value).__name__}")


def decode_attr(value: Any) -> Any:
    """An attribute value as read by h5py, as a plain Python value (bytes to str, numpy scalars unwrapped)."""
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.generic):
        return value.item()
    return value


def write_json_atomic(path: str | os.PathLike, payload: Any) -> pathlib.Path:
    """Write ``payload`` as indented JSON through :func:`atomic_path`: readers see old or new, never half.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "state.json"
    >>> _ = write_json_atomic(target, {"interval": 5})
    >>> target.read_text()
    '{\\n  "interval": 5\\n}'
    """
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(payload, indent=2))
    return pathlib.Path(path)

"""Is an HDF5 file whole? The one check every reader of a run's HDF5 files makes first.

HDF5 opened with ``swmr=True`` (how cavein reads a series that may be being written) retries
for ever on a file cut short, waiting for a writer to finish it; a plain open fails at once
but also refuses a file whose writer was killed. So before any open the file's length is
compared with the end-of-file address its superblock records: a copy cut short, a transfer
that stopped, a ``truncate`` leave the file shorter than that address and are refused
here, within milliseconds, naming the file and how much is missing.

The superblock (HDF5 file format specification, section II.A): the signature
``\\x89HDF\\r\\n\\x1a\\n`` at byte 0, 512, 1024, 2048, ... (after a user block); its version
byte follows. Versions 0 and 1 give the size of offsets at byte 13 and the addresses (base,
free space, end of file, driver) from byte 24 (version 0) or 28 (version 1); versions 2
and 3 the size of offsets at byte 9 and the addresses (base, extension, end of file, root)
from byte 12. The end of file is relative to the base address.

Examples
--------
>>> import tempfile, pathlib, h5py, os
>>> path = pathlib.Path(tempfile.mkdtemp()) / "a.h5"
>>> with h5py.File(path, "w", libver="latest") as f:
...     _ = f.create_dataset("x", data=list(range(1000)))
>>> check_hdf5(path)
>>> os.truncate(path, os.path.getsize(path) - 100)
>>> check_hdf5(path)
Traceback (most recent call last):
...
cavein.coupling.output.damaged.DamagedFile: ... is damaged: it is cut short, ... bytes of ... (100 bytes missing at its end...
"""
from __future__ import annotations

import os
import pathlib

SIGNATURE = b"\x89HDF\r\n\x1a\n"
_UNDEFINED = 0xFFFFFFFFFFFFFFFF


class DamagedFile(ValueError):
    """A run's file that cannot be read as it is: ``path`` and what is wrong with it."""

    def __init__(self, path: str | os.PathLike, what: str):
        self.path = pathlib.Path(path)
        super().__init__(f"{self.path} is damaged: {what}")


def superblock_end(path: str | os.PathLike) -> tuple[int, int] | None:
    """``(superblock offset, end of file in bytes)`` as the superblock of ``path`` records
    them; None if the file holds no HDF5 signature (it is not an HDF5 file) or records no end."""
    with open(path, "rb") as stream:
        size = os.fstat(stream.fileno()).st_size
        offset, head = 0, b""
        while offset < size:
            stream.seek(offset)
            head = stream.read(64)
            if head[:8] == SIGNATURE:
                break
            offset = 512 if offset == 0 else 2 * offset
        else:
            return None
        if len(head) < 16:
            return None
        version = head[8]
        if version in (0, 1):
            width, start = head[13], 24 if version == 0 else 28
        elif version in (2, 3):
            width, start = head[9], 12
        else:
            return None
        if width not in (2, 4, 8) or len(head) < start + 3 * width:
            return None

        def address(k: int) -> int:
            return int.from_bytes(head[start + k * width:start + (k + 1) * width], "little")

        base, end = address(0), address(2)
        if end == (1 << (8 * width)) - 1 or end == _UNDEFINED:
            return None
        return offset, base + end


def check_hdf5(path: str | os.PathLike) -> None:
    """Refuse (:class:`DamagedFile`) an HDF5 file that is cut short or holds no HDF5 header;
    a missing file is left to the caller's open (FileNotFoundError)."""
    path = pathlib.Path(path)
    size = path.stat().st_size
    if size == 0:
        raise DamagedFile(path, "it is empty (0 bytes)")
    found = superblock_end(path)
    if found is None:
        raise DamagedFile(path, f"it is not an HDF5 file (no HDF5 header in its {size:,} bytes)")
    _, end = found
    if size < end:
        raise DamagedFile(path, f"it is cut short, {size:,} bytes of {end:,} ({end - size:,} bytes missing at its "
                                "end: an interrupted copy or transfer?)")

"""Cell fields as VTK files for ParaView, and the ``.pvd`` collection that plays them in time.

:func:`write_vtk_cells` writes, by the file's suffix,

* ``.vtk``: legacy ``STRUCTURED_POINTS``, binary (the legacy format's binary is big-endian);
* ``.vti``: XML ``ImageData`` with the values appended raw (little-endian).

Both hold the ``(ny, nx)`` grid as ``nx`` by ``ny`` by 1 cells with the values as
``CELL_DATA`` in VTK's order (x fastest, i.e. ``array.ravel()`` of a ``(ny, nx)`` array), and
the time as a field array. Values are float64; NaN (e.g. head in cells outside the flow
domain) is written as an IEEE NaN, which is why the data are binary: VTK's ASCII parsers do
not read ``nan``. ParaView shows NaN cells in its "NaN colour".

ParaView's ``.pvd`` reader picks the reader for each entry by its suffix and knows only the
XML formats, so a ``.pvd`` must list ``.vti`` files; :func:`write_pvd` refuses ``.vtk``.
"""
from __future__ import annotations

import os
import pathlib
from typing import Iterable, Mapping
from xml.sax.saxutils import quoteattr

import numpy as np

from cavein.coupling.geometry.grid import CellGrid
from cavein.coupling.output.atomic import atomic_path, check_name


def _cell_arrays(grid: CellGrid, fields: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    if not fields:
        raise ValueError("write_vtk_cells needs at least one field")
    return {check_name("field", name): grid.require_shape(name, values).ravel()
            for name, values in fields.items()}


def _number(value: float) -> str:
    return repr(float(value))


def write_vtk_cells(path: str | os.PathLike, grid: CellGrid, fields: Mapping[str, np.ndarray],
                    time_s: float) -> pathlib.Path:
    """Write the cell ``fields`` (each ``(ny, nx)``) at ``time_s`` to ``path`` (.vtk or .vti).

    The file is replaced atomically. Returns the path.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> grid = CellGrid(x0=0.0, y0=0.0, dx=0.5, dy=0.5, nx=3, ny=2)
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "cells_0001.vtk"
    >>> _ = write_vtk_cells(path, grid, {"porosity": np.full((2, 3), 0.3)}, time_s=1.5)
    >>> path.read_bytes().split(b"\\n")[4]
    b'DIMENSIONS 4 3 1'
    """
    path = pathlib.Path(path)
    arrays = _cell_arrays(grid, fields)
    if path.suffix == ".vtk":
        payload = _legacy(grid, arrays, float(time_s))
    elif path.suffix == ".vti":
        payload = _image_data(grid, arrays, float(time_s))
    else:
        raise ValueError(f"VTK file {path.name} must end in .vtk (legacy) or .vti (XML)")
    with atomic_path(path) as tmp:
        tmp.write_bytes(payload)
    return path


def _legacy(grid: CellGrid, arrays: Mapping[str, np.ndarray], time_s: float) -> bytes:
    head = [
        "# vtk DataFile Version 3.0",
        f"cavein cell fields time_s={_number(time_s)}",
        "BINARY",
        "DATASET STRUCTURED_POINTS",
        # Point dimensions: cells are the gaps between points; one layer of points in z
        # makes a 2D image of nx * ny cells.
        f"DIMENSIONS {grid.nx + 1} {grid.ny + 1} 1",
        f"ORIGIN {_number(grid.x0)} {_number(grid.y0)} 0.0",
        f"SPACING {_number(grid.dx)} {_number(grid.dy)} 1.0",
        "FIELD FieldData 1",
        "TIME 1 1 double",
    ]
    parts = ["\n".join(head).encode() + b"\n", np.array([time_s], ">f8").tobytes(), b"\n",
             f"CELL_DATA {grid.nx * grid.ny}\n".encode()]
    for name, values in arrays.items():
        parts += [f"SCALARS {name} double 1\nLOOKUP_TABLE default\n".encode(),
                  values.astype(">f8").tobytes(), b"\n"]
    return b"".join(parts)


def _image_data(grid: CellGrid, arrays: Mapping[str, np.ndarray], time_s: float) -> bytes:
    # Appended raw data: each block is a UInt64 byte count then the values; offsets count
    # from the byte after the "_" marker. Raw avoids base64's header-padding ambiguity.
    blocks, offsets, at = [], [], 0
    for values in [np.array([time_s]), *arrays.values()]:
        data = values.astype("<f8").tobytes()
        blocks.append(np.array([len(data)], "<u8").tobytes() + data)
        offsets.append(at)
        at += len(blocks[-1])
    extent = f"0 {grid.nx} 0 {grid.ny} 0 0"
    names = list(arrays)
    lines = [
        '<?xml version="1.0"?>',
        '<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" header_type="UInt64">',
        f'  <ImageData WholeExtent="{extent}" Origin="{_number(grid.x0)} {_number(grid.y0)} 0.0" '
        f'Spacing="{_number(grid.dx)} {_number(grid.dy)} 1.0">',
        "    <FieldData>",
        f'      <DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="appended" offset="{offsets[0]}"/>',
        "    </FieldData>",
        f'    <Piece Extent="{extent}">',
        f"      <CellData Scalars={quoteattr(names[0])}>",
        *[f'        <DataArray type="Float64" Name={quoteattr(name)} format="appended" offset="{offset}"/>'
          for name, offset in zip(names, offsets[1:])],
        "      </CellData>",
        "    </Piece>",
        "  </ImageData>",
        '  <AppendedData encoding="raw">',
    ]
    tail = "\n  </AppendedData>\n</VTKFile>\n"
    return ("\n".join(lines) + "\n   _").encode() + b"".join(blocks) + tail.encode()


def write_pvd(path: str | os.PathLike, entries: Iterable[tuple[float, str | os.PathLike]]) -> pathlib.Path:
    """Write a ParaView collection listing ``(time_s, file)`` entries, replaced atomically.

    File names are written relative to the ``.pvd`` file's folder when they lie inside it,
    so the output folder can be moved as a whole.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = write_pvd(folder / "cells.pvd", [(0.0, folder / "c_0.vti"), (2.5, "c_1.vti")])
    >>> [line.strip() for line in (folder / "cells.pvd").read_text().splitlines()][4]
    '<DataSet timestep="2.5" group="" part="0" file="c_1.vti"/>'
    """
    path = pathlib.Path(path)
    rows = []
    for time_s, name in entries:
        name = pathlib.Path(name)
        if name.suffix == ".vtk":
            raise ValueError(f"{name}: ParaView's .pvd reader reads XML VTK files only; write .vti files")
        if name.is_absolute() and name.resolve().is_relative_to(path.parent.resolve()):
            name = name.resolve().relative_to(path.parent.resolve())
        rows.append(f'    <DataSet timestep="{_number(time_s)}" group="" part="0" file={quoteattr(name.as_posix())}/>')
    text = "\n".join(['<?xml version="1.0"?>',
                      '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
                      "  <Collection>", *rows, "  </Collection>", "</VTKFile>"]) + "\n"
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return path

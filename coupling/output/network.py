"""The contact network of a snapshot as LAMMPS files: a data file, so that MDAnalysis (and
OVITO) read it as a topology (the disks in contact are the atoms, the contacts are the
bonds), and a ``dump local`` file with the forces, so that OVITO draws force chains.

Bond type 1 is an intact contact bond, type 2 a frictional contact (never bonded, or
broken). A data file has no place for forces; the snapshot's HDF5 file (``contacts/fn``,
``contacts/fs``) and the dump local file hold them. Read the data file with::

    import MDAnalysis as mda
    u = mda.Universe("dumps/contacts.000010.data", atom_style="id type x y z")
    u.bonds  # one per contact

The dump local file (:func:`write_contacts_dump`, the layout of LAMMPS's ``dump local``:
``ITEM: TIMESTEP``, ``ITEM: NUMBER OF ENTRIES``, ``ITEM: BOX BOUNDS``, then ``ITEM: ENTRIES``
and the column names, one contact a line) has the columns :data:`DUMP_COLUMNS`: ``index``,
``batom1``, ``batom2`` (atom IDs), ``btype`` (1 bonded, 2 frictional), ``bonded`` (1 or 0),
``fn`` and ``fs`` (normal and shear force, N per metre of disk thickness). In OVITO, load the
atoms dump (``dumps/atoms.*.dump``), add a *Load trajectory* modifier with
``dumps/contacts.*.dump`` and map the columns to the bond properties of
:data:`OVITO_COLUMNS` (``Particle Identifiers.1`` and ``.2`` make them the bonds); colour or
size the bonds by ``Normal Force``. The files share the atoms dumps' step numbers, and OVITO
pairs the frames in order.

Examples
--------
>>> import tempfile, pathlib
>>> from cavein.coupling.output.snapshots import ContactNetwork
>>> net = ContactNetwork(i=[1, 2], j=[2, 3], fn=[5.0, 1.5], fs=[0.0, 0.2], bonded=[True, False],
...                      xi=[0.0, 0.01], yi=[0.0, 0.0], xj=[0.01, 0.02], yj=[0.0, 0.0])
>>> path = write_network_data(pathlib.Path(tempfile.mkdtemp()) / "c.data", net, (0.0, 0.1, 0.0, 0.1))
>>> text = path.read_text()
>>> "3 atoms" in text and "2 bonds" in text and "2 bond types" in text
True
"""
from __future__ import annotations

import pathlib

import numpy as np

from cavein.coupling.output.atomic import atomic_path
from cavein.coupling.output.snapshots import ContactNetwork


#: The columns of a contacts dump local file.
DUMP_COLUMNS = ("index", "batom1", "batom2", "btype", "bonded", "fn", "fs")

#: The OVITO bond property each column maps to (Load trajectory's column mapping; None: ignore).
OVITO_COLUMNS = (None, "Particle Identifiers.1", "Particle Identifiers.2", "Bond Type", "Bonded",
                 "Normal Force", "Shear Force")


def write_contacts_dump(path: pathlib.Path, network: ContactNetwork, box: tuple[float, float, float, float],
                        step: int) -> pathlib.Path:
    """Write ``network`` as a LAMMPS ``dump local`` snapshot at timestep ``step`` in the box
    ``(xlo, xhi, ylo, yhi)`` (m); columns :data:`DUMP_COLUMNS`.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from cavein.coupling.output.snapshots import ContactNetwork
    >>> net = ContactNetwork(i=[1, 2], j=[2, 3], fn=[5.0, 1.5], fs=[0.0, 0.2], bonded=[True, False],
    ...                      xi=[0.0, 0.01], yi=[0.0, 0.0], xj=[0.01, 0.02], yj=[0.0, 0.0])
    >>> path = write_contacts_dump(pathlib.Path(tempfile.mkdtemp()) / "c.dump", net, (0.0, 0.1, 0.0, 0.1), 4343)
    >>> print(path.read_text())
    ITEM: TIMESTEP
    4343
    ITEM: NUMBER OF ENTRIES
    2
    ITEM: BOX BOUNDS ff fm pp
    0.0 0.1
    0.0 0.1
    -0.5 0.5
    ITEM: ENTRIES index batom1 batom2 btype bonded fn fs
    1 1 2 1 1 5.0 0.0
    2 2 3 2 0 1.5 0.2
    <BLANKLINE>
    """
    xlo, xhi, ylo, yhi = (float(v) for v in box)
    bonded = np.asarray(network.bonded, dtype=bool)
    # Boundary flags as the strata deck's box and its atoms dumps (common/setup2d.in: f fm p).
    lines = ["ITEM: TIMESTEP", str(int(step)), "ITEM: NUMBER OF ENTRIES", str(len(network)),
             "ITEM: BOX BOUNDS ff fm pp", f"{xlo!r} {xhi!r}", f"{ylo!r} {yhi!r}", "-0.5 0.5",
             "ITEM: ENTRIES " + " ".join(DUMP_COLUMNS)]
    lines += [f"{n + 1} {int(a)} {int(b)} {1 if k else 2} {int(k)} {float(fn)!r} {float(fs)!r}"
              for n, (a, b, k, fn, fs) in enumerate(zip(network.i, network.j, bonded, network.fn, network.fs))]
    path = pathlib.Path(path)
    with atomic_path(path) as tmp:
        pathlib.Path(tmp).write_text("\n".join(lines) + "\n")
    return path


def write_network_data(path: pathlib.Path, network: ContactNetwork, box: tuple[float, float, float, float]) -> pathlib.Path:
    """Write ``network`` (atom IDs and centres, m) in the box ``(xlo, xhi, ylo, yhi)`` (m)."""
    ids = np.concatenate([network.i, network.j])
    x = np.concatenate([network.xi, network.xj])
    y = np.concatenate([network.yi, network.yj])
    unique, first = np.unique(ids, return_index=True)

    xlo, xhi, ylo, yhi = (float(v) for v in box)
    lines = ["cavein contact network (atoms: disks in contact; bonds: contacts, type 1 bonded, 2 frictional)",
             "", f"{len(unique)} atoms", f"{len(network)} bonds", "1 atom types", "2 bond types", "",
             f"{xlo!r} {xhi!r} xlo xhi", f"{ylo!r} {yhi!r} ylo yhi", "-0.5 0.5 zlo zhi", "",
             "Masses", "", "1 1.0", "", "Atoms # atomic", ""]
    lines += [f"{int(a)} 1 {float(x[k])!r} {float(y[k])!r} 0.0" for a, k in zip(unique, first)]
    if len(network):
        lines += ["", "Bonds", ""]
        kinds = np.where(network.bonded, 1, 2)
        lines += [f"{n + 1} {int(t)} {int(a)} {int(b)}" for n, (t, a, b) in enumerate(zip(kinds, network.i, network.j))]
    path = pathlib.Path(path)
    with atomic_path(path) as tmp:
        pathlib.Path(tmp).write_text("\n".join(lines) + "\n")
    return path

"""The contact network as a LAMMPS data file: MDAnalysis reads the contacts back as bonds."""
from __future__ import annotations

import warnings

import MDAnalysis as mda
import numpy as np

from cavein.coupling.output.network import write_network_data
from cavein.coupling.output.snapshots import ContactNetwork


def test_mdanalysis_reads_contacts_as_bonds(tmp_path):
    rng = np.random.default_rng(3)
    n = 40
    centres = rng.uniform(0.0, 0.1, size=(n, 2))
    ids = np.arange(101, 101 + n)
    pairs = np.array([(a, b) for a in range(n) for b in range(a + 1, n)
                      if np.hypot(*(centres[a] - centres[b])) < 0.02])
    bonded = rng.random(len(pairs)) < 0.5
    net = ContactNetwork(i=ids[pairs[:, 0]], j=ids[pairs[:, 1]], fn=rng.random(len(pairs)), fs=np.zeros(len(pairs)),
                         bonded=bonded, xi=centres[pairs[:, 0], 0], yi=centres[pairs[:, 0], 1],
                         xj=centres[pairs[:, 1], 0], yj=centres[pairs[:, 1], 1])
    path = write_network_data(tmp_path / "contacts.000000.data", net, (0.0, 0.1, 0.0, 0.1))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        u = mda.Universe(str(path), atom_style="id type x y z")
    assert len(u.bonds) == len(net)
    read = {tuple(sorted(b.atoms.ids)): b.type for b in u.bonds}
    for a, b, glued in zip(net.i, net.j, net.bonded):
        assert read[tuple(sorted((a, b)))] == ("1" if glued else "2")
    in_contact = np.unique(np.concatenate([net.i, net.j]))
    assert sorted(u.atoms.ids) == in_contact.tolist()
    by_id = dict(zip(ids, centres))
    for atom in u.atoms:
        assert np.allclose(atom.position[:2], by_id[atom.id])

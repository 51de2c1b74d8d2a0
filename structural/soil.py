"""Compression-only radial soil springs at the ring nodes (the bedding).

A spring pushes back only when the ring moves outward into the soil; it
counts as active at zero gap, so an unloaded ring starts supported. Its
stiffness is the subgrade modulus (:meth:`cavein.structural.config.Soil.subgrade_modulus`,
from the soil's Young's modulus) times the node's share of the outer surface
(arc times ring width), times the bedding factor of the node's sector at the
moment (:mod:`cavein.structural.loads`): over a sector where the soil is gone (the
cave, the opening) the springs carry nothing, slack or not.

Over sectors where the soil is present a slack spring keeps ``SLACK``
(0.1 %) of its stiffness: a ring that contracts away from every spring would
otherwise float, and the given pressures need not balance, so the springs,
not a support, must take the imbalance. The direction is the reference
radial one.

Examples
--------
>>> import numpy as np
>>> from cavein.structural.config import RingConfig
>>> from cavein.structural.mesh import RingMesh
>>> cfg = RingConfig()
>>> soil = SoilSprings(RingMesh.build(cfg), cfg)
>>> u = np.zeros(3 * soil.normal.shape[1]); u[0::3] = soil.normal[0] * 1e-4; u[1::3] = soil.normal[1] * 1e-4
>>> f, k = soil.evaluate(u)
>>> round(float((f[0::3] * soil.normal[0] + f[1::3] * soil.normal[1]).sum() / (1e-4 * soil.stiffness.sum())), 6)
1.0
>>> gone = np.ones(12); gone[3] = 0.0            # no soil at the right waist
>>> f, k = soil.evaluate(-u, gone)               # the ring contracts: every spring slack
>>> float(np.abs(f[0::3][soil.sector == 3]).max())
0.0
"""
from __future__ import annotations

import numpy as np
from scipy import sparse

from cavein.structural.config import RingConfig
from cavein.structural.loads import sector_of
from cavein.structural.mesh import RingMesh

SLACK = 1e-3


class SoilSprings:
    def __init__(self, mesh: RingMesh, config: RingConfig) -> None:
        g = config.geometry
        i, j = mesh.elements
        ds = mesh.node_s[j] - mesh.node_s[i]
        share = np.zeros(mesh.n_nodes)
        np.add.at(share, i, 0.5 * ds)
        np.add.at(share, j, 0.5 * ds)
        self.modulus = config.soil.subgrade_modulus(g.outer_radius)
        self.stiffness = self.modulus * g.width * share * g.outer_radius / g.centre_radius
        self.normal = mesh.node_xy / np.linalg.norm(mesh.node_xy, axis=0)
        self.sector = sector_of(np.arange(12), mesh.node_angle).astype(int)

    def evaluate(self, u, bedding=None):
        """Spring force vector (as internal resistance) and tangent; ``bedding`` the 12 sector
        factors of the moment (default: soil present all round)."""
        ur = u[0::3] * self.normal[0] + u[1::3] * self.normal[1]
        active = ur >= 0.0
        k = np.where(active, self.stiffness, SLACK * self.stiffness)
        if bedding is not None:
            k = k * np.asarray(bedding, dtype=float)[self.sector]
        f = np.zeros_like(u)
        f[0::3] = k * ur * self.normal[0]
        f[1::3] = k * ur * self.normal[1]
        n = u.size
        nodes = np.arange(self.normal.shape[1])
        rows, cols, vals = [], [], []
        for a in range(2):
            for b in range(2):
                rows.append(3 * nodes + a)
                cols.append(3 * nodes + b)
                vals.append(k * self.normal[a] * self.normal[b])
        K = sparse.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                              shape=(n, n))
        return f, K

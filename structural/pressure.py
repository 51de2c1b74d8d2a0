"""External loads on the segments: earth pressure (follower or dead) and self-weight,
as scikit-fem linear forms, with the load stiffness of the follower pressure.

The pressure acts on the outer surface, so on the centre line it is scaled by
``R_outer / R_centre``. A follower pressure pushes along the current inward
normal of the deformed ring; a dead one keeps the reference direction.

Examples
--------
>>> import numpy as np
>>> from cavein.structural.config import RingConfig
>>> from cavein.structural.mesh import RingMesh
>>> cfg = RingConfig()
>>> mesh = RingMesh.build(cfg)
>>> load = PressureLoad(mesh, cfg)
>>> f = load.force(np.zeros(mesh.n_dofs), np.full(12, 1e3), follower=True)
>>> abs(float(f[0::3].sum())) < 1e-9, abs(float(f[1::3].sum())) < 1e-9
(True, True)
"""
from __future__ import annotations

import numpy as np
from scipy import sparse
from skfem import BilinearForm, LinearForm

from cavein.structural.config import RingConfig
from cavein.structural.loads import interpolate
from cavein.structural.mesh import RingMesh


@LinearForm
def _line_load(v, w):
    # force per unit arc length: p (r'_y, -r'_x) is -p times the outward normal
    return w["p"] * (w["ry"] * v.value[0] - w["rx"] * v.value[1]) + w["gy"] * v.value[1]


@BilinearForm
def _follower_stiffness(u, v, w):
    return w["p"] * (u.grad[1][0] * v.value[0] - u.grad[0][0] * v.value[1])


class PressureLoad:
    """Earth pressure and self-weight on the ring mesh.

    The line load is linear in the 12 sector pressures and, for a follower
    load, linear in ``u'``; both are assembled once per sector (hat function
    of the periodic interpolation) and combined by the sector values.
    """

    def __init__(self, mesh: RingMesh, config: RingConfig) -> None:
        self.mesh = mesh
        g = config.geometry
        self.scale = g.width * g.outer_radius / g.centre_radius
        basis = mesh.basis_load
        s = basis.global_coordinates().value[0]
        self.angle = np.mod(mesh.joint_angles[0] + np.degrees(s / mesh.radius), 360.0)
        i, j = mesh.elements
        ds = mesh.node_s[j] - mesh.node_s[i]
        chord = (mesh.node_xy[:, j] - mesh.node_xy[:, i]) / ds
        nq = s.shape[1]
        rx, ry = (np.repeat(chord[c][:, None], nq, axis=1) for c in range(2))
        weight = config.lining.density * config.loading.gravity * g.width * g.thickness
        zero = np.zeros_like(s)
        self.gravity_force = _line_load.assemble(basis, p=zero, rx=rx, ry=ry, gy=zero - weight)
        forces, rows, cols, data = [], [], [], []
        for k in range(12):
            hat = interpolate(np.eye(12)[k], self.angle) * self.scale
            forces.append(_line_load.assemble(basis, p=hat, rx=rx, ry=ry, gy=zero))
            K = _follower_stiffness.assemble(basis, p=hat).tocoo()
            rows.append(K.row); cols.append(K.col); data.append((k, K.data))
        self.sector_force = np.array(forces).T
        r, c = np.concatenate(rows), np.concatenate(cols)
        n = mesh.n_dofs
        key, inverse = np.unique(r.astype(np.int64) * n + c, return_inverse=True)
        table = np.zeros((key.size, 12))
        start = 0
        for k, d in data:
            np.add.at(table[:, k], inverse[start:start + d.size], d)
            start += d.size
        self._rows, self._cols, self._table = key // n, key % n, table

    def stiffness(self, sector_pressure):
        """d(force)/du of the follower pressure (not symmetric element by element)."""
        n = self.mesh.n_dofs
        return sparse.csr_matrix((self._table @ np.asarray(sector_pressure, float),
                                  (self._rows, self._cols)), shape=(n, n))

    def force(self, u, sector_pressure, follower: bool, gravity: bool = False) -> np.ndarray:
        """External force vector (pressure, plus self-weight if ``gravity``)."""
        p = np.asarray(sector_pressure, float)
        f = self.sector_force @ p
        if follower:
            f = f + self.stiffness(p) @ u
        return f + self.gravity_force if gravity else f

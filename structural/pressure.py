"""External loads on the segments: earth pressure (follower or dead) and self-weight,
as scikit-fem linear forms, with the load stiffness of the follower pressure.

The pressure acts on the outer surface, so on the centre line it is scaled by
``R_outer / R_centre``. A follower pressure pushes along the current inward
normal of the deformed ring; a dead one keeps the reference direction.

Examples
--------
>>> import numpy as np
>>> from structural.config import RingConfig
>>> from structural.mesh import RingMesh
>>> cfg = RingConfig()
>>> mesh = RingMesh.build(cfg)
>>> load = PressureLoad(mesh, cfg)
>>> f = load.force(np.zeros(mesh.n_dofs), np.full(12, 1e3), follower=True)
>>> abs(float(f[0::3].sum())) < 1e-9, abs(float(f[1::3].sum())) < 1e-9
(True, True)
"""
from __future__ import annotations

import numpy as np
from skfem import BilinearForm, LinearForm

from structural.config import RingConfig
from structural.loads import LoadState
from structural.mesh import RingMesh


@LinearForm
def _line_load(v, w):
    # force per unit arc length: p (r'_y, -r'_x) is -p times the outward normal
    return w["p"] * (w["ry"] * v.value[0] - w["rx"] * v.value[1]) + w["gy"] * v.value[1]


@BilinearForm
def _follower_stiffness(u, v, w):
    return w["p"] * (u.grad[1][0] * v.value[0] - u.grad[0][0] * v.value[1])


class PressureLoad:
    """Earth pressure and self-weight on the ring mesh."""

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
        self.chord = [np.repeat(chord[c][:, None], nq, axis=1) for c in range(2)]
        weight = config.lining.density * config.loading.gravity * g.width * g.thickness
        self.gravity = -weight if config.loading.self_weight else 0.0

    def line_pressure(self, sector_pressure) -> np.ndarray:
        return LoadState(0, sector_pressure).pressure_at(self.angle) * self.scale

    def _tangent(self, u):
        w = self.mesh.basis_load.interpolate(u)
        return self.chord[0] + w.grad[0][0], self.chord[1] + w.grad[1][0]

    def force(self, u, sector_pressure, follower: bool, gravity: bool = False) -> np.ndarray:
        """External force vector (pressure, plus self-weight if ``gravity``)."""
        p = self.line_pressure(sector_pressure)
        rx, ry = self._tangent(u) if follower else self.chord
        gy = np.full_like(p, self.gravity if gravity else 0.0)
        return _line_load.assemble(self.mesh.basis_load, p=p, rx=rx, ry=ry, gy=gy)

    def stiffness(self, sector_pressure):
        """d(force)/du of the follower pressure (not symmetric element by element)."""
        p = self.line_pressure(sector_pressure)
        return _follower_stiffness.assemble(self.mesh.basis_load, p=p)

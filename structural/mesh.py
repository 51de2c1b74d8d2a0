"""The ring as a scikit-fem line mesh in arc length, one chain of elements per segment.

scikit-fem has no line mesh embedded in 2D, so the mesh lives in the arc
length ``s`` (m, measured clockwise from the first joint) and the global
displacements ``ux, uy`` and the rotation ``theta`` are three P1 fields of
``s``. Segment ends are separate nodes at the same ``s``: the joint model
decides how they are tied. The reference ring is the polygon through the
nodes on the centre-line circle.

Examples
--------
>>> from cavein.structural.config import RingConfig
>>> mesh = RingMesh.build(RingConfig())
>>> mesh.n_segments, mesh.n_elements >= 192, len(mesh.joint_pairs)
(6, True, 6)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem import Basis, ElementLineP1, ElementVector, MeshLine1

from cavein.structural.angles import point_on_circle
from cavein.structural.config import RingConfig

ONE_POINT = (np.array([[0.5]]), np.array([1.0]))


@dataclass
class RingMesh:
    """Nodes, elements and the scikit-fem bases of the ring."""

    radius: float
    node_s: np.ndarray
    node_angle: np.ndarray
    node_xy: np.ndarray
    node_segment: np.ndarray
    elements: np.ndarray
    joint_pairs: np.ndarray
    joint_angles: np.ndarray
    mesh: MeshLine1
    basis: Basis
    basis_load: Basis

    @property
    def n_nodes(self) -> int:
        return self.node_s.size

    @property
    def n_elements(self) -> int:
        return self.elements.shape[1]

    @property
    def n_segments(self) -> int:
        return self.joint_angles.size

    @property
    def n_dofs(self) -> int:
        return 3 * self.n_nodes

    @classmethod
    def build(cls, config: RingConfig) -> "RingMesh":
        R = config.geometry.centre_radius
        spans = np.asarray(config.layout.segments_deg, float)
        first = config.layout.first_joint_deg + config.layout.rotation_deg
        per_segment = np.maximum(2, np.round(config.solver.elements * spans / 360.0)).astype(int)
        s_list, seg_list, elems, start_nodes, end_nodes = [], [], [], [], []
        offset, node = 0.0, 0
        for k, (span, n) in enumerate(zip(spans, per_segment)):
            local = offset + np.linspace(0.0, span, n + 1)
            s_list.append(local)
            seg_list.append(np.full(n + 1, k))
            elems.append(np.vstack([np.arange(node, node + n), np.arange(node + 1, node + n + 1)]))
            start_nodes.append(node)
            end_nodes.append(node + n)
            node += n + 1
            offset += span
        arc_deg = np.concatenate(s_list)
        angle = np.mod(first + arc_deg, 360.0)
        x, y = point_on_circle(0.0, 0.0, R, first + arc_deg)
        s = np.radians(arc_deg) * R
        t = np.hstack(elems)
        # joint k sits at the start of segment k: the end of segment k-1 meets it
        pairs = np.array([[end_nodes[k - 1], start_nodes[k]] for k in range(len(spans))])
        mesh = MeshLine1(s[None, :], t)
        element = ElementVector(ElementLineP1(), 3)
        # one-point integration of membrane and shear removes locking; a new
        # element instance per basis because scikit-fem caches on elements
        basis = Basis(mesh, element, quadrature=ONE_POINT)
        basis_load = Basis(mesh, ElementVector(ElementLineP1(), 3), intorder=2)
        return cls(R, s, angle, np.vstack([x, y]), np.concatenate(seg_list), t, pairs,
                   np.mod(first + np.concatenate([[0.0], np.cumsum(spans)[:-1]]), 360.0),
                   mesh, basis, basis_load)

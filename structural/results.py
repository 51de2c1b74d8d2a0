"""Result records of a ring analysis and their JSON file.

Units at this boundary: mm for displacements and convergence, N m and N for
the internal forces of the whole ring width; moment positive with tension on
the inside, axial force positive in compression (the paper's signs).
Convergence is the shortening of the vertical diameter (crown moving toward
the invert is positive).

Examples
--------
>>> rec = MomentRecord(1, 0.02, 1.0, [], [], False, True, 1.0, "static", 0.02, "", [])
>>> RingResult([rec], None).to_dict()["moments"][0]["convergence_mm"]
0.02
"""
from __future__ import annotations

import json
import os
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class NodeRecord:
    angle_deg: float
    ux_mm: float
    uy_mm: float
    moment_Nm: float
    axial_N: float


@dataclass(frozen=True)
class MomentRecord:
    """State of the ring at the end of one load moment.

    ``hinges``: plastic hinges (crushed joints, crushed sections) in the order
    they formed; ``open_joints``: joints rocking on an edge without crushing.
    ``collapsed``: the ring lost equilibrium, by ``collapse_criterion`` (``"limit
    point"``, ``"unstable"``, ``"runaway"``, ``"mechanism"``, see
    :mod:`cavein.structural.sequence`), explained in ``collapse_reason``.
    ``four_hinge_mechanism``: four or more plastic hinges, the paper's collapse
    reading, a diagnostic only. ``lowest_frequency_ratio``: the tangent's signed
    lowest eigenfrequency over the ring's lowest bending one (negative: unstable).
    ``bedding_gone_deg``: the sectors whose soil is gone at this moment.
    """

    moment: int
    convergence_mm: float
    convergence_prototype_mm: float
    hinges: list
    open_joints: list
    collapsed: bool
    analysed: bool
    load_factor: float
    analysis: str
    peak_convergence_mm: float
    collapse_reason: str
    nodes: list = field(repr=False)
    four_hinge_mechanism: bool = False
    collapse_criterion: str = ""
    lowest_frequency_ratio: float | None = None
    bedding_gone_deg: list = field(default_factory=list)


@dataclass(frozen=True)
class RingResult:
    moments: list
    collapse_moment: int | None

    def to_dict(self) -> dict:
        return {"collapse_moment": self.collapse_moment,
                "moments": [asdict(m) for m in self.moments]}

    def write_json(self, path) -> Path:
        return write_json_atomic(path, self.to_dict())

    @classmethod
    def from_dict(cls, data: dict) -> "RingResult":
        """The result of its :meth:`to_dict` form (as in ``ring.json``; other keys are ignored).

        Examples
        --------
        >>> node = NodeRecord(0.0, 0.0, -0.5, 1.0, 2.0)
        >>> rec = MomentRecord(1, 0.5, 25.0, [12.0], [], False, True, 1.0, "static", 0.5, "", [node])
        >>> RingResult.from_dict(json.loads(json.dumps(RingResult([rec], None).to_dict()))) == RingResult([rec], None)
        True
        """
        moments = [MomentRecord(**{**m, "nodes": [NodeRecord(**n) for n in m["nodes"]]}) for m in data["moments"]]
        return cls(moments, data["collapse_moment"])

    @classmethod
    def read_json(cls, path) -> "RingResult":
        """Read a ``ring.json``."""
        with Path(path).open() as fh:
            return cls.from_dict(json.load(fh))


def write_json_atomic(path, data) -> Path:
    """Write atomically: a killed run leaves the old file or none, never half of one."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix="." + path.stem + "-", suffix=".json", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as fh:
            json.dump(data, fh, indent=1)
            fh.flush()
            os.fsync(fh.fileno())
        # mkstemp creates the file private; give it the usual permissions
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def _ring_interp(angles, values, at):
    order = np.argsort(angles)
    a, v = angles[order], values[order]
    return float(np.interp(np.mod(at, 360.0), np.concatenate([a - 360, a, a + 360]), np.tile(v, 3)))


def convergence(mesh, u) -> float:
    """Shortening of the vertical diameter (m): uy(invert) - uy(crown)."""
    uy = u[1::3]
    return _ring_interp(mesh.node_angle, uy, 180.0) - _ring_interp(mesh.node_angle, uy, 0.0)


def nodal_forces(model, ev):
    """Moment (tension inside positive) and axial force (compression positive) at the nodes.

    Element values are extrapolated linearly from each side to the node and
    averaged, which recovers the peak under a point load; segment end nodes
    take the joint forces.
    """
    mesh = model.mesh
    me, ne = ev.beam.response.moment, -ev.beam.response.axial
    i, j = mesh.elements
    moment = np.zeros(mesh.n_nodes)
    axial = np.zeros(mesh.n_nodes)
    count = np.zeros(mesh.n_nodes)
    left = -np.ones(mesh.n_nodes, int)
    right = -np.ones(mesh.n_nodes, int)
    left[j] = np.arange(i.size)
    right[i] = np.arange(i.size)
    for side, other in ((left, right), (right, left)):
        has = side >= 0
        e = side[has]
        nxt = left[i[e]] if side is left else right[j[e]]
        ok = nxt >= 0
        m_ext = np.where(ok, 1.5 * me[e] - 0.5 * me[np.where(ok, nxt, 0)], me[e])
        n_ext = np.where(ok, 1.5 * ne[e] - 0.5 * ne[np.where(ok, nxt, 0)], ne[e])
        moment[has] += m_ext
        axial[has] += n_ext
        count[has] += 1
    moment /= np.maximum(count, 1)
    axial /= np.maximum(count, 1)
    if ev.joints is not None:
        for k, (a, b) in enumerate(mesh.joint_pairs):
            moment[[a, b]] = ev.joints.moment[k]
            axial[[a, b]] = ev.joints.axial[k]
    return moment, axial


def node_records(model, ev, u) -> list:
    moment, axial = nodal_forces(model, ev)
    ux, uy = u[0::3] * 1e3, u[1::3] * 1e3
    return [NodeRecord(float(a), float(x), float(y), float(m), float(n))
            for a, x, y, m, n in zip(model.mesh.node_angle, ux, uy, moment, axial)]

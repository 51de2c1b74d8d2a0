"""Plastic hinges of the ring, kept in the order they formed.

Joint hinges come from the joint springs: a joint whose rotational
stiffness is lost with crushed springs is a plastic hinge ("joint crushed");
one that only rocks on its edge without crushing is an "joint open" hinge,
kinematically a hinge too but not a plastic one; section hinges from the layered section (crushed
layer, bending tangent below 2 % of elastic). Section hinges closer than
``merge_deg`` to a known hinge belong to it.

Examples
--------
>>> log = HingeLog()
>>> [log.add(a, k) for a, k in ((12.0, "joint"), (14.0, "section"), (168.0, "joint"))]
[True, False, True]
>>> log.angles
[12.0, 168.0]
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def _gap(a, b):
    return abs((a - b + 180.0) % 360.0 - 180.0)


@dataclass
class HingeLog:
    merge_deg: float = 10.0
    angles: list = field(default_factory=list)
    kinds: list = field(default_factory=list)

    def add(self, angle: float, kind: str) -> bool:
        near = [i for i, a in enumerate(self.angles) if _gap(angle, a) < self.merge_deg]
        if near:
            # an open joint that later crushes becomes a plastic hinge at that time
            i = near[0]
            if self.kinds[i] == "joint open" and kind != "joint open":
                del self.angles[i], self.kinds[i]
            else:
                return False
        self.angles.append(round(float(angle), 3))
        self.kinds.append(kind)
        return True

    def update(self, model, ev) -> None:
        """Record the hinges present in a converged evaluation."""
        if ev.joints is not None:
            for k in np.nonzero(ev.joints.hinge)[0]:
                kind = "joint crushed" if ev.joints.crushed[k] else "joint open"
                self.add(model.mesh.joint_angles[k], kind)
        section = model.section.hinge(ev.beam.response, ev.state.section)
        if section.any():
            mid = _element_angles(model.mesh)
            for e in np.nonzero(section)[0]:
                self.add(mid[e], "section")

    @property
    def plastic(self) -> list:
        """Angles of the plastic hinges (crushed joints and sections), in order."""
        return [a for a, k in zip(self.angles, self.kinds) if k != "joint open"]

    @property
    def open_joints(self) -> list:
        return [a for a, k in zip(self.angles, self.kinds) if k == "joint open"]

    def copy(self) -> "HingeLog":
        return HingeLog(self.merge_deg, list(self.angles), list(self.kinds))


def _element_angles(mesh) -> np.ndarray:
    i, j = mesh.elements
    x = mesh.node_xy[:, i] + mesh.node_xy[:, j]
    return np.degrees(np.arctan2(x[0], x[1])) % 360.0

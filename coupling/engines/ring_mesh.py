"""The tunnel wall as an ASCII STL mesh for LIGGGHTS, with or without the opening.

LIGGGHTS walls are primitives (planes, cylinders) or triangle meshes; a ring with a gap is
only a mesh. The ring is a polygon of ``segments`` chords between points on the circle,
each chord a rectangle of two triangles spanning ``z`` in ``[-half_depth, half_depth]``
(the 2D model's disks sit at z = 0). With 720 chords the polygon lies within
``R (1 - cos(0.25 deg)) = 1e-5 R`` inside the circle. Lengths in m.
"""
from __future__ import annotations

import pathlib

import numpy as np

from cavein.coupling.geometry.tunnel import TunnelGeometry


def ring_vertices(tunnel: TunnelGeometry, segments: int = 720, gap_deg: tuple[float, float] | None = None):
    """Polyline points ``(x, y)`` of the wall, clockwise from the crown (or from the gap's end).

    ``gap_deg`` is the opening as (start, end) angles from the crown, clockwise; the wall
    then runs from its end round to its start, so the gap's ends are vertices.

    Examples
    --------
    >>> x, y = ring_vertices(TunnelGeometry(0.0, 0.0, 1.0), segments=4)
    >>> np.round(x, 12).tolist(), np.round(y, 12).tolist()
    ([0.0, 1.0, 0.0, -1.0, -0.0], [1.0, 0.0, -1.0, -0.0, 1.0])
    """
    if gap_deg is None:
        angles = np.linspace(0.0, 360.0, segments + 1)
    else:
        start, end = gap_deg
        wall = (start - end) % 360.0
        count = max(1, int(np.ceil(segments * wall / 360.0)))
        angles = end + np.linspace(0.0, wall, count + 1)
    return tunnel.point(angles)


def write_ring_stl(path: pathlib.Path, tunnel: TunnelGeometry, half_depth: float, segments: int = 720,
                   gap_deg: tuple[float, float] | None = None) -> pathlib.Path:
    """Write the wall mesh to ``path`` (see :func:`ring_vertices`) and return the path."""
    x, y = ring_vertices(tunnel, segments, gap_deg)
    lines = ["solid tunnel_wall"]
    for k in range(len(x) - 1):
        a, b = (x[k], y[k]), (x[k + 1], y[k + 1])
        for triangle in ((a, -1, b, -1, b, 1), (a, -1, b, 1, a, 1)):
            lines += [" facet normal 0 0 0", "  outer loop"]
            for point, side in zip(triangle[0::2], triangle[1::2]):
                lines.append(f"   vertex {point[0]:.12g} {point[1]:.12g} {side * half_depth:.12g}")
            lines += ["  endloop", " endfacet"]
    lines.append("endsolid tunnel_wall")
    path = pathlib.Path(path)
    path.write_text("\n".join(lines) + "\n")
    return path

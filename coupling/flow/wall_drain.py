"""A drained stretch of the tunnel wall, held at p = 0 on the wall itself.

Units: lengths in m, heads in m (total head ``h = p/gamma_w + y``), elevations ``y`` in m.

Why not drained cells: holding p = 0 at the centres of the soil cells next to the opening
puts the drained boundary 8-15 mm into the soil on the paper's 20 mm cells, so the pressure
the drag fix interpolates is flat in front of the opening and the disks of the face feel
almost no seepage force (13.9 N/m on the 0-12.5 mm zone in front of the model test's
opening against 46 N/m grid-converged). Here each soil cell ``P`` next to a tunnel cell
``Q`` across the drained arc is linked to the point ``W`` where the segment ``P -> Q``
crosses the wall (the Shortley-Weller treatment of a curved Dirichlet boundary): the link's
transmissibility is ``k_P * (face length) / |PW|`` with the head ``y_W`` (p = 0) at ``W``.
Summed over x- and y-links, the face lengths are the projections of the wall's length on
the axes, which is what the normal flux through a curved wall needs. An x-link stands for
the piece of wall whose projection on y is its face (a y-link: on x); at the ends of the
arc only the share of that projection that lies within the arc counts, so the drained
length does not jump by a cell as the grid changes (the flux density is singular at the
ends, where a whole-cell jitter moved the model test's inflow by 4 %).

The drag fix interpolates cell-centred pressures bilinearly, so the tunnel cell ``Q`` gets
the ghost pressure that puts zero on ``W`` along ``P -> Q``: ``p_Q = p_P (1 - 1/theta)``
with ``theta = |PW| / |PQ|`` (the mean over its links when it has several).

Examples
--------
>>> from cavein.coupling.geometry.grid import CellGrid
>>> from cavein.coupling.geometry.tunnel import TunnelGeometry
>>> grid = CellGrid(x0=0.0, y0=0.0, dx=0.1, dy=0.1, nx=10, ny=10)
>>> ring = TunnelGeometry(cx=0.5, cy=0.5, radius=0.22)
>>> drain = wall_drain(grid, ring, (0.0, 360.0))
>>> bool(np.all((drain.fraction > 0) & (drain.fraction <= 1)))
True
>>> # The x-links' face lengths sum to the ring's projected height, twice (both sides).
>>> bool(abs(drain.face_length[drain.axis == 0].sum() - 4 * 0.22) < 0.2)
True
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cavein.coupling.geometry.grid import CellGrid
from cavein.coupling.geometry.tunnel import TunnelGeometry

FOOTPRINT_SAMPLES = 32
"""Points along a link's face that tell which share of its wall piece lies in the arc."""

SMALLEST_FRACTION = 1e-3
"""Shortest link, as a share of the centre spacing: a soil centre on the wall itself would
otherwise give an infinite transmissibility."""


@dataclass(frozen=True, eq=False)
class WallDrain:
    """Links from soil cells to p = 0 points on the wall.

    Attributes
    ----------
    cell, across : flat indices (``j * nx + i``) of the soil cell ``P`` and the tunnel cell ``Q``.
    axis : 0 for a link along x, 1 along y.
    fraction : ``theta = |PW| / |PQ|`` in (0, 1].
    face_length : the face of ``P`` towards ``Q`` (m).
    distance : ``|PW|`` (m).
    head : total head at ``W`` (m): its elevation, since p = 0 there.
    """

    cell: np.ndarray
    across: np.ndarray
    axis: np.ndarray
    fraction: np.ndarray
    face_length: np.ndarray
    distance: np.ndarray
    head: np.ndarray

    @property
    def conductance(self) -> np.ndarray:
        """Geometric factor of each link (face length over distance); times ``k_P`` it is the
        link's transmissibility (m^2/s per metre)."""
        return self.face_length / self.distance

    def ghost_pressure(self, pressure: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The tunnel cells behind the links and their ghost pressures (Pa), from the solved
        cell ``pressure`` (shaped like the grid)."""
        flat = np.asarray(pressure, dtype=float).ravel()
        ghost = flat[self.cell] * (1.0 - 1.0 / self.fraction)
        cells, slot = np.unique(self.across, return_inverse=True)
        total = np.bincount(slot, weights=ghost, minlength=cells.size)
        count = np.bincount(slot, minlength=cells.size)
        return cells, total / count


def _angle_in_arc(angle: np.ndarray, start: float, span: float) -> np.ndarray:
    return ((angle - start) % 360.0 <= span) if span < 360.0 else np.ones(angle.shape, bool)


def wall_drain(grid: CellGrid, tunnel: TunnelGeometry, arc: tuple[float, float]) -> WallDrain:
    """The links of every soil cell next to the tunnel across the wall arc ``arc = (start,
    end)`` (degrees from the crown, clockwise; ``(0, 360)`` the whole ring).

    A soil cell has its centre outside the circle, a tunnel cell inside. If no link meets
    the wall within the arc (an arc shorter than a cell), the link nearest to the arc's
    middle is used, so the opening always drains.
    """
    start, end = (float(a) for a in arc)
    span = 360.0 if (start, end) == (0.0, 360.0) else (end - start) % 360.0
    x, y = grid.centres()
    inside = tunnel.contains(x, y)
    rows = []
    for axis, (dj, di), step in ((0, (0, 1), grid.dx), (0, (0, -1), grid.dx),
                                 (1, (1, 0), grid.dy), (1, (-1, 0), grid.dy)):
        j, i = np.nonzero(~inside)
        jq, iq = j + dj, i + di
        within = (jq >= 0) & (jq < grid.ny) & (iq >= 0) & (iq < grid.nx)
        j, i, jq, iq = j[within], i[within], jq[within], iq[within]
        crossing = inside[jq, iq]
        j, i, jq, iq = j[crossing], i[crossing], jq[crossing], iq[crossing]
        px, py = x[j, i] - tunnel.cx, y[j, i] - tunnel.cy
        ux, uy = di * step, dj * step
        # |P + t u| = R: the root in (0, 1] where the segment enters the circle.
        a = ux * ux + uy * uy
        b = 2.0 * (px * ux + py * uy)
        c = px * px + py * py - tunnel.radius ** 2
        t = (-b - np.sqrt(np.maximum(b * b - 4 * a * c, 0.0))) / (2 * a)
        t = np.clip(t, SMALLEST_FRACTION, 1.0)
        wx, wy = tunnel.cx + px + t * ux, tunnel.cy + py + t * uy
        face = grid.dy if axis == 0 else grid.dx
        share = _share_in_arc(tunnel, axis, px, py, wx - tunnel.cx, wy - tunnel.cy, face, start, span)
        rows.append(dict(cell=j * grid.nx + i, across=jq * grid.nx + iq, axis=np.full(j.size, axis),
                         fraction=t, face_length=face * share, distance=t * step, head=wy,
                         angle=tunnel.angle_of(wx, wy)))
    links = {name: np.concatenate([row[name] for row in rows]) for name in rows[0]}
    chosen = links["face_length"] > 0
    if not chosen.any():
        mid = (start + span / 2) % 360.0
        nearest = int(np.argmin(np.abs((links["angle"] - mid + 180.0) % 360.0 - 180.0)))
        chosen[nearest] = True
        links["face_length"][nearest] = grid.dy if links["axis"][nearest] == 0 else grid.dx
    return WallDrain(**{name: values[chosen] for name, values in links.items() if name != "angle"})


def _share_in_arc(tunnel, axis, px, py, wx, wy, face, start, span) -> np.ndarray:
    """Share of each link's wall piece inside the arc: the piece is the wall, on the side
    of the link's wall point ``(wx, wy)`` (relative to the centre), whose projection on the
    axis across the link is the link's face, centred on ``P = (px, py)``."""
    offsets = ((np.arange(FOOTPRINT_SAMPLES) + 0.5) / FOOTPRINT_SAMPLES - 0.5) * face
    r = tunnel.radius
    if axis == 0:   # along x: the face spans y
        ys = np.clip(py[:, None] + offsets[None, :], -r, r)
        xs = np.sign(wx)[:, None] * np.sqrt(r * r - ys * ys)
    else:
        xs = np.clip(px[:, None] + offsets[None, :], -r, r)
        ys = np.sign(wy)[:, None] * np.sqrt(r * r - xs * xs)
    angle = tunnel.angle_of(tunnel.cx + xs, tunnel.cy + ys)
    return _angle_in_arc(angle, start, span).mean(axis=1)

"""How high a cave reaches, and whether its soil falls as blocks or as grains.

* **Cave height**: the void cells of a snapshot's porosity field (area porosity above
  ``VOID_POROSITY``) connected to the opening, their top above the tunnel's crown (m).
* **Soil at the opening**: what holds a face or a cave that stopped eroding. Within a
  radius of the opening's midpoint on the wall: the disks, the bonds with an end there now
  and at the leak's start, and how far those disks moved over the last dump period.
* **Falling soil**: between two dumps, the disks that dropped by more than ``drop`` (default
  the smallest diameter) or fell into the tunnel. Of those, the bonded contacts of the first
  dump's snapshot give clusters: the mass of the largest cluster (kg per metre of tunnel) and
  the share of the falling disks bonded to another falling disk. A block that falls keeps its
  bonds; grain rain has none.

Examples
--------
Four falling disks, three of them bonded in a chain, one loose:

>>> falling = falling_clusters(np.array([1, 2, 3, 4, 5]), np.array([True, True, True, True, False]),
...                            np.full(5, 0.01), 2700.0, np.array([1, 2, 4]), np.array([2, 3, 5]))
>>> falling.disks, round(falling.bonded_share, 2), round(falling.largest_cluster_kg_per_m / (2700 * np.pi * 1e-4), 3)
(4, 0.75, 3.0)
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

VOID_POROSITY = 0.5


def cave_height(porosity: np.ndarray, grid, tunnel, opening_deg: tuple[float, float]) -> float:
    """Top of the void connected to the opening above the crown (m; 0 when there is none).

    ``porosity`` is the snapshot's area porosity on ``grid`` (NaN where no soil is sampled,
    inside the tunnel).
    """
    x, y = grid.centres()
    void = np.nan_to_num(np.asarray(porosity, dtype=float), nan=0.0) > VOID_POROSITY
    start, end = opening_deg
    span = (end - start) % 360.0
    angle = np.radians(start + np.linspace(0.0, span, 16))
    reach = tunnel.radius + 0.75 * max(grid.dx, grid.dy)
    seeds = np.zeros_like(void)
    for a in angle:
        sx, sy = tunnel.cx + reach * np.sin(a), tunnel.cy + reach * np.cos(a)
        i = int(np.clip((sx - grid.x0) // grid.dx, 0, grid.nx - 1))
        j = int(np.clip((sy - grid.y0) // grid.dy, 0, grid.ny - 1))
        seeds[j, i] = True
    labels, _ = ndimage.label(void)
    connected = np.isin(labels, np.unique(labels[seeds & void]))
    if not connected.any():
        return 0.0
    top = float((y[connected] + 0.5 * grid.dy).max())
    return max(0.0, top - (tunnel.cy + tunnel.radius))


@dataclass(frozen=True)
class FallingSoil:
    disks: int                      #: disks that fell between the two dumps
    bonded_share: float             #: of those, bonded to another falling disk
    largest_cluster_kg_per_m: float #: the heaviest bonded cluster of falling disks
    falling_kg_per_m: float         #: all the falling disks


def falling_clusters(ids, falling, radius, density: float, bond_i, bond_j) -> FallingSoil:
    """Clusters of falling disks ``ids[falling]`` joined by the bonded pairs ``(bond_i, bond_j)``."""
    ids = np.asarray(ids)
    falling = np.asarray(falling, dtype=bool)
    mass = density * np.pi * np.asarray(radius, dtype=float) ** 2
    index = {int(k): n for n, k in enumerate(ids[falling])}
    count = len(index)
    if count == 0:
        return FallingSoil(0, 0.0, 0.0, 0.0)
    pairs = [(index[int(a)], index[int(b)]) for a, b in zip(bond_i, bond_j) if int(a) in index and int(b) in index]
    rows = np.array([p[0] for p in pairs], dtype=int)
    cols = np.array([p[1] for p in pairs], dtype=int)
    graph = coo_matrix((np.ones(rows.size), (rows, cols)), shape=(count, count))
    _, label = connected_components(graph, directed=False)
    fallen_mass = mass[falling]
    cluster_mass = np.bincount(label, weights=fallen_mass)
    bonded = np.zeros(count, dtype=bool)
    bonded[rows] = True
    bonded[cols] = True
    return FallingSoil(disks=count, bonded_share=float(bonded.mean()),
                       largest_cluster_kg_per_m=float(cluster_mass.max()),
                       falling_kg_per_m=float(fallen_mass.sum()))


def falling_between(first, second, contacts, density: float, drop: float) -> FallingSoil:
    """The soil that fell from dump ``first`` to dump ``second`` (DiskFrames, ids sorted);
    ``contacts`` is the ContactNetwork of ``first``'s snapshot."""
    where = np.searchsorted(second.ids, first.ids)
    where = np.clip(where, 0, max(0, second.ids.size - 1))
    kept = second.ids.size > 0
    present = (second.ids[where] == first.ids) if kept else np.zeros(first.ids.size, dtype=bool)
    dropped = np.zeros(first.ids.size, dtype=bool)
    dropped[present] = (first.y[present] - second.y[where[present]]) > drop
    falling = dropped | ~present
    bonded = np.asarray(contacts.bonded, dtype=bool)
    return falling_clusters(first.ids, falling, first.radius, density, contacts.i[bonded], contacts.j[bonded])


@dataclass(frozen=True)
class OpeningSoil:
    """The soil within ``radius_m`` of the opening's midpoint on the wall (SI)."""

    radius_m: float
    disks: int                  #: disks whose centre is within the radius in the last dump
    bonds_intact: int           #: bonds with an end within the radius, last snapshot
    bonds_intact_at_start: int  #: the same at the leak's start
    moved_median_m: float       #: median displacement of those disks over the period
    moved_max_m: float
    period_s: float             #: from the dump before the last to the last


def opening_chord(tunnel, opening_deg: tuple[float, float]) -> float:
    """The chord of the opening's arc on the wall (m)."""
    start, end = opening_deg
    return 2.0 * tunnel.radius * math.sin(math.radians((end - start) % 360.0) / 2.0)


def _bonds_near(contacts, centre, radius: float) -> int:
    bonded = np.asarray(contacts.bonded, dtype=bool)
    near_i = np.hypot(np.asarray(contacts.xi) - centre[0], np.asarray(contacts.yi) - centre[1]) < radius
    near_j = np.hypot(np.asarray(contacts.xj) - centre[0], np.asarray(contacts.yj) - centre[1]) < radius
    return int((bonded & (near_i | near_j)).sum())


def soil_at_opening(before, last, start_contacts, last_contacts, centre, radius: float) -> OpeningSoil:
    """The soil within ``radius`` of ``centre`` in dump ``last`` (DiskFrames, ids sorted), its
    motion since dump ``before`` (disks present in both) and its bonds in the contact networks
    of the leak's start and of the last snapshot.

    Examples
    --------
    Two disks by the opening, one bonded pair; one disk moved 1 mm, the other not at all; by
    the end the bond has broken:

    >>> from types import SimpleNamespace as F
    >>> before = F(time_s=1.9, ids=np.array([1, 2, 3]), x=np.array([0.0, 0.01, 0.5]), y=np.zeros(3))
    >>> last = F(time_s=2.0, ids=np.array([1, 2, 3]), x=np.array([0.001, 0.01, 0.5]), y=np.zeros(3))
    >>> bond = dict(xi=[0.0], yi=[0.0], xj=[0.01], yj=[0.0])
    >>> soil = soil_at_opening(before, last, F(bonded=[True], **bond), F(bonded=[False], **bond), (0.0, 0.0), 0.05)
    >>> soil.disks, soil.bonds_intact_at_start, soil.bonds_intact, round(soil.moved_max_m * 1e3, 3)
    (2, 1, 0, 1.0)
    """
    near = np.hypot(last.x - centre[0], last.y - centre[1]) < radius
    ids = last.ids[near]
    where = np.clip(np.searchsorted(before.ids, ids), 0, max(0, before.ids.size - 1))
    present = before.ids[where] == ids if before.ids.size else np.zeros(ids.size, dtype=bool)
    moved = np.hypot(last.x[near][present] - before.x[where[present]],
                     last.y[near][present] - before.y[where[present]])
    return OpeningSoil(radius_m=float(radius), disks=int(near.sum()),
                       bonds_intact=_bonds_near(last_contacts, centre, radius),
                       bonds_intact_at_start=_bonds_near(start_contacts, centre, radius),
                       moved_median_m=float(np.median(moved)) if moved.size else math.nan,
                       moved_max_m=float(moved.max()) if moved.size else math.nan,
                       period_s=float(last.time_s - before.time_s))

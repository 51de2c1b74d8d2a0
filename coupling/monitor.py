"""Monitoring layers: tracked disks at fixed heights above the crown (the paper's Fig. 11).

A layer holds the disks whose centres lie within half a largest diameter of its height
and horizontally within the tunnel's width of its axis. Its settlement is the fall of their
mean elevation; disks that left (into the tunnel) drop out of the mean.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coupling.strata.config import StrataConfig

LAYER_HEIGHTS = (0.0, 0.1, 0.2, 0.3, 0.4)
"""Heights (m) above the crown of the paper's monitoring layers."""


@dataclass(frozen=True)
class MonitoringLayers:
    heights: tuple[float, ...]
    ids: tuple[np.ndarray, ...]
    initial_mean_y: np.ndarray


def _local(lmp):
    n = lmp.extract_global("nlocal")
    return (lmp.numpy.extract_atom("id")[:n].copy(), lmp.numpy.extract_atom("x")[:n, :2].copy())


def _allgather(comm, array):
    return array if comm is None or comm.size == 1 else np.concatenate(comm.allgather(array))


def pick_layers(lmp, config: StrataConfig, comm=None, heights=LAYER_HEIGHTS) -> MonitoringLayers:
    """Choose the tracked disks (a collective call under MPI)."""
    ring, d_max = config.tunnel_geometry, config.particles.d_max
    crown = ring.cy + ring.radius
    ids, xy = _local(lmp)
    ids, xy = _allgather(comm, ids), _allgather(comm, xy)
    kept_heights, chosen, means = [], [], []
    for h in heights:
        level = crown + max(h, d_max)
        if level > config.domain.height - d_max:
            continue
        near = (np.abs(xy[:, 1] - level) < d_max / 2) & (np.abs(xy[:, 0] - ring.cx) < ring.radius)
        if near.sum() == 0:
            continue
        kept_heights.append(h)
        chosen.append(np.sort(ids[near]))
        means.append(xy[near, 1].mean())
    return MonitoringLayers(tuple(kept_heights), tuple(chosen), np.array(means))


def layer_settlement(lmp, layers: MonitoringLayers, comm=None) -> np.ndarray:
    """Settlement (m, positive downwards) of each layer now (a collective call)."""
    ids, xy = _local(lmp)
    sums = np.zeros((len(layers.ids), 2))
    for k, tracked in enumerate(layers.ids):
        inside = np.isin(ids, tracked, assume_unique=True)
        sums[k] = xy[inside, 1].sum(), inside.sum()
    if comm is not None and comm.size > 1:
        sums = comm.allreduce(sums)
    with np.errstate(invalid="ignore"):
        return layers.initial_mean_y - sums[:, 0] / sums[:, 1]

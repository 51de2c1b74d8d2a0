"""Monitoring layers: tracked disks at fixed heights above the crown (the paper's Fig. 11).

A layer holds the disks whose centres lie within half a largest diameter of its height
and horizontally within the tunnel's width of its axis; the layer at the cover's height is
the ground surface, the top row of disks there (:func:`layer_members`). Its settlement is the mean fall of
those disks. A disk that has left (into the tunnel) keeps the fall it had when it was last
seen, a lower bound of its true fall: dropping it from the mean instead would make a layer
rise each time its most-fallen disks are lost. The layers, with those last elevations, are
saved with each checkpoint (:func:`save_layers`), so a resumed run measures from the same
disks and the same start.

Examples
--------
>>> import tempfile, pathlib
>>> layers = MonitoringLayers((0.0,), (np.array([3, 7]),), np.array([0.5]), [np.array([0.5, 0.5])])
>>> path = save_layers(layers, pathlib.Path(tempfile.mkdtemp()) / "layers.npz")
>>> again = load_layers(path)
>>> again.heights, again.ids[0].tolist(), again.last_y[0].tolist()
((0.0,), [3, 7], [0.5, 0.5])
"""
from __future__ import annotations

import pathlib
from dataclasses import dataclass

import numpy as np

from cavein.coupling.config.strata import StrataConfig
from cavein.coupling.output.atomic import atomic_path

LAYER_HEIGHTS = (0.0, 0.1, 0.2, 0.3, 0.4)
"""Heights (m) above the crown of the paper's monitoring layers."""


@dataclass(frozen=True)
class MonitoringLayers:
    """Tracked disk IDs per layer (sorted), their mean elevation at the start (m), and the
    elevation each tracked disk was last seen at (m; updated in place by
    :func:`layer_settlement`)."""

    heights: tuple[float, ...]
    ids: tuple[np.ndarray, ...]
    initial_mean_y: np.ndarray
    last_y: list


def save_layers(layers: MonitoringLayers, path) -> "pathlib.Path":
    """Write the layers to ``path`` (.npz, replaced atomically)."""
    path = pathlib.Path(path)
    arrays = {"heights": np.asarray(layers.heights, dtype=float), "initial_mean_y": layers.initial_mean_y}
    for k, (ids, last) in enumerate(zip(layers.ids, layers.last_y)):
        arrays[f"ids_{k}"], arrays[f"last_y_{k}"] = ids, last
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)
    return path


def load_layers(path) -> MonitoringLayers:
    with np.load(path) as data:
        count = len(data["heights"])
        return MonitoringLayers(tuple(float(h) for h in data["heights"]),
                                tuple(data[f"ids_{k}"] for k in range(count)), data["initial_mean_y"].copy(),
                                [data[f"last_y_{k}"].copy() for k in range(count)])


def _allgather(comm, array):
    return array if comm is None or comm.size == 1 else np.concatenate(comm.allgather(array))


def is_surface_layer(height: float, config: StrataConfig) -> bool:
    """Whether the layer ``height`` (m) above the crown is the ground surface: the cover is
    that thick, within a largest diameter (the paper's 400 mm layer over its 400 mm cover)."""
    return abs(height - config.tunnel.crown_depth) <= config.particles.d_max


def layer_members(x: np.ndarray, y: np.ndarray, config: StrataConfig, height: float,
                  band: np.ndarray | None = None) -> np.ndarray:
    """Which of the disks at ``(x, y)`` (m) form the layer ``height`` above the crown: those
    within half a largest diameter of ``crown + max(height, d_max)``; for the surface layer
    (:func:`is_surface_layer`) the top row, the disks within a largest diameter of the highest
    centre over ``band`` (default: over the tunnel's width), since the surface lies under the
    box top by the bed's own settling. Empty for a layer above the cover."""
    ring, d_max = config.tunnel_geometry, config.particles.d_max
    over_tunnel = np.abs(x - ring.cx) < ring.radius
    band = over_tunnel if band is None else band
    if is_surface_layer(height, config):
        if not band.any():
            return np.zeros(len(y), dtype=bool)
        return y > y[band].max() - d_max
    level = ring.cy + ring.radius + max(height, d_max)
    if level > config.domain.height - d_max:
        return np.zeros(len(y), dtype=bool)
    return np.abs(y - level) < d_max / 2


def pick_layers(disks: tuple[np.ndarray, np.ndarray], config: StrataConfig, comm=None,
                heights=LAYER_HEIGHTS) -> MonitoringLayers:
    """Choose the tracked disks from this rank's ``disks``, ``(ids, xy)`` with ``xy`` in m
    (an engine's :meth:`~cavein.coupling.engines.Engine.local_disks`; a collective call under MPI):
    per height, the layer's disks (:func:`layer_members`) over the tunnel's width."""
    ring = config.tunnel_geometry
    ids, xy = disks
    ids, xy = _allgather(comm, ids), _allgather(comm, xy)
    over_tunnel = np.abs(xy[:, 0] - ring.cx) < ring.radius
    kept_heights, chosen, means, last = [], [], [], []
    for h in heights:
        near = layer_members(xy[:, 0], xy[:, 1], config, h) & over_tunnel
        if near.sum() == 0:
            continue
        order = np.argsort(ids[near])
        kept_heights.append(h)
        chosen.append(ids[near][order])
        means.append(xy[near, 1].mean())
        last.append(xy[near, 1][order].copy())
    return MonitoringLayers(tuple(kept_heights), tuple(chosen), np.array(means), last)


def layer_settlement(disks: tuple[np.ndarray, np.ndarray], layers: MonitoringLayers, comm=None) -> np.ndarray:
    """Settlement (m, positive downwards) of each layer now, from this rank's ``disks``
    ``(ids, xy)`` (a collective call).

    Updates ``layers.last_y`` with the elevations of the tracked disks still present.
    """
    ids, xy = disks
    settlement = np.zeros(len(layers.ids))
    for k, tracked in enumerate(layers.ids):
        inside = np.isin(ids, tracked, assume_unique=True)
        seen_ids, seen_y = _allgather(comm, ids[inside]), _allgather(comm, xy[inside, 1])
        where = np.searchsorted(tracked, seen_ids)
        layers.last_y[k][where] = seen_y
        settlement[k] = layers.initial_mean_y[k] - layers.last_y[k].mean()
    return settlement

"""A loose, overlap-free cloud of disks in the soil box, to be expanded and settled by LAMMPS.

PFC's way to reach a stated porosity is radius expansion: the number of disks is chosen so
that their full-size area leaves exactly the target porosity in the whole box; they are
placed at a fraction ``scale`` of their size, where random placement without overlap is
easy, and LAMMPS grows them back to full size in the closed box
(``lammps_inputs/strata_pack.in``). The cloud fills the tunnel too: the bed is consolidated as
level ground and the tunnel is put into it afterwards (:mod:`cavein.coupling.strata.bed`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cavein.coupling.config.strata import StrataConfig

INITIAL_AREA_FRACTION = 0.3
"""Solid fraction of the shrunken cloud: random placement stays quick well below jamming."""


@dataclass(frozen=True)
class LooseCloud:
    """Disk centres (m), final diameters (m), and the factor the diameters start at."""

    x: np.ndarray
    y: np.ndarray
    diameter: np.ndarray
    scale: float

    @property
    def count(self) -> int:
        return int(self.x.size)


def soil_area(config: StrataConfig) -> float:
    """Area (m^2) the cloud fills: the whole box, the tunnel's place included."""
    return config.domain.width * config.domain.height


def diameters_for_porosity(config: StrataConfig, rng: np.random.Generator) -> np.ndarray:
    """Diameters uniform in [d_min, d_max] whose total area is (1 - target) times the soil area."""
    p = config.particles
    target_area = (1.0 - p.target_porosity) * soil_area(config)
    mean_area = math.pi / 4 * (p.d_min ** 2 + p.d_min * p.d_max + p.d_max ** 2) / 3
    diameters = rng.uniform(p.d_min, p.d_max, int(1.2 * target_area / mean_area) + 16)
    count = int(np.searchsorted(np.cumsum(math.pi / 4 * diameters ** 2), target_area))
    return diameters[:count]


def loose_cloud(config: StrataConfig, max_tries: int = 200) -> LooseCloud:
    """Place every disk, shrunk by ``scale``, at random without overlaps (largest first).

    Examples
    --------
    >>> from cavein.coupling.config.strata import Domain, Particles, StrataConfig, Tunnel
    >>> config = StrataConfig(domain=Domain(0.2, 0.15), tunnel=Tunnel(0.04, 0.06),
    ...                       particles=Particles(d_min=0.002, d_max=0.004, allow_small_res=True))
    >>> cloud = loose_cloud(config)
    >>> cloud.count > 1000, 0.5 < cloud.scale < 1
    (True, True)
    """
    rng = np.random.default_rng(config.particles.seed)
    diameters = np.sort(diameters_for_porosity(config, rng))[::-1]
    scale = math.sqrt(INITIAL_AREA_FRACTION / (1.0 - config.particles.target_porosity))
    radii = 0.5 * scale * diameters
    width, height = config.domain.width, config.domain.height
    cell = 2.0 * radii[0]
    nx, ny = int(width / cell) + 1, int(height / cell) + 1
    buckets: dict[tuple[int, int], list[int]] = {}
    x = np.empty(diameters.size)
    y = np.empty(diameters.size)
    for k, r in enumerate(radii):
        for _ in range(max_tries):
            cx, cy = rng.uniform(r, width - r), rng.uniform(r, height - r)
            i, j = int(cx / cell), int(cy / cell)
            neighbours = [m for di in (-1, 0, 1) for dj in (-1, 0, 1)
                          for m in buckets.get((i + di, j + dj), ())]
            if neighbours:
                # Squared distances: only +, * and comparisons, rounded the same on every
                # host (numpy's hypot takes CPU-dependent SIMD paths).
                dx, dy, reach = x[neighbours] - cx, y[neighbours] - cy, radii[neighbours] + r
                if np.any(dx * dx + dy * dy < reach * reach):
                    continue
            x[k], y[k] = cx, cy
            buckets.setdefault((i, j), []).append(k)
            break
        else:
            raise RuntimeError(f"could not place disk {k} of {radii.size} without overlap in "
                               f"{max_tries} tries: particles.target_porosity too low for random placement")
    return LooseCloud(x=x, y=y, diameter=diameters, scale=scale)

"""The flow side of a leakage run, built once: grids, tunnel flow model, cut-cell shares,
the Kozeny-Carman law anchored on the bed, and the tunnel cells behind the opening; then,
every coupling interval, the cell fields from the solid fraction and the flow solve with the
pressure the drag fix gets. SI units (m, m/s, Pa).

Two nested grids. The *porosity cells* (``[coupling] cell_mm``, the paper's 20 mm) carry the
porosity and the Kozeny-Carman conductivity: over 20 mm a cell holds 15-60 disks, enough for
a porosity to mean something. The *pressure cells* (``[coupling] pressure_cell_mm``, a whole
fraction of them) carry the heads the flow solver computes and the drag fix interpolates:
each inherits its porosity cell's conductivity. On the paper's 20 mm cells the face of the
opening lies within one cell of the drained wall, and the seepage force on the 12.5 mm in
front of it is 9 % off the grid-converged value; on 5 mm cells it is within 1 %
(``tests/test_face_seepage.py``). Equal sizes give the paper's single grid.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cavein.coupling.config.run import RunConfig
from cavein.coupling.flow.cells import area_porosity, open_fraction
from cavein.coupling.flow.darcy import FlowField, build_tunnel_flow, solve_darcy
from cavein.coupling.flow.permeability import SOILS, KozenyCarman, porosity_3d_from_area
from cavein.coupling.geometry.grid import CellGrid


@dataclass(frozen=True)
class FlowSetup:
    """The flow side of the coupling, built once.

    ``grid`` holds the pressure cells (the flow solve, the drag fix and its solid fraction);
    ``porosity_grid`` the porosity cells, each ``refine`` x ``refine`` pressure cells, with
    ``open_share`` (the share of each outside the tunnel) and the Kozeny-Carman ``law``;
    ``pocket`` marks the pressure cells inside the tunnel behind the opening.
    """

    grid: CellGrid
    porosity_grid: CellGrid
    refine: int
    model: object
    open_share: np.ndarray
    law: KozenyCarman
    pocket: np.ndarray

    def to_porosity_cells(self, values: np.ndarray) -> np.ndarray:
        """Mean of a pressure-cell field over each porosity cell (NaN-aware: a porosity cell
        is NaN only where all its pressure cells are)."""
        r, (ny, nx) = self.refine, self.porosity_grid.shape
        blocks = np.asarray(values, dtype=float).reshape(ny, r, nx, r)
        count = np.isfinite(blocks).sum(axis=(1, 3))
        total = np.where(np.isfinite(blocks), blocks, 0.0).sum(axis=(1, 3))
        return np.divide(total, count, out=np.full(count.shape, np.nan), where=count > 0)

    def to_pressure_cells(self, values: np.ndarray) -> np.ndarray:
        """A porosity-cell field repeated onto its pressure cells."""
        r = self.refine
        return np.repeat(np.repeat(np.asarray(values), r, axis=0), r, axis=1)


def flow_setup(config: RunConfig, bed_porosity: float) -> FlowSetup:
    strata = config.strata
    box = (0.0, strata.domain.width, 0.0, strata.domain.height)
    cells = CellGrid.covering(*box, config.coupling.cell)
    refine = config.coupling.refine
    grid = CellGrid(x0=cells.x0, y0=cells.y0, dx=cells.dx / refine, dy=cells.dy / refine,
                    nx=cells.nx * refine, ny=cells.ny * refine)
    model = build_tunnel_flow(grid, strata.tunnel_geometry, strata.opening_deg, config.water_table,
                              domain=box)
    # Kozeny-Carman is anchored on the bed as built: its measured area porosity, in 3D,
    # carries the soil's measured conductivity.
    n0 = float(porosity_3d_from_area(bed_porosity))
    law = KozenyCarman.for_soil(SOILS[config.coupling.soil], n0=n0)
    px, py, pr = strata.pocket
    x, y = grid.centres()
    reach = pr + 0.5 * np.hypot(grid.dx, grid.dy)
    pocket = ~model.active & (np.hypot(x - px, y - py) <= reach)
    return FlowSetup(grid=grid, porosity_grid=cells, refine=refine, model=model,
                     open_share=open_fraction(cells, strata.tunnel_geometry), law=law, pocket=pocket)


def cell_fields(setup: FlowSetup, solid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Area porosity (NaN outside the soil) and conductivity (m/s) of every porosity cell,
    from the solid fraction of the pressure cells (exact disk areas, so their mean is the
    porosity cell's solid fraction)."""
    n2 = area_porosity(setup.to_porosity_cells(solid), setup.open_share)
    soil = np.isfinite(n2)
    # Cells without soil carry no flow; they get the bed's conductivity all the same, so
    # that a pressure cell whose centre lies outside the ring in a porosity cell whose
    # sampled soil share is zero (a sliver) still has a soil's conductivity.
    conductivity = np.full(n2.shape, float(setup.law.conductivity(setup.law.n0)))
    conductivity[soil] = setup.law.conductivity(porosity_3d_from_area(n2[soil]))
    return n2, conductivity


LOOSEST_SEEPAGE_POROSITY = 0.9
"""Area porosity above which the ``total`` drag law stops growing: a cell under 10 % solid
holds a few loose disks in moving water, where Darcy's law no longer describes the flow (the
same bound as Kozeny-Carman's upper porosity, :data:`cavein.coupling.flow.permeability.DEFAULT_N_MAX`)."""


def seepage_factor(setup: FlowSetup, porosity: np.ndarray, law: str) -> np.ndarray | None:
    """Seepage factor of every pressure cell for the drag fix: None for the paper's law (1
    everywhere), ``1 / (1 - n)`` for the total seepage force, with ``n`` the area porosity of
    the pressure cell's porosity cell (1 where the cell holds no soil).

    The disks of a cell occupy ``(1 - n)`` of its area, so ``V gamma_w i / (1 - n)`` on each
    adds up to ``gamma_w i`` per unit area of soil: all the seepage force, carried by the
    grains.
    """
    if law == "paper":
        return None
    if law != "total":
        raise ValueError(f"drag law must be 'paper' or 'total', got {law!r}")
    n = np.where(np.isfinite(porosity), np.minimum(porosity, LOOSEST_SEEPAGE_POROSITY), 0.0)
    return setup.to_pressure_cells(1.0 / (1.0 - n))


def solve_flow(setup: FlowSetup, conductivity: np.ndarray, opened: bool,
               method: str) -> tuple[FlowField, np.ndarray]:
    """Flow field with the opening drained (opened) or the whole tunnel sealed, and the pore
    pressure to hand to the drag fix on every pressure cell; ``conductivity`` is on the
    porosity cells (:func:`cell_fields`).

    The rule is :meth:`FlowField.drag_pressure`. Behind a closed wall the tunnel cells take
    the harmonic extension of the soil's pressure (the water load on the wall is not an earth
    pressure). Behind the opening the tunnel is at atmospheric pressure: the pocket's cells
    are drained, so the disks at the opening feel the full gradient out of the soil rather
    than the flat field an extension would give them.
    """
    model = setup.model
    conductivity = setup.to_pressure_cells(conductivity)
    if not opened:
        field = solve_darcy(setup.grid, conductivity, model.boundary, active=model.active,
                            open_x=model.open_x, open_y=model.open_y, gamma_w=model.gamma_w, method=method)
        return field, field.drag_pressure()
    field = model.solve(conductivity, method=method)
    return field, field.drag_pressure(drained=setup.pocket)

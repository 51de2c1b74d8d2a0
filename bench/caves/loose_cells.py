"""Whether a run opened a cave: per snapshot, the cave height (cavein's: void cells, porosity
above 0.5, connected to the opening), the 20 mm cells above the crown's level looser than 0.4
(the top row left out: the surface sinks into it), the loosest of them, and the least and
most solid fraction of the column over the crown (within 16 mm of the tunnel's centre line,
5 mm steps from the lining to the surface).

    python bench/caves/loose_cells.py RUN_DIR [EVERY]

EVERY: every how many snapshots (default 10). Prints one line per snapshot.
"""
import sys

import numpy as np

from cavein.coupling.report.run_data import RunData
from cavein.coupling.study.caves import cave_height

HALF_WIDTH = 0.016
STEP = 0.005


def column_solid_fraction(frame, tunnel, top_of_soil: float) -> np.ndarray:
    """Solid fraction of the column over the crown, in STEP bins, sampled on a 9 x 4 grid each."""
    top = tunnel.cy + tunnel.radius
    near = (np.abs(frame.x - tunnel.cx) < HALF_WIDTH + 0.006) & (frame.y > top - 0.006)
    x, y, r = frame.x[near], frame.y[near], frame.radius[near]
    xs = np.linspace(tunnel.cx - HALF_WIDTH, tunnel.cx + HALF_WIDTH, 9)
    fractions = []
    for y0 in np.arange(top, top_of_soil - STEP, STEP):
        px, py = np.meshgrid(xs, np.linspace(y0, y0 + STEP, 4))
        inside = ((px.ravel()[:, None] - x) ** 2 + (py.ravel()[:, None] - y) ** 2 < r ** 2).any(axis=1)
        fractions.append(inside.mean())
    return np.array(fractions)


def main(folder: str, every: int = 10) -> None:
    run = RunData.open(folder)
    tunnel = run.strata.tunnel_geometry
    crown = tunnel.cy + tunnel.radius
    for time_s, _ in run.snapshots[::every]:
        snapshot = run.nearest_snapshot(time_s)
        grid, porosity = snapshot.grid, snapshot.fields["porosity"]
        yc, xc = grid.y_centres(), grid.x_centres()
        above = np.broadcast_to(((yc > crown) & (yc < yc.max() - 0.5 * grid.dy))[:, None], porosity.shape)
        loose = above & (porosity > 0.4)
        j, i = np.unravel_index(np.where(above, porosity, -1.0).argmax(), porosity.shape)
        height = cave_height(porosity, grid, tunnel, run.strata.opening_deg)
        column = column_solid_fraction(run.nearest_dump(time_s), tunnel, crown + 0.3)
        print(f"{time_s:.2f} s: cave {1e3 * height:.0f} mm; {int(loose.sum())} cells above the crown's level looser "
              f"than 0.4, the loosest {porosity[j, i]:.2f} at ({1e3 * xc[i]:.0f}, {1e3 * yc[j]:.0f}) mm; column over "
              f"the crown, 300 mm: solid fraction {column.min():.2f}-{column.max():.2f}")


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 10)

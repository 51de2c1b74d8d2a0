"""Benchmark the Darcy solver: direct (SuperLU) against algebraic multigrid (pyamg).

Not a test. The model is the paper's 800 x 660 mm box with the 124 mm tunnel and a 5 cm
opening at 285 deg, refined to 40x33, 400x330 and 1600x1320 cells, with a lognormal
conductivity field around soil B. For each size it reports the median of a few repeats of

* ``solve_direct`` / ``solve_amg``: one full ``TunnelFlowModel.solve`` (assembly, solve,
  fluxes, pressure fill), the call the coupling loop makes every interval;
* ``spsolve``, ``splu_factor``, ``splu_solve``, ``amg_setup``, ``amg_solve``: the linear
  system alone (captured from a solve);

and the ratios direct / AMG measured in the same run (the machine is noisy: compare
ratios, not absolute times). Run: ``PYTHONPATH=. python bench/bench_flow.py [--repeats 3]``.
"""
from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np
from scipy.sparse.linalg import splu, spsolve

import cavein.coupling.flow.darcy as flow
from cavein.coupling.flow.darcy import build_tunnel_flow
from cavein.coupling.geometry.grid import CellGrid
from cavein.coupling.geometry.tunnel import TunnelGeometry, opening_arc

try:
    import pyamg
except ImportError:  # AMG is optional: report direct only
    pyamg = None

SIZES = ((40, 33), (400, 330), (1600, 1320))


def median_time(action, repeats: int):
    """Median wall time (s) of ``repeats`` calls, and the last call's result."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = action()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def captured_system(model, k):
    """The free-cell matrix and right-hand side that ``model.solve`` builds."""
    seen = {}
    original = flow._solve_linear

    def spy(matrix, rhs, method, tol):
        seen["matrix"], seen["rhs"] = matrix, rhs
        return original(matrix, rhs, method, tol)

    flow._solve_linear = spy
    try:
        model.solve(k)
    finally:
        flow._solve_linear = original
    return seen["matrix"], seen["rhs"]


def bench_size(nx: int, ny: int, repeats: int) -> dict:
    grid = CellGrid(x0=0.0, y0=0.0, dx=0.8 / nx, dy=0.66 / ny, nx=nx, ny=ny)
    model = build_tunnel_flow(grid, TunnelGeometry(0.4, 0.198, 0.062), opening_arc(285.0, 0.05, 0.062),
                              water_table=0.66)
    k = np.exp(np.random.default_rng(0).normal(np.log(1.33e-4), 0.5, grid.shape))
    matrix, rhs = captured_system(model, k)
    csc = matrix.tocsc()
    row: dict = {"cells": nx * ny, "unknowns": int(matrix.shape[0])}
    row["solve_direct_s"], direct = median_time(lambda: model.solve(k), repeats)
    row["spsolve_s"], _ = median_time(lambda: spsolve(csc, rhs), repeats)
    row["splu_factor_s"], lu = median_time(lambda: splu(csc), repeats)
    row["splu_solve_s"], _ = median_time(lambda: lu.solve(rhs), repeats)
    row["splu_fill_ratio"] = (lu.L.nnz + lu.U.nnz) / matrix.nnz
    del lu
    if pyamg is not None:
        row["solve_amg_s"], amg = median_time(lambda: model.solve(k, method="amg"), repeats)
        row["amg_setup_s"], hierarchy = median_time(lambda: pyamg.smoothed_aggregation_solver(matrix), repeats)
        row["amg_solve_s"], _ = median_time(lambda: hierarchy.solve(rhs, tol=1e-10, accel="cg"), repeats)
        row["amg_vs_direct_max_head_diff_m"] = float(np.nanmax(np.abs(direct.head - amg.head)))
        row["ratio_solve_direct_over_amg"] = row["solve_direct_s"] / row["solve_amg_s"]
        row["ratio_spsolve_over_amg_setup_plus_solve"] = row["spsolve_s"] / (row["amg_setup_s"] + row["amg_solve_s"])
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--max-cells", type=int, default=None, help="skip sizes with more cells")
    parser.add_argument("--min-cells", type=int, default=None, help="skip sizes with fewer cells")
    args = parser.parse_args()
    table = {"pyamg": getattr(pyamg, "__version__", None), "repeats": args.repeats, "sizes": {}}
    for nx, ny in SIZES:
        if args.max_cells is not None and nx * ny > args.max_cells:
            continue
        if args.min_cells is not None and nx * ny < args.min_cells:
            continue
        table["sizes"][f"{nx}x{ny}"] = {key: (float(f"{value:.4g}") if isinstance(value, float) else value)
                                        for key, value in bench_size(nx, ny, args.repeats).items()}
        print(f"{nx}x{ny} done", flush=True)
    print(json.dumps(table, indent=2))


if __name__ == "__main__":
    main()

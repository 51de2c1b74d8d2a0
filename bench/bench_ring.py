"""Time a six-moment sequential ring analysis with about 200 elements.

Run: ``PYTHONPATH=. python bench/bench_ring.py [LOADS.csv] [RING.toml]``
(defaults: the synthetic paper-like table and the default ring). The target
on the project machine is under 5 s; the time is printed, not asserted.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

from structural.config import RingConfig
from structural.loads import LoadTable
from structural.model import RingModel
from structural.sequence import analyse
from structural.tomlconfig import read_config

HERE = Path(__file__).resolve().parents[1] / "examples" / "ring"


def main() -> int:
    loads = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "paper_like_loads.csv"
    config = read_config(sys.argv[2]) if len(sys.argv) > 2 else RingConfig()
    table = LoadTable.read_csv(loads)
    start = time.perf_counter()
    model = RingModel(config)
    built = time.perf_counter()
    result = analyse(config, table, model)
    done = time.perf_counter()
    print(f"{len(table.states)} moments, {model.mesh.n_elements} elements, {model.evaluations} "
          f"residual/tangent evaluations")
    for m in result.moments:
        print(f"  moment {m.moment}: convergence {m.convergence_mm:.4f} mm model, "
              f"{m.convergence_prototype_mm:.2f} mm prototype, hinges {m.hinges}, collapsed {m.collapsed}")
    print(f"build {built - start:.3f} s, analysis {done - built:.3f} s, total {done - start:.3f} s (target < 5 s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

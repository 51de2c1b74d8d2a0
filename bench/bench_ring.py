"""Time a six-moment sequential ring analysis (about 200 elements by default).

Run: ``PYTHONPATH=. python bench/bench_ring.py [LOADS.csv] [RING.toml] [--elements N ...] [--json]``
(defaults: the synthetic paper-like table and the default ring). ``--elements`` overrides the
ring's ``[solver] elements`` and times one analysis per value given. The target on the
project machine is under 5 s at about 200 elements; the time is printed, not asserted.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

from cavein.structural.config import RingConfig
from cavein.structural.loads import LoadTable
from cavein.structural.model import RingModel
from cavein.structural.sequence import analyse
from cavein.structural.tomlconfig import read_config

HERE = Path(__file__).resolve().parents[1] / "examples" / "ring"


def time_analysis(config: RingConfig, table: LoadTable) -> dict:
    """Build and analyse the ring once; wall seconds of each part and what it found."""
    start = time.perf_counter()
    model = RingModel(config)
    built = time.perf_counter()
    result = analyse(config, table, model)
    done = time.perf_counter()
    return {"elements": model.mesh.n_elements, "moments": len(table.states),
            "evaluations": model.evaluations, "build_s": built - start, "analysis_s": done - built,
            "total_s": done - start,
            "moments_found": [{"moment": m.moment, "convergence_mm": m.convergence_mm,
                               "convergence_prototype_mm": m.convergence_prototype_mm,
                               "hinges": m.hinges, "collapsed": m.collapsed} for m in result.moments]}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("loads", type=Path, nargs="?", default=HERE / "paper_like_loads.csv")
    parser.add_argument("ring", type=Path, nargs="?", default=None, help="ring config (TOML)")
    parser.add_argument("--elements", type=int, nargs="+", default=None,
                        help="[solver] elements to time (default: the config's)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    config = read_config(args.ring) if args.ring else RingConfig()
    table = LoadTable.read_csv(args.loads)
    counts = args.elements or [config.solver.elements]
    rows = [time_analysis(dataclasses.replace(config, solver=dataclasses.replace(config.solver, elements=n)),
                          table) for n in counts]
    if args.json:
        print(json.dumps({"benchmark": "six-moment sequential ring analysis", "loads": str(args.loads),
                          "ring": str(args.ring) if args.ring else "default RingConfig", "runs": rows},
                         indent=2))
        return 0
    for row in rows:
        print(f"{row['moments']} moments, {row['elements']} elements, {row['evaluations']} "
              f"residual/tangent evaluations")
        for m in row["moments_found"]:
            print(f"  moment {m['moment']}: convergence {m['convergence_mm']:.4f} mm model, "
                  f"{m['convergence_prototype_mm']:.2f} mm prototype, hinges {m['hinges']}, "
                  f"collapsed {m['collapsed']}")
        print(f"build {row['build_s']:.3f} s, analysis {row['analysis_s']:.3f} s, total {row['total_s']:.3f} s "
              "(target < 5 s at about 200 elements)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

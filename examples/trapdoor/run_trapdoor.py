"""The trapdoor benchmark: ``python examples/trapdoor/run_trapdoor.py [--out DIR] [--only H/B ...] [--settings TOML]``.

Reads ``trapdoor.toml`` next to this file (or ``--settings``: ``checks/`` holds the one-change checks), runs one dry bed per H/B
(:func:`cavein.coupling.strata.trapdoor.lower_door`; each bed is reused from ``DIR/hb-<H/B>`` once
built), and writes ``DIR/trapdoor.json`` (the curves, the minima, Terzaghi's K0 and K = 1
ratios, the criteria of :func:`cavein.coupling.strata.arching.judge_minima`) and
``DIR/fig20_trapdoor.png``. ``--scale`` shrinks the door and the travel (a CI-short run).
"""
from __future__ import annotations

import argparse
import json
import pathlib
import sys

import cavein.coupling  # noqa: F401  (loads libmpi before lammps)
from cavein.coupling.output.atomic import write_json_atomic
from cavein.coupling.report.trapdoor_figure import trapdoor_figure
from cavein.coupling.strata.arching import judge_minima
from cavein.coupling.strata.trapdoor import Trapdoor, lower_door, trapdoor_strata
from cavein.structural.tomlio import read_toml_file

HERE = pathlib.Path(__file__).resolve().parent


def run(out: pathlib.Path, settings: pathlib.Path = HERE / "trapdoor.toml", only=None, scale: float = 1.0,
        travel_over_width: float | None = None, comm=None) -> dict | None:
    """Run the H/B of ``settings`` (or ``only`` those); rank 0 returns the record."""
    document = read_toml_file(settings, "trapdoor settings")
    model = read_toml_file((settings.parent / document["model"]).resolve(), "trapdoor model")
    width = scale * document["door_width_mm"] * 1e-3
    phi = float(document["friction_angle_deg"])
    travel = (travel_over_width or document["travel_over_width"]) * width
    results = []
    for hb in only or document["depth_over_width"]:
        strata = trapdoor_strata(model, document["box_width_over_door"] * width, hb * width)
        test = Trapdoor(strata, width, rate=document["rate_mm_per_s"] * 1e-3, travel=travel)
        result = lower_door(test, out / f"hb-{hb:g}", comm=comm)
        results.append(result.to_dict())
        if comm is None or comm.rank == 0:
            print(f"H/B = {hb:g} (measured {result.depth / width:.3f}): {result.atoms} disks, initial load "
                  f"{result.initial_load / result.overburden:.3f} of the overburden, minimum "
                  f"{result.minimum_ratio:.3f} at {result.minimum_at / width:.3%} of B, steady {result.final_ratio:.3f}; "
                  f"{result.seconds:.0f} s", flush=True)
    if comm is not None and comm.rank != 0:
        return None
    verdict = judge_minima([r["depth_over_width"] for r in results], [r["minimum_ratio"] for r in results], phi)
    record = {"settings": document, "door_width_m": width, "friction_angle_deg": phi, "results": results,
              "criteria": verdict}
    write_json_atomic(out / "trapdoor.json", record)
    trapdoor_figure(results, phi, out)
    return record


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("runs/trapdoor"))
    parser.add_argument("--only", type=float, nargs="*", default=None, help="only these H/B")
    parser.add_argument("--scale", type=float, default=1.0, help="door width factor (CI-short runs)")
    parser.add_argument("--settings", type=pathlib.Path, default=HERE / "trapdoor.toml",
                        help="the benchmark's settings (default: trapdoor.toml here; checks/ holds one-change checks)")
    args = parser.parse_args(argv)
    record = run(args.out, settings=args.settings.resolve(), only=args.only, scale=args.scale)
    for row in record["criteria"]["rows"]:
        print(f"H/B {row['depth_over_width']:.2f}: minimum {row['minimum_ratio']:.3f}, Terzaghi K=1 "
              f"{row['terzaghi_k1']:.3f}, K0 {row['terzaghi_k0']:.3f}: {'within' if row['within'] else 'outside'}")
    print(f"falls with H/B: {record['criteria']['falls_with_depth']}; holds: {record['criteria']['holds']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

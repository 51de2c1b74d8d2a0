"""The paper's strata sequence and ring, point by point, on runs of the model test.

    python -m cavein.coupling.study.against_paper RUN_DIR [RUN_DIR ...] [--ring RING.toml] [--out FILE.md]

measures each run as the strength map does (:func:`cavein.coupling.study.strength_map.measure_case`)
and prints one row per point of the paper's sequence (issue 32, point 5) with, for each run,
what was measured and whether the point holds. Units: s, kPa, kg/m, mm (prototype).
"""
from __future__ import annotations

import argparse
import math
import pathlib

from cavein.coupling.study.strength_map import CaseOutcome, impact_rises_kpa, measure_case


def _f(value, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:.{digits}g}"


def measured(outcome: CaseOutcome) -> dict[str, str]:
    """What was measured for each point of :func:`cavein.coupling.study.strength_map.paper_checks`."""
    impacts = outcome.impacts
    layers = ", ".join(_f(v) for v in outcome.layer_passes_1mm_s.values())
    rises = impact_rises_kpa(impacts)
    ring = outcome.ring or {}
    hinges = ", ".join(f"{h['angle_deg']:g}@{h['moment']}" for h in ring.get("hinges_in_order") or [])
    collapse = ring.get("collapse_moment")
    return {
        "inrush above 0.5 kg/m within 1 s": " and ".join(
            f"{_f(outcome.inrush_kg_per_m.get(k))} kg/m at {k} s" for k in ("0.5", "1")
            if outcome.inrush_kg_per_m.get(k) is not None) or "none",
        "two or more arch cycles": f"{len(outcome.arch_cycles)} cycles",
        "layers pass 1 mm in order": f"at {layers} s" if layers else "none",
        "impacts grow": "largest crown sector " + (", ".join(_f(i["sector_peak_kpa"]) for i in impacts) or "none")
        + " kPa",
        "largest impact at least 10 kPa": (f"{_f(max(i['sector_peak_kpa'] for i in impacts))} kPa one sector "
                                           f"({_f(max(i['crown_mean_peak_kpa'] for i in impacts))} crown mean)")
        if impacts else "none",
        "an impact rises 10 kPa or more above the load before it, over 5 ms":
            f"at most {_f(max(rises))} kPa" if rises else "none",
        "60-120 deg within 25 % of their first interval": f"x {_f(outcome.load_60_120_ratio)}",
        "240 deg loses load": f"x {_f(outcome.load_240_ratio)}",
        "hinges at the crown and invert before the waists": hinges or "none",
        "the ring collapses at an impact": (f"at moment {collapse} ({ring.get('collapse_kind')})"
                                            if collapse is not None else "stands"),
    }


def table(outcomes: list[CaseOutcome]) -> str:
    """The points as rows, the runs as columns: measured, then holds or not."""
    head = "| the paper | " + " | ".join(o.name for o in outcomes) + " |"
    lines = [head, "|---|" + "---|" * len(outcomes)]
    values = [measured(o) for o in outcomes]
    for point in outcomes[0].paper_checks:
        cells = [f"{v[point]}: {'holds' if o.paper_checks[point] else 'does not hold'}" for o, v in zip(outcomes, values)]
        lines.append(f"| {point} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m cavein.coupling.study.against_paper",
                                     description="the paper's sequence, point by point, on model-test runs")
    parser.add_argument("runs", nargs="+", type=pathlib.Path, help="run folders")
    parser.add_argument("--ring", type=pathlib.Path, default=None,
                        help="analyse each ring again with this ring config instead of reading summary.json")
    parser.add_argument("--out", type=pathlib.Path, default=None, help="write the table to this Markdown file")
    args = parser.parse_args(argv)
    for folder in args.runs:
        if not (folder / "series.h5").is_file():
            parser.error(f"{folder}: no series.h5, not a run folder")
    text = table([measure_case(folder, ring_config=args.ring) for folder in args.runs])
    if args.out is not None:
        args.out.write_text(text)
    print(text, end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

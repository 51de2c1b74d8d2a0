"""The synthetic paper-like table on the paper layout at three soil moduli (0.5, 1.5, 3 MPa),
static and with dynamic impacts, with and without pore water, and with the opening sectors
kept bedded (a variant of the table's synthetic bedding); prints one line per moment.

Run from the repository root: ``python examples/ring/sensitivity.py [OUT.json]``.
"""
import dataclasses
import json
import sys
import time
from pathlib import Path

from cavein.structural.loads import LoadTable
from cavein.structural.sequence import analyse
from cavein.structural.tomlconfig import read_config

HERE = Path(__file__).parent
CASES = [("static", "paper_collapse.toml", True), ("dynamic", "paper_collapse_dynamic.toml", True),
         ("static, no water", "paper_collapse.toml", False),
         ("static, opening bedded", "paper_collapse.toml", True),
         ("dynamic, opening bedded", "paper_collapse_dynamic.toml", True)]
OPENING = (9, 10)  # the sectors at 270 and 300 deg


def opening_bedded(table: LoadTable) -> LoadTable:
    """The table with soil kept at the opening sectors (only the crown cave is gone)."""
    states = []
    for s in table.states:
        bedding = s.bedding.copy()
        bedding[list(OPENING)] = 1.0
        states.append(dataclasses.replace(s, bedding=bedding))
    return LoadTable(tuple(states))


def main(out=None):
    table = LoadTable.read_csv(HERE / "paper_like_loads.csv")
    rows = []
    for label, toml, water in CASES:
        for young in (0.5e6, 1.5e6, 3.0e6):
            cfg = read_config(HERE / toml)
            cfg = dataclasses.replace(cfg, soil=dataclasses.replace(cfg.soil, young_modulus=young),
                                      loading=dataclasses.replace(cfg.loading, water=water))
            started = time.perf_counter()
            result = analyse(cfg, opening_bedded(table) if "opening bedded" in label else table)
            k = cfg.soil.subgrade_modulus(cfg.geometry.outer_radius)
            for m in result.moments:
                row = dict(case=label, young_MPa=young / 1e6, k_MPa_per_m=round(k / 1e6, 2), moment=m.moment,
                           prototype_mm=round(m.convergence_prototype_mm, 2), hinges=m.hinges,
                           open_joints=m.open_joints, four_hinge=m.four_hinge_mechanism,
                           collapsed=m.collapsed, analysed=m.analysed, criterion=m.collapse_criterion,
                           reason=m.collapse_reason, frequency_ratio=m.lowest_frequency_ratio,
                           load_factor=m.load_factor)
                rows.append(row)
                print(json.dumps(row), flush=True)
            print(f"# {label} E_s {young / 1e6} MPa: {time.perf_counter() - started:.1f} s", flush=True)
    if out:
        Path(out).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)

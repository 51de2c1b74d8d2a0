"""What a bonded soil keeps of its tension once unloaded, against the unloading number.

A contact bond is made where two disks press on each other; the soil is bonded under its own
weight. When a cave or the opening unloads it, the compression stored in the contacts is set
free, and bonds about as strong as those contact forces break. The **unloading number** is
the bond strength over the mean contact force at the bonding stress, ``U = T / (sigma_b
d_mean)`` (per metre of thickness, with the 2D contact force per unit length about
``sigma_b d_mean``). Direct tension tests (``cavein calibrate --tests tension``) give the
tension kept, and this module reads them across strengths, bonding stresses and disk sizes:

    python -m cavein.coupling.study.tension_map DIR [DIR ...] --out OUT

finds every ``calibration.json`` with a ``tension`` record under the folders and writes
``OUT/tension_map.json``, ``.md`` and the figure ``fig21_tension_map.png`` (``.svg``). Units
are SI: N per metre for bond strengths, Pa for stresses, m for lengths.

Examples
--------
>>> case = TensionCase(name="8N", bond_strength=8.0, bonding_stress=2e3, mean_diameter=0.00375,
...                    tensile_strength=97.0, standard_error=16.0, bonds_kept=(0.75, 0.77))
>>> round(case.unloading_number, 3), round(case.tension_per_newton, 2), round(case.relative_tension, 4)
(1.067, 12.12, 0.0455)
"""
from __future__ import annotations

import argparse
import json
import pathlib
from dataclasses import asdict, dataclass

import numpy as np

from cavein.coupling.output.atomic import atomic_path, write_json_atomic
from cavein.coupling.study.strength_numbers import largest_hanging_block

MODEL_TEST_LOAD = dict(buoyant_unit_weight=10.2e3, gradient=4.47)
"""The model test's load on a roof over the opening (``docs/validation.md``): gamma' and the
mean gradient within the opening's chord."""


@dataclass(frozen=True)
class TensionCase:
    """One soil's direct tension tests (SI units); ``bonds_kept``: the least and largest share
    of the bonds intact after unloading, over the packings; ``per_packing``: each test's
    tension (Pa)."""

    name: str
    bond_strength: float
    bonding_stress: float
    mean_diameter: float
    tensile_strength: float
    standard_error: float
    bonds_kept: tuple[float, float]
    per_packing: tuple[float, ...] = ()

    @property
    def unloading_number(self) -> float:
        """Bond strength over the mean contact force at bonding, ``T / (sigma_b d_mean)``."""
        return self.bond_strength / (self.bonding_stress * self.mean_diameter)

    @property
    def tension_per_newton(self) -> float:
        """Tension kept per newton of bond strength (Pa per N, i.e. 1/m)."""
        return self.tensile_strength / self.bond_strength

    @property
    def relative_tension(self) -> float:
        """Tension kept over the bond strength per mean diameter, ``sigma_t d / T``: a number."""
        return self.tensile_strength * self.mean_diameter / self.bond_strength


def bond_strength_of(config: dict) -> float:
    """The tensile bond strength (N per metre) of a calibration's ``config`` record. A strength
    given as a stress acts on the section ``2 min(ri, rj)`` x 1 m, whose mean for diameters
    drawn uniformly from ``[d_min, d_max]`` is ``d_min + (d_max - d_min) / 3``."""
    bonds, particles = config["bonds"], config["particles"]
    if bonds.get("tensile_stress") is not None:
        return bonds["tensile_stress"] * (particles["d_min"] + (particles["d_max"] - particles["d_min"]) / 3.0)
    return float(bonds["tensile_strength"])


def read_case(path: pathlib.Path, record: dict | None = None) -> TensionCase:
    """The tension record of one ``calibration.json`` (``record``: its contents, if read already)."""
    record = json.loads(pathlib.Path(path).read_text()) if record is None else record
    if "tension" not in record:
        raise ValueError(f"{path} holds no tension tests (run cavein calibrate --tests tension)")
    tension, particles = record["tension"], record["config"]["particles"]
    kept = [t["bonds_at_start"] / t["bonds_created"] for t in tension["tests"] if t["bonds_created"] > 0]
    return TensionCase(name=pathlib.Path(path).parent.name, bond_strength=bond_strength_of(record["config"]),
                       bonding_stress=float(tension["settings"]["bonding_stress"]),
                       mean_diameter=0.5 * (particles["d_min"] + particles["d_max"]),
                       tensile_strength=float(tension["mean_pa"]), standard_error=float(tension["standard_error_pa"]),
                       bonds_kept=(min(kept), max(kept)) if kept else (float("nan"), float("nan")),
                       per_packing=tuple(float(t["tensile_strength"]) for t in tension["tests"]))


def find_cases(folders) -> list[TensionCase]:
    """Every tension calibration under ``folders``, ordered by disk size, bonding stress, strength."""
    cases = []
    for folder in folders:
        for path in sorted(pathlib.Path(folder).rglob("calibration.json")):
            record = json.loads(path.read_text())
            if "tension" in record:
                cases.append(read_case(path, record))
    return sorted(cases, key=lambda c: (c.mean_diameter, c.bonding_stress, c.bond_strength))


def table(cases: list[TensionCase], load: dict = MODEL_TEST_LOAD) -> str:
    """A markdown table: the tension kept and the tallest block it hangs under ``load``."""
    lines = ["| mean disk (mm) | bonded at (kPa) | bond (N) | unloading number | bonds kept | tension (Pa) "
             "| per newton (1/m) | over T / d | tallest hanging block (mm; disks in a square) |", "|" + "---|" * 9]
    for c in cases:
        width, disks = largest_hanging_block(max(c.tensile_strength, 0.0), load["buoyant_unit_weight"],
                                             load["gradient"], c.mean_diameter)
        lines.append(f"| {c.mean_diameter * 1e3:.2f} | {c.bonding_stress / 1e3:g} | {c.bond_strength:.3g} | "
                     f"{c.unloading_number:.2f} | {100 * c.bonds_kept[0]:.0f}-{100 * c.bonds_kept[1]:.0f} % | "
                     f"{c.tensile_strength:.3g} ± {c.standard_error:.2g} | {c.tension_per_newton:.3g} | "
                     f"{c.relative_tension:.3f} | "
                     f"{width * 1e3:.2g} ({disks:.2g}) |")
    return "\n".join(lines)


def write(cases: list[TensionCase], out: pathlib.Path) -> list[pathlib.Path]:
    """``tension_map.json``, ``tension_map.md`` and the figure into ``out``."""
    from cavein.coupling.report.tension_figure import tension_figure

    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    records = [dict(asdict(c), unloading_number=c.unloading_number, tension_per_newton=c.tension_per_newton,
                    relative_tension=c.relative_tension) for c in cases]
    paths = [out / "tension_map.json", out / "tension_map.md"]
    write_json_atomic(paths[0], {"load_on_a_hanging_block": MODEL_TEST_LOAD, "cases": records})
    with atomic_path(paths[1]) as partial:
        partial.write_text(table(cases) + "\n")
    paths.append(tension_figure(cases, out))
    return paths


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m cavein.coupling.study.tension_map",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("folders", nargs="+", type=pathlib.Path, help="folders searched for calibration.json")
    parser.add_argument("--out", type=pathlib.Path, required=True, help="folder for tension_map.* and the figure")
    args = parser.parse_args(argv)
    cases = find_cases(args.folders)
    if not cases:
        parser.error(f"no calibration.json with tension tests under {', '.join(map(str, args.folders))}")
    for path in write(cases, args.out):
        print(f"wrote {path}")
    print(table(cases))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

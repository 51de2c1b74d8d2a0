"""``cavein calibrate CONFIG [--out DIR] [--stresses-kpa ...] [--tests biaxial tension]``: the soil's c, phi and tension.

CONFIG is a TOML file whose ``[strata.*]`` tables describe the soil (``examples/strata``).
Biaxial tests give the Mohr-Coulomb fit; direct tension tests (``--tests tension``, one per
packing, bonded at ``--bonding-stress-kpa`` and unloaded before the pull) give the tension
the bonds carry. Every test goes to ``DIR/calibration.json``.

Examples
--------
>>> import argparse
>>> parser = argparse.ArgumentParser(prog="cavein")
>>> register(parser.add_subparsers(dest="command"))
>>> args = parser.parse_args(["calibrate", "soil_B.toml", "--stresses-kpa", "2", "5", "10"])
>>> args.func.__name__, args.stresses_kpa, str(args.out), args.packings, args.tests
('run', [2.0, 5.0, 10.0], 'None', 1, ['biaxial'])
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
from dataclasses import asdict

from cavein.coupling.config.strata import strata_from_toml
from cavein.coupling.output.atomic import atomic_path
from cavein.coupling.strata.calibrate import DEFAULT_STRESSES, BiaxialSettings, Calibration, calibrate
from cavein.coupling.strata.tension import TensileStrength, TensionSettings, tensile_strength
from cavein.structural.tomlio import read_toml_file


def read_strata(path: pathlib.Path):
    """The strata config of a TOML file's ``[strata.*]`` tables."""
    return strata_from_toml(read_toml_file(path).get("strata", {}))


def write_json(path: pathlib.Path, payload: dict) -> pathlib.Path:
    """Write ``payload`` to ``path`` through a temporary file, so readers never see half of it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(payload, indent=2))
        os.chmod(tmp, 0o644)
    return path


def summary(calibration: Calibration) -> str:
    """Readable lines: the soil's micro-parameters, one line per test, then the fit (kPa, degrees)."""
    c, b = calibration.config.contacts, calibration.config.bonds
    if not b.enabled:
        bonds = "no bonds"
    elif b.by_stress:
        bonds = (f"bond strengths {b.tensile_stress:g} Pa (tensile), {b.shear_stress:g} Pa (shear) "
                 "over 2 min(ri, rj) x 1 m")
    else:
        bonds = f"bond strengths {b.tensile_strength:g} N (tensile), {b.shear_strength:g} N (shear)"
    lines = [f"friction {c.friction:g}, rolling friction {c.rolling_friction:g}, {bonds}"]
    for t in calibration.tests:
        lines.append(f"seed {t.packing_seed}: sigma3 {t.sigma3 / 1e3:7.3f} kPa (target {t.sigma3_target / 1e3:g}): peak sigma1 "
                     f"{t.sigma1 / 1e3:7.3f} kPa, deviator {t.peak_deviator / 1e3:6.3f} kPa at axial strain "
                     f"{t.peak_strain:.4f}; porosity {t.porosity:.3f}, bonds {t.bonds_created} -> "
                     f"{t.bonds_at_peak} at peak, I = {t.inertial_number:.1e}, {t.seconds:.0f} s")
    f = calibration.fit
    lines.append(f"Mohr-Coulomb: c = {f.cohesion / 1e3:.3f} +- {f.cohesion_standard_error / 1e3:.3f} kPa, "
                 f"phi = {f.friction_angle_deg:.2f} +- {f.friction_angle_standard_error_deg:.2f} deg, "
                 f"R^2 = {f.r_squared:.4f}, residuals {', '.join(f'{r / 1e3:+.3f}' for r in f.residuals)} kPa; "
                 f"{calibration.seconds:.0f} s in all")
    r = calibration.residual_fit
    lines.append(f"residual (last quarter of loading): c = {r.cohesion / 1e3:.3f} +- "
                 f"{r.cohesion_standard_error / 1e3:.3f} kPa, phi = {r.friction_angle_deg:.2f} +- "
                 f"{r.friction_angle_standard_error_deg:.2f} deg, R^2 = {r.r_squared:.4f}")
    return "\n".join(lines)


def tension_summary(strength: TensileStrength) -> str:
    """Readable lines: one per direct tension test, then the mean tensile strength (kPa)."""
    lines = []
    for t in strength.tests:
        lines.append(f"seed {t.packing_seed}: bonded at {t.bonding_stress / 1e3:g} kPa, bonds {t.bonds_created} -> "
                     f"{t.bonds_at_start} after unloading; tension {t.tensile_strength / 1e3:.4f} kPa at axial strain "
                     f"{t.peak_strain:.2e} ({t.broken_in_tension} broken in tension, {t.broken_in_shear} in shear "
                     f"by then), {t.seconds:.0f} s")
    error = "" if strength.standard_error != strength.standard_error else f" +- {strength.standard_error / 1e3:.4f}"
    lines.append(f"tensile strength: {strength.mean / 1e3:.4f}{error} kPa over {len(strength.tests)} "
                 f"packing(s); {strength.seconds:.0f} s in all")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Handler of ``cavein calibrate``: 0 on success, 2 on bad input."""
    if args.out is None:
        args.out = pathlib.Path("runs") / pathlib.Path(args.config).stem
    tests = getattr(args, "tests", ["biaxial"])
    try:
        config = read_strata(pathlib.Path(args.config))
        stresses = [1e3 * s for s in args.stresses_kpa]
        if len(stresses) < 3 or min(stresses) <= 0:
            raise ValueError(f"--stresses-kpa needs three or more values > 0, got {args.stresses_kpa}")
        settings = BiaxialSettings(packings=args.packings)
        bonding = getattr(args, "bonding_stress_kpa", 2.0)
        if not 0 < bonding <= 100:
            raise ValueError(f"--bonding-stress-kpa = {bonding!r} must lie in (0, 100] kPa")
        tension = TensionSettings(preparation=settings,
                                  bonding_stress=1e3 * bonding)
        if "tension" in tests and not config.bonds.enabled:
            raise ValueError("--tests tension needs a bonded soil ([strata.bonds] enabled = true): "
                             "disks without bonds carry no tension")
    except (ValueError, OSError) as exc:
        print(f"cavein calibrate: {exc}", file=sys.stderr)
        return 2
    out = pathlib.Path(args.out)
    record: dict = {}
    printed = []
    if "biaxial" in tests:
        calibration = calibrate(config, out, stresses, settings, workers=args.workers)
        record.update(calibration.as_dict())
        printed.append(summary(calibration))
    if "tension" in tests:
        strength = tensile_strength(config, out / "tension", tension, workers=args.workers)
        record.setdefault("config", asdict(config))
        record["tension"] = strength.as_dict()
        printed.append(tension_summary(strength))
    path = write_json(out / "calibration.json", record)
    if not args.quiet:
        print("\n".join(printed))
    print(f"wrote {path}")
    return 0


def register(subparsers) -> None:
    """Add the ``calibrate`` subcommand to an argparse subparsers object."""
    p = subparsers.add_parser("calibrate", help="DEM biaxial tests of the bonded soil, fitted to Mohr-Coulomb c and phi",
                              description=__doc__.splitlines()[0])
    p.add_argument("config", help="TOML with [strata.particles], [strata.contacts], [strata.bonds] tables")
    p.add_argument("--out", type=pathlib.Path, default=None,
                   help="output folder for calibration.json and the test logs (default runs/<name of the input file>)")
    p.add_argument("--quiet", action="store_true",
                   help="no progress bar, no intermediate lines (errors and the closing line still print)")
    p.add_argument("--stresses-kpa", type=float, nargs="+", default=[s / 1e3 for s in DEFAULT_STRESSES],
                   help="confining stresses in kPa, three or more (default 2 5 10)")
    p.add_argument("--workers", type=int, default=min(len(DEFAULT_STRESSES), os.cpu_count() or 1),
                   help="tests run at once, one process each (default: up to the number of cores)")
    p.add_argument("--packings", type=int, default=1,
                   help="packings (particle seeds) tested at every stress, all fitted together (default 1)")
    p.add_argument("--tests", nargs="+", choices=("biaxial", "tension"), default=["biaxial"],
                   help="biaxial: compression tests and their c, phi (default); tension: one direct tension "
                        "test per packing, the tension the bonds carry once unloaded")
    p.add_argument("--bonding-stress-kpa", type=float, default=2.0,
                   help="tension tests: the stress the cell is bonded at, then unloaded from (kPa, > 0; default 2)")
    p.set_defaults(func=run)

"""The regression case: a shipped bed at rest, a short leakage from it, and what is compared.

Why it is built this way. A granular flow amplifies a last-bit difference into another
trajectory within a few thousand steps, and hosts differ in their last bits: numpy picks
SIMD kernels by CPU (AVX-512 or AVX2), OpenBLAS picks its kernels by CPU (the flow solve's
SuperLU calls them), and a new numpy or scipy may round differently. So the case

1. starts from a bed shipped in ``tests/data/regression/bed/`` (the binary restart of
   ``case.toml``'s bed at rest, with its bonds and contact history), so that no host rebuilds
   it;
2. compares positions bit-close only over the *horizon*: the intervals over which a 1e-12 m
   displacement of one disk of that bed stays 100 times below the comparison tolerance
   (measured by ``--regenerate``; a host's last-bit difference starts far below 1e-12 m);
3. compares, over the whole run, statistics (inrush count, bonds broken, the mean loads on
   the top, waist and bottom sectors, total drag, inflow, layer settlement, porosity change
   per cell) with the mean of an ensemble from the shipped bed (``ENSEMBLE`` runs, each with
   one disk moved by 1e-12 m, and one run under each of ``HOST_KERNELS``, OpenBLAS's kernels
   of other CPUs: what a change of host does to the run), within ``SIGMAS`` of the
   ensemble's standard deviation. Each member is also compared with the others
   (leave-one-out); a statistic that fails that, such as the settlement of the ten or so
   disks of the tiny case's one layer, whose fall comes in whole disks, is compared within
   the seed-to-seed spread instead (``tolerance_spread`` in ``reference.json`` says which);
4. checks a freshly built bed (porosity, disks, bonds, loads at rest) against the spread over
   ``SPREAD_SEEDS`` packing seeds. The seed-to-seed spread of the run statistics is measured
   too and recorded: it is 1.2 to 11 times the ensemble's (bonds broken: 99 against 30),
   wide enough to hide a change of the leakage's physics, and it measures a new bed, which
   the shipped bed rules out.

``reference.json`` holds the measured horizon, the ensemble's mean and spread, the seed
spreads, and the sensitivity checks (friction 0.8 -> 0.6, the pore pressure handed to the
drag fix halved, each in the leakage; friction 0.6 in the bed), with the date and versions
they were measured with. Regenerate, when the physics changes on purpose::

    python tests/regression_case.py --regenerate      # about 12 minutes (687 s on 2026-12-17)
"""
from __future__ import annotations

import argparse
import dataclasses
import datetime
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
from contextlib import contextmanager

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
CASE = HERE / "data" / "regression"
CONFIG = CASE / "case.toml"
BED = CASE / "bed"
DUMPS = CASE / "dumps"
REFERENCE = CASE / "reference.json"

BED_FILES = ("at_rest.restart", "bed.json")
POSITION_TOLERANCE = 1e-7     # m: a 30,000th of the smallest disk
HORIZON_MARGIN = 100.0        # the perturbed run must stay this far below the tolerance
PERTURBATION = 1e-12          # m, one disk, along x
HORIZON_INTERVAL = 0.0005     # s: coupling interval of the bit-close run (181 steps)
HORIZON_DURATION = 0.005      # s
SPREAD_SEEDS = (1, 2, 3, 4, 5, 6, 7, 8)
ENSEMBLE = 30                 # runs from the shipped bed: the unperturbed one and 29 moved disks
# Ten members (the first reference) put the layer settlement's spread at 0.11 mm; 34 members
# with four kernels gave 0.42 mm, and the unperturbed run under Haswell's kernels 1.8 mm
# against a mean of 3.6: a host change is one more member, and ten do not show the tails.
HOST_KERNELS = ("Haswell", "Sandybridge", "SkylakeX", "Zen")
"""OPENBLAS_CORETYPE values of the ensemble's host members (each must run on the host that
regenerates: these four run on the AVX-512 Xeon of 2026-12-17)."""
# A new run against the mean of ENSEMBLE others: 4 sigma is 3.8 of the difference's standard
# deviations, so some 20 compared numbers fail together by chance well under once in 100 runs.
SIGMAS = 4.0
# Share of the cells whose porosity change must lie within SIGMAS: each of the ENSEMBLE runs
# against the other nine had 0.984 or more, half the drag 0.833.
POROSITY_CELL_SHARE = 0.92
LOAD_GROUPS = {"top": [11, 0, 1], "waists": [2, 3, 4, 8, 9, 10], "bottom": [5, 6, 7]}
"""Sector columns (0 = crown, 30 deg each) of the paper's groups in Fig. 12. A single sector's
mean over 0.2 s of this small case hangs on a few contacts: one of ten runs put the crown
sector 3.7 of its standard deviations from the other nine's mean."""


# -- the case -------------------------------------------------------------------------------

def case_config(seed: int | None = None, friction: float | None = None, duration: float | None = None,
                interval: float | None = None):
    """``case.toml`` as a RunConfig, with an optional packing seed, friction, duration or
    coupling interval (s)."""
    from cavein.coupling.config.run import load_run_config

    config = load_run_config(CONFIG)
    strata = config.strata
    if seed is not None:
        strata = dataclasses.replace(strata, particles=dataclasses.replace(strata.particles, seed=seed))
    if friction is not None:
        strata = dataclasses.replace(strata, contacts=dataclasses.replace(strata.contacts, friction=friction))
    settings = config.coupling
    if duration is not None:
        settings = dataclasses.replace(settings, duration=duration)
    if interval is not None:
        settings = dataclasses.replace(settings, interval=interval)
    return dataclasses.replace(config, strata=strata, coupling=settings)


def install_bed(cache: pathlib.Path, config, source: pathlib.Path = BED) -> pathlib.Path:
    """Put the shipped bed where ``run_leakage`` looks for the bed of ``config``.

    The bed is installed under the key of ``config`` whatever that key is: a change of
    friction or drag then acts on the same bed (as the sensitivity checks need), and a change
    of the bed's recipe is caught by :func:`check_bed_matches`, not by a silent rebuild.
    """
    folder = cache / f"bed-{config.strata.bed_key()}"
    folder.mkdir(parents=True, exist_ok=True)
    for name in BED_FILES:
        shutil.copyfile(source / name, folder / name)
    record = json.loads((folder / "bed.json").read_text())
    record["key"] = config.strata.bed_key()
    (folder / "bed.json").write_text(json.dumps(record))
    return folder


def check_bed_matches(config) -> str | None:
    """None when the shipped bed was made from ``config``'s strata; else what to do."""
    shipped = json.loads((BED / "bed.json").read_text())["key"]
    if shipped != config.strata.bed_key():
        return (f"the shipped bed ({BED}) has key {shipped}, case.toml's strata now give "
                f"{config.strata.bed_key()}: the bed recipe or the case changed; regenerate with "
                f"`python tests/regression_case.py --regenerate` and commit it with the change")
    return None


@contextmanager
def drag_scaled(factor: float):
    """Scale the pore pressure handed to the drag fix (a deliberate change of the physics)."""
    import cavein.coupling.leakage.run as leakage

    original = leakage.solve_flow

    def scaled(*args, **kwargs):
        flow, pressure = original(*args, **kwargs)
        return flow, pressure * factor

    leakage.solve_flow = scaled
    try:
        yield
    finally:
        leakage.solve_flow = original


def run_case(out: pathlib.Path, cache: pathlib.Path, config, ranks: int = 1, drag: float = 1.0) -> pathlib.Path:
    """Run the leakage of ``config`` into ``out`` (in this process for one rank)."""
    out = pathlib.Path(out)
    if ranks == 1:
        from cavein.coupling.leakage.run import run_leakage

        with drag_scaled(drag):
            run_leakage(config, out, cache=cache, progress=False)
        return out
    if drag != 1.0:
        raise ValueError("drag scaling runs in this process only (ranks = 1)")
    toml = out.parent / f"{out.name}.toml"
    toml.write_text(CONFIG.read_text().replace("duration_s = 0.2", f"duration_s = {config.coupling.duration!r}"))
    mpiexec = shutil.which("mpiexec", path=str(pathlib.Path(sys.executable).parent))
    # From a temporary folder: from the source tree `-m cavein.coupling.cli` would import the
    # sources rather than the installed package with its compiled plugin.
    run = subprocess.run([mpiexec, "-n", str(ranks), sys.executable, "-m", "cavein.coupling.cli", "strata", str(toml),
                          "--out", str(out), "--cache", str(cache), "--quiet"],
                         capture_output=True, text=True, timeout=1200, cwd=out.parent)
    if run.returncode != 0:
        raise RuntimeError(f"{ranks}-rank run failed:\n{run.stdout}\n{run.stderr}")
    return out


def perturb_bed(source: pathlib.Path, target: pathlib.Path, config, atom_id: int, dx: float) -> None:
    """A copy of the bed in ``source`` with disk ``atom_id`` moved by ``dx`` (m) along x."""
    from cavein.coupling.strata.bed import load_bed, open_bed

    bed = load_bed(source)
    lmp, _ = open_bed(config.strata, bed, source="restart")
    try:
        # `set`, not `displace_atoms`: the latter refuses a restart with per-atom fix data
        # not yet handed back, and a `run 0` first would advance the contact history.
        ids = lmp.numpy.extract_atom("id")
        x = lmp.numpy.extract_atom("x")
        where = np.flatnonzero(ids == atom_id)
        lmp.command(f"set atom {atom_id} x {float(x[where[0], 0]) + dx!r}")
        target.mkdir(parents=True, exist_ok=True)
        lmp.command(f"write_restart {target / 'at_rest.restart'}")
    finally:
        lmp.close()
    shutil.copyfile(source / "bed.json", target / "bed.json")


# -- what is compared -----------------------------------------------------------------------

def read_positions(path: pathlib.Path) -> tuple[np.ndarray, np.ndarray]:
    """Ids and (x, y) positions (m) of a one-frame LAMMPS dump, sorted by id, in float64.

    Read with numpy, not MDAnalysis: MDAnalysis keeps positions in float32 (7 digits, some
    10 nm at 0.1 m), too coarse for a comparison to 1e-9 m.
    """
    lines = pathlib.Path(path).read_text().splitlines()
    header = next(k for k, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
    columns = lines[header].split()[2:]
    table = np.loadtxt(lines[header + 1:], ndmin=2)
    ids = table[:, columns.index("id")].astype(int)
    order = np.argsort(ids)
    return ids[order], table[order][:, [columns.index("x"), columns.index("y")]]


def dumps_by_step(out: pathlib.Path) -> list[pathlib.Path]:
    return sorted((out / "dumps").glob("atoms.*.dump"), key=lambda p: int(p.name.split(".")[1]))


def largest_shift(a: pathlib.Path, b: pathlib.Path) -> float:
    """The largest position difference (m) between two dumps of the same disks; inf if not."""
    ids_a, xa = read_positions(a)
    ids_b, xb = read_positions(b)
    if ids_a.shape != ids_b.shape or np.any(ids_a != ids_b):
        return float("inf")
    return float(np.abs(xa - xb).max())


def case_statistics(out: pathlib.Path) -> dict[str, list[float] | float]:
    """The statistics of a finished case run in ``out`` that the comparison uses."""
    from cavein.coupling.output.series import read_time_series
    from cavein.coupling.output.snapshots import list_snapshots, read_snapshot

    series = read_time_series(out / "series.h5").data
    sectors = series["sector_pressure_kpa"][1:]
    snapshots = list_snapshots(out / "snapshots")
    first, last = read_snapshot(snapshots[0][1]), read_snapshot(snapshots[-1][1])
    change = last.fields["porosity"] - first.fields["porosity"]
    return {
        "inrush_count": float(series["inrush_count"][-1]),
        "bonds_broken": float(series["bonds_broken"][-1] - series["bonds_broken"][0]),
        "load_mean_kpa": [float(sectors[:, columns].mean()) for columns in LOAD_GROUPS.values()],
        "drag_y_mean_N_per_m": float(series["drag_y_N_per_m"][1:].mean()),
        "flow_rate_mean_m3_s_per_m": float(series["flow_rate_m3_s_per_m"][1:].mean()),
        "layer_settlement_end_m": np.atleast_1d(series["layer_settlement_m"][-1]).tolist(),
        "porosity_change": np.nan_to_num(change).ravel().tolist(),
    }


def mean(samples: list[dict]) -> dict[str, list[float] | float]:
    """The mean of each statistic over runs."""
    return {name: np.mean([np.asarray(s[name], dtype=float) for s in samples], axis=0).tolist()
            for name in samples[0]}


def spread(samples: list[dict]) -> dict[str, list[float] | float]:
    """Sample standard deviation of each statistic over runs (ddof = 1)."""
    return {name: np.std([np.asarray(s[name], dtype=float) for s in samples], axis=0, ddof=1).tolist()
            for name in samples[0]}


def compare(stats: dict, reference: dict, sigma: dict, floor: dict | None = None) -> list[str]:
    """What lies outside ``SIGMAS`` standard deviations of the reference; empty when all holds.

    ``floor`` bounds each tolerance from below (a count cannot be resolved below one).
    """
    return list(failures_by_name(stats, reference, sigma, floor).values())


def failures_by_name(stats: dict, reference: dict, sigma: dict, floor: dict | None = None) -> dict[str, str]:
    """:func:`compare`'s failures keyed by the statistic that failed."""
    floor = floor or {}
    failures = {}
    for name in reference:
        value, ref = np.asarray(stats[name], dtype=float), np.asarray(reference[name], dtype=float)
        tolerance = np.maximum(SIGMAS * np.asarray(sigma[name], dtype=float), floor.get(name, 0.0))
        outside = np.abs(value - ref) > tolerance
        if name == "porosity_change":
            share = 1.0 - outside.mean()
            if share < POROSITY_CELL_SHARE:
                failures[name] = (f"porosity change: {share:.1%} of cells within {SIGMAS:g} sigma "
                                  f"(needs {POROSITY_CELL_SHARE:.0%})")
        elif np.any(outside):
            where = np.flatnonzero(np.atleast_1d(outside))
            failures[name] = (f"{name}{'' if value.ndim == 0 else f' at {where.tolist()}'}: "
                              f"{np.round(np.atleast_1d(value)[where], 4).tolist()} against "
                              f"{np.round(np.atleast_1d(ref)[where], 4).tolist()} "
                              f"+- {np.round(np.atleast_1d(tolerance)[where], 4).tolist()}")
    return failures


def bed_statistics(bed) -> dict[str, list[float] | float]:
    """What a bed at rest is compared by: disks, porosity, bonds, sector loads (kPa)."""
    return {"atoms": float(bed.atoms), "porosity": float(bed.porosity), "bonds": float(bed.bonds),
            "sector_pressure_kpa": list(bed.sector_pressure_kpa)}


def compare_beds(stats: dict, reference: dict, sigma: dict) -> list[str]:
    """The bed statistics outside ``SIGMAS`` seed-to-seed standard deviations."""
    failures = []
    for name, ref in reference.items():
        value, ref = np.asarray(stats[name], dtype=float), np.asarray(ref, dtype=float)
        tolerance = np.maximum(SIGMAS * np.asarray(sigma[name], dtype=float), 1e-12)
        if np.any(np.abs(value - ref) > tolerance):
            failures.append(f"bed {name}: {np.round(value, 4).tolist()} against {np.round(ref, 4).tolist()} "
                            f"+- {np.round(tolerance, 4).tolist()}")
    return failures


FLOORS = {"inrush_count": 1.0, "bonds_broken": 1.0, "load_mean_kpa": 0.1, "porosity_change": 1e-3,
          "drag_y_mean_N_per_m": 1.0, "flow_rate_mean_m3_s_per_m": 1e-8, "layer_settlement_end_m": 1e-5}
"""Lower bounds of the tolerances: a count is not resolved below one; a group's mean load
below 0.1 kPa, the weight of some six disks on its sectors (the bottom sectors of this bed
carry a few disks: a 2-rank run put 0.15 kPa there against the ten runs' 0.05 +- 0.016); the
total drag below the buoyancy of some eight disks (0.12 N/m each): one run of ten, with a
disk or two more in the tunnel than the others, lay 7 of their standard deviations off."""


def load_reference() -> dict:
    return json.loads(REFERENCE.read_text())


# -- regeneration ---------------------------------------------------------------------------

def _versions() -> dict[str, str]:
    from importlib.metadata import version

    return {name: version(name) for name in ("numpy", "scipy", "lammps", "mpich", "mpi4py")}


def regenerate(work: pathlib.Path) -> dict:
    """Build the bed, measure horizon, spread and sensitivities; write ``reference.json``."""
    from cavein.coupling.strata.bed import build_bed

    config = case_config()
    bed = build_bed(config.strata, work / "beds")
    shutil.rmtree(BED, ignore_errors=True)
    BED.mkdir(parents=True)
    for name in BED_FILES:
        shutil.copyfile(bed.folder / name, BED / name)

    horizon, shifts, kept = measure_horizon(work)
    shutil.rmtree(DUMPS, ignore_errors=True)
    DUMPS.mkdir()
    for dump in kept:
        shutil.copyfile(dump, DUMPS / dump.name)

    base = run_case(work / "base", _fresh_cache(work, "base", config), config)
    ensemble = [case_statistics(base)]
    ids, _ = read_positions(dumps_by_step(base)[0])
    for atom in ids[:: max(1, ids.size // ENSEMBLE)][1:ENSEMBLE]:
        cache = work / f"cache-ensemble-{atom}"
        perturb_bed(BED, cache / f"bed-{config.strata.bed_key()}", config, atom_id=int(atom), dx=PERTURBATION)
        ensemble.append(case_statistics(run_case(work / f"ensemble-{atom}", cache, config)))
    ensemble += [run_under_kernel(work / f"kernel-{kernel}", kernel) for kernel in HOST_KERNELS]
    reference, sigma = mean(ensemble), spread(ensemble)

    seeded = [ensemble[0]] + [case_statistics(run_case(work / f"seed{seed}", work / "beds", case_config(seed=seed)))
                              for seed in SPREAD_SEEDS[1:]]
    seed_sigma = spread(seeded)
    outliers = leave_one_out(ensemble)
    tolerance = {name: (np.maximum(np.asarray(sigma[name]), np.asarray(seed_sigma[name])).tolist()
                        if any(name in failed for failed in outliers.values()) else sigma[name])
                 for name in sigma}
    beds = [bed_statistics(build_bed(case_config(seed=seed).strata, work / "beds")) for seed in SPREAD_SEEDS]
    bed_reference, bed_sigma = mean(beds), spread(beds)

    sensitivity = {}
    for name, label, variant, drag in (
            ("friction", "leakage with friction 0.8 -> 0.6", case_config(friction=0.6), 1.0),
            ("drag", "leakage with the pore pressure to the drag fix halved", config, 0.5)):
        out = run_case(work / name, _fresh_cache(work, name, variant), variant, drag=drag)
        sensitivity[label] = compare(case_statistics(out), reference, tolerance, FLOORS)
    softer = build_bed(case_config(friction=0.6).strata, work / "beds")
    sensitivity["bed with friction 0.8 -> 0.6"] = compare_beds(bed_statistics(softer), bed_reference, bed_sigma)

    record = {
        "measured": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "versions": _versions(),
        "bed_key": config.strata.bed_key(),
        "horizon": {"interval_s": HORIZON_INTERVAL, "dumps": [d.name for d in kept],
                    "perturbation_m": PERTURBATION, "limit_m": POSITION_TOLERANCE / HORIZON_MARGIN,
                    "largest_shift_m": shifts},
        "sigmas": SIGMAS,
        "reference": reference,
        "ensemble_spread": sigma,
        "ensemble_samples": [_scalars(x) for x in ensemble],
        "ensemble_members": ENSEMBLE, "host_kernels": list(HOST_KERNELS),
        "leave_one_out": outliers,
        "tolerance_spread": tolerance,
        "widened_to_seed_spread": sorted({n for failed in outliers.values() for n in failed}),
        "seeds": list(SPREAD_SEEDS),
        "seed_spread": {k: v for k, v in spread(seeded).items() if k != "porosity_change"},
        "seed_samples": {str(s): _scalars(x) for s, x in zip(SPREAD_SEEDS, seeded)},
        "bed_reference": bed_reference,
        "bed_spread": bed_sigma,
        "bed_samples": {str(s): b for s, b in zip(SPREAD_SEEDS, beds)},
        "sensitivity": sensitivity,
    }
    REFERENCE.write_text(json.dumps(record, indent=1) + "\n")
    return record


def leave_one_out(ensemble: list[dict]) -> dict[str, list[str]]:
    """Each member against the mean and spread of the others: the statistics it fails, by
    member (``"member 3"``); members that pass are left out."""
    failed = {}
    for k, member in enumerate(ensemble):
        others = ensemble[:k] + ensemble[k + 1:]
        names = list(failures_by_name(member, mean(others), spread(others), FLOORS))
        if names:
            failed[f"member {k}"] = names
    return failed


def run_under_kernel(out: pathlib.Path, kernel: str) -> dict:
    """The statistics of the unperturbed case run in a new process under OpenBLAS's ``kernel``
    (the kernels are chosen when OpenBLAS loads, so it cannot be this process)."""
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, OPENBLAS_CORETYPE=kernel)
    subprocess.run([sys.executable, str(pathlib.Path(__file__).resolve()), "--member", str(out)],
                   check=True, env=env, cwd=out, timeout=1200)
    return json.loads((out / "statistics.json").read_text())


def horizon_config():
    """The case with short coupling intervals, a dump at each: the bit-close comparison."""
    return case_config(interval=HORIZON_INTERVAL, duration=HORIZON_DURATION)


def perturbed_disks(dump: pathlib.Path, config) -> dict[str, int]:
    """Ids of three disks to move: the largest (id 1), the nearest the opening, the nearest the crown."""
    from cavein.structural.angles import point_on_circle

    ids, xy = read_positions(dump)
    ring = config.strata.tunnel_geometry
    nearest = {}
    for name, angle in (("opening", config.strata.opening.centre_deg), ("crown", 0.0)):
        px, py = point_on_circle(ring.cx, ring.cy, ring.radius, angle)
        nearest[name] = int(ids[np.argmin(np.hypot(xy[:, 0] - px, xy[:, 1] - py))])
    return {"largest": 1, **nearest}


def measure_horizon(work: pathlib.Path) -> tuple[int, dict[str, list[float]], list[pathlib.Path]]:
    """How many dumps of :func:`horizon_config` a 1e-12 m move of one disk leaves within
    ``POSITION_TOLERANCE / HORIZON_MARGIN``, for each of three disks (the shortest counts)."""
    config = horizon_config()
    base = dumps_by_step(run_case(work / "horizon", _fresh_cache(work, "horizon", config), config))
    shifts = {}
    for name, atom in perturbed_disks(base[0], config).items():
        cache = work / f"cache-moved-{name}"
        perturb_bed(BED, cache / f"bed-{config.strata.bed_key()}", config, atom_id=atom, dx=PERTURBATION)
        moved = dumps_by_step(run_case(work / f"moved-{name}", cache, config))
        shifts[f"{name} (id {atom})"] = [largest_shift(a, b) for a, b in zip(base, moved)]
    limit = POSITION_TOLERANCE / HORIZON_MARGIN
    horizon = min(next((k for k, v in enumerate(series) if v > limit), len(series)) for series in shifts.values())
    return horizon, shifts, base[:horizon]


def _scalars(stats: dict) -> dict:
    return {k: v for k, v in stats.items() if k != "porosity_change"}


def _fresh_cache(work: pathlib.Path, name: str, config) -> pathlib.Path:
    cache = work / f"cache-{name}"
    install_bed(cache, config)
    return cache


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--regenerate", action="store_true", help="rebuild the bed and every reference")
    parser.add_argument("--keep", type=pathlib.Path, default=None, help="keep the work folder here")
    parser.add_argument("--member", type=pathlib.Path, default=None,
                        help="run the unperturbed case into this folder; write its statistics.json")
    args = parser.parse_args()
    if args.member:
        import cavein.coupling  # noqa: F401  (loads libmpi before lammps)

        config = case_config()
        stats = case_statistics(run_case(args.member / "run", _fresh_cache(args.member, "member", config), config))
        (args.member / "statistics.json").write_text(json.dumps(stats))
    if args.regenerate:
        import cavein.coupling  # noqa: F401  (loads libmpi before lammps)

        work = args.keep or pathlib.Path(tempfile.mkdtemp(prefix="cavein-regression-"))
        record = regenerate(work)
        print(json.dumps({k: record[k] for k in ("measured", "horizon", "sensitivity")}, indent=1))

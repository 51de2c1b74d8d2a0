"""Cost per atom-step of a packed bed: fine (the paper's 0.25-2.5 mm) against coarse disks,
our plugin's contacts (bonded and unbonded) against LAMMPS's own plain granular.

For each size range a small strata model (a box holding --atoms disks around a small tunnel)
is packed by cavein's own stage 1 (``strata_pack.in``: radius expansion in the closed box),
cut short: a few thousand steps of expansion, relaxation and settling instead of the full
consolidation, which is enough for a jammed bed whose contact network is that of the soil.
Three LAMMPS instances per size range then run on that ``bed.data``:

* ``bonded``: ``strata_state.in`` (pair linear/contactbond, box and tunnel walls, gravity,
  hydrostatic fix darcy/drag, local damping) with ``fix bond/contacts`` bonds, as a bed at rest;
* ``unbonded``: the same without bonds;
* ``granular``: LAMMPS alone, no plugin: pair granular hooke + linear_history, the same
  walls, gravity and timestep (the engine's ceiling for this bed).

The timestep and the neighbour skin are cavein's for each size range (a fifth of
sqrt(m_min/kn); 0.3 d_max). Timed blocks of steps alternate over all six instances in
rotating order; CPU time of this process is compared. Prints one JSON object.

    python bench/bench_polydisperse.py [--atoms 8000] [--steps 300] [--repeats 5]
"""
from __future__ import annotations

import argparse
import math
import pathlib
import re
import statistics
import sys
import tempfile
import time

import cavein.coupling  # noqa: F401  (loads libmpi)

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from bench_strata import timing_breakdown  # noqa: E402
from bench_json import emit  # noqa: E402

SIZES = {"fine": (0.00025, 0.0025), "coarse": (0.0048, 0.0072)}   # m: paper.toml, quick.toml
PACK_STEPS = {"expand_steps": 4000, "relax_steps": 1000, "settle_steps": 1000}
BOND = "tolerance 0.1 tensile 36 shear 36"   # paper.toml's bonds (N; gap tolerance of the radius)


def small_model(d_min: float, d_max: float, atoms: int):
    """A strata config whose box holds about ``atoms`` disks around a tunnel 4 d_max wide."""
    from cavein.coupling.config.strata import Domain, Opening, Particles, StrataConfig, Tunnel

    mean_area = math.pi / 4 * (d_min ** 2 + d_min * d_max + d_max ** 2) / 3
    tunnel = 4 * d_max
    area = atoms * mean_area / 0.8 + math.pi * tunnel ** 2 / 4
    width = math.sqrt(1.2 * area)
    return StrataConfig(domain=Domain(width, area / width),
                        tunnel=Tunnel(diameter=tunnel, crown_depth=area / width / 3),
                        opening=Opening(arc_length=tunnel / 2),
                        particles=Particles(d_min=d_min, d_max=d_max, allow_small_res=True))


def pack(config, folder: pathlib.Path) -> float:
    """Stage 1 of cavein cut short (the level bed, then the tunnel cut out of it without the
    floor servo); returns its wall seconds. Writes ``folder/bed.data``."""
    import lammps

    from cavein.coupling.lammps.decks import run_deck
    from cavein.coupling.lammps.data_files import write_disk_data
    from cavein.coupling.lammps.plugin import load_plugin
    from cavein.coupling.strata.bed import pack_variables, tunnel_variables
    from cavein.coupling.strata.packing import loose_cloud

    start = time.perf_counter()
    folder.mkdir(parents=True, exist_ok=True)
    cloud = loose_cloud(config)
    write_disk_data(folder / "loose.data", cloud.x, cloud.y, cloud.diameter * cloud.scale,
                    (0.0, config.domain.width, 0.0, config.domain.height), density=config.particles.density)
    lmp = lammps.lammps(cmdargs=["-log", str(folder / "pack.log"), "-screen", "none", "-nocite"])
    try:
        load_plugin(lmp)
        run_deck(lmp, "strata_pack.in",
                 dict(pack_variables(config, folder / "loose.data", cloud.scale, folder), **PACK_STEPS))
    finally:
        lmp.close()
    lmp = lammps.lammps(cmdargs=["-log", str(folder / "tunnel.log"), "-screen", "none", "-nocite"])
    try:
        load_plugin(lmp)
        variables = dict(tunnel_variables(config, folder / "level.restart", folder),
                         settle_steps=PACK_STEPS["settle_steps"])
        run_deck(lmp, "strata_tunnel.in", variables)
        run_deck(lmp, "strata_tunnel_rest.in", variables)
    finally:
        lmp.close()
    return time.perf_counter() - start


def granular_deck(config, data: pathlib.Path) -> str:
    """LAMMPS alone on the bed: the contact law of linear_contacts.in in pair granular's words."""
    from cavein.coupling.strata.bed import model_variables

    v = model_variables(config)
    wall = (f"granular hooke {v['wall_kn']} 0.0 tangential linear_history {v['wall_ks']} 0.0 "
            f"{v['wall_friction']} damping mass_velocity")
    return f"""
units si
dimension 2
boundary f fm p
atom_modify map array
comm_modify vel yes
newton on
atom_style sphere
read_data {data}
pair_style granular
pair_coeff * * hooke {v['kn']} 0.0 tangential linear_history {v['ks']} 0.0 {v['friction']} damping mass_velocity
fix box_sides all wall/gran {wall} xplane 0.0 {v['width']}
fix box_floor all wall/gran {wall} yplane 0.0 NULL
region tunnel_outside cylinder z {v['tunnel_cx']} {v['tunnel_cy']} {v['tunnel_r']} INF INF side out
fix tunnel_wall all wall/gran/region {wall} region tunnel_outside
neighbor {v['skin']} bin
neigh_modify delay 0 every 1 check yes
fix move all nve/sphere disc
fix weight all gravity 9.81 vector 0 -1 0
fix flat all enforce2d
timestep {v['dt']}
"""


def start(case: str, config, data: pathlib.Path, log: pathlib.Path):
    import lammps

    from cavein.coupling.lammps.decks import run_deck
    from cavein.coupling.lammps.plugin import load_plugin
    from cavein.coupling.strata.bed import model_variables

    lmp = lammps.lammps(cmdargs=["-log", str(log), "-screen", "none", "-nocite"])
    if case == "granular":
        lmp.commands_string(granular_deck(config, data))
    elif case == "lean":
        # The leakage stage's set-up (common/leak_setup.in: plugin walls near the disks; one
        # fix for gravity, buoyancy and local damping), bonded: what a paper-resolution
        # leakage step costs, without the flow solve and the outputs.
        load_plugin(lmp)
        width, height = config.domain.width, config.domain.height
        run_deck(lmp, "common/leak_setup.in", dict(model_variables(config), bed=data, bed_format="data"))
        lmp.commands_string(f"fix water all darcy/drag 0 0 {width / 2!r} {height / 2!r} 2 2 hydrostatic "
                            f"{9810.0!r} {height!r} gravity 9.81 local_damping {config.contacts.damping!r} "
                            f"{config.contacts.damping!r}\n"
                            f"fix glue all bond/contacts {BOND}\nrun 0\nunfix glue")
    else:
        load_plugin(lmp)
        run_deck(lmp, "strata_state.in", dict(model_variables(config), bed=data, bed_format="data"))
        if case == "bonded":
            lmp.commands_string(f"fix glue all bond/contacts {BOND}\nrun 0\nunfix glue")
    lmp.command("thermo_modify norm no")
    lmp.command("run 200")          # neighbour lists and contact records; not timed
    return lmp


def neighbour_stats(log: pathlib.Path) -> dict[str, float]:
    """Neighbours per atom and neighbour-list builds of the last run in a LAMMPS log."""
    text = log.read_text()
    neighs = re.findall(r"Ave neighs/atom = ([0-9.eE+-]+)", text)
    builds = re.findall(r"Neighbor list builds = (\d+)", text)
    return {"neighbours_per_atom": float(neighs[-1]) if neighs else None,
            "neighbour_builds_last_block": int(builds[-1]) if builds else None}


def spread(values) -> dict[str, float]:
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--atoms", type=int, default=8000, help="disks per bed (about)")
    parser.add_argument("--steps", type=int, default=300, help="steps per timed block")
    parser.add_argument("--repeats", type=int, default=5, help="blocks per case")
    parser.add_argument("--out", type=pathlib.Path, default=None)
    args = parser.parse_args()
    if args.atoms < 500:
        parser.error(f"--atoms = {args.atoms}: must be >= 500 (a bed around a tunnel)")

    from cavein.coupling.config.timestep import stable_timestep

    workdir = pathlib.Path(tempfile.mkdtemp(prefix="cavein-bench-poly-"))
    models = {name: small_model(*SIZES[name], args.atoms) for name in SIZES}
    pack_seconds = {name: pack(models[name], workdir / name) for name in SIZES}
    cases = [f"{size}/{kind}" for size in SIZES for kind in ("bonded", "lean", "unbonded", "granular")]
    logs = {case: workdir / (case.replace("/", "_") + ".log") for case in cases}
    instances = {case: start(case.split("/")[1], models[case.split("/")[0]],
                             workdir / case.split("/")[0] / "bed.data", logs[case]) for case in cases}
    atoms = {case: int(lmp.get_natoms()) for case, lmp in instances.items()}
    cpu = {case: [] for case in cases}
    for repeat in range(args.repeats):
        shift = repeat % len(cases)
        for case in (cases[shift:] + cases[:shift])[:: 1 if repeat % 2 == 0 else -1]:
            c0 = time.process_time()
            instances[case].command(f"run {args.steps} pre no post no")
            cpu[case].append(time.process_time() - c0)
    for lmp in instances.values():     # one untimed block each: the logs end on LAMMPS' breakdown
        lmp.command(f"run {args.steps} pre no post yes")
    from cavein.coupling.lammps.contacts import bond_counts

    bonds = {case: bond_counts(instances[case])["intact"] for case in cases if case.endswith("/bonded")}
    for lmp in instances.values():
        lmp.close()

    def speeds(case):
        return spread([atoms[case] * args.steps / t for t in cpu[case]])

    def ratio(a, b):
        """Per-repeat speed ratio a/b (the same repeat saw the same machine load)."""
        return spread([tb / ta for ta, tb in zip(cpu[a], cpu[b])])

    report = {
        "benchmark": "cost per atom-step, fine vs coarse disks, plugin vs plain granular",
        "steps_per_block": args.steps, "blocks_per_case": args.repeats,
        "beds": {name: {"d_min_m": SIZES[name][0], "d_max_m": SIZES[name][1],
                        "box_m": [models[name].domain.width, models[name].domain.height],
                        "atoms": atoms[f"{name}/bonded"], "timestep_s": stable_timestep(models[name]),
                        "skin_m": 0.3 * SIZES[name][1], "pack_wall_seconds": pack_seconds[name],
                        "bonds_per_atom": bonds[f"{name}/bonded"] / atoms[f"{name}/bonded"]}
                 for name in SIZES},
        "atom_steps_per_cpu_second": {case: speeds(case) for case in cases},
        "speed_bonded_over_granular": {s: ratio(f"{s}/bonded", f"{s}/granular") for s in SIZES},
        "speed_bonded_over_unbonded": {s: ratio(f"{s}/bonded", f"{s}/unbonded") for s in SIZES},
        "speed_fine_over_coarse_bonded": ratio("fine/bonded", "coarse/bonded"),
        "neighbours": {case: neighbour_stats(logs[case]) for case in cases},
        "lammps_timing_percent": {case: timing_breakdown(logs[case]) for case in cases},
    }
    emit(report, args.out)


if __name__ == "__main__":
    main()

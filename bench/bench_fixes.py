"""Where a leakage step's "Modify" time goes: the cost of each fix, by leaving it out.

LAMMPS' timing breakdown puts every fix into one "Modify" line. Here one process holds one
instance per case, all set up as ``run_leakage`` sets up the preset (bench_coupled's
``start``: bed at rest, ``strata_leak.in``, wall open, fix darcy/drag with a solved field);
each case then removes one fix (``unfix``) and timed blocks of steps alternate over the cases
in rotating order. A fix's cost is the per-repeat CPU time of the full case minus that of the
case without it, per atom-step (ns). The cases without a fix are not runs one would make
(without the walls disks leave the box): blocks are short, and each case restarts from the
same state only once, so what a fix costs is read before the state drifts far.

One more case keeps every fix but drops the gate (``fix evaporate/gate``) of the inrush
removal: ``fix evaporate`` then runs every hundredth of an interval whether or not a disk
is in the tunnel, and each of its calls forces a neighbour-list rebuild. Its speed against
the full (gated) case is reported, with the neighbour-list builds of one interval of each.

The lean step (issue 18) is judged against the pair alone: a "pair_only" case keeps the
contacts, the integration and the neighbour lists and drops every other fix, and runs at a
millionth of the timestep: without gravity and walls the bed would unload within tens of
steps and lose the contacts whose cost is the pair's, so the bed is held as it is (a step's
work does not depend on the timestep; neighbour lists are then never rebuilt, against about
3 rebuilds in an interval of the full case). The leakage
deck before the lean step (``strata_leak_regions.in``: region walls, fix gravity, fix
damping/cundall) runs in the same process, in full and pair-only, so that both decks' step
over pair-only ratios, and the lean deck's speed over the old one, come from one run.

    python bench/bench_fixes.py [--config examples/quick.toml] [--cache DIR] [--steps 300] [--repeats 5]
"""
from __future__ import annotations

import argparse
import pathlib
import statistics
import sys
import tempfile
import time
from bench_json import emit  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

QUICK = HERE.parent / "examples" / "quick.toml"
# The fixes of strata_leak.in (and the files it includes) that act every step: "water" is
# gravity, drag and local damping in one pass; "inrush" is the removal, fix evaporate and its
# gate, left out together.
FIXES = ("water", "tunnel_wall", "box_sides", "box_floor", "flat", "inrush")
# Everything but the pair, the integration (fix move) and the neighbour lists.
PAIR_ONLY = ("sector_loads", "water", "tunnel_wall", "box_sides", "box_floor", "flat", "inrush_gate", "inrush")
REGION_PAIR_ONLY = PAIR_ONLY + ("weight", "local_damping")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=pathlib.Path, default=QUICK)
    parser.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("/tmp/cavein-bench-beds"))
    parser.add_argument("--steps", type=int, default=300, help="steps per timed block")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", type=pathlib.Path, default=None)
    args = parser.parse_args()
    if args.steps < 10 or args.repeats < 2:
        parser.error(f"--steps {args.steps} (>= 10), --repeats {args.repeats} (>= 2)")

    import cavein.coupling  # noqa: F401  (loads libmpi)

    from bench_coupled import start
    from bench_polydisperse import neighbour_stats, spread
    from cavein.coupling.leakage.flow import flow_setup
    from cavein.coupling.config.run import load_run_config
    from cavein.coupling.strata.bed import build_bed

    config = load_run_config(args.config)
    bed = build_bed(config.strata, args.cache.resolve())
    setup = flow_setup(config, bed.porosity)
    scratch = pathlib.Path(tempfile.mkdtemp(prefix="cavein-bench-fixes-"))
    cases = ("all",) + FIXES + ("inrush_ungated", "pair_only", "regions_all", "regions_pair_only")
    steps_per_interval = config.steps_per_interval
    instances = {}
    for case in cases:
        deck = "strata_leak_regions.in" if case.startswith("regions_") else "strata_leak.in"
        lmp, _ = start(config, bed, setup, None, scratch / f"{case}.log", scratch, deck=deck)
        # The deck's thermo line names fixes; thermo is off inside the blocks anyway.
        lmp.command("thermo_style custom step")
        if case == "inrush_ungated":
            lmp.command("unfix inrush_gate")
            lmp.command("unfix inrush")
            lmp.command(f"fix inrush all evaporate {max(1, steps_per_interval // 100)} 1000000000 "
                        "tunnel_inside 4927")
        elif case == "inrush":
            lmp.command("unfix inrush_gate")
            lmp.command("unfix inrush")
        elif case in ("pair_only", "regions_pair_only"):
            for fix in (PAIR_ONLY if case == "pair_only" else REGION_PAIR_ONLY):
                lmp.command(f"unfix {fix}")
            # Without gravity and the walls the bed would unload within tens of steps and
            # its contacts (the pair's cost) fall away; a millionth of the timestep keeps
            # the bed of the full case while every step still does all its work.
            lmp.command(f"timestep {config.timestep * 1e-6!r}")
        elif case not in ("all", "regions_all"):
            if case == "tunnel_wall":     # fix sector/loads reads the wall's contacts
                lmp.command("unfix sector_loads")
            lmp.command(f"unfix {case}")
        if case not in ("all", "regions_all"):
            lmp.command("run 0 post no")
        instances[case] = lmp
    atoms = int(instances["all"].get_natoms())
    cpu = {case: [] for case in cases}
    for repeat in range(args.repeats):
        shift = repeat % len(cases)
        for case in (cases[shift:] + cases[:shift])[:: 1 if repeat % 2 == 0 else -1]:
            c0 = time.process_time()
            instances[case].command(f"run {args.steps} pre no post no")
            cpu[case].append(time.process_time() - c0)
    for lmp in instances.values():     # one interval each, untimed, for its neighbour builds
        lmp.command(f"run {steps_per_interval} pre no post yes")
        lmp.close()
    per_atom_step = 1e9 / (atoms * args.steps)

    def cost(case):
        return spread([(a - b) * per_atom_step for a, b in zip(cpu["all"], cpu[case])])

    def ratio(a, b):
        return spread([x / y for x, y in zip(cpu[a], cpu[b])])

    report = {
        "benchmark": f"cost of each fix of a leakage step ({args.config.name}), by leaving it out",
        "atoms": atoms, "steps_per_block": args.steps, "blocks_per_case": args.repeats,
        "all_fixes_ns_per_atom_step": {"median": statistics.median(cpu["all"]) * per_atom_step,
                                       "min": min(cpu["all"]) * per_atom_step,
                                       "max": max(cpu["all"]) * per_atom_step},
        "pair_only_ns_per_atom_step": statistics.median(cpu["pair_only"]) * per_atom_step,
        "step_over_pair_only": ratio("all", "pair_only"),
        "regions_step_ns_per_atom_step": statistics.median(cpu["regions_all"]) * per_atom_step,
        "regions_step_over_pair_only": ratio("regions_all", "regions_pair_only"),
        "speed_lean_over_regions": ratio("regions_all", "all"),
        "fix_cost_ns_per_atom_step": {case: cost(case) for case in FIXES},
        "speed_all_over_inrush_ungated": spread([b / a for a, b in zip(cpu["all"], cpu["inrush_ungated"])]),
        "neighbour_builds_per_interval": {case: neighbour_stats(scratch / f"{case}.log")["neighbour_builds_last_block"]
                                          for case in ("all", "inrush", "inrush_ungated")},
        "steps_per_interval": steps_per_interval,
    }
    emit(report, args.out)


if __name__ == "__main__":
    main()

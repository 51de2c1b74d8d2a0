"""The ``cavein`` command line.

Exit codes: 0 done; 1 a bug (a traceback); 2 a user error (config, paths, the run folder,
a damaged input file, no command: a one-line message); 3 the run stopped itself as unstable
(``sweep``, ``ensemble``: a case or member failed, the others ran); 4 the disk is full (the message names the file
and the free space); 5 stopped by SIGTERM or SIGINT (``--resume`` continues).

Every command that writes files takes ``--out DIR`` (default ``runs/<name of its input
file>``; ``demo``: ``runs/demo``) and ``--quiet`` (no progress bar, no per-moment lines; errors
and the closing line still print).
"""
from __future__ import annotations

import argparse
import errno
import os
import pathlib
import sys

from mpi4py import MPI

import cavein.coupling
from cavein.coupling.config.moments import MomentSettings
from cavein.coupling.config.run import CouplingSettings, load_run_config
from cavein.coupling.config.strata import STRATA_SECTIONS
from cavein.coupling.config.study import (ReportSettings, StudyConfig, inline_ring_file, load_study_config,
                                   study_config_from_toml)
from cavein.coupling.study.plan import (MEASURED, format_plan, format_sweep_plan, plan_run, read_throughput,
                                        refuse_unsized, throughput_from_run)
from cavein.coupling.demo import HeaveDemo, run_demo
from cavein.coupling.lammps.about import version_report
from cavein.coupling.lammps.plugin import plugin_path
from cavein.coupling.leakage.run import RunStopped, run_leakage
from cavein.coupling.leakage import signals as stop_signals
from cavein.coupling.leakage.signals import EXIT_INTERRUPTED, RunInterrupted, last_words, resume_hint, stop_at_once
from cavein.coupling.output.atomic import DiskFull, free_bytes, is_disk_full
from cavein.coupling.output.lock import RunLock
from cavein.coupling.output.record import read_record
from cavein.coupling.output.rundir import RunFolder
from cavein.coupling.output.series import export_csv, truncate_time_series
from cavein.coupling.report import ring_figures
from cavein.coupling.strata.calibrate_cli import register as register_calibrate
from cavein.coupling.study.branch import parent_bed_folder, parent_config, plan_branch, read_branch, seed_branch
from cavein.coupling.study.run import postprocess, run_study
from cavein.coupling.study.ensemble import load_ensemble, run_ensemble
from cavein.coupling.study.ensemble_stats import parse_seeds
from cavein.coupling.study.sweep import failed_cases, load_sweep, run_sweep
from cavein.structural.cli import register as register_ring
from cavein.structural.config import SECTIONS as RING_SECTIONS, LayoutKeys, RingConfig
from cavein.structural.tomlio import describe_keys, read_toml_file


class _Version(argparse.Action):
    """``--version``: cavein's version, the LAMMPS version and the plugin's path, then exit 0."""

    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS,
                         help="print cavein's version, the LAMMPS version and the plugin's path, and exit")

    def __call__(self, parser, namespace, values, option_string=None):
        print(version_report())
        parser.exit()


def _plugin_path(args: argparse.Namespace) -> int:
    print(plugin_path())
    return 0


def _demo(args: argparse.Namespace) -> int:
    demo = HeaveDemo(disks=args.disks)
    result = run_demo(demo, args.out, progress=not args.quiet)
    print(f"critical gradient: measured {result.critical_gradient}, expected "
          f"{result.critical_gradient_expected:.3f} (rho_s/rho_w - 1); outputs in {args.out}")
    return 0


EXIT_USER, EXIT_STOPPED, EXIT_DISK_FULL = 2, 3, 4


def _plugin_or_none() -> pathlib.Path | None:
    try:
        return plugin_path()
    except FileNotFoundError:
        return None


def _in_run_folder(args: argparse.Namespace, config, document: dict, work) -> int:
    """Run ``work()`` in the run folder ``args.out``: locked, checked against another run and
    the recorded physics (on --resume), described by config.toml and run.json; the exit
    status is recorded. Stops by a check, a full disk or a signal become a message and
    their exit code (on rank 0; every rank returns it)."""
    comm = MPI.COMM_WORLD
    folder = RunFolder.open(args.out, config, document=document, config_file=args.config, resume=args.resume,
                            force=args.force, comm=comm, plugin=_plugin_or_none())
    status = 1
    try:
        with last_words(lambda: folder.close(EXIT_INTERRUPTED)), stop_at_once(comm, _stopped_outside_loop(args, comm)):
            status = _stops_as_codes(args, comm, work)
        return status
    except (ValueError, FileNotFoundError):
        status = EXIT_USER
        raise
    except OSError as error:
        status = EXIT_DISK_FULL if is_disk_full(error) else (EXIT_USER if _user_caused(error) else 1)
        raise
    finally:
        try:
            folder.close(status)
        except DiskFull:
            pass  # the full disk is already the message; run.json keeps exit_status null


def _stopped_outside_loop(args: argparse.Namespace, comm):
    """What a signal outside the coupling loop (the bed build, the report) says on rank 0."""
    def say(name: str) -> None:
        if comm.rank == 0:
            print(f"\ncavein {args.command}: stopped by {name} outside the coupling loop (in the bed build or the "
                  f"report), at once; {args.out}/run.json records exit status {EXIT_INTERRUPTED}. To continue: "
                  f"{resume_hint(comm.size)}", file=sys.stderr, flush=True)
    return say


def _engine_disk_full(args: argparse.Namespace, error: Exception) -> DiskFull | None:
    """A DEM engine's failed write (LAMMPS says only "I/O error" or "Cannot open") on a file
    system with less than 1 MiB left: the disk is full."""
    text = str(error)
    places = [p for p in (getattr(args, "cache", None), args.out) if p is not None]
    for place in places:
        free = free_bytes(place)
        if is_disk_full(error) or (free is not None and free < 2 ** 20 and (
                "I/O error" in text or "Cannot open" in text or "write" in text.lower())):
            return DiskFull(place, free)
    return None


def _stops_as_codes(args: argparse.Namespace, comm, work) -> int:
    say = (lambda text: print(f"cavein {args.command}: {text}", file=sys.stderr)) if comm.rank == 0 else (
        lambda text: None)
    try:
        return work()
    except RunStopped as stop:
        say(f"stopped: {stop}; the outputs up to the last interval are in {args.out}; "
            f"'cavein report {args.out}' analyses them")
        return EXIT_STOPPED
    except RunInterrupted as stop:
        say(f"{stop}. To continue: {resume_hint(comm.size)}")
        return EXIT_INTERRUPTED
    except DiskFull as full:
        say(f"error: {full}. The outputs up to the last complete write are readable, the last "
            f"checkpoint in {args.out} is whole; free space and continue with: {resume_hint(comm.size)}")
        return EXIT_DISK_FULL
    except Exception as error:
        full = None if isinstance(error, (ValueError, FileNotFoundError)) else _engine_disk_full(args, error)
        if full is None:
            raise
        say(f"error: {full} ({str(error).splitlines()[0] if str(error) else type(error).__name__}). The files "
            f"hold what was complete; free space and continue with: {resume_hint(comm.size)}")
        return EXIT_DISK_FULL


def _default_out(args: argparse.Namespace, source: pathlib.Path) -> None:
    if args.out is None:
        args.out = pathlib.Path("runs") / pathlib.Path(source).stem


def _strata(args: argparse.Namespace) -> int:
    # Checked before any LAMMPS work starts, on every rank.
    config = load_run_config(args.config)
    document = read_toml_file(args.config)
    refuse_unsized(document, config, args.config)
    _default_out(args, args.config)
    comm = MPI.COMM_WORLD

    def work() -> int:
        state = run_leakage(config, args.out, cache=args.cache, comm=comm, resume=args.resume,
                            progress=not args.quiet)
        if comm.rank == 0:
            print(f"leakage run: {state.interval} intervals, t = {state.time:.4g} s, inrush "
                  f"{state.inrush_mass:.4g} kg/m ({state.inrush_count} disks); outputs in {args.out}")
        return 0

    return _in_run_folder(args, config, document, work)


def _run(args: argparse.Namespace) -> int:
    # Every section (strata, coupling, moments, ring, report) is checked before LAMMPS starts.
    config = load_study_config(args.config)
    refuse_unsized(config.document, config.run, args.config)
    _default_out(args, args.config)
    comm = MPI.COMM_WORLD
    if args.resume and read_branch(args.out) is not None:
        raise ValueError(f"--resume: {args.out} is a branch of {read_branch(args.out).parent}: continue it with "
                         f"'cavein branch PARENT {args.config} --at SECONDS --out {args.out} --resume'")

    def work() -> int:
        result = run_study(config, args.out, cache=args.cache, comm=comm, resume=args.resume,
                           progress=not args.quiet)
        if result is not None:
            _print_study(result, args.quiet)
        return 0

    return _in_run_folder(args, config.run, inline_ring_file(config.document, args.config.parent), work)


def _branch(args: argparse.Namespace) -> int:
    # Everything is checked before LAMMPS starts: the config, the parent, its kept checkpoint
    # and its bed, and on --resume that the branch in --out is this one.
    config = load_study_config(args.config)
    refuse_unsized(config.document, config.run, args.config)
    if not args.parent.is_dir():
        raise ValueError(f"PARENT {args.parent} is not a folder: give the run folder to branch from")
    if args.at < 0:
        raise ValueError(f"--at {args.at:g} is out of range: a leakage time in s, >= 0")
    comm = MPI.COMM_WORLD
    branch = plan_branch(args.parent, config.run, args.at)
    cache = parent_bed_folder(args.parent, args.cache)
    bed_strata = parent_config(args.parent).strata
    if args.out is None:
        args.out = args.parent.parent / f"{args.parent.name}-branch-{branch.time_s:g}s"
    existing = read_branch(args.out)
    if args.resume:
        if existing is None or (existing.parent, existing.interval) != (branch.parent, branch.interval):
            raise ValueError(f"--resume: {args.out} holds no branch of {args.parent} at {branch.time_s:g} s")
    else:
        if args.out.exists() and any(args.out.iterdir()):
            raise ValueError(f"--out {args.out} is not empty: a branch starts in a new folder (or pass --resume)")
        comm.Barrier()  # every rank has looked at --out before rank 0 fills it
        if comm.rank == 0:
            seed_branch(branch, args.out, parent_config(args.parent).steps_per_interval)
        comm.Barrier()
    if comm.rank == 0 and not args.quiet:
        print(f"cavein branch: {args.parent} from {branch.time_s:g} s (interval {branch.interval}), "
              f"changing {'; '.join(branch.changes) or 'nothing'}; outputs in {args.out}")
    args.resume, args.force, args.cache = True, False, cache

    def work() -> int:
        result = run_study(config, args.out, cache=cache, comm=comm, resume=True, progress=not args.quiet,
                           bed_strata=bed_strata)
        if result is not None:
            _print_study(result, args.quiet)
        return 0

    return _in_run_folder(args, config.run, inline_ring_file(config.document, args.config.parent), work)


def _report(args: argparse.Namespace) -> int:
    if args.out is None:
        # cavein report DIR: the config recorded in DIR/run.json.
        args.out = args.target
        record = read_record(args.out) if args.out.is_dir() else None
        if record is None:
            what = "is not a folder" if not args.out.is_dir() else "has no run.json (a run made by an older cavein)"
            raise ValueError(f"{args.out} {what}: give the config as well: "
                             f"cavein report CONFIG --out {args.out}")
        try:
            config = study_config_from_toml(record["config"])
        except ValueError as error:
            raise ValueError(f"{args.out / 'run.json'}: the recorded config: {error}") from error
    else:
        config = load_study_config(args.target)
        if not args.out.is_dir():
            raise ValueError(f"--out {args.out} is not a folder: give the run directory to analyse")
    if not (args.out / "series.h5").is_file():
        raise ValueError(f"{args.out} holds no series.h5: not a run directory (or the run wrote nothing yet)")
    # The analysis writes into the folder: not while a run writes there.
    with RunLock(args.out) as lock, last_words(lock.release), stop_at_once(MPI.COMM_WORLD, lambda name: print(
            f"\ncavein report: stopped by {name}, at once: the report of {args.out} is unfinished (its files are "
            "each whole or absent); run 'cavein report' again", file=sys.stderr, flush=True)):
        _print_study(postprocess(config, args.out), args.quiet)
    return 0


def _sweep(args: argparse.Namespace) -> int:
    sweep = load_sweep(args.sweep)  # every case checked before the first one runs
    for case in sweep.cases:
        refuse_unsized(case.config.document, case.config.run, f"{args.sweep}: case {case.name!r}")
    _default_out(args, args.sweep)
    comm = MPI.COMM_WORLD
    rows = run_sweep(sweep, args.out, comm=comm, progress=not args.quiet, only=args.case)
    if rows is None:
        return 0
    for row in rows:
        print(f"{row['name']}: inrush {row['inrush_final_kg_per_m']:.4g} kg/m, impacts {row['impacts_kpa']} kPa, "
              f"largest convergence {row['largest_convergence_prototype_mm']} mm (prototype), "
              f"collapse moment {row['collapse_moment']}")
    failed = failed_cases(args.out)
    for row in failed:
        print(f"cavein sweep: case {row['name']} failed: {row['error']}", file=sys.stderr)
    print(f"sweep: {args.out / 'sweep.json'}, {args.out / 'sweep.png'}"
          + (f"; {len(failed)} case(s) failed (listed in sweep.json, 'failed')" if failed else ""))
    return EXIT_STOPPED if failed else 0


def _ensemble(args: argparse.Namespace) -> int:
    # Every member's config is checked before the first one runs.
    ensemble = load_ensemble(args.config, parse_seeds(args.seeds))
    for case in ensemble.sweep.cases:
        refuse_unsized(case.config.document, case.config.run, f"{args.config} at {case.name}")
    _default_out(args, args.config)
    comm = MPI.COMM_WORLD
    record = run_ensemble(ensemble, args.out, cache=args.cache, comm=comm, progress=not args.quiet,
                          at_rest_only=args.at_rest)
    if record is None:
        return 0
    rest = record.get("at_rest")
    if rest is not None:
        ratios = ", ".join(f"{a:g}: {r:.2f}" for a, r in zip(rest["sector_angles_deg"], rest["mean_over_geostatic"]))
        print(f"at rest, mean of {rest['n']} seeds over geostatic: {ratios}; the bed's criteria "
              f"{'hold' if rest['criteria']['holds'] else 'do not hold'}")
    for row in record["failed"]:
        print(f"cavein ensemble: seed {row['seed']} failed: {row['error']}", file=sys.stderr)
    print(f"ensemble: {args.out / 'ensemble.json'}, figures in {args.out / 'figures'}"
          + (f"; {len(record['failed'])} member(s) failed" if record["failed"] else ""))
    return EXIT_STOPPED if record["failed"] else 0


def _repair(args: argparse.Namespace) -> int:
    path = args.folder / "series.h5"
    if not path.is_file():
        raise FileNotFoundError(f"{args.folder} holds no series.h5")
    with RunLock(args.folder):  # not while a run writes there
        rows = truncate_time_series(path)
        export_csv(path, args.folder / "series.csv")
    kept = path.with_name(path.name + ".damaged")
    damaged = f" (it was damaged: the rows after the last whole one are dropped; the damaged file is {kept})" \
        if kept.is_file() and kept.stat().st_mtime >= path.stat().st_mtime - 60 else ""
    print(f"cavein repair: {path} rewritten as a closed file of its {rows} complete rows{damaged}; "
          f"{args.folder / 'series.csv'} written")
    return 0


def config_rows(study: StudyConfig) -> list[dict[str, str]]:
    """Every config key of ``study`` as the rows ``cavein config`` prints (``key``, ``value``,
    ``unit``, ``default``, ``allowed``); the documentation's config reference is made from them."""
    parts = [(cls, getattr(study.run.strata, cls.SECTION.removeprefix("strata."))) for cls in STRATA_SECTIONS]
    parts += [(CouplingSettings, study.run.coupling), (MomentSettings, study.moments), (ReportSettings, study.report)]
    return [row for cls, instance in parts for row in describe_keys(cls, instance)] + _ring_rows(study.ring)


def _config(args: argparse.Namespace) -> int:
    study = load_study_config(args.config) if args.config is not None else StudyConfig()
    rows = config_rows(study)
    header = {"key": "key", "value": "value" if args.config is not None else "value (defaults)", "unit": "unit",
              "default": "default", "allowed": "allowed"}
    widths = {name: max(len(header[name]), *(len(row[name]) for row in rows)) for name in ("key", "value", "unit",
                                                                                        "default")}
    for row in [header] + rows:
        print("  ".join(row[name].ljust(widths[name]) for name in widths) + "  " + row["allowed"])
    print(f"{len(rows)} keys" + (f"; {args.config} is valid" if args.config is not None else ""))
    return 0


def _ring_rows(ring: RingConfig) -> list[dict[str, str]]:
    """The ``[ring.*]`` keys of ``cavein config``, from the ring's records; ``[ring.layout]``
    shows the layout ``ring`` resolved to (its spans, first joint and rotation)."""
    rows = []
    for cls in RING_SECTIONS:
        instance = LayoutKeys.of(ring.layout) if cls is LayoutKeys else getattr(ring, cls.SECTION)
        rows += [{**row, "key": f"ring.{row['key']}"} for row in describe_keys(cls, instance)]
    return rows


def _plan(args: argparse.Namespace) -> int:
    if args.ranks is not None and args.ranks < 1:
        raise ValueError(f"--ranks = {args.ranks} is out of range: must be a whole number >= 1")
    if args.bench and args.from_run:
        raise ValueError("--bench and --from-run: give one of them, the throughput to plan with")
    throughput = (read_throughput(args.bench) if args.bench else
                  throughput_from_run(args.from_run) if args.from_run else MEASURED)
    document = read_toml_file(args.config)
    if "case" in document or "base" in document:  # a sweep file: each case, and the sum
        sweep = load_sweep(args.config)
        print(format_sweep_plan([(case.name, plan_run(case.config.run, throughput)) for case in sweep.cases],
                                ranks=args.ranks))
        return 0
    print(format_plan(plan_run(load_run_config(args.config), throughput), ranks=args.ranks))
    return 0


def _print_study(result, quiet: bool = False) -> None:
    for m in (result.moments if not quiet else ()):
        print(f"moment {m.number} ({m.kind.replace('_', ' ')}): t = {m.time_s:.3f} s, crown load "
              f"{m.crown_pressure_kpa:.2f} kPa")
    if result.ring is not None:
        state = (f"collapse at moment {result.ring.collapse_moment}" if result.ring.collapse_moment is not None
                 else "the ring stands")
        print(f"ring: {state}; hinges {result.ring.moments[-1].hinges}")
    print(f"report: {result.report}; summary: {result.summary}")


def _add_leakage_options(parser: argparse.ArgumentParser) -> None:
    """The options every command that runs the leakage stage takes."""
    parser.add_argument("--cache", type=pathlib.Path, default=None,
                        help="folder of reusable consolidated beds (default OUT/beds)")
    parser.add_argument("--resume", action="store_true",
                        help="continue from the last checkpoint in OUT (physics keys must be unchanged)")
    parser.add_argument("--force", action="store_true",
                        help="OUT holds another run: delete its outputs first (OUT/beds is kept)")
    _add_quiet(parser)


def _add_out(parser: argparse.ArgumentParser, what: str, default: str = "runs/<name of the input file>") -> None:
    parser.add_argument("--out", type=pathlib.Path, default=None, help=f"{what} (default {default})")


def _add_quiet(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quiet", action="store_true",
                        help="no progress bar, no intermediate lines (errors and the closing line still print)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cavein",
        description="Leakage-induced collapse of segmental shield tunnels: coupled DEM-Darcy "
                    "strata on LAMMPS and a nonlinear segmental ring on scikit-fem.")
    parser.add_argument("--version", action=_Version)
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")

    path = commands.add_parser(
        "plugin-path",
        help="print the absolute path of the installed LAMMPS plugin (for 'plugin load' in a deck)")
    path.set_defaults(func=_plugin_path)

    demo = commands.add_parser(
        "demo", help="small two-way coupled DEM-Darcy demo: upward seepage lifts a bed (about 2 min)")
    demo.add_argument("--out", type=pathlib.Path, default=pathlib.Path("runs/demo"),
                      help="output folder (default runs/demo)")
    demo.add_argument("--disks", type=int, default=900, help="number of disks (default 900, >= 50)")
    _add_quiet(demo)
    demo.set_defaults(func=_demo)

    run = commands.add_parser(
        "run", help="the whole study: bed, coupled leakage run, key moments, ring, report "
                    "(serial, or under mpiexec -n N)")
    run.add_argument("config", type=pathlib.Path, help="study config (TOML), e.g. examples/quick.toml")
    _add_out(run, "output folder, the run directory")
    _add_leakage_options(run)
    run.set_defaults(func=_run)

    branch = commands.add_parser(
        "branch", help="a one-change check: go on from a kept checkpoint of a run with another config "
                       "(contacts, damping) into a new folder")
    branch.add_argument("parent", type=pathlib.Path, help="the run folder to branch from (run with "
                        "coupling.keep_checkpoints_every)")
    branch.add_argument("config", type=pathlib.Path, help="study config (TOML): the parent's, changed")
    branch.add_argument("--at", type=float, required=True, metavar="SECONDS",
                        help="leakage time to start from: the last kept checkpoint at or before it")
    branch.add_argument("--out", type=pathlib.Path, default=None,
                        help="output folder (default PARENT-branch-<time>s beside PARENT)")
    branch.add_argument("--cache", type=pathlib.Path, default=None,
                        help="the bed cache the parent ran with (default PARENT/beds)")
    branch.add_argument("--resume", action="store_true", help="continue a stopped branch in --out")
    _add_quiet(branch)
    branch.set_defaults(func=_branch)

    report = commands.add_parser(
        "report", help="redo key moments, ring and report from the files of a run directory: "
                       "'cavein report DIR' (the config recorded in DIR) or 'cavein report CONFIG --out DIR'")
    report.add_argument("target", type=pathlib.Path, metavar="DIR|CONFIG",
                        help="the run directory, or with --out a study config (TOML) to analyse it with")
    report.add_argument("--out", type=pathlib.Path, default=None,
                        help="the run directory, with CONFIG (default: DIR, the folder given)")
    _add_quiet(report)
    report.set_defaults(func=_report)

    sweep = commands.add_parser(
        "sweep", help="a parameter study: one 'cavein run' per case of a sweep file, and a comparison figure")
    sweep.add_argument("sweep", type=pathlib.Path, help="sweep file (TOML), e.g. examples/sweep.toml")
    _add_out(sweep, "output folder (one sub-folder a case)", "runs/<name of the sweep file>")
    sweep.add_argument("--case", action="append", metavar="NAME", default=None,
                       help="run only this case (repeat for more); finished cases are skipped in any case")
    _add_quiet(sweep)
    sweep.set_defaults(func=_sweep)

    ensemble = commands.add_parser(
        "ensemble", help="one 'cavein run' per packing seed, and the statistics over them: bands, "
                         "spreads, the ring on the mean loads (serial, or under mpiexec -n N)")
    ensemble.add_argument("config", type=pathlib.Path, help="study config (TOML), e.g. examples/quick.toml")
    ensemble.add_argument("--seeds", required=True, metavar="LIST",
                          help="packing seeds (strata.particles.seed): a list such as 1-5, 1,3,7 or 1-3,7")
    _add_out(ensemble, "output folder (one sub-folder seed-N a member)")
    ensemble.add_argument("--at-rest", action="store_true",
                          help="only each seed's bed at rest and its statistics (no leakage run)")
    ensemble.add_argument("--cache", type=pathlib.Path, default=None,
                          help="folder of reusable consolidated beds (default OUT/beds)")
    _add_quiet(ensemble)
    ensemble.set_defaults(func=_ensemble)

    strata = commands.add_parser(
        "strata", help="coupled leakage run of the strata model (serial, or under mpiexec -n N)")
    strata.add_argument("config", type=pathlib.Path, help="run config (TOML)")
    _add_out(strata, "output folder, the run directory")
    _add_leakage_options(strata)
    strata.set_defaults(func=_strata)

    plan = commands.add_parser(
        "plan", help="size and cost of a run before it starts: disks, steps, cells, memory, "
                     "core-hours per simulated second, a rank count (no DEM work)")
    plan.add_argument("config", type=pathlib.Path, help="run or study config, or a sweep file (TOML)")
    plan.add_argument("--ranks", type=int, default=None, help="rank count for the wall time (default: suggested)")
    plan.add_argument("--bench", type=pathlib.Path, default=None,
                      help="a bench/run results.json whose measured throughput to use")
    plan.add_argument("--from-run", type=pathlib.Path, default=None, metavar="DIR",
                      help="use the throughput a run reached on this host (its folder's LAMMPS logs)")
    plan.set_defaults(func=_plan)

    config = commands.add_parser(
        "config", help="every config key with its unit, default and allowed range (and, given FILE, "
                       "its value there, after checking FILE)")
    config.add_argument("config", type=pathlib.Path, nargs="?", default=None, metavar="FILE",
                        help="run or study config (TOML) to check and show")
    config.set_defaults(func=_config)

    repair = commands.add_parser(
        "repair", help="rewrite DIR/series.h5 of a run killed while it wrote a row (HDF5's 'already open "
                       "for write') as a closed file of its complete rows, and DIR/series.csv")
    repair.add_argument("folder", type=pathlib.Path, metavar="DIR", help="the run directory")
    repair.set_defaults(func=_repair)

    register_calibrate(commands)

    register_ring(commands, figures=ring_figures)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if argv is None:
        # From the command line a second SIGTERM/SIGINT ends the process at once.
        stop_signals.HARD_STOP = True
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return EXIT_USER
    try:
        code = args.func(args)
    except (ValueError, FileNotFoundError) as error:
        print(f"cavein {args.command}: error: {error}", file=sys.stderr)
        code = EXIT_USER
    except OSError as error:
        if not is_disk_full(error):
            if not _user_caused(error):
                raise
            print(f"cavein {args.command}: error: {_os_message(error)}", file=sys.stderr)
            return EXIT_USER
        if not isinstance(error, DiskFull):
            # A writer that names no file: the file system of the outputs.
            place = error.filename or getattr(args, "out", None) or pathlib.Path.cwd()
            error = DiskFull(place, free_bytes(place))
        print(f"cavein {args.command}: error: {error}", file=sys.stderr)
        code = EXIT_DISK_FULL
    if code == EXIT_DISK_FULL and argv is None:
        # HDF5 cannot close a file it failed to flush and crashes at exit trying again:
        # the message is out and every file holds what was complete, so leave now.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    return code


#: Operating-system errors a user causes (a path, a permission, a read-only folder): a message, not a traceback.
_USER_ERRNOS = {errno.ENOENT, errno.EACCES, errno.EPERM, errno.EROFS, errno.EISDIR, errno.ENOTDIR, errno.EEXIST,
                errno.ENAMETOOLONG, errno.ELOOP}


def _user_caused(error: OSError) -> bool:
    return error.errno in _USER_ERRNOS


def _os_message(error: OSError) -> str:
    where = error.filename if error.filename is not None else "?"
    return f"{error.strerror or error}: {where}"


if __name__ == "__main__":
    sys.exit(main())

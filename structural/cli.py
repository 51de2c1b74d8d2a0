"""``cavein ring LOADS.csv --config RING.toml --out DIR``: the segmental ring under a load sequence.

Writes into DIR: ``ring.json`` (the result, the config and the software versions),
``nodes.csv`` (every node at every analysed moment, see :mod:`cavein.structural.outputs`) and, when
the command is registered with a figure drawer (``cavein`` registers the report's), figures
14-16 of the paper (internal forces, collapse curve, deformed ring) as PNG and SVG.

Examples
--------
>>> import argparse
>>> parser = argparse.ArgumentParser(prog="cavein")
>>> register(parser.add_subparsers(dest="command"))
>>> args = parser.parse_args(["ring", "loads.csv", "--out", "out"])
>>> args.func.__name__, args.config, args.quiet
('run', None, False)
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from cavein.structural.config import RingConfig
from cavein.structural.loads import LoadTable
from cavein.structural.model import RingModel
from cavein.structural.outputs import write_ring_outputs
from cavein.structural.sequence import analyse
from cavein.structural.tomlconfig import read_config


def run(args: argparse.Namespace) -> int:
    """Handler of ``cavein ring``: 0 on success, 2 on bad input."""
    if args.out is None:
        args.out = Path("runs") / Path(args.loads).stem
    try:
        config = read_config(args.config) if args.config else RingConfig()
        table = LoadTable.read_csv(args.loads, negative_pressure=config.loading.negative_pressure)
        model = RingModel(config)
        _writable_folder(Path(args.out))  # before the analysis, not after it
    except (ValueError, OSError) as exc:
        print(f"cavein ring: error: {_os_message(exc)}", file=sys.stderr)
        return 2
    result = analyse(config, table, model)
    paths = write_ring_outputs(result, config, args.out, config_file=args.config, loads_file=args.loads)
    for m in (result.moments if not args.quiet else ()):
        state = f"collapsed, {m.collapse_criterion}" if m.collapsed and m.analysed else (
            "collapsed" if m.collapsed else "stands")
        print(f"moment {m.moment}: convergence {m.convergence_mm:.4f} mm "
              f"({m.convergence_prototype_mm:.2f} mm prototype), hinges {m.hinges}"
              + (" (four plastic hinges: diagnostic only)" if m.four_hinge_mechanism else "") + f", {state}"
              + (f" ({m.collapse_reason})" if m.collapse_reason and m.analysed else ""))
    written = list(paths.values())
    draw = getattr(args, "draw_figures", None)
    if draw is not None:
        if any(m.analysed for m in result.moments):
            written += [figure.png for figure in draw(result, config, Path(args.out))]
        else:
            print("no moment was analysed: figures 14-16 not drawn", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in written))
    return 0


def _writable_folder(folder: Path) -> None:
    """Make ``folder`` and check that a file can be written there; an OSError names it."""
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"--out {folder} is a file, not a folder")
    folder.mkdir(parents=True, exist_ok=True)
    probe = folder / f".cavein-write-test-{os.getpid()}"
    try:
        probe.write_bytes(b"")
    finally:
        probe.unlink(missing_ok=True)


def _os_message(exc: Exception) -> str:
    # An OSError's own text repeats errno; the reason and the path are what the user needs.
    if isinstance(exc, OSError) and exc.filename is not None:
        return f"{exc.strerror or exc}: {exc.filename}"
    return str(exc)


def register(subparsers, figures=None) -> None:
    """Add the ``ring`` subcommand to an argparse subparsers object.

    ``figures``: ``figures(result, config, out_dir)`` draws figures 14-16 and returns them
    (records with a ``png`` path); None: the command writes only its data files. The ring
    package draws nothing itself: the figures belong to the report (:mod:`cavein.coupling.report`).
    """
    p = subparsers.add_parser("ring", help="nonlinear segmental ring under a sequence of earth-pressure moments",
                              description=__doc__.splitlines()[0])
    p.add_argument("loads", help="CSV with columns moment,angle_deg,pressure_kPa (12 angles a moment); "
                   "optional water_kPa (pore pressure on the extrados) and bedding (0 soil gone, 1 present)")
    p.add_argument("--config", help="ring TOML (defaults: the paper's 1:50 gypsum ring)")
    p.add_argument("--out", type=Path, default=None, help="output folder for ring.json, nodes.csv"
                   + (" and figures 14-16" if figures is not None else "") + " (default runs/<LOADS name>)")
    p.add_argument("--quiet", action="store_true",
                   help="no progress bar, no intermediate lines (errors and the closing line still print)")
    p.set_defaults(func=run, draw_figures=figures)

"""``cavein ring LOADS.csv --config RING.toml --out DIR``: the segmental ring under a load sequence.

Writes into DIR: ``ring.json`` (the result, the config and the software versions),
``nodes.csv`` (every node at every analysed moment, see :mod:`structural.outputs`) and, when
the command is registered with a figure drawer (``cavein`` registers the report's), figures
14-16 of the paper (internal forces, collapse curve, deformed ring) as PNG and SVG.

Examples
--------
>>> import argparse
>>> parser = argparse.ArgumentParser(prog="cavein")
>>> register(parser.add_subparsers(dest="command"))
>>> args = parser.parse_args(["ring", "loads.csv", "--out", "out"])
>>> args.func.__name__, args.config
('run', None)
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from structural.config import RingConfig
from structural.loads import LoadTable
from structural.model import RingModel
from structural.outputs import write_ring_outputs
from structural.sequence import analyse
from structural.tomlconfig import read_config


def run(args: argparse.Namespace) -> int:
    """Handler of ``cavein ring``: 0 on success, 2 on bad input."""
    try:
        config = read_config(args.config) if args.config else RingConfig()
        table = LoadTable.read_csv(args.loads)
        model = RingModel(config)
    except (ValueError, OSError) as exc:
        print(f"cavein ring: {exc}", file=sys.stderr)
        return 2
    result = analyse(config, table, model)
    paths = write_ring_outputs(result, config, args.out, config_file=args.config, loads_file=args.loads)
    for m in result.moments:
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


def register(subparsers, figures=None) -> None:
    """Add the ``ring`` subcommand to an argparse subparsers object.

    ``figures``: ``figures(result, config, out_dir)`` draws figures 14-16 and returns them
    (records with a ``png`` path); None: the command writes only its data files. The ring
    package draws nothing itself: the figures belong to the report (:mod:`coupling.report`).
    """
    p = subparsers.add_parser("ring", help="nonlinear segmental ring under a sequence of earth-pressure moments",
                              description=__doc__.splitlines()[0])
    p.add_argument("loads", help="CSV with columns moment,angle_deg,pressure_kPa (12 angles a moment); "
                   "optional water_kPa (pore pressure on the extrados) and bedding (0 soil gone, 1 present)")
    p.add_argument("--config", help="ring TOML (defaults: the paper's 1:50 gypsum ring)")
    p.add_argument("--out", required=True, help="output folder for ring.json, nodes.csv"
                   + (" and figures 14-16" if figures is not None else ""))
    p.set_defaults(func=run, draw_figures=figures)

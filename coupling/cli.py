"""The ``cavein`` command line."""
from __future__ import annotations

import argparse
import pathlib
import sys

import coupling


def _plugin_path(args: argparse.Namespace) -> int:
    from coupling.plugin import plugin_path

    print(plugin_path())
    return 0


def _demo(args: argparse.Namespace) -> int:
    from coupling.demo import HeaveDemo, run_demo

    demo = HeaveDemo(disks=args.disks)
    result = run_demo(demo, args.out, progress=not args.quiet)
    print(f"critical gradient: measured {result.critical_gradient}, expected "
          f"{result.critical_gradient_expected:.3f} (rho_s/rho_w - 1); outputs in {args.out}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cavein",
        description="Leakage-induced collapse of segmental shield tunnels: coupled DEM-Darcy "
                    "strata on LAMMPS and a nonlinear segmental ring on scikit-fem.")
    parser.add_argument("--version", action="version", version=f"cavein {coupling.__version__}")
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
    demo.add_argument("--quiet", action="store_true", help="no progress bar")
    demo.set_defaults(func=_demo)

    from structural.cli import register as register_ring

    register_ring(commands)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    try:
        return args.func(args)
    except (ValueError, FileNotFoundError) as error:
        print(f"cavein {args.command}: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

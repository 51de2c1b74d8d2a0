"""The files of a ring analysis: ``ring.json`` (the result with the config and the software
that made it) and ``nodes.csv`` (the ring's nodes at every analysed moment).

``nodes.csv`` columns, units in the names and signs as in :mod:`cavein.structural.results`:

============================ ==========================================================
``moment``                   the load moment
``angle_deg``                node angle from the crown, clockwise
``ux_mm``, ``uy_mm``         displacement (x to the right, y up; model scale)
``radial_inward_mm``         displacement toward the centre: the node's share of the
                             convergence of its diameter (crown + invert = the ring's
                             top-bottom convergence)
``diameter_convergence_mm``  shortening of the diameter through the node
``bending_moment_Nm``        + tension inside, whole ring width
``axial_force_N``            + compression, whole ring width
============================ ==========================================================

Moments the ring did not reach (after a collapse) have no rows.

Examples
--------
>>> import numpy as np
>>> rows = node_rows(_two_node_result())
>>> [(r["angle_deg"], r["radial_inward_mm"]) for r in rows]
[(0.0, 0.5), (180.0, 0.25)]
>>> rows[0]["diameter_convergence_mm"]
0.75
"""
from __future__ import annotations

import csv
import importlib.metadata as md
import os
import platform
from pathlib import Path

import numpy as np

from cavein.structural.config import RingConfig
from cavein.structural.results import MomentRecord, NodeRecord, RingResult, write_json_atomic
from cavein.structural.tomlconfig import config_fields

FORMAT, FORMAT_VERSION = "cavein ring", 1
CONFIG_UNITS = "SI (m, Pa, N, kg, s); angles in deg where the name says so"
NODE_COLUMNS = ("moment", "angle_deg", "ux_mm", "uy_mm", "radial_inward_mm", "diameter_convergence_mm",
                "bending_moment_Nm", "axial_force_N")
_HEADER = ("# the ring's nodes at each analysed load moment (model scale): angle from the crown, clockwise;\n"
           "# displacements x right, y up; radial_inward = toward the centre (crown + invert = the\n"
           "# top-bottom convergence); diameter_convergence = shortening of the diameter through the\n"
           "# node; bending moment + tension inside, axial force + compression, both for the whole width\n")


def software_versions() -> dict[str, str]:
    """Python and the installed versions of the packages the ring runs on."""
    versions = {"python": platform.python_version()}
    for name in ("cavein", "numpy", "scipy", "scikit-fem"):
        try:
            versions[name] = md.version(name)
        except md.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def radial_inward_mm(angle_deg, ux_mm, uy_mm) -> np.ndarray:
    """Displacement toward the ring's centre of nodes at ``angle_deg`` (clockwise from the crown)."""
    theta = np.radians(np.asarray(angle_deg, dtype=float))
    return -(np.asarray(ux_mm, dtype=float) * np.sin(theta) + np.asarray(uy_mm, dtype=float) * np.cos(theta))


def node_rows(result: RingResult) -> list[dict]:
    """One row per node and analysed moment, keyed by :data:`NODE_COLUMNS`, sorted by angle."""
    rows = []
    for record in result.moments:
        if not record.analysed:
            continue
        nodes = sorted(record.nodes, key=lambda n: _get(n, "angle_deg"))
        angle = np.array([_get(n, "angle_deg") for n in nodes], dtype=float)
        inward = radial_inward_mm(angle, [_get(n, "ux_mm") for n in nodes], [_get(n, "uy_mm") for n in nodes])
        # The opposite end of each node's diameter, interpolated around the closed ring.
        ring_angle = np.concatenate([angle - 360.0, angle, angle + 360.0])
        opposite = np.interp(np.mod(angle + 180.0, 360.0), ring_angle, np.tile(inward, 3))
        for node, a, r, d in zip(nodes, angle, inward, inward + opposite):
            rows.append({"moment": int(record.moment), "angle_deg": float(a), "ux_mm": float(_get(node, "ux_mm")),
                         "uy_mm": float(_get(node, "uy_mm")), "radial_inward_mm": float(r),
                         "diameter_convergence_mm": float(d), "bending_moment_Nm": float(_get(node, "moment_Nm")),
                         "axial_force_N": float(_get(node, "axial_N"))})
    return rows


def write_nodes_csv(result: RingResult, path) -> Path:
    """Write :func:`node_rows` as CSV (floats as the shortest text that reads back exactly)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(f".{path.name}.partial")
    with partial.open("w", newline="") as fh:
        fh.write(_HEADER)
        writer = csv.writer(fh)
        writer.writerow(NODE_COLUMNS)
        for row in node_rows(result):
            writer.writerow([row["moment"]] + [repr(row[name]) for name in NODE_COLUMNS[1:]])
    os.replace(partial, path)
    return path


def ring_document(result: RingResult, config: RingConfig, *, config_file=None, loads_file=None) -> dict:
    """What ``ring.json`` holds: the result, the config (the :class:`RingConfig` fields, SI)
    and the files and software that made it."""
    return {"format": FORMAT, "format_version": FORMAT_VERSION, **result.to_dict(),
            "config": config_fields(config), "config_units": CONFIG_UNITS,
            "config_file": None if config_file is None else str(Path(config_file).resolve()),
            "loads_file": None if loads_file is None else str(Path(loads_file).resolve()),
            "versions": software_versions()}


def write_ring_outputs(result: RingResult, config: RingConfig, folder, *, config_file=None,
                       loads_file=None) -> dict[str, Path]:
    """Write ``ring.json`` and ``nodes.csv`` into ``folder``; returns their paths by name."""
    folder = Path(folder)
    document = ring_document(result, config, config_file=config_file, loads_file=loads_file)
    return {"ring.json": write_json_atomic(folder / "ring.json", document),
            "nodes.csv": write_nodes_csv(result, folder / "nodes.csv")}


def _get(node, name: str) -> float:
    return node[name] if isinstance(node, dict) else getattr(node, name)


def _two_node_result() -> RingResult:
    """A made-up two-node record for the examples: crown down 0.5 mm, invert up 0.25 mm."""
    nodes = [NodeRecord(180.0, 0.0, 0.25, 0.0, 0.0), NodeRecord(0.0, 0.0, -0.5, 1.0, 2.0)]
    return RingResult([MomentRecord(1, 0.75, 37.5, [], [], False, True, 1.0, "static", 0.75, "", nodes)], None)

"""``cavein ring``: figures 14-16, the per-node CSV against the thin-ring closed form, and a
``ring.json`` that records its config and software."""
from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from cavein.coupling.cli import main
from cavein.structural.outputs import NODE_COLUMNS, node_rows
from cavein.structural.results import MomentRecord, NodeRecord, RingResult
from cavein.structural.tomlconfig import read_config

# A slender monolithic elastic ring (R/t about 58) with no soil: the thin-ring formulas hold.
THIN_RING = """[geometry]
thickness_mm = 1.0

[layout]
segments_deg = [60, 60, 60, 60, 60, 60]
first_joint_deg = 0

[joints]
model = "rigid"

[soil]
springs = false

[lining]
section = "elastic"

[loading]
negative_pressure = true  # the cos 2 theta load pulls where it is negative
"""
P2_KPA = 0.005  # small enough to stay linear: the convergence is 0.4 % of the radius


def read_nodes(path):
    with path.open() as fh:
        comments = [line for line in fh if line.startswith("#")]
    with path.open() as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    return comments, rows


@pytest.fixture(scope="module")
def cos2_ring(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ring")
    (folder / "thin.toml").write_text(THIN_RING)
    loads = "moment,angle_deg,pressure_kPa\n" + "".join(
        f"1,{a},{P2_KPA * math.cos(math.radians(2 * a))!r}\n" for a in range(0, 360, 30))
    (folder / "cos2.csv").write_text(loads)
    out = folder / "out"
    assert main(["ring", str(folder / "cos2.csv"), "--config", str(folder / "thin.toml"), "--out", str(out)]) == 0
    return folder, out


def test_ring_draws_figures_14_to_16(cos2_ring):
    _, out = cos2_ring
    for stem in ("fig14_internal_forces", "fig15_collapse_curve", "fig16_deformed_ring"):
        png = out / f"{stem}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5_000, stem
        assert (out / f"{stem}.svg").is_file()


def test_node_csv_matches_the_thin_ring_under_a_cos2_load(cos2_ring):
    folder, out = cos2_ring
    comments, rows = read_nodes(out / "nodes.csv")
    assert tuple(rows[0]) == NODE_COLUMNS and comments
    angle = np.array([float(r["angle_deg"]) for r in rows])
    inward = np.array([float(r["radial_inward_mm"]) for r in rows])
    diameter = np.array([float(r["diameter_convergence_mm"]) for r in rows])
    moment = np.array([float(r["bending_moment_Nm"]) for r in rows])
    assert {r["moment"] for r in rows} == {"1"} and np.all(np.diff(angle) >= 0)

    cfg = read_config(folder / "thin.toml")
    g = cfg.geometry
    R, EI = g.centre_radius, cfg.lining.elastic_modulus * g.width * g.thickness ** 3 / 12
    # The load is linear between the 12 sectors: its cos 2θ part is sinc²(π/6) of the samples'
    # (the aliased n = 10, 14 parts move the ring 1e4 times less); it acts on the outer face.
    q2 = P2_KPA * 1e3 * g.outer_radius / R * g.width * (math.sin(math.pi / 6) / (math.pi / 6)) ** 2
    w0_mm = q2 * R ** 4 / (9 * EI) * 1e3  # inextensible thin ring, n = 2
    m0 = q2 * R ** 2 / 3
    c = np.cos(2 * np.radians(angle))
    # The support (one clamped node) adds a rigid translation: the cos θ and sin θ parts.
    basis = np.column_stack([c, np.cos(np.radians(angle)), np.sin(np.radians(angle))])
    amplitude = np.linalg.lstsq(basis, inward, rcond=None)[0][0]
    # measured: 0.06 %, 0.36 % of w0, 0.1 % and 1.5 % of m0
    assert amplitude == pytest.approx(w0_mm, rel=0.01)
    assert np.abs(diameter - 2 * w0_mm * c).max() < 0.01 * w0_mm
    assert np.linalg.lstsq(c[:, None], moment, rcond=None)[0][0] == pytest.approx(m0, rel=0.01)
    assert np.abs(moment - m0 * c).max() < 0.03 * m0  # + tension inside: positive at the crown

    ring = json.loads((out / "ring.json").read_text())
    record = ring["moments"][0]
    assert np.interp(0.0, angle, diameter) == pytest.approx(record["convergence_mm"], rel=1e-9)
    nodes = sorted(record["nodes"], key=lambda n: n["angle_deg"])
    assert [float(r["ux_mm"]) for r in rows] == [n["ux_mm"] for n in nodes]
    assert [float(r["axial_force_N"]) for r in rows] == [n["axial_N"] for n in nodes]


def test_ring_json_records_config_files_and_versions(cos2_ring):
    folder, out = cos2_ring
    ring = json.loads((out / "ring.json").read_text())
    assert ring["format"] == "cavein ring"
    assert ring["config"]["geometry"]["thickness"] == pytest.approx(1e-3)
    assert ring["config"]["joints"]["model"] == "rigid" and "SI" in ring["config_units"]
    assert ring["config_file"] == str((folder / "thin.toml").resolve())
    assert ring["loads_file"] == str((folder / "cos2.csv").resolve())
    assert ring["versions"]["python"].count(".") == 2 and ring["versions"]["scikit-fem"] != "not installed"
    again = RingResult.read_json(out / "ring.json")
    assert again.moments[0].convergence_mm == ring["moments"][0]["convergence_mm"]
    assert isinstance(again.moments[0].nodes[0], NodeRecord)


def test_moments_after_a_collapse_have_no_node_rows():
    node = [NodeRecord(0.0, 0.0, -1.0, 0.0, 0.0), NodeRecord(180.0, 0.0, 1.0, 0.0, 0.0)]
    done = MomentRecord(1, 2.0, 100.0, [], [], True, True, 0.5, "static", 2.0, "limit point", node)
    frozen = MomentRecord(2, 2.0, 100.0, [], [], True, False, 0.0, "none", 2.0, "collapsed at 1", node)
    rows = node_rows(RingResult([done, frozen], 1))
    assert [r["moment"] for r in rows] == [1, 1]
    assert [r["diameter_convergence_mm"] for r in rows] == [2.0, 2.0]

"""The load sequence carries history from moment to moment; ring.json and the CLI."""
import argparse
import json

import numpy as np
import pytest

from cavein.structural import results
from cavein.structural.cli import register
from cavein.structural.config import Joints, Layout, RingConfig, Soil, Solver
from cavein.structural.loads import LoadState, LoadTable
from cavein.structural.sequence import analyse

SHAPE = np.array([1.0, 0.8, 0.5, 0.4, 0.5, 0.8, 1.0, 0.8, 0.5, 0.4, 0.5, 0.8])


def small_ring():
    return RingConfig(layout=Layout((90.0,) * 4, 0.0), joints=Joints(contact_height=0.002, compression_springs=4),
                      solver=Solver(elements=48))


def test_crushing_is_carried_to_the_next_moment():
    heavy, light = LoadState(1, pressure_kpa=40.0 * SHAPE), LoadState(2, pressure_kpa=np.full(12, 20.0))
    fresh = analyse(small_ring(), LoadTable((light,)))
    after = analyse(small_ring(), LoadTable((heavy, light)))
    print("fresh", fresh.moments[0].convergence_mm, fresh.moments[0].hinges,
          "after heavy", after.moments[1].convergence_mm, after.moments[1].hinges)
    assert fresh.moments[0].hinges == []
    assert after.moments[0].hinges and after.moments[1].hinges == after.moments[0].hinges
    # the crushed joints keep their permanent set: the ring does not recover
    assert after.moments[1].convergence_mm > 2 * abs(fresh.moments[0].convergence_mm)


def test_records_and_ring_json(tmp_path):
    table = LoadTable((LoadState(1, pressure_kpa=np.full(12, 8.0)), LoadState(2, pressure_kpa=12.0 * SHAPE)))
    result = analyse(RingConfig(solver=Solver(elements=48)), table)
    path = result.write_json(tmp_path / "out" / "ring.json")
    data = json.loads(path.read_text())
    m = data["moments"][1]
    for key in ("convergence_mm", "convergence_prototype_mm", "hinges", "collapsed"):
        assert key in m
    assert m["convergence_prototype_mm"] == pytest.approx(50.0 * m["convergence_mm"])
    node = m["nodes"][0]
    assert set(node) == {"angle_deg", "ux_mm", "uy_mm", "moment_Nm", "axial_N"}
    # under external pressure the ring is in compression everywhere: axial positive
    assert min(n["axial_N"] for n in m["nodes"]) > 0
    # the crown-invert loading bends the crown with tension inside: positive moment
    crown = min(m["nodes"], key=lambda n: min(n["angle_deg"], 360 - n["angle_deg"]))
    assert crown["moment_Nm"] > 0


def test_ring_json_write_is_atomic(tmp_path, monkeypatch):
    table = LoadTable((LoadState(1, pressure_kpa=np.full(12, 8.0)),))
    result = analyse(RingConfig(solver=Solver(elements=24)), table)
    path = result.write_json(tmp_path / "ring.json")
    before = path.read_text()

    def killed(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(results.json, "dump", killed)
    with pytest.raises(KeyboardInterrupt):
        result.write_json(path)
    assert path.read_text() == before
    assert [p.name for p in tmp_path.iterdir()] == ["ring.json"]


def test_cli_ring_subcommand(tmp_path, capsys):
    loads = tmp_path / "loads.csv"
    loads.write_text("moment,angle_deg,pressure_kPa\n" + "".join(f"1,{a},8.0\n" for a in range(0, 360, 30)))
    cfg = tmp_path / "ring.toml"
    cfg.write_text("[solver]\nelements = 48\n")
    parser = argparse.ArgumentParser(prog="cavein")
    register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["ring", str(loads), "--config", str(cfg), "--out", str(tmp_path / "o")])
    assert args.func(args) == 0
    assert json.loads((tmp_path / "o" / "ring.json").read_text())["moments"][0]["moment"] == 1
    cfg.write_text("[soil]\nmodulus_MPa_per_m = -2.0\n")
    assert args.func(args) == 2
    assert "soil.modulus_MPa_per_m" in capsys.readouterr().err

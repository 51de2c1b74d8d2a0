"""``cavein plan``: the size and cost of a run before it starts."""
from __future__ import annotations

import json
import pathlib

import pytest

from cavein.coupling.config.run import load_run_config
from cavein.coupling.strata.bed import build_bed
from cavein.coupling.study.plan import MEASURED, Throughput, format_plan, plan_run, read_throughput

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def test_disk_count_is_the_beds(bed_cache):
    config = load_run_config(EXAMPLES / "tiny.toml")
    # The core's disks are deleted by position, estimated by area: within 1 % (1 100 of 1 101 here).
    assert abs(plan_run(config).disks / build_bed(config.strata, bed_cache).atoms - 1) < 0.01


def test_cost_follows_disks_steps_and_throughput():
    config = load_run_config(EXAMPLES / "model_test.toml")
    plan = plan_run(config, Throughput(1e6, 1000.0, "test"))
    per_second = plan.disks * plan.steps_per_interval / config.coupling.interval
    assert plan.core_hours_per_simulated_s == pytest.approx(per_second / 1e6 / 3600)
    assert plan.core_hours_leakage == pytest.approx(plan.core_hours_per_simulated_s * 10.0)
    assert plan.pressure_cells == (160, 132) and plan.porosity_cells == (40, 33)
    assert plan.suggested_ranks == plan.disks // 5000
    # The measured default: the model test costs about what its 2-rank leakage stage took
    # after the lean step (4.22-4.27 s per interval, README: 0.236 core-hours per simulated
    # second), within a factor of 1.5.
    measured = plan_run(config, MEASURED).core_hours_per_simulated_s
    assert 0.236 / 1.5 < measured < 0.236 * 1.5
    text = format_plan(plan, ranks=2)
    assert f"{plan.disks:,}" in text and "wall time on 2" in text


def test_reads_a_bench_result(tmp_path):
    path = tmp_path / "results.json"
    path.write_text(json.dumps({"environment": {"started_utc": "T"}, "sections": {
        "polydisperse": {"atom_steps_per_cpu_second": {"fine/bonded": {"median": 2.5e6}}},
        "growth": {"bed_resident_bytes_per_atom_slope": 900.0}}}))
    throughput = read_throughput(path)
    assert throughput.atom_steps_per_core_second == 2.5e6 and throughput.bytes_per_disk == 900.0
    assert throughput.bed_rate == 2.5e6
    measured = path.read_text().replace('{"fine/bonded"', '{"fine/lean": {"median": 4e6}, "fine/bonded"')
    path.write_text(measured)
    lean = read_throughput(path)
    assert lean.atom_steps_per_core_second == 4e6 and lean.bed_rate == 2.5e6
    path.write_text("{}")
    with pytest.raises(ValueError, match="results.json"):
        read_throughput(path)


def test_plan_command_prints_the_plan_and_checks_its_options(capsys):
    from cavein.coupling.cli import main

    assert main(["plan", str(EXAMPLES / "model_test.toml"), "--ranks", "2"]) == 0
    out = capsys.readouterr().out
    assert "pressure cells        160 x 132" in out and "wall time on 2" in out
    assert main(["plan", str(EXAMPLES / "model_test.toml"), "--ranks", "0"]) == 2
    assert "--ranks" in capsys.readouterr().err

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


def test_reads_the_throughput_of_a_run_from_its_logs(tmp_path):
    from cavein.coupling.study.plan import throughput_from_run

    # Three intervals of 1000 steps on 2 procs with 10 000 atoms, one of them paused for a
    # minute, and LAMMPS's setup loop of 0 steps: the median is the unpaused intervals'.
    (tmp_path / "log.lammps").write_text(
        "Loop time of 9.1e-06 on 2 procs for 0 steps with 10000 atoms\n"
        "Loop time of 2.0 on 2 procs for 1000 steps with 10000 atoms\n"
        "Loop time of 62.0 on 2 procs for 1000 steps with 10000 atoms\n")
    (tmp_path / "log.resume.lammps").write_text("Loop time of 2.0 on 2 procs for 1000 steps with 10000 atoms\n")
    throughput = throughput_from_run(tmp_path)
    assert throughput.atom_steps_per_core_second == pytest.approx(2.5e6)
    assert throughput.bed_rate / throughput.atom_steps_per_core_second == pytest.approx(
        MEASURED.bed_rate / MEASURED.atom_steps_per_core_second)
    with pytest.raises(ValueError, match="no LAMMPS loop"):
        throughput_from_run(tmp_path / "missing")


def test_plan_of_a_sweep_file_gives_each_case_and_the_sum(tmp_path, capsys):
    from cavein.coupling.cli import main

    sweep = tmp_path / "sweep.toml"
    sweep.write_text(f'base = "{EXAMPLES / "tiny.toml"}"\n'
                     '[[case]]\nname = "short"\nset = { "coupling.duration_s" = 0.1 }\n'
                     '[[case]]\nname = "long"\nset = { "coupling.duration_s" = 0.3 }\n')
    assert main(["plan", str(sweep), "--ranks", "1"]) == 0
    out = capsys.readouterr().out
    short, long = (float(line.split()[4]) for line in out.splitlines() if line.split()[0] in ("short", "long"))
    assert long == pytest.approx(3 * short, rel=0.05)
    assert "all 2 cases" in out and "(1 bed)" in out
    assert main(["plan", str(sweep), "--bench", "a.json", "--from-run", "b"]) == 2
    assert "--from-run" in capsys.readouterr().err

"""``cavein sweep``: cases built and checked up front, run into their folders, compared."""
from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest

from cavein.coupling.output.series import read_time_series
from cavein.coupling.study.sweep import load_sweep, run_sweep

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def _base(folder: pathlib.Path) -> pathlib.Path:
    base = folder / "base.toml"
    base.write_text((EXAMPLES / "tiny.toml").read_text().replace("duration_s = 0.1", "duration_s = 0.03")
                    + "\n[report]\nanimation = false\n")
    return base


def test_two_cases_run_and_differ_as_set(tmp_path, bed_cache):
    _base(tmp_path)
    sweep_file = tmp_path / "sweep.toml"
    sweep_file.write_text('base = "base.toml"\n'
                          '[[case]]\nname = "soil_A"\nset = { "coupling.soil" = "A" }\n'
                          '[[case]]\nname = "soil_D"\nset = { "coupling.soil" = "D" }\n')
    sweep = load_sweep(sweep_file)
    assert [c.config.run.coupling.soil for c in sweep.cases] == ["A", "D"]
    rows = run_sweep(sweep, tmp_path / "out", cache=bed_cache, progress=False)
    assert [r["name"] for r in rows] == ["soil_A", "soil_D"]
    assert json.loads((tmp_path / "out" / "sweep.json").read_text())["cases"] == rows
    assert (tmp_path / "out" / "sweep.png").stat().st_size > 10_000
    # Soil D conducts more water than soil A (Table 1): the flow into the opening over the
    # first interval says so (row 0 is the leak's start, before any flow).
    flow = {name: read_time_series(tmp_path / "out" / name / "series.h5")["flow_rate_m3_s_per_m"][1]
            for name in ("soil_A", "soil_D")}
    assert flow["soil_D"] != pytest.approx(flow["soil_A"], rel=0.1)


@pytest.mark.parametrize("cases, message", [
    ('[[case]]\nname = "x"\nset = { "coupling.soill" = "A" }\n', "case 'x': unknown key 'coupling.soill'"),
    ('[[case]]\nname = "y"\nset = { "strata.tunnel.crown_depth_mm" = -5 }\n', "case 'y': strata.tunnel.crown_depth_mm = -5 is out of range: must be > 0 mm"),
    ('[[case]]\nname = "a b"\n', "unique folder name"),
    ('[[case]]\nname = "z"\nsett = {}\n', "case 'z'"),
    ('', "no [[case]]"),
])
def test_bad_sweep_fails_before_any_run(tmp_path, cases, message):
    _base(tmp_path)
    sweep_file = tmp_path / "sweep.toml"
    sweep_file.write_text('base = "base.toml"\n' + '[[case]]\nname = "fine"\n' * bool(cases and "z" in cases) + cases)
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("(", r"\(")):
        load_sweep(sweep_file)


def test_a_stopped_case_continues_from_its_checkpoint(tmp_path, bed_cache, monkeypatch):
    # A long sweep outlasts a sitting: its case stopped mid-run continues where it stopped,
    # when it started with the same overrides; with other overrides it starts afresh.
    import cavein.coupling.study.sweep as sweep_module
    from cavein.coupling.leakage.run import run_leakage

    base = _base(tmp_path)
    base.write_text(base.read_text().replace("duration_s = 0.03", "duration_s = 0.06")
                    .replace("checkpoint_every = ", "checkpoint_every = 2\n#"))
    sweep_file = tmp_path / "sweep.toml"
    sweep_file.write_text('base = "base.toml"\n[[case]]\nname = "soil_A"\nset = { "coupling.soil" = "A" }\n')
    sweep = load_sweep(sweep_file)
    calls, real_study = [], sweep_module.run_study

    def stopped_once(config, out, **options):
        calls.append(options["resume"])
        if len(calls) == 1:
            run_leakage(config.run, out, cache=options["cache"], progress=False, stop_after=2)
            raise sweep_module.RunStopped("stopped for the test")
        return real_study(config, out, **options)

    monkeypatch.setattr(sweep_module, "run_study", stopped_once)
    run_sweep(sweep, tmp_path / "out", cache=bed_cache, progress=False)
    assert json.loads((tmp_path / "out" / "sweep.json").read_text())["failed"][0]["name"] == "soil_A"
    rows = run_sweep(sweep, tmp_path / "out", cache=bed_cache, progress=False)
    assert calls == [False, True]
    assert [r["name"] for r in rows] == ["soil_A"]
    series = read_time_series(tmp_path / "out" / "soil_A" / "series.h5")
    assert series.rows == 7
    assert np.allclose(np.diff(series["time_s"]), series["time_s"][1], rtol=1e-9)  # no interval run twice
    # Other overrides: the stopped folder is not continued.
    sweep_file.write_text('base = "base.toml"\n[[case]]\nname = "soil_A"\nset = { "coupling.soil" = "D" }\n')
    assert not sweep_module._started_with(tmp_path / "out" / "soil_A", load_sweep(sweep_file).cases[0])


def test_a_case_can_leave_out_a_key_of_the_base(tmp_path):
    # Bond strengths as stresses are refused beside the base's strengths as forces: the case
    # leaves those out.
    base = _base(tmp_path)
    base.write_text(base.read_text().replace("[strata.bonds]\n", "[strata.bonds]\ntensile_strength_N = 14\n"
                                             "shear_strength_N = 14\n"))
    sweep_file = tmp_path / "sweep.toml"
    sweep_file.write_text('base = "base.toml"\n[[case]]\nname = "pa"\n'
                          'unset = ["strata.bonds.tensile_strength_N", "strata.bonds.shear_strength_N"]\n'
                          'set = { "strata.bonds.tensile_strength_Pa" = 36.0, "strata.bonds.shear_strength_Pa" = 36.0 }\n')
    bonds = load_sweep(sweep_file).cases[0].config.run.strata.bonds
    assert bonds.tensile_stress == 36.0
    sweep_file.write_text('base = "base.toml"\n[[case]]\nname = "pa"\nunset = ["strata.bonds.tensile_strength_Pa"]\n')
    with pytest.raises(ValueError, match="case 'pa': unset 'strata.bonds.tensile_strength_Pa': the base config does not set it"):
        load_sweep(sweep_file)

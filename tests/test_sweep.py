"""``cavein sweep``: cases built and checked up front, run into their folders, compared."""
from __future__ import annotations

import json
import pathlib

import pytest

from coupling.output.series import read_time_series
from coupling.study.sweep import load_sweep, run_sweep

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

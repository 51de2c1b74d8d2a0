"""Bad input fails early with a ValueError naming the parameter and its range."""
import numpy as np
import pytest

from cavein.structural.config import Joints, Layout, RingConfig, Soil
from cavein.structural.loads import LoadTable
from cavein.structural.model import RingModel
from cavein.structural.tomlconfig import parse_config, read_config


def test_joint_angles_must_sum_to_360():
    with pytest.raises(ValueError, match=r"layout.segments_deg must sum to 360"):
        Layout((16.0, 65.0, 65.0, 84.0, 65.0, 60.0))
    with pytest.raises(ValueError, match=r"segments_deg must sum to 360"):
        parse_config({"layout": {"segments_deg": [90, 90, 90]}})


def test_load_table_needs_12_angles_per_moment(tmp_path):
    rows = [(1, a, 5.0) for a in range(0, 360, 30)] + [(2, a, 5.0) for a in range(0, 330, 30)]
    path = tmp_path / "loads.csv"
    path.write_text("moment,angle_deg,pressure_kPa\n" + "".join(f"{m},{a},{p}\n" for m, a, p in rows))
    with pytest.raises(ValueError, match=r"moment 2 must give angle_deg 0, 30, \.\.\., 330"):
        LoadTable.read_csv(path)


def test_load_table_needs_its_columns(tmp_path):
    path = tmp_path / "loads.csv"
    path.write_text("moment,angle,pressure\n1,0,5\n")
    with pytest.raises(ValueError, match="moment,angle_deg,pressure_kPa"):
        LoadTable.read_csv(path)


@pytest.mark.parametrize("section, key, value, message", [
    ("soil", "modulus_MPa_per_m", -1.0, r"soil.modulus_MPa_per_m .* must be >= 0"),
    ("joints", "contact_stiffness_MPa_per_mm", -5.0, r"joints.contact_stiffness_MPa_per_mm .* must be > 0"),
    ("joints", "bolt_stiffness_N_per_mm", -1.0, r"joints.bolt_stiffness_N_per_mm .* must be >= 0"),
    ("lining", "elastic_modulus_MPa", 0.0, r"lining.elastic_modulus_MPa .* must be > 0"),
])
def test_negative_stiffness_is_rejected(section, key, value, message):
    with pytest.raises(ValueError, match=message):
        parse_config({section: {key: value}})


def test_unknown_key_is_named(tmp_path):
    path = tmp_path / "ring.toml"
    path.write_text("[soil]\nspring_modulus = 3.0\n")
    with pytest.raises(ValueError, match=r"unknown key 'soil.spring_modulus'"):
        read_config(path)
    with pytest.raises(ValueError, match=r"unknown section \[soils\]"):
        parse_config({"soils": {}})


def test_errors_come_before_any_solve():
    # the model is built (and checked) before anything is solved
    with pytest.raises(ValueError, match=r"joints.contact_height must be in \(0, thickness"):
        RingModel(RingConfig(joints=Joints(contact_height=0.01)))
    # A record built in Python (SI) is named by its TOML key, the value in the key's unit.
    with pytest.raises(ValueError, match=r"soil.modulus_MPa_per_m = -1e-06 is out of range: must be >= 0 MPa/m"):
        Soil(modulus=-1.0)


def test_example_configs_read(tmp_path):
    from pathlib import Path
    for path in sorted(Path(__file__).parents[1].joinpath("examples", "ring").glob("*.toml")):
        cfg = read_config(path)
        assert np.isclose(sum(cfg.layout.segments_deg), 360.0)


@pytest.mark.parametrize("section, key, value, message", [
    # A quoted "false" is truthy: it would turn the water load on.
    ("loading", "water", "false", r"loading.water: expected true or false"),
    ("soil", "springs", 0, r"soil.springs: expected true or false"),
    ("soil", "young_modulus_MPa", float("inf"), r"soil.young_modulus_MPa: expected a finite number"),
    ("lining", "elastic_modulus_MPa", float("nan"), r"lining.elastic_modulus_MPa: expected a finite number"),
])
def test_switches_and_non_finite_numbers_are_refused(section, key, value, message):
    with pytest.raises(ValueError, match=message):
        parse_config({section: {key: value}})


def _ring_keys():
    import dataclasses

    from cavein.structural.config import SECTIONS
    from cavein.structural.tomlio import ALLOWED, FACTOR, TOML

    for cls in SECTIONS:
        for item in dataclasses.fields(cls):
            if TOML in item.metadata:
                yield cls, item.metadata[TOML], item.metadata[FACTOR], item.metadata[ALLOWED]


def test_every_ring_key_declares_its_range_and_a_converted_key_its_unit():
    from cavein.structural.tomlio import key_unit

    keys = list(_ring_keys())
    assert len(keys) == 58  # 8 geometry, 5 layout, 14 lining, 8 joints, 4 soil, 5 loading, 14 solver
    for cls, key, factor, allowed in keys:
        assert allowed is not None, f"{cls.SECTION}.{key} declares no range"
        if factor not in (None, 1.0):
            assert key_unit(key), f"{cls.SECTION}.{key} is converted by {factor} but names no unit"


@pytest.mark.parametrize("section, key, bad", [
    (cls.SECTION, key, (allowed.low - 1 if allowed.integer or allowed.ends[0] == "[" else allowed.low)
     if allowed.low is not None else (allowed.high + 1 if allowed.high is not None else "nonsense"))
    for cls, key, _, allowed in _ring_keys() if allowed.words or allowed.low is not None or allowed.high is not None])
def test_every_bounded_ring_key_out_of_range_is_named_as_written(section, key, bad):
    from cavein.structural.tomlio import key_unit, value_text

    allowed = {(c.SECTION, k): a for c, k, _, a in _ring_keys()}[section, key]
    bad = [bad] if allowed.sequence else bad
    with pytest.raises(ValueError) as error:
        parse_config({section: {key: bad}})
    assert str(error.value).startswith(f"{section}.{key} = {value_text(bad)} is out of range: must be "
                                       f"{allowed.describe(key_unit(key))}")

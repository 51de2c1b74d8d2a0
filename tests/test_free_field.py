"""The bed's own at-rest stress state (:mod:`cavein.coupling.strata.free_field`).

Against manufactured stress fields (a geostatic field with a known K and gamma', a field
that differs only where the free field must not look), and on a real tiny bed: its K is
recorded at rest, is the one a second measurement of the same restart gives, and lies where
a frictional granular bed at rest can lie.
"""
from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest

from cavein.coupling.config.study import load_study_config
from cavein.coupling.geometry.tunnel import TunnelGeometry
from cavein.coupling.strata.bed import build_bed, load_bed, open_bed
from cavein.coupling.strata.free_field import (EDGE_CLEARANCE, TUNNEL_CLEARANCE, WALL_CLEARANCE,
                                               free_field_stress, measure_free_field)
from cavein.coupling.strata.geostatic import buoyant_unit_weight

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
TUNNEL = TunnelGeometry(0.5, 0.25, 0.05)
D = 0.005


def grid(width=1.0, height=0.5, step=D):
    g = np.mgrid[step / 2:width:step, step / 2:height:step].reshape(2, -1).T
    return g, step ** 2


@pytest.mark.parametrize("k, gamma", [(0.4, 8000.0), (0.83, 13342.0), (1.0, 1e4)])
def test_a_manufactured_geostatic_field_is_read_back(k, gamma):
    points, volume = grid()
    depth = 0.5 - points[:, 1]
    stress = np.column_stack([k * gamma * depth, gamma * depth]) * volume
    field = free_field_stress(points, stress, TUNNEL, 1.0, 0.0, 0.5, D, gamma)
    assert field.lateral_ratio == pytest.approx(k, rel=1e-12)
    assert field.vertical_over_geostatic == pytest.approx(1.0, rel=1e-9)


def test_stresses_near_the_tunnel_walls_floor_and_surface_are_left_out():
    points, volume = grid()
    x, y = points[:, 0], points[:, 1]
    stress = np.column_stack([0.5 * (0.5 - y), 0.5 - y]) * 1e4 * volume
    base = free_field_stress(points, stress, TUNNEL, 1.0, 0.0, 0.5, D, 1e4)
    # Anything, however large, beside the tunnel, at the side walls, the floor or the surface.
    near = ((np.abs(x - TUNNEL.cx) < TUNNEL_CLEARANCE * TUNNEL.radius - D) | (x < WALL_CLEARANCE * D - D)
            | (x > 1.0 - WALL_CLEARANCE * D + D) | (y < EDGE_CLEARANCE * D - D) | (y > 0.5 - EDGE_CLEARANCE * D + D))
    disturbed = stress.copy()
    disturbed[near] *= np.array([50.0, 0.1])
    again = free_field_stress(points, disturbed, TUNNEL, 1.0, 0.0, 0.5, D, 1e4)
    assert again.lateral_ratio == pytest.approx(base.lateral_ratio, rel=1e-12)
    assert again.vertical_over_geostatic == pytest.approx(base.vertical_over_geostatic, rel=1e-12)
    # And a change inside the free field is seen.
    disturbed[~near] *= np.array([1.2, 1.0])
    assert free_field_stress(points, disturbed, TUNNEL, 1.0, 0.0, 0.5, D, 1e4).lateral_ratio > base.lateral_ratio


def test_a_box_without_room_beside_the_tunnel_is_named():
    points, volume = grid(width=0.2)
    stress = np.ones((len(points), 2)) * volume
    with pytest.raises(ValueError, match="strata.domain.width_mm"):
        free_field_stress(points, stress, TunnelGeometry(0.1, 0.25, 0.06), 0.2, 0.0, 0.5, D, 1e4)


def test_the_tiny_bed_records_its_free_field_at_rest(bed_cache):
    strata = load_study_config(EXAMPLES / "tiny.toml").run.strata
    bed = build_bed(strata, bed_cache)
    record = json.loads((bed.folder / "bed.json").read_text())
    assert record["lateral_stress_ratio"] == bed.lateral_stress_ratio
    # A frictional bed at rest: between a Rankine active state for phi ~ 40 deg and isotropy
    # with some margin; sigma_v near gamma' z (the free field carries its own weight).
    assert 0.2 < bed.lateral_stress_ratio < 1.3
    assert 0.7 < bed.free_field_vertical_ratio < 1.3
    lmp, _ = open_bed(strata, bed, source="restart")
    try:
        again = measure_free_field(lmp, strata.tunnel_geometry, strata.domain.width, bed.floor, bed.surface,
                                   strata.particles.d_max,
                                   buoyant_unit_weight(bed.porosity, strata.particles.density))
    finally:
        lmp.close()
    assert again.lateral_ratio == pytest.approx(bed.lateral_stress_ratio, rel=1e-9)


def test_a_cached_bed_from_before_the_free_field_gets_it_measured(bed_cache, tmp_path):
    import shutil

    strata = load_study_config(EXAMPLES / "tiny.toml").run.strata
    bed = build_bed(strata, bed_cache)
    old = tmp_path / bed.folder.name
    shutil.copytree(bed.folder, old)
    record = json.loads((old / "bed.json").read_text())
    for name in ("lateral_stress_ratio", "free_field_vertical_ratio"):
        record.pop(name)
    record["folder"] = str(old)
    (old / "bed.json").write_text(json.dumps(record))
    assert load_bed(old).lateral_stress_ratio is None
    upgraded = build_bed(strata, tmp_path)
    assert upgraded.lateral_stress_ratio == pytest.approx(bed.lateral_stress_ratio, rel=1e-9)
    assert json.loads((old / "bed.json").read_text())["lateral_stress_ratio"] == upgraded.lateral_stress_ratio

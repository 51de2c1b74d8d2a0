"""Loads and layout: periodic sector interpolation, resultants, self-weight, joint angles."""
import numpy as np
import pytest

from cavein.structural.config import PAPER_JOINTS_DEG, Layout, Loading, RingConfig
from cavein.structural.loads import LoadState
from cavein.structural.mesh import RingMesh
from cavein.structural.pressure import PressureLoad


def test_sector_interpolation_is_periodic_and_linear():
    state = LoadState(1, pressure_kpa=np.arange(12.0))
    assert state.pressure_kpa_at([0.0, 30.0, 330.0, 360.0]) == pytest.approx([0.0, 1.0, 11.0, 0.0])
    assert state.pressure_kpa_at([345.0, 15.0, -15.0]) == pytest.approx([5.5, 0.5, 5.5])
    assert state.pressure_pa == pytest.approx(1e3 * np.arange(12.0))


def test_pressures_are_keyword_only_so_an_old_call_in_pa_fails_loudly():
    # LoadState(1, p) took Pa before the field was named pressure_kpa; it must not be read as kPa.
    with pytest.raises(TypeError):
        LoadState(1, np.full(12, 8e3))
    with pytest.raises(ValueError, match="water_kpa"):
        LoadState(1, pressure_kpa=np.zeros(12), water_kpa=np.full(12, -1.0))


def test_uniform_pressure_has_no_resultant_and_self_weight_weighs_the_ring():
    cfg = RingConfig(loading=Loading(self_weight=True))
    mesh = RingMesh.build(cfg)
    load = PressureLoad(mesh, cfg)
    f = load.force(np.zeros(mesh.n_dofs), np.full(12, 10e3), follower=True)
    assert abs(f[0::3].sum()) < 1e-9 and abs(f[1::3].sum()) < 1e-9
    w = load.force(np.zeros(mesh.n_dofs), np.zeros(12), follower=False, gravity=True)
    g, lin = cfg.geometry, cfg.lining
    ring_length = mesh.node_s.max()
    assert w[1::3].sum() == pytest.approx(-lin.density * 9.81 * g.width * g.thickness * ring_length)


def test_crown_load_resultant_points_down():
    cfg = RingConfig()
    mesh = RingMesh.build(cfg)
    p = np.zeros(12)
    p[0] = 10e3
    f = PressureLoad(mesh, cfg).force(np.zeros(mesh.n_dofs), p, follower=False)
    # a hat of half-width 30 deg at the crown: resultant p R_out w * (integral of the hat * cos)
    g = cfg.geometry
    t = np.radians(30.0)
    hat_cos = 2 * (1 - np.cos(t)) / t
    assert f[1::3].sum() == pytest.approx(-10e3 * g.outer_radius * g.width * hat_cos, rel=1e-3)
    assert abs(f[0::3].sum()) < 1e-9


def test_layouts_place_the_joints():
    assert Layout().joints_deg.tolist() == [352.0, 8.0, 73.0, 138.0, 222.0, 287.0]
    assert Layout(rotation_deg=10.0).joints_deg.tolist() == [2.0, 18.0, 83.0, 148.0, 232.0, 297.0]
    paper = Layout.from_joints(PAPER_JOINTS_DEG)
    assert sorted(paper.joints_deg.tolist()) == sorted(PAPER_JOINTS_DEG)
    mesh = RingMesh.build(RingConfig(layout=paper))
    assert sorted(mesh.joint_angles.tolist()) == sorted(PAPER_JOINTS_DEG)

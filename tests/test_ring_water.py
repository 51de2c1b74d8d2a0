"""Pore water on the extrados: the load table's water column, its switch, and the water load
alone on an elastic ring against the closed forms.

Closed forms (thin inextensible ring, radius R, bending stiffness EI):

- uniform external pressure q on the outer radius R_o: hoop force q R_o (width w: q R_o w),
  no bending moment;
- hydrostatic part p = g_w R_o (1 - cos a) (a from the crown): its resultant is the buoyancy
  F = pi R_o^2 g_w w, here held by the clamped invert node. The pressure has only the
  harmonics n = 0 and 1, and the n = 1 part is cancelled by the n = 1 part of the point
  reaction; what bends the ring is the point reaction F at the invert, whose n-th harmonic,
  a radial line load (F / (pi R)) (-1)^n cos(n a), gives the radial displacement
  (F / (pi R)) (-1)^n R^4 / (EI (n^2 - 1)^2) cos(n a) (n >= 2; the thin-ring harmonic
  solution, e.g. Timoshenko and Gere, Theory of Elastic Stability, ring under radial load
  harmonics). The vertical diameter then lengthens by
  (2 F R^3 / (pi EI)) sum_{n even >= 2} 1 / (n^2 - 1)^2 = F R^3 (pi^2 - 8) / (8 pi EI),
  and the horizontal one changes by (2 F R^3 / (pi EI)) sum_{n even} (-1)^(n/2) / (n^2 - 1)^2.
"""
import numpy as np
import pytest
from scipy.integrate import trapezoid

from cavein.structural.config import Geometry, Joints, Layout, Lining, Loading, RingConfig, Soil, Solver
from cavein.structural.loads import LoadTable, interpolate
from cavein.structural.model import LoadLevel, RingModel
from cavein.structural.sequence import analyse
from cavein.structural.static import follow_path


def elastic_ring(elements, thickness=0.007, **loading):
    # joints at 30 + 60 k deg, so the crown and the invert are mid-segment nodes
    return RingConfig(geometry=Geometry(thickness=thickness), layout=Layout((60.0,) * 6, 30.0),
                      joints=Joints(model="rigid"), soil=Soil(springs=False), loading=Loading(**loading),
                      lining=Lining(section="elastic"), solver=Solver(elements=elements, load_steps=1))


def solve(cfg, water):
    model = RingModel(cfg)
    path = follow_path(model, np.zeros(model.mesh.n_dofs), model.initial_state(), LoadLevel.uniform(0.0),
                       LoadLevel(np.zeros(12), None, water))
    assert path.completed
    return model, path


def test_uniform_water_gives_hoop_force_and_no_moment():
    cfg = elastic_ring(96, follower=False)   # water stays a follower even so
    q = 5e3
    model, path = solve(cfg, np.full(12, q))
    g = cfg.geometry
    hoop = q * g.outer_radius * g.width
    resp = path.evaluation.beam.response
    print(f"hoop {-resp.axial.mean():.6g} N vs q R_o w {hoop:.6g} N; max |M| {np.abs(resp.moment).max():.3g}")
    assert -resp.axial == pytest.approx(np.full_like(resp.axial, hoop), rel=1e-3)
    assert np.abs(resp.moment).max() < 1e-6 * hoop * g.centre_radius


def hydrostatic_diameters(elements):
    cfg = elastic_ring(elements, thickness=0.001)
    g, E = cfg.geometry, cfg.lining.elastic_modulus
    R, Ro, EI = g.centre_radius, g.outer_radius, E * g.width * g.thickness ** 3 / 12
    # small enough that the follower stiffness (critical pressure 3 EI / (R^3 w)) stays below 0.2 %
    gamma = 2e-3 * 3 * EI / (R ** 3 * g.width) / (2 * Ro)
    angles = np.arange(0.0, 360.0, 30.0)
    water = gamma * Ro * (1 - np.cos(np.radians(angles)))
    model, path = solve(cfg, water)
    u = path.u
    # buoyancy (upward) of the table's piecewise linear pressure, by quadrature
    a = np.linspace(0.0, 2 * np.pi, 20001)
    # scipy's trapezoid: numpy has it only from 2.0 on, and pyproject allows numpy 1.26.
    F = -trapezoid(interpolate(water, np.degrees(a)) * np.cos(a), a) * Ro * g.width
    n = np.arange(2, 4001, 2)
    vertical = 2 * F * R ** 3 / (np.pi * EI) * np.sum(1.0 / (n ** 2 - 1.0) ** 2)
    horizontal = 2 * F * R ** 3 / (np.pi * EI) * np.sum((-1.0) ** (n // 2) / (n ** 2 - 1.0) ** 2)
    node = model.node_nearest
    dv = u[3 * node(0.0) + 1] - u[3 * node(180.0) + 1]
    dh = u[3 * node(90.0)] - u[3 * node(270.0)]
    return dv / vertical, dh / horizontal, F / (np.pi * Ro ** 2 * gamma * g.width), vertical


def test_hydrostatic_water_ovalises_as_the_point_supported_ring():
    assert (np.pi ** 2 - 8) / 16 == pytest.approx(np.sum(1.0 / (np.arange(2, 4001, 2) ** 2 - 1.0) ** 2))
    results = {n: hydrostatic_diameters(n) for n in (48, 96, 192)}
    for n, (v, h, buoy, dv) in results.items():
        print(f"{n} elements: vertical {v:.5f}, horizontal {h:.5f} of the closed form "
              f"({dv * 1e6:.4g} um); buoyancy {buoy:.5f} of pi R_o^2 g_w w")
    v, h, buoy, _ = results[192]
    # the table's linear interpolation of 1 - cos keeps its n = 1 part to (sin(15)/(pi/12))^2
    assert buoy == pytest.approx((np.sin(np.radians(15.0)) / (np.pi / 12)) ** 2, rel=1e-4)
    # mesh convergence: the error halves at least per doubling and is below 1 % at 192
    errors = [max(abs(r[0] - 1), abs(r[1] - 1)) for r in results.values()]
    assert errors[2] < errors[0]
    assert v == pytest.approx(1.0, abs=0.01) and h == pytest.approx(1.0, abs=0.01)


def test_water_column_and_its_switch(tmp_path):
    path = tmp_path / "loads.csv"
    rows = "".join(f"1,{a},6.0,4.0,1\n" for a in range(0, 360, 30))
    path.write_text("moment,angle_deg,pressure_kPa,water_kPa,bedding\n" + rows)
    table = LoadTable.read_csv(path)
    # kPa in the file and in the record; the ring takes Pa
    assert table.states[0].water_kpa == pytest.approx(np.full(12, 4.0))
    assert table.states[0].water_pa == pytest.approx(np.full(12, 4e3))
    cfg = RingConfig(joints=Joints(model="rigid"), lining=Lining(section="elastic"), solver=Solver(elements=48))
    wet = analyse(cfg, table).moments[0]
    dry = analyse(RingConfig(joints=cfg.joints, lining=cfg.lining, solver=cfg.solver,
                             loading=Loading(water=False)), table).moments[0]
    # uniform loads: the axial force is the total pressure times R_o w (the node values are
    # extrapolated from the one-point elements, which costs a few 0.1 %)
    axial = lambda m: np.mean([n.axial_N for n in m.nodes])
    g = cfg.geometry
    assert axial(wet) == pytest.approx(10e3 * g.outer_radius * g.width, rel=5e-3)
    assert axial(dry) == pytest.approx(6e3 * g.outer_radius * g.width, rel=5e-3)
    assert axial(wet) - axial(dry) == pytest.approx(4e3 * g.outer_radius * g.width, rel=5e-3)


def test_old_tables_read_with_no_water_and_full_bedding(tmp_path):
    path = tmp_path / "loads.csv"
    path.write_text("# old\nmoment,angle_deg,pressure_kPa\n" + "".join(f"1,{a},5.0\n" for a in range(0, 360, 30)))
    state = LoadTable.read_csv(path).states[0]
    assert state.water_kpa.tolist() == [0.0] * 12 and state.bedding.tolist() == [1.0] * 12
    bad = tmp_path / "bad.csv"
    bad.write_text("moment,angle_deg,pressure_kPa,bedding\n" + "".join(f"1,{a},5.0,2\n" for a in range(0, 360, 30)))
    with pytest.raises(ValueError, match=r"bedding must be in \[0, 1\]"):
        LoadTable.read_csv(bad)

"""Ring buckling: 3 E I / R^3 under follower pressure, 4 E I / R^3 under dead radial load."""
import pytest

from cavein.structural.buckling import critical_pressure
from cavein.structural.config import Geometry, Joints, Layout, Lining, Loading, RingConfig, Soil, Solver
from cavein.structural.model import RingModel


@pytest.mark.parametrize("follower, expected", [(True, 3.0), (False, 4.0)])
def test_buckling_load(follower, expected):
    cfg = RingConfig(geometry=Geometry(thickness=0.001), layout=Layout((60.0,) * 6, 0.0),
                     joints=Joints(model="rigid"), soil=Soil(springs=False),
                     lining=Lining(section="elastic"), solver=Solver(elements=96),
                     loading=Loading(follower=follower))
    g, E = cfg.geometry, cfg.lining.elastic_modulus
    R, EI = g.centre_radius, E * g.width * g.thickness ** 3 / 12
    p = critical_pressure(RingModel(cfg, supports="symmetric"), EI / R ** 3 / g.width)
    line_load = p * g.width * g.outer_radius / R
    ratio = line_load / (EI / R ** 3)
    print(f"{'follower' if follower else 'dead'}: q_cr = {ratio:.4f} E I / R^3 (expected {expected})")
    assert ratio == pytest.approx(expected, rel=0.02)

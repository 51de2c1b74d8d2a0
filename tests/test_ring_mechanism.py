"""Collapse detection: four hinges without soil springs is a mechanism; the same
ring bedded in soil springs carries the load."""
import numpy as np

from cavein.structural.config import Joints, Layout, RingConfig, Soil, Solver
from cavein.structural.loads import LoadState, LoadTable
from cavein.structural.sequence import analyse

# four joints at crown, waists and invert whose narrow contact (2 mm, 4 springs)
# crushes under the ring's hoop force once an ovalising load opens them
SHAPE = np.array([1.0, 0.8, 0.5, 0.4, 0.5, 0.8, 1.0, 0.8, 0.5, 0.4, 0.5, 0.8])
TABLE = LoadTable((LoadState(1, pressure_kpa=np.full(12, 10.0)), LoadState(2, pressure_kpa=25.0 * SHAPE)))


def four_joint_ring(soil: bool) -> RingConfig:
    return RingConfig(layout=Layout((90.0,) * 4, 0.0), soil=Soil(springs=soil),
                      joints=Joints(contact_height=0.002, compression_springs=4),
                      solver=Solver(elements=96))


def test_four_hinges_without_soil_is_a_mechanism():
    result = analyse(four_joint_ring(soil=False), TABLE)
    first, second = result.moments
    print(second.hinges, second.collapse_reason, second.load_factor)
    assert not first.collapsed and first.hinges == []
    assert second.collapsed and result.collapse_moment == 2
    assert sorted(second.hinges) == [0.0, 90.0, 180.0, 270.0]
    assert "mechanism" in second.collapse_reason


def test_same_ring_in_soil_carries_the_load():
    result = analyse(four_joint_ring(soil=True), TABLE)
    second = result.moments[1]
    print(second.hinges, second.convergence_mm)
    assert not second.collapsed and result.collapse_moment is None
    assert second.load_factor == 1.0
    assert second.convergence_mm < 0.1 * 124.0

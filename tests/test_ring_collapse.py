"""Collapse is a loss of equilibrium; four plastic hinges in bedding springs are a diagnostic."""

import numpy as np
import pytest

from cavein.structural.config import Joints, Layout, RingConfig, Soil, Solver
from cavein.structural.loads import LoadState, LoadTable
from cavein.structural.sequence import analyse
from cavein.structural.tomlconfig import parse_config

SHAPE = np.array([1.0, 0.8, 0.5, 0.4, 0.5, 0.8, 1.0, 0.8, 0.5, 0.4, 0.5, 0.8])


def four_joint_ring(**soil):
    return RingConfig(layout=Layout((90.0,) * 4, 0.0), soil=Soil(**soil),
                      joints=Joints(contact_height=0.002, compression_springs=4), solver=Solver(elements=96))


def test_four_plastic_hinges_in_springs_are_reported_not_collapse():
    table = LoadTable((LoadState(1, pressure_kpa=np.full(12, 10.0)), LoadState(2, pressure_kpa=25.0 * SHAPE)))
    second = analyse(four_joint_ring(modulus=2e7), table).moments[1]
    print(second.hinges, second.four_hinge_mechanism, second.lowest_frequency_ratio)
    assert len(second.hinges) >= 4 and second.four_hinge_mechanism
    assert not second.collapsed and second.collapse_criterion == ""
    assert second.lowest_frequency_ratio > 0


def test_same_ring_with_its_bedding_gone_is_a_mechanism():
    gone = np.zeros(12)
    table = LoadTable((LoadState(1, pressure_kpa=np.full(12, 10.0)), LoadState(2, pressure_kpa=25.0 * SHAPE, bedding=gone)))
    result = analyse(four_joint_ring(modulus=2e7), table)
    second = result.moments[1]
    print(second.hinges, second.collapse_criterion, second.collapse_reason)
    assert second.collapsed and second.collapse_criterion == "mechanism"
    assert second.bedding_gone_deg == list(np.arange(0.0, 360.0, 30.0))


def test_the_old_four_hinge_switch_is_refused_with_its_reason():
    with pytest.raises(ValueError, match="four_hinge_mechanism"):
        parse_config({"solver": {"four_hinge_collapse": True}})

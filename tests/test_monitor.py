"""Monitoring layers: a lost disk keeps its last fall; the layers survive a save and load."""
from __future__ import annotations

import numpy as np
import pytest

from cavein.coupling.leakage.monitor import MonitoringLayers, layer_settlement, load_layers, save_layers


def FakeDisks(ids, y):
    """What an engine hands cavein.coupling.leakage.monitor: IDs and (x, y) positions of local disks."""
    return np.asarray(ids, dtype=np.int64), np.c_[np.zeros(len(ids)), np.asarray(y, dtype=float)]


def test_lost_disk_keeps_its_last_fall(tmp_path):
    tracked = np.array([2, 5, 9])
    layers = MonitoringLayers((0.0,), (tracked,), np.array([1.0]), [np.ones(3)])
    # All three fall; then disk 5, the one that fell most, is lost into the tunnel.
    assert layer_settlement(FakeDisks([9, 2, 5, 11], [0.99, 0.98, 0.9, 3.0]), layers) == pytest.approx(
        [1.0 - (0.98 + 0.9 + 0.99) / 3])
    after = layer_settlement(FakeDisks([2, 9, 11], [0.97, 0.99, 3.0]), layers)
    assert after == pytest.approx([1.0 - (0.97 + 0.9 + 0.99) / 3])
    # Dropping the lost disk instead would have made the layer rise: 0.02 m, not 0.047 m.
    assert after[0] > 1.0 - (0.97 + 0.99) / 2
    again = load_layers(save_layers(layers, tmp_path / "layers.npz"))
    assert again.last_y[0].tolist() == pytest.approx([0.97, 0.9, 0.99])
    assert layer_settlement(FakeDisks([2, 9], [0.97, 0.99]), again) == pytest.approx(after)

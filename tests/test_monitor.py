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


def _grid_bed(strata, top):
    """Disks on a square grid of d_max over the box, up to the elevation ``top`` (m), with
    the tunnel's disks left out: IDs and (x, y)."""
    d = strata.particles.d_max
    ring = strata.tunnel_geometry
    # Rows offset by d/3, so that no row lies exactly between two layer bands.
    x, y = np.mgrid[d / 2:strata.domain.width:d, d / 3:top:d].reshape(2, -1)
    keep = np.hypot(x - ring.cx, y - ring.cy) > ring.radius + d / 2
    return np.arange(1, keep.sum() + 1, dtype=np.int64), np.c_[x[keep], y[keep]]


@pytest.mark.parametrize("preset, heights", [("quick", (0.0, 0.1, 0.2)), ("model_test", (0.0, 0.1, 0.2, 0.3, 0.4)),
                                             ("tiny", (0.0,))])
def test_the_layer_at_the_covers_height_is_the_top_row_of_disks(preset, heights):
    import pathlib

    from cavein.coupling.config.study import load_study_config
    from cavein.coupling.leakage.monitor import is_surface_layer, pick_layers

    strata = load_study_config(pathlib.Path(__file__).resolve().parents[1] / "examples" / f"{preset}.toml").run.strata
    # The bed settles under the box top by a few millimetres; its top row is the surface.
    top = strata.domain.height - 0.006
    ids, xy = _grid_bed(strata, top)
    layers = pick_layers((ids, xy), strata)
    assert layers.heights == heights
    highest = xy[:, 1].max()
    for h, tracked, mean in zip(layers.heights, layers.ids, layers.initial_mean_y):
        y = xy[np.searchsorted(ids, tracked), 1]
        if is_surface_layer(h, strata):
            # The top row, over the tunnel's width, not a level the bed does not reach.
            assert np.all(y > highest - strata.particles.d_max) and mean == pytest.approx(highest)
        else:
            crown = strata.tunnel_geometry.cy + strata.tunnel_geometry.radius
            assert np.all(np.abs(y - (crown + max(h, strata.particles.d_max))) < strata.particles.d_max / 2)
    assert sum(is_surface_layer(h, strata) for h in layers.heights) == (0 if preset == "tiny" else 1)

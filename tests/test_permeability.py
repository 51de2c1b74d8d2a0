"""Kozeny-Carman law, its bounds, the 2D -> 3D porosity map and the Table 1 presets."""
import numpy as np
import pytest

from cavein.coupling.geometry.grid import CellGrid
from cavein.coupling.flow.permeability import (DEFAULT_N_MAX, DEFAULT_N_MIN, SOILS, KozenyCarman, area_porosity_from_3d,
                                   conductivity_from_solid_fraction, kozeny_carman_ratio,
                                   porosity_3d_from_area)


def test_ratio_law_matches_void_ratio_form():
    n = np.linspace(0.05, 0.95, 37)
    n0 = 0.37
    e, e0 = n / (1 - n), n0 / (1 - n0)
    expected = (e ** 3 / (1 + e)) / (e0 ** 3 / (1 + e0))
    assert np.max(np.abs(kozeny_carman_ratio(n, n0) / expected - 1)) < 1e-12
    assert kozeny_carman_ratio(n0, n0) == pytest.approx(1.0, rel=1e-15)


@pytest.mark.parametrize("name, k0", [("A", 2.21e-3), ("B", 1.33e-4), ("C", 8.04e-5), ("D", 6.45e-5)])
def test_presets_and_calibration(name, k0):
    soil = SOILS[name]
    assert soil.k0 == k0
    law = KozenyCarman.for_soil(soil, n0=0.4)
    assert float(law.conductivity(0.4)) == pytest.approx(k0, rel=1e-14)
    # 0.45 / 0.4: (0.45^3/0.55^2) / (0.4^3/0.6^2) = 1.6946...
    assert float(law.conductivity(0.45)) / k0 == pytest.approx((0.45 ** 3 / 0.55 ** 2) / (0.4 ** 3 / 0.36), rel=1e-14)


def test_presets_are_frozen():
    with pytest.raises(AttributeError):
        SOILS["B"].k0 = 1.0


def test_bounds_clip_before_the_law():
    law = KozenyCarman(k0=1e-4, n0=0.4, n_min=0.2, n_max=0.7)
    below, low, high, above = law.conductivity([0.0, 0.2, 0.7, 1.0])
    assert below == low and above == high
    assert low == pytest.approx(1e-4 * kozeny_carman_ratio(0.2, 0.4), rel=1e-14)
    assert high == pytest.approx(1e-4 * kozeny_carman_ratio(0.7, 0.4), rel=1e-14)
    k = law.conductivity(np.linspace(0.2, 0.7, 50))
    assert np.all(np.diff(k) > 0)
    default = KozenyCarman(k0=1e-4, n0=0.4)
    assert (default.n_min, default.n_max) == (DEFAULT_N_MIN, DEFAULT_N_MAX)
    assert np.all(np.isfinite(default.conductivity([0.0, 1.0]))) and np.all(default.conductivity([0.0, 1.0]) > 0)


def test_area_to_volume_porosity_map():
    assert float(porosity_3d_from_area(0.0931)) == pytest.approx(0.2595, abs=1e-4)
    assert float(porosity_3d_from_area(1.0)) == 1.0
    n2 = np.linspace(0.0, 1.0, 21)
    n3 = porosity_3d_from_area(n2)
    assert np.all(np.diff(n3) > 0) and np.all(n3 > n2 - 1e-15)    # 2D packings are denser
    assert np.max(np.abs(area_porosity_from_3d(n3) - n2)) < 1e-12


def test_conductivity_from_solid_fraction():
    grid = CellGrid(x0=0.0, y0=0.0, dx=0.02, dy=0.02, nx=4, ny=3)
    n0_area = 0.2
    law = KozenyCarman.for_soil(SOILS["B"], n0=float(porosity_3d_from_area(n0_area)))
    solid = np.full(12, 1 - n0_area)
    solid[5] = 0.0                                           # an emptied (eroded) cell
    k = conductivity_from_solid_fraction(solid, law, grid)
    assert k.shape == grid.shape
    assert k.flat[0] == pytest.approx(SOILS["B"].k0, rel=1e-12)
    assert k.flat[5] == pytest.approx(SOILS["B"].k0 * kozeny_carman_ratio(law.n_max, law.n0), rel=1e-12)
    volume = conductivity_from_solid_fraction(0.6, KozenyCarman(k0=1.0, n0=0.4), area_porosity=False)
    assert float(volume) == pytest.approx(1.0, rel=1e-14)


# --- bad input --------------------------------------------------------------------------

@pytest.mark.parametrize("bad", [0.0, 1.0, -0.1, 1.2, np.nan])
def test_rejects_porosity_outside_open_unit_interval(bad):
    with pytest.raises(ValueError, match="porosity"):
        kozeny_carman_ratio([0.3, bad], 0.4)
    with pytest.raises(ValueError, match="n0"):
        KozenyCarman(k0=1e-4, n0=bad)


@pytest.mark.parametrize("bad", [0.0, -1e-4, np.nan, np.inf])
def test_rejects_non_positive_k0(bad):
    with pytest.raises(ValueError, match="k0"):
        KozenyCarman(k0=bad, n0=0.4)


def test_rejects_bad_bounds_and_porosities():
    with pytest.raises(ValueError, match="n_min must be < n_max"):
        KozenyCarman(k0=1e-4, n0=0.4, n_min=0.6, n_max=0.5)
    with pytest.raises(ValueError, match="n_max"):
        KozenyCarman(k0=1e-4, n0=0.4, n_max=1.0)
    law = KozenyCarman(k0=1e-4, n0=0.4)
    with pytest.raises(ValueError, match="porosity"):
        law.conductivity([0.3, np.nan])
    with pytest.raises(ValueError, match="porosity"):
        law.conductivity(1.5)
    with pytest.raises(ValueError, match="n2"):
        porosity_3d_from_area(-0.01)
    with pytest.raises(ValueError, match="n3"):
        area_porosity_from_3d(0.1)


def test_rejects_bad_solid_fraction():
    grid = CellGrid(x0=0.0, y0=0.0, dx=0.02, dy=0.02, nx=4, ny=3)
    law = KozenyCarman(k0=1e-4, n0=0.4)
    with pytest.raises(ValueError, match="solid_fraction"):
        conductivity_from_solid_fraction(np.full(11, 0.8), law, grid)
    with pytest.raises(ValueError, match=r"solid_fraction must lie in \[0.0, 1.0\]"):
        conductivity_from_solid_fraction([0.8, 1.01], law)
    with pytest.raises(ValueError, match="solid_fraction"):
        conductivity_from_solid_fraction([0.8, np.nan], law)

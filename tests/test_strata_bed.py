"""The consolidated strata bed: porosity, static balance, sector loads; bad input."""
from __future__ import annotations

import hashlib
import math
import json
import shutil
import warnings
from dataclasses import asdict, replace

import numpy as np
import pytest

from cavein.coupling.config.timestep import critical_timestep
from cavein.coupling.strata import bed as beds
from cavein.coupling.strata.bed import BedNotAtRest, build_bed, load_bed, open_bed
from cavein.coupling.config.strata import (BED_RECIPE, Bonds, Contacts, Domain, Opening, Particles, StrataConfig, Tunnel,
                                    strata_from_toml)
from cavein.coupling.lammps.measure import bed_weight, wall_reaction
from cavein.coupling.lammps.wall import wall_contacts
from cavein.coupling.strata.sectors import sector_loads
from cavein.structural.angles import SECTORS

SMALL = StrataConfig(domain=Domain(0.2, 0.16), tunnel=Tunnel(0.04, 0.06), opening=Opening(arc_length=0.012),
                     particles=Particles(d_min=0.003, d_max=0.005, allow_small_res=True))


@pytest.fixture(scope="module")
def small_bed(tmp_path_factory):
    return build_bed(SMALL, tmp_path_factory.mktemp("beds"))


def test_bed_reaches_target_porosity(small_bed):
    assert small_bed.atoms > 1500
    assert abs(small_bed.porosity - SMALL.particles.target_porosity) <= 0.02
    # The surface stays close to the box top: the expansion filled it at the target porosity.
    assert SMALL.domain.height - 2 * SMALL.particles.d_max < small_bed.surface <= SMALL.domain.height + 1e-9


def test_the_level_bed_records_that_it_came_to_rest(small_bed):
    record = json.loads((small_bed.folder.parent / f"level-{SMALL.level_key()}" / "level.json").read_text())
    assert record["at_rest"] and record["rms_speed"] < beds.SETTLE_SPEED
    assert record["settle_time"] < beds.MAX_SETTLE_TIME


def test_a_level_bed_still_moving_at_the_settling_cap_is_reported(tmp_path, monkeypatch):
    # A bed packed looser than its disks stand at compacts far beyond the cap (README,
    # Performance: the paper window); the build goes on with it, and says so.
    monkeypatch.setattr(beds, "MAX_SETTLE_TIME", 0.002)
    with pytest.warns(BedNotAtRest, match=r"target_porosity = 0.2 may be looser than 3-5 mm disks"):
        record = beds._pack_level(SMALL, tmp_path / "level")
    assert not record["at_rest"] and record["rms_speed"] > beds.SETTLE_SPEED
    assert json.loads((tmp_path / "level" / "level.json").read_text()) == record


def test_bed_is_reused_from_its_key(small_bed):
    again = load_bed(small_bed.folder)
    assert again == small_bed
    assert small_bed.folder.name == f"bed-{SMALL.bed_key()}"
    assert SMALL.bed_key() != StrataConfig(domain=SMALL.domain, tunnel=SMALL.tunnel,
                                           particles=Particles(d_min=0.003, d_max=0.005, seed=2,
                                                               allow_small_res=True)).bed_key()


def test_a_bed_records_its_rank_count_and_its_reuse_on_another_is_told(small_bed, tmp_path):
    # A bed built on other ranks is another sample of the packing (the domain decomposition
    # orders the force sums differently): reused as it is, and said so, stage by stage.
    assert small_bed.ranks == 1
    level = json.loads((small_bed.folder.parent / f"level-{SMALL.level_key()}" / "level.json").read_text())
    assert level["ranks"] == 1
    cache = tmp_path / "beds"
    shutil.copytree(small_bed.folder.parent, cache)
    record = cache / small_bed.folder.name / "bed.json"
    record.write_text(json.dumps({**json.loads(record.read_text()), "ranks": 2}))
    with pytest.warns(beds.BedFromOtherRanks, match=r"built on 2 ranks and is reused on 1"):
        again = build_bed(SMALL, cache)
    assert again.ranks == 2 and again.atoms == small_bed.atoms
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        build_bed(SMALL, small_bed.folder.parent)  # the same rank count: no word


def test_bed_at_rest_weight_balances_wall_reactions(small_bed):
    # Measured at static rest, on the state that the leakage stage starts from.
    fx, fy = small_bed.wall_reaction
    # The bed is saturated: the walls carry its buoyant weight. Buoyancy is the displaced
    # water's weight, rho_w/rho_s of the disks' weight.
    assert small_bed.buoyancy == pytest.approx(small_bed.weight * 1000.0 / 2700.0, rel=1e-9)
    buoyant_weight = small_bed.weight - small_bed.buoyancy
    assert fy == pytest.approx(buoyant_weight, rel=0.02)
    assert abs(fx) < 0.02 * buoyant_weight
    pressure = np.array(small_bed.sector_pressure_kpa)
    # Bed recipe 5 leaves this small bed's crown sector without a contact (9 disks touch its
    # 40 mm wall): the loads are non-negative and the wall carries some.
    assert pressure.shape == (SECTORS,) and pressure.sum() > 0 and np.all(pressure >= -1e-9)


def test_bonded_bed_has_bonds_between_touching_disks(small_bed, tmp_path):
    # In a 2D disk packing at rest each disk touches about three to four others.
    assert 1.0 < 2 * small_bed.bonds / small_bed.atoms < 5.0
    assert small_bed.at_rest.is_file()
    lmp, _ = open_bed(SMALL, small_bed, log=tmp_path / "log.lammps", source="restart")
    try:
        from cavein.coupling.lammps.contacts import bond_counts

        lmp.command("run 100")
        counts = bond_counts(lmp)
        assert counts["intact"] == small_bed.bonds
    finally:
        lmp.close()


def test_reloaded_bed_sectors_add_up_to_the_wall_force(small_bed, tmp_path):
    lmp, _ = open_bed(SMALL, small_bed, log=tmp_path / "log.lammps")
    try:
        lmp.command("run 200")
        px, py, wx, wy = wall_contacts(lmp)
        loads = sector_loads(SMALL.tunnel_geometry, px, py, wx, wy)
        assert loads.contacts.sum() == px.size >= 5
        # Sector resultants add up to the resultant of all tunnel contacts, and to the
        # tunnel's share of the wall reaction.
        np.testing.assert_allclose(loads.total_force, (-wx.sum(), -wy.sum()), rtol=1e-12)
        _, tunnel_fy = wall_reaction(lmp, walls=("tunnel_wall",))
        assert -loads.total_force[1] == pytest.approx(tunnel_fy, rel=1e-12)
        assert bed_weight(lmp) == pytest.approx(small_bed.weight, rel=1e-12)
    finally:
        lmp.close()


PARTS = {"tunnel": Tunnel, "opening": Opening, "particles": Particles, "contacts": Contacts, "bonds": Bonds}


@pytest.mark.parametrize("part, values, name", [
    ("tunnel", dict(diameter=0.3, crown_depth=0.06), "tunnel"),
    ("tunnel", dict(diameter=0.04, crown_depth=0.15), "tunnel"),
    ("opening", dict(centre_deg=400.0), "opening.centre_deg"),
    ("opening", dict(arc_length=0.1), "opening.arc_length"),
    ("particles", dict(d_min=0.005, d_max=0.003, allow_small_res=True), "particles.d_max"),
    ("contacts", dict(kn=-1.0), "contacts.kn"),
    ("contacts", dict(rolling_friction=-0.1), "contacts.rolling_friction"),
    ("contacts", dict(rolling_friction=1.5), "contacts.rolling_friction"),
    ("bonds", dict(tensile_strength=-5.0), "bonds.tensile_strength"),
    ("particles", dict(d_min=0.003, d_max=0.005), "RES"),
])
def test_bad_strata_input_is_refused_before_lammps(part, values, name):
    parts = dict(domain=SMALL.domain, tunnel=SMALL.tunnel, opening=SMALL.opening, particles=SMALL.particles)
    with pytest.raises(ValueError, match=name):
        parts[part] = PARTS[part](**values)
        StrataConfig(**parts)


def test_paper_geometry_and_res():
    paper = StrataConfig(particles=Particles(d_min=0.00025, d_max=0.0025))
    assert paper.res == pytest.approx(45.09, abs=0.01)
    start, end = paper.opening_deg
    assert start < 270 < 300 < end
    assert paper.tunnel_geometry.cy + paper.tunnel_geometry.radius == pytest.approx(0.66 - 0.4)
    assert critical_timestep(paper) == pytest.approx(np.sqrt(2700 * np.pi * 0.000125 ** 2 / 1e8))


def test_rolling_friction_keys_its_own_bed_and_leaves_older_keys_alone():
    plain = StrataConfig(domain=SMALL.domain, tunnel=SMALL.tunnel, particles=SMALL.particles)
    rolling = replace(plain, contacts=Contacts(rolling_friction=0.3))
    assert rolling.bed_key() != plain.bed_key()
    # With rolling resistance off the key is the one of a config written before it existed.
    payload = {name: asdict(getattr(plain, name)) for name in ("domain", "tunnel", "particles", "contacts", "bonds")}
    del payload["contacts"]["rolling_friction"]
    del payload["bonds"]["tensile_stress"], payload["bonds"]["shear_stress"]
    del payload["bonds"]["weight_at_bonding"]
    del payload["bonds"]["opening_zone"], payload["bonds"]["opening_zone_strength"]
    payload["recipe"] = BED_RECIPE
    assert plain.bed_key() == hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:16]


def test_bond_strengths_as_stresses_read_from_toml_and_key_their_own_bed():
    config = strata_from_toml({"bonds": {"tensile_strength_Pa": 36.0, "shear_strength_Pa": 36.0}})
    assert config.bonds.by_stress and config.bonds.tensile_stress == 36.0
    assert config.bonds.deck_variables() == dict(tensile_strength=36.0, shear_strength=36.0, bond_area=1.0)
    forces = strata_from_toml({"bonds": {"tensile_strength_N": 36.0, "shear_strength_N": 36.0}})
    assert not forces.bonds.by_stress and forces.bonds.deck_variables()["bond_area"] == 0.0
    assert config.bed_key() != forces.bed_key()


@pytest.mark.parametrize("bonds, message", [
    ({"tensile_strength_N": 36.0, "shear_strength_Pa": 36.0}, "either forces"),
    ({"tensile_strength_Pa": 36.0}, "go together"),
    ({"tensile_strength_Pa": -1.0, "shear_strength_Pa": 36.0}, r"bonds.tensile_strength_Pa.*>= 0 Pa"),
])
def test_bad_bond_stresses_are_refused_naming_the_key(bonds, message):
    with pytest.raises(ValueError, match=message):
        strata_from_toml({"bonds": bonds})


def test_rolling_friction_reads_from_toml():
    config = strata_from_toml({"contacts": {"rolling_friction": 0.4}})
    assert config.contacts.rolling_friction == 0.4 and StrataConfig().contacts.rolling_friction == 0.0


def test_only_contacts_on_the_ring_load_the_sectors():
    from cavein.coupling.strata.sectors import sector_loads
    from cavein.coupling.geometry.tunnel import TunnelGeometry

    tunnel = TunnelGeometry(0.1, 0.2, 0.062)
    # On the ring at the crown and at 90 deg, and one on the pocket's arc inside the ring.
    x = [0.1, 0.162, 0.1 - 0.05]
    y = [0.262, 0.2, 0.2]
    loads = sector_loads(tunnel, x, y, [0.0, 4.0, 3.0], [10.0, 0.0, 0.0])
    assert loads.contacts.tolist() == [1, 0, 0, 1] + [0] * 8
    assert loads.normal_force[0] == pytest.approx(10.0) and loads.normal_force[3] == pytest.approx(4.0)
    assert loads.total_force == pytest.approx((-4.0, -10.0))


def test_weight_at_bonding_reads_from_toml_keys_its_own_bed_and_is_checked():
    lightened = strata_from_toml({"bonds": {"weight_at_bonding": 0.125}})
    assert lightened.bonds.weight_at_bonding == 0.125
    assert lightened.bed_key() != strata_from_toml({}).bed_key()
    # The stage before bonding does not depend on it: the tunnel cut is shared.
    assert beds.pack_key(lightened) == beds.pack_key(strata_from_toml({}))
    for share in (0.0, -0.5, 1.5):
        with pytest.raises(ValueError, match=r"strata.bonds.weight_at_bonding.*share of the buoyant weight"):
            strata_from_toml({"bonds": {"weight_at_bonding": share}})


def _walls_carry(lmp) -> float:
    """The walls' upward reaction over the bed's buoyant weight."""
    buoyant = bed_weight(lmp) * (1.0 - 1000.0 / SMALL.particles.density)
    return wall_reaction(lmp)[1] / buoyant


def test_a_bed_bonded_lightened_carries_that_share_then_its_whole_weight(small_bed, tmp_path):
    # The bonding stage of a bed bonded at a quarter of its weight, run by hand in pieces.
    # This small bed creeps (its walls carry 0.85-0.94 of its buoyant weight from one
    # thousand steps to the next), so the shares are read against the share at the start:
    # lightened, 0.21 against 0.94 x 0.25 (2026-12-24). A bed whose buoyancy was not scaled
    # would float (about 0), one not lightened would stay near 0.94.
    from cavein.coupling.lammps.decks import run_deck
    from cavein.coupling.lammps.contacts import bond_counts

    variables = dict(beds.model_variables(SMALL, floor=small_bed.floor), bed=small_bed.restart,
                     bed_format="restart", weight_at_bonding=0.25, lighten_steps=40000,
                     static_gamma=beds.mean_disk_mass(SMALL) / beds.STATIC_RELAXATION,
                     settle_speed=beds.STATIC_SPEED)
    lmp, _ = open_bed(SMALL, small_bed, log=tmp_path / "log.lammps", setup=False)
    try:
        run_deck(lmp, "strata_state.in", variables)
        lmp.command("run 0")
        whole = _walls_carry(lmp)
        run_deck(lmp, "common/lightened_bonding.in", variables)
        assert _walls_carry(lmp) == pytest.approx(0.25 * whole, abs=0.06)
        lmp.command("fix glue all bond/contacts tolerance 0.1 tensile 2.0 shear 2.0")
        lmp.command("run 0")
        made = bond_counts(lmp)["intact"]
        run_deck(lmp, "common/full_weight.in", variables)
        lmp.command(f"fix calm all viscous {variables['static_gamma']}")
        lmp.command("run 40000")
        assert _walls_carry(lmp) == pytest.approx(whole, abs=0.1)
        assert 0 < bond_counts(lmp)["intact"] <= made
    finally:
        lmp.close()


def test_an_opening_zone_reads_from_toml_keys_its_own_bed_and_is_checked():
    zone = strata_from_toml({"bonds": {"opening_zone_radius_mm": 150, "opening_zone_strength_N": 8.0}})
    assert zone.bonds.opening_zone == pytest.approx(0.15) and zone.bonds.opening_zone_strength == 8.0
    plain = strata_from_toml({})
    assert zone.bed_key() != plain.bed_key()
    # The zone sits on the opening, so its bed depends on it; a bed without one does not.
    moved = strata_from_toml({"bonds": {"opening_zone_radius_mm": 150, "opening_zone_strength_N": 8.0},
                              "opening": {"centre_deg": 90}})
    assert moved.bed_key() != zone.bed_key()
    assert strata_from_toml({"opening": {"centre_deg": 90}}).bed_key() == plain.bed_key()
    assert beds.pack_key(zone) == beds.pack_key(plain)
    x, y = zone.opening_centre
    ring = zone.tunnel_geometry
    assert math.hypot(x - ring.cx, y - ring.cy) == pytest.approx(ring.radius) and x < ring.cx


@pytest.mark.parametrize("bonds, message", [
    ({"opening_zone_radius_mm": 150}, "go together"),
    ({"opening_zone_strength_N": 8.0}, "go together"),
    ({"opening_zone_radius_mm": -1, "opening_zone_strength_N": 8.0}, r"opening_zone_radius_mm.*>= 0"),
    ({"opening_zone_radius_mm": 150, "opening_zone_strength_N": -1.0}, r"opening_zone_strength_N.*>= 0"),
    ({"opening_zone_radius_mm": 150, "opening_zone_strength_N": 8.0,
      "tensile_strength_Pa": 36.0, "shear_strength_Pa": 36.0}, "either forces"),
])
def test_bad_opening_zones_are_refused_naming_the_key(bonds, message):
    with pytest.raises(ValueError, match=message):
        strata_from_toml({"bonds": bonds})
    with pytest.raises(ValueError, match="opening_zone_strength_N is a force"):
        Bonds(tensile_stress=36.0, shear_stress=36.0, opening_zone=0.15, opening_zone_strength=8.0)


def _bonds_by_place(config, bed, folder, radius):
    """Intact bonds 200 steps after the bonding deck and a shake (every disk moved at random by
    up to 10 nm: contact forces change by about 1 N, far below the plain bonds' 36 N): both
    disks within ``radius`` of the opening's midpoint, and both beyond ``radius`` + 2 d_max."""
    from cavein.coupling.lammps.contacts import bond_counts, contact_records
    from cavein.coupling.lammps.decks import run_deck

    lmp, library = open_bed(config, bed, log=folder / "log.lammps", setup=False)
    try:
        run_deck(lmp, "strata_bond.in", beds.bonding_variables(config, bed))
        made = bond_counts(lmp)["created"]
        lmp.command("displace_atoms all random 1e-8 1e-8 0 4711 units box")
        lmp.command("run 200")
        records = contact_records(lmp, library)
        count = lmp.extract_global("nlocal")
        ids = lmp.numpy.extract_atom("id")[:count].copy()  # the views die with the instance
        x = lmp.numpy.extract_atom("x")[:count, :2].copy()
    finally:
        lmp.close()
    cx, cy = config.opening_centre
    distance = dict(zip(ids.tolist(), np.hypot(x[:, 0] - cx, x[:, 1] - cy).tolist()))
    pairs = [(distance[i], distance[j]) for i, j, b in zip(records["i"], records["j"], records["bonded"]) if b and i < j]
    inside = sum(1 for a, b in pairs if a < radius and b < radius)
    far = sum(1 for a, b in pairs if min(a, b) > radius + 2 * config.particles.d_max)
    return made, inside, far


def test_bonds_within_the_opening_zone_take_its_strength(small_bed, tmp_path):
    # Bonds of (almost) no strength within 15 mm of the opening break under a shake that the
    # plain bonds hold; the bonds away from the zone are the plain bed's.
    radius = 0.015
    zone = replace(SMALL, bonds=replace(SMALL.bonds, opening_zone=radius, opening_zone_strength=1e-9))
    plain_made, plain_inside, plain_far = _bonds_by_place(SMALL, small_bed, tmp_path, radius)
    zone_made, zone_inside, zone_far = _bonds_by_place(zone, small_bed, tmp_path, radius)
    assert zone_made == plain_made  # the same pairs, bonded once each
    assert plain_inside > 30
    assert zone_inside <= 0.05 * plain_inside
    assert zone_far == pytest.approx(plain_far, rel=0.03)

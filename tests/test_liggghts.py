"""The LIGGGHTS engine: drag, porosity, errors, and the same coupled run as on LAMMPS.

The tests that run LIGGGHTS are skipped when libliggghts.so is not installed (Debian: apt-get install liggghts libliggghts-dev).
"""
from __future__ import annotations

import dataclasses
import math
import pathlib

import numpy as np
import pytest

from cavein.coupling.engines.liggghts_library import library_path

needs_liggghts = pytest.mark.skipif(library_path() is None, reason="libliggghts.so not installed "
                                    "(apt-get install -y liggghts libliggghts-dev)")

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
GAMMA_W = 9810.0


@pytest.fixture(scope="module")
def tiny():
    from cavein.coupling.config.run import load_run_config

    return load_run_config(EXAMPLES / "tiny.toml")


def with_coupling(config, **changes):
    return dataclasses.replace(config, coupling=dataclasses.replace(config.coupling, **changes))


def with_strata(config, section, **changes):
    strata = config.strata
    return dataclasses.replace(config, strata=dataclasses.replace(
        strata, **{section: dataclasses.replace(getattr(strata, section), **changes)}))


def one_disk(x, y, radius, density):
    return {"id": np.array([1]), "x": np.array([[x, y, 0.0]]), "v": np.zeros((1, 3)),
            "omega": np.zeros((1, 3)), "radius": np.array([radius]),
            "rmass": np.array([density * math.pi * radius ** 2])}


@needs_liggghts
def test_single_disk_drag_is_volume_times_gamma_w_times_gradient(tiny, tmp_path):
    from cavein.coupling.engines.liggghts import LiggghtsEngine
    from cavein.coupling.leakage.flow import flow_setup

    # No local damping, so the disk's horizontal motion is the drag's alone.
    config = with_strata(tiny, "contacts", damping=0.0)
    grid = flow_setup(config, 0.2).grid
    gradient = 0.7                                 # hydraulic gradient i, towards -x
    x, y = grid.centres()
    pressure = GAMMA_W * (config.water_table - y) + GAMMA_W * gradient * x
    radius, density = 0.002, config.strata.particles.density
    engine = LiggghtsEngine.from_disks(config, grid, tmp_path, one_disk(0.03, 0.10, radius, density))
    try:
        engine.set_pressure(pressure)
        steps = 2000
        engine.advance(steps)
        vx = engine.atoms["v"][0, 0]
        drag_x, _, outside = engine.drag_totals()
    finally:
        engine.close()
    force = -math.pi * radius ** 2 * GAMMA_W * gradient   # V gamma_w i per metre, down the gradient
    mass = density * math.pi * radius ** 2
    assert drag_x == pytest.approx(force, rel=1e-9)
    assert outside == 0
    assert vx == pytest.approx(force / mass * steps * config.timestep, rel=1e-6)


def test_numpy_solid_fraction_and_seepage_force_match_the_plugin():
    # The LIGGGHTS engine's porosity and drag are numpy versions of fix darcy/drag's C++:
    # the same disks and pressure grid must give the same numbers.
    import lammps

    from cavein.coupling.engines.darcy_numpy import seepage_force, solid_fraction
    from cavein.coupling.geometry.grid import CellGrid
    from cavein.coupling.lammps.plugin import DarcyDragFix, load_plugin

    rng = np.random.default_rng(7)
    n = 300
    x, y = rng.uniform(0.0, 0.1, n), rng.uniform(0.0, 0.08, n)
    r = rng.uniform(0.001, 0.004, n)
    grid = CellGrid(x0=0.0, y0=0.0, dx=0.01, dy=0.01, nx=10, ny=8)
    pressure = rng.uniform(0.0, 1000.0, grid.shape)
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        library = load_plugin(lmp)
        lmp.commands_string("units si\ndimension 2\natom_style sphere\nboundary f f p\natom_modify map array\n"
                            "region box block -0.01 0.11 -0.01 0.09 -0.5 0.5\ncreate_box 1 box")
        for k in range(n):
            lmp.command(f"create_atoms 1 single {x[k]} {y[k]} 0.0")
            lmp.command(f"set atom {k + 1} diameter {2 * r[k]}")
        lmp.command("fix water all darcy/drag 0 0 0.01 0.01 10 8")
        fix = DarcyDragFix.attach(lmp, library, "water")
        plugin_solid = fix.solid_fraction()
        fix.set_pressure(pressure)
        lmp.command("run 0")
        count = lmp.extract_global("nlocal")
        order = np.argsort(lmp.numpy.extract_atom("id")[:count])
        plugin_force = np.array(lmp.numpy.extract_atom("f")[:count, :2])[order]
    finally:
        lmp.close()
    np.testing.assert_allclose(solid_fraction(grid, x, y, r), plugin_solid, rtol=0, atol=1e-12)
    fx, fy = seepage_force(grid, pressure, x, y, r)
    scale = np.abs(plugin_force).max()
    np.testing.assert_allclose(np.column_stack([fx, fy]), plugin_force, rtol=0, atol=1e-12 * scale)


@needs_liggghts
def test_a_liggghts_error_is_a_python_exception_and_the_log_stays(tmp_path):
    from cavein.coupling.engines.liggghts_process import LiggghtsError, LiggghtsProcess

    process = LiggghtsProcess(tmp_path / "log.liggghts")
    try:
        process.commands("units si\natom_style granular")
        with pytest.raises(LiggghtsError, match="Invalid pair style"):
            process.commands("pair_style no_such_style")
        # The child is gone; later calls say so instead of hanging.
        with pytest.raises(LiggghtsError):
            process.ping()
    finally:
        process.close()
    # LIGGGHTS writes a few stray bytes after its message: read bytes, not text.
    assert b"ERROR: Invalid pair style" in (tmp_path / "log.liggghts").read_bytes()


@needs_liggghts
def test_liggghts_refuses_bonds_and_mpi_ranks(tiny, tmp_path):
    from cavein.coupling.engines.liggghts import LiggghtsEngine
    from cavein.coupling.leakage.flow import flow_setup

    bonded = with_strata(tiny, "bonds", enabled=True)
    with pytest.raises(ValueError, match="strata.bonds.enabled"):
        LiggghtsEngine.from_disks(bonded, flow_setup(tiny, 0.2).grid, tmp_path, one_disk(0.03, 0.1, 0.002, 2700))

    class TwoRanks:
        size = 2

    with pytest.raises(ValueError, match="serially"):
        LiggghtsEngine.start(config=tiny, setup=None, bed=None, out=tmp_path, start_file=None, resume=False,
                             comm=TwoRanks())


def run_both(config, bed_cache, tmp_path, intervals, **liggghts_options):
    from cavein.coupling.leakage.run import run_leakage
    from cavein.coupling.output import read_time_series

    series = {}
    for engine in ("lammps", "liggghts"):
        out = tmp_path / engine
        run_leakage(with_coupling(config, engine=engine), out, cache=bed_cache, progress=False,
                    stop_after=intervals, engine_options=liggghts_options if engine == "liggghts" else None)
        series[engine] = read_time_series(out / "series.h5")
    return series["lammps"], series["liggghts"]


@needs_liggghts
def test_closed_wall_loads_agree_between_engines(tiny, bed_cache, tmp_path):
    # The bed at rest behind a closed wall: the same disks, contact law, drag and wall on
    # both engines; LIGGGHTS starts without the tangential contact history (lost in the
    # hand-over), so the loads settle differently. On bed recipe 5's tiny bed, whose invert
    # load the floor servo put there and friction holds, the ring total over 3 intervals is
    # 6.6-7.5 kPa on LIGGGHTS against 8.1-8.3 on LAMMPS, and 6.9-7.3 on LAMMPS started from
    # the same state without the history (written to a data file): the history, not the
    # engine, makes the difference (recipe 4's bed: -7 %). Drag equal to rounding.
    closed = with_strata(tiny, "opening", open_time=10.0)
    lammps_run, liggghts_run = run_both(closed, bed_cache, tmp_path, intervals=3)
    # The LAMMPS series has a row at t = 0 that LIGGGHTS's has not: compare the intervals.
    sectors_l = lammps_run["sector_pressure_kpa"][1:]
    crown_l, crown_g = sectors_l[:, 0], liggghts_run["sector_pressure_kpa"][:, 0]
    assert crown_g.mean() == pytest.approx(crown_l.mean(), rel=0.2)
    total_l = sectors_l.sum(axis=1).mean()
    total_g = liggghts_run["sector_pressure_kpa"].sum(axis=1).mean()
    assert total_g == pytest.approx(total_l, rel=0.25)
    np.testing.assert_allclose(liggghts_run["drag_y_N_per_m"], lammps_run["drag_y_N_per_m"][1:], rtol=1e-6)
    assert np.all(liggghts_run["inrush_count"] == 0)


@needs_liggghts
@pytest.mark.long
def test_open_leak_inrush_and_crown_load_agree_between_engines(tiny, bed_cache, tmp_path):
    # The tiny example's leak over its 10 intervals. The engines' openings differ at their
    # ends (LAMMPS: region union with a pocket; LIGGGHTS: mesh edges, on which disks lodge),
    # and LIGGGHTS does not damp spins, so the agreement is loose: measured inrush
    # 0.59 (LAMMPS) vs 0.23 kg/m (LIGGGHTS; 0.29-0.31 with other drag refresh periods),
    # crown load 0.46 vs 0.80 kPa on average over the run.
    lammps_run, liggghts_run = run_both(tiny, bed_cache, tmp_path, intervals=10)
    inrush_l, inrush_g = lammps_run["inrush_mass_kg_per_m"][-1], liggghts_run["inrush_mass_kg_per_m"][-1]
    assert inrush_l > 0 and inrush_g > 0
    assert 1 / 4 < inrush_g / inrush_l < 4
    crown_l = lammps_run["sector_pressure_kpa"][1:, 0].mean()
    crown_g = liggghts_run["sector_pressure_kpa"][:, 0].mean()
    assert 1 / 2.5 < crown_g / crown_l < 2.5


@pytest.mark.parametrize("name", ["cavein.coupling.engines.darcy_numpy", "cavein.coupling.engines.ring_mesh",
                                  "cavein.coupling.engines.liggghts_process"])
def test_engine_docstring_examples(name):
    # tests/test_docstrings.py lists the other modules; these run here.
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


def _drag_gradient(grid, pressure, x, y, radius):
    """Jacobian of :func:`seepage_force` in the disk's position, from the cell it lies in.

    Within one cell of the bilinear pressure interpolant the force is affine in position
    (fx depends on y alone, fy on x alone), so this first-order change is exact for a disk
    that stays in its cell. Returns ``(dfx_dy, dfy_dx, cell)``, ``cell`` the (i, j) pair.
    """
    sx = (x - grid.x0) / grid.dx - 0.5
    sy = (y - grid.y0) / grid.dy - 0.5
    i = np.clip(np.floor(sx).astype(int), 0, grid.nx - 2)
    j = np.clip(np.floor(sy).astype(int), 0, grid.ny - 2)
    p = pressure
    twist = (p[j + 1, i + 1] - p[j + 1, i]) - (p[j, i + 1] - p[j, i])
    volume = np.pi * radius ** 2
    return -volume * twist / (grid.dx * grid.dy), -volume * twist / (grid.dx * grid.dy), np.column_stack([i, j])


def _refresh_period(tiny, bed_cache, tmp_path, drag_every=None):
    """Three intervals of the tiny leak, then one drag refresh period of the default schedule.

    Returns the relative mismatch between the drag the fix holds after that period and the
    drag of the disks' new positions (0 when the refresh came on schedule), and the held
    drag's staleness against its first-order prediction from each disk's displacement.
    """
    from cavein.coupling.engines import open_engine
    from cavein.coupling.engines.darcy_numpy import seepage_force
    from cavein.coupling.engines.lammps import inrush_every
    from cavein.coupling.leakage.flow import cell_fields, flow_setup, solve_flow
    from cavein.coupling.strata.bed import build_bed

    bed = build_bed(tiny.strata, bed_cache)
    setup = flow_setup(tiny, bed.porosity)
    (tmp_path / "dumps").mkdir()
    engine = open_engine("liggghts", config=tiny, setup=setup, bed=bed, out=tmp_path, start_file=bed.at_rest,
                         resume=False, drag_every=drag_every)

    def state():
        # Rows in id order: LIGGGHTS sorts its atoms during a run.
        atoms = engine.process.atoms("id", "x", "radius")
        order = np.argsort(atoms["id"])
        drag = np.column_stack([engine.process.fix_vector_atom("drag_x"), engine.process.fix_vector_atom("drag_y")])
        return atoms["id"][order], atoms["x"][order, :2], atoms["radius"][order], drag[order]

    def field(x, radius):
        return np.column_stack(seepage_force(setup.grid, pressure, x[:, 0], x[:, 1], radius))
    try:
        engine.open_wall()
        for _ in range(3):
            _, conductivity = cell_fields(setup, engine.solid_fraction())
            _, pressure = solve_flow(setup, conductivity, True, "direct")
            engine.set_pressure(pressure)
            engine.advance(tiny.steps_per_interval)
        engine.set_pressure(pressure)
        ids, x0, radius, held = state()
        handed_over = np.linalg.norm(held - field(x0, radius)) / np.linalg.norm(held)
        engine.advance(inrush_every(tiny))  # one period of the default refresh schedule
        ids_after, x1, radius_after, now = state()
        # Disks that fell into the tunnel in the period are removed; compare the others.
        kept = np.isin(ids, ids_after)
        ids, x0, radius, held = ids[kept], x0[kept], radius[kept], held[kept]
        assert np.array_equal(ids, ids_after), "disks appeared during the period"
        fresh = field(x1, radius_after)
        mismatch = np.linalg.norm(now - fresh) / np.linalg.norm(fresh)
        dfx_dy, dfy_dx, cell = _drag_gradient(setup.grid, pressure, x0[:, 0], x0[:, 1], radius)
        cell_after = _drag_gradient(setup.grid, pressure, x1[:, 0], x1[:, 1], radius)[2]
        move = x1 - x0
        predicted = np.column_stack([dfx_dy * move[:, 1], dfy_dx * move[:, 0]])
        stayed = np.all(cell == cell_after, axis=1)
        staleness = fresh - held
        return {"handed_over": handed_over, "mismatch": mismatch, "moved": float(np.abs(move).max()),
                "stayed": float(stayed.mean()),
                "staleness": np.linalg.norm(staleness) / np.linalg.norm(fresh),
                "staleness_in_cell": np.linalg.norm(staleness[stayed]) / np.linalg.norm(fresh),
                "unexplained": np.linalg.norm((staleness - predicted)[stayed]) / np.linalg.norm(fresh)}
    finally:
        engine.close()


@needs_liggghts
def test_drag_held_between_refreshes_is_the_drag_of_the_last_refresh(tiny, bed_cache, tmp_path):
    # Bound by what does not depend on where the granular flow goes (issue 28: on an AMD host
    # the same period's staleness was 3.0e-3, on Intel 6e-5, the disks having moved more):
    # - the force handed over with a pressure field is the field's at the disks' positions;
    # - after one refresh period the fix holds the force of the disks' new positions;
    # - in between, each disk carried its force from the last refresh: the staleness is the
    #   field's change over the disk's own displacement (exact to first order within a cell).
    result = _refresh_period(tiny, bed_cache, tmp_path)
    assert result["moved"] > 1e-9, "the disks must move in the period, or nothing is checked"
    assert result["handed_over"] < 1e-12
    assert result["mismatch"] < 1e-12
    assert result["unexplained"] < 1e-9 + 1e-6 * result["staleness_in_cell"]
    assert result["stayed"] > 0.5


@needs_liggghts
def test_drag_refreshed_once_per_interval_fails_the_refresh_check(tiny, bed_cache, tmp_path):
    # The check above must see a broken schedule: with the drag refreshed once per interval,
    # after one period of the default schedule the fix still holds the old force.
    result = _refresh_period(tiny, bed_cache, tmp_path, drag_every=tiny.steps_per_interval)
    assert result["moved"] > 1e-9
    assert result["mismatch"] > 1e3 * 1e-12
    # ...and what it holds is off by exactly the staleness of the held force.
    assert abs(result["mismatch"] - result["staleness"]) < 1e-9 + 1e-6 * result["staleness"]


@needs_liggghts
def test_force_chains_of_the_bed_match_the_lammps_contact_records(tiny, bed_cache, tmp_path):
    # On the bed as handed over (the same positions), the LIGGGHTS engine's pairs and
    # normal forces (kn * overlap) are the LAMMPS pair style's own contact records.
    from cavein.coupling.engines import open_engine
    from cavein.coupling.leakage.flow import flow_setup
    from cavein.coupling.strata.bed import build_bed

    bed = build_bed(tiny.strata, bed_cache)
    setup = flow_setup(tiny, bed.porosity)
    forces = {}
    for name in ("lammps", "liggghts"):
        out = tmp_path / name
        (out / "dumps").mkdir(parents=True)
        engine = open_engine(name, config=tiny, setup=setup, bed=bed, out=out, start_file=bed.at_rest, resume=False)
        try:
            chains = engine.contacts()[0]
        finally:
            engine.close()
        forces[name] = {(int(i), int(j)): fn for i, j, fn in zip(chains["i"], chains["j"], chains["fn"])}
    assert len(forces["lammps"]) > 1000
    assert forces["liggghts"].keys() == forces["lammps"].keys()
    pairs = sorted(forces["lammps"])
    np.testing.assert_allclose([forces["liggghts"][p] for p in pairs], [forces["lammps"][p] for p in pairs],
                               rtol=1e-9)


@needs_liggghts
@pytest.mark.long
def test_liggghts_run_resumes_from_its_checkpoint(tiny, bed_cache, tmp_path):
    # The checkpoint holds the disks, not LIGGGHTS's contact history, so the resumed run
    # is not bit-identical to an uninterrupted one: checked are the continuity of the
    # series and the counts, and that another engine may not resume it.
    from cavein.coupling.leakage.run import run_leakage
    from cavein.coupling.output import read_time_series

    config = with_coupling(tiny, engine="liggghts", duration=0.06, checkpoint_every=2, snapshot_every=2)
    first = run_leakage(config, tmp_path, cache=bed_cache, progress=False, stop_after=4)
    state = run_leakage(config, tmp_path, cache=bed_cache, progress=False, resume=True)
    series = read_time_series(tmp_path / "series.h5")
    # One row per interval: LIGGGHTS's wall forces are known only once a step has run, so its
    # series has no row at t = 0.
    assert first.interval == 4 and state.interval == 6 and series.rows == 6
    np.testing.assert_allclose(series["time_s"], np.arange(1, 7) * config.steps_per_interval * config.timestep)
    assert np.all(np.diff(series["inrush_count"]) >= 0) and state.inrush_count == series["inrush_count"][-1]
    steps = sorted(int(p.name.split(".")[1]) for p in (tmp_path / "dumps").glob("atoms.*.dump"))
    assert steps == [k * 2 * config.steps_per_interval for k in range(4)]
    with pytest.raises(ValueError, match="written by engine 'liggghts'"):
        run_leakage(with_coupling(config, engine="lammps"), tmp_path, cache=bed_cache, progress=False, resume=True)


@needs_liggghts
def test_sjkr_cohesion_acts_between_the_disks(tiny, bed_cache, tmp_path):
    # What LIGGGHTS offers instead of bonds, as its own key (the LAMMPS engine refuses it).
    # sjkr pulls with k A, A ~ pi R delta, against the spring's kn delta, so k must be of
    # order kn / (pi R) (here 3e10 J/m^3) to matter; 5e9 is a sixth of that. Over the tiny
    # leak's 10 intervals the same 7 disks are lost with and without it (measured), so what
    # is checked is that the forces change: the wall loads differ.
    from cavein.coupling.leakage.run import run_leakage
    from cavein.coupling.output import read_time_series

    config = with_coupling(tiny, engine="liggghts", duration=0.1, snapshot_every=10, checkpoint_every=10)
    run_leakage(config, tmp_path / "loose", cache=bed_cache, progress=False)
    run_leakage(with_coupling(config, liggghts_cohesion=5e9), tmp_path / "sticky", cache=bed_cache, progress=False)
    loose, sticky = (np.asarray(read_time_series(tmp_path / name / "series.h5")["sector_pressure_kpa"])
                     for name in ("loose", "sticky"))
    assert np.all(np.isfinite(sticky)) and np.abs(sticky - loose).max() > 0.01 * np.abs(loose).max()
    with pytest.raises(ValueError, match="liggghts_cohesion_J_m3"):
        with_coupling(tiny, liggghts_cohesion=1e5)

"""``python mirror_check.py CONFIG CHANGE``: one-change mirror checks: does a strata stage treat left and right alike?

A pile of disks falls onto the tunnel of the tiny preset (contacts, rolling, walls, damping
as the bed stages set them up: lammps_inputs/strata_state.in). The same pile mirrored about the
tunnel's vertical axis (x -> W - x) is run too. A left-right symmetric model keeps the mirrored
run the mirror image of the first to round-off, until chaos amplifies it; a handed term (a
sign error in a tangential or rolling law, a wall that is not symmetric) breaks it at once.
Prints the largest mirror mismatch of positions (m) and spins (rad/s) after each block of steps.
"""
import dataclasses, pathlib, sys, json, tempfile
import numpy as np
from mpi4py import MPI
import cavein.coupling, lammps
from cavein.coupling.config.study import load_study_config
from cavein.coupling.lammps.data_files import write_disk_data
from cavein.coupling.lammps.decks import run_deck
from cavein.coupling.lammps.plugin import load_plugin
from cavein.coupling.strata.bed import model_variables

def pile(config, seed=3):
    p, d = config.particles, config.domain
    rng = np.random.default_rng(seed)
    ring = config.tunnel_geometry
    pitch = 1.05 * p.d_max
    xs, ys, ds = [], [], []
    for j in range(int(d.height / pitch)):
        for i in range(int(d.width / pitch)):
            x = (i + 0.5) * pitch + (0.25 * pitch if j % 2 else 0.0)
            y = (j + 0.5) * pitch
            if x > d.width - pitch / 2:
                continue
            if np.hypot(x - ring.cx, y - ring.cy) < ring.radius + pitch:
                continue
            xs.append(x); ys.append(y); ds.append(rng.uniform(p.d_min, p.d_max))
    return np.array(xs), np.array(ys), np.array(ds)

def run(config, x, y, dia, folder, steps, blocks, comm):
    folder.mkdir(parents=True, exist_ok=True)
    data = folder / "pile.data"
    if comm.rank == 0:
        write_disk_data(data, x, y, dia, (0.0, config.domain.width, 0.0, config.domain.height),
                        density=config.particles.density)
    comm.Barrier()
    lmp = lammps.lammps(comm=comm, cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    load_plugin(lmp)
    run_deck(lmp, "strata_state.in", dict(model_variables(config), bed=data, bed_format="data"))
    if DAMP:
        lmp.command(f"fix local_damping all damping/cundall {config.contacts.damping} {config.contacts.damping}")
    states = []
    for k in range(blocks):
        if BONDS and k == 2:
            # Bond the touching pairs as strata_bond.in does (the quick preset's 14 N bonds).
            lmp.command("fix glue all bond/contacts tolerance 0.1 tensile 14 shear 14 area 0.0")
            lmp.command("run 0")
            lmp.command("unfix glue")
        lmp.command(f"run {steps}")
        ids = np.concatenate(comm.allgather(np.asarray(lmp.numpy.extract_atom("id"))[:lmp.extract_global("nlocal")].copy()))
        xx = np.concatenate(comm.allgather(np.asarray(lmp.numpy.extract_atom("x"))[:lmp.extract_global("nlocal"), :2].copy()))
        om = np.concatenate(comm.allgather(np.asarray(lmp.numpy.extract_atom("omega"))[:lmp.extract_global("nlocal"), 2].copy()))
        order = np.argsort(ids)
        states.append((xx[order], om[order]))
    lmp.close()
    return states

if __name__ == "__main__":
    comm = MPI.COMM_WORLD
    study = load_study_config(pathlib.Path(sys.argv[1]))
    change = sys.argv[2] if len(sys.argv) > 2 else "none"
    config = study.run.strata
    c = config.contacts
    STEPS, BLOCKS = 4000, 8
    DAMP = change != "no_damping"
    BONDS = change == "bonds"
    repl = {"no_friction": dict(friction=0.0, wall_friction=0.0), "no_wall_friction": dict(wall_friction=0.0),
            "no_pair_friction": dict(friction=0.0), "no_rolling": dict(rolling_friction=0.0),
            "rolling": dict(rolling_friction=0.65)}.get(change, {})
    config = dataclasses.replace(config, contacts=dataclasses.replace(c, **repl))
    x, y, d = pile(config)
    W = config.domain.width
    ring = config.tunnel_geometry
    assert abs(ring.cx - W / 2) < 1e-15
    base = pathlib.Path(tempfile.mkdtemp()) / change
    a = run(config, x, y, d, base / "a", STEPS, BLOCKS, comm)
    if change == "control":
        # Not mirrored: the same pile with one disk moved by 1e-15 m, to show how fast
        # round-off alone grows in this pile.
        xc = x.copy(); xc[0] += 1e-15
        b = run(config, xc, y, d, base / "b", STEPS, BLOCKS, comm)
        b = [(np.column_stack([W - xb[:, 0], xb[:, 1]]), -ob) for xb, ob in b]
    else:
        b = run(config, W - x, y, d, base / "b", STEPS, BLOCKS, comm)
    if comm.rank == 0:
        rows = []
        for k, ((xa, oa), (xb, ob)) in enumerate(zip(a, b)):
            dx = np.max(np.abs(xb[:, 0] - (W - xa[:, 0])))
            dy = np.max(np.abs(xb[:, 1] - xa[:, 1]))
            do = np.max(np.abs(ob + oa))
            moved = np.max(np.abs(xa[:, 1] - y))
            rows.append(dict(step=STEPS * (k + 1), mirror_dx_m=dx, mirror_dy_m=dy, mirror_domega=do,
                             max_omega=float(np.max(np.abs(oa))), fall_m=moved))
        print(json.dumps({"change": change, "ranks": comm.size, "disks": int(x.size), "rows": rows}))

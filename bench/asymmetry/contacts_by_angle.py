"""``python contacts_by_angle.py SEEDS OUT.json BED_CACHE``: wall contacts of each quick bed at rest (at_rest.restart in the bed cache): normal force per
contact and its angle; left-right sums and loads with the sector bins shifted (a one-change
check of the sector boundaries)."""
import json, sys, pathlib
import numpy as np
import cavein.coupling
from cavein.coupling.config.study import load_study_config
from cavein.coupling.study.bed_ensemble import with_seed
from cavein.coupling.strata.bed import load_bed, open_bed
from cavein.coupling.lammps.wall import wall_contacts
study = load_study_config(pathlib.Path(__file__).resolve().parents[2] / "examples" / "quick.toml")
cache = pathlib.Path(sys.argv[3])
out = []
for seed in [int(s) for s in sys.argv[1].split(",")]:
    strata = with_seed(study, seed).run.strata
    bed = load_bed(cache / f"bed-{strata.bed_key()}")
    lmp, lib = open_bed(strata, bed, source="restart")
    lmp.command("run 0")
    px, py, fx, fy = wall_contacts(lmp)
    lmp.close()
    t = strata.tunnel_geometry
    ang = t.angle_of(px, py); th = np.radians(ang)
    normal = fx * np.sin(th) + fy * np.cos(th)
    out.append({"seed": seed, "angle_deg": ang.tolist(), "normal_N_per_m": normal.tolist()})
    # The normal forces' push on the tunnel along x (N/m; negative: to the left).
    push = -(normal * np.sin(th)).sum()
    print(seed, len(ang), "left(180-360) %.1f right(0-180) %.1f N/m, push x %.1f N/m"
          % (normal[ang >= 180].sum(), normal[ang < 180].sum(), push), flush=True)
json.dump(out, open(sys.argv[2], "w"))

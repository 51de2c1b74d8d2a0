"""``python free_field_k.py CONFIG SEEDS BED_CACHE``: each seed's bed at rest, its free field's
K = sigma_h / sigma_v and sigma_v / gamma' z (:mod:`cavein.coupling.strata.free_field`), over the
whole free field and in ``BANDS`` depth bands, re-read from the bed's ``at_rest.restart``;
one JSON line a seed, then K's mean and standard deviation over the seeds."""
import json
import pathlib
import sys

import numpy as np

import cavein.coupling  # noqa: F401  (loads libmpi before lammps)
from cavein.coupling.config.study import load_study_config
from cavein.coupling.strata.bed import load_bed, open_bed
from cavein.coupling.strata.free_field import EDGE_CLEARANCE, disk_stresses, free_field_stress
from cavein.coupling.strata.geostatic import buoyant_unit_weight
from cavein.coupling.study.bed_ensemble import with_seed

BANDS = 4

study = load_study_config(pathlib.Path(sys.argv[1]))
cache = pathlib.Path(sys.argv[3])
records = []
for seed in [int(s) for s in sys.argv[2].split(",")]:
    strata = with_seed(study, seed).run.strata
    bed = load_bed(cache / f"bed-{strata.bed_key()}")
    lmp, _ = open_bed(strata, bed, source="restart")
    xy, stress_volume = disk_stresses(lmp)
    lmp.close()
    args = (strata.tunnel_geometry, strata.domain.width)
    d_max, gamma = strata.particles.d_max, buoyant_unit_weight(bed.porosity, strata.particles.density)
    whole = free_field_stress(xy, stress_volume, *args, bed.floor, bed.surface, d_max, gamma)
    margin = EDGE_CLEARANCE * d_max
    edges = np.linspace(bed.floor + margin, bed.surface - margin, BANDS + 1)
    bands = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        # A band as a free field of its own: its floor and surface set back by the clearance.
        band = free_field_stress(xy, stress_volume, *args, lo - margin, hi + margin, d_max, gamma)
        bands.append({"depth_m": bed.surface - 0.5 * (lo + hi), "K": band.lateral_ratio,
                      "sigma_v_over_gamma_z": band.vertical_over_geostatic})
    record = {"seed": seed, "K_free_field": whole.lateral_ratio,
              "sigma_v_over_gamma_z": whole.vertical_over_geostatic, "disks": whole.disks, "bands": bands}
    print(json.dumps(record), flush=True)
    records.append(record)
ks = np.array([r["K_free_field"] for r in records])
print("K over seeds: mean %.3f sd %.3f n %d" % (ks.mean(), ks.std(ddof=1) if len(ks) > 1 else 0.0, len(ks)))

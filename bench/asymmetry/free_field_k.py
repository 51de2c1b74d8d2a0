"""``python free_field_k.py CONFIG SEEDS BED_CACHE [LEVEL_CACHE]``: the lateral stress ratio
K = sigma_xx / sigma_yy of each bed at rest, measured from the contact stresses
(``compute stress/atom``, pairs and bonds) of the disks in the free field: columns clear of
the tunnel by ``CLEAR`` tunnel radii and of the side walls by ``WALL_CLEAR`` d_max, in depth
bands. With a level bed (no tunnel) in LEVEL_CACHE its whole width is used too."""
import json, sys, pathlib, types
import numpy as np
import cavein.coupling
from cavein.coupling.config.study import load_study_config
from cavein.coupling.study.bed_ensemble import with_seed
from cavein.coupling.strata.bed import load_bed, open_bed
from cavein.coupling.strata.geostatic import buoyant_unit_weight

CLEAR = 1.5        # tunnel radii from the tunnel's centre line
WALL_CLEAR = 3.0   # d_max from each side wall
BANDS = 4

def stresses(lmp):
    lmp.command("compute cavein_s all stress/atom NULL pair bond")
    lmp.command("run 0")
    n = lmp.get_natoms()
    x = np.array(lmp.numpy.extract_atom("x")[:, :2])
    s = np.array(lmp.numpy.extract_compute("cavein_s", 1, 2)[:, :2])  # -stress*volume: xx, yy
    return x, -s

study = load_study_config(pathlib.Path(sys.argv[1]))
cache = pathlib.Path(sys.argv[3])
out = []
for seed in [int(s) for s in sys.argv[2].split(",")]:
    strata = with_seed(study, seed).run.strata
    bed = load_bed(cache / f"bed-{strata.bed_key()}")
    lmp, _ = open_bed(strata, bed, source="restart")
    x, s = stresses(lmp); lmp.close()
    t = strata.tunnel_geometry
    w = strata.domain.width; dmax = strata.particles.d_max
    xc, yc, r = t.cx, t.cy, t.radius
    side = (np.abs(x[:, 0] - xc) > CLEAR * r) & (x[:, 0] > WALL_CLEAR * dmax) & (x[:, 0] < w - WALL_CLEAR * dmax)
    rows = []
    gamma = buoyant_unit_weight(bed.porosity, strata.particles.density)
    edges = np.linspace(bed.floor + 2 * dmax, bed.surface - 2 * dmax, BANDS + 1)
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = side & (x[:, 1] >= lo) & (x[:, 1] < hi)
        area = ((w - 2 * WALL_CLEAR * dmax) - 2 * CLEAR * r) * (hi - lo)
        depth = bed.surface - 0.5 * (lo + hi)
        rows.append({"depth_m": depth, "disks": int(m.sum()),
                     "K": float(s[m, 0].sum() / s[m, 1].sum()),
                     "sigma_v_over_gamma_z": float(s[m, 1].sum() / area / (gamma * depth))})
    m = side & (x[:, 1] > edges[0]) & (x[:, 1] < edges[-1])
    k_all = float(s[m, 0].sum() / s[m, 1].sum())
    rec = {"seed": seed, "K_free_field": k_all, "bands": rows,
           "sigma_v_over_gamma_z": float(np.mean([b["sigma_v_over_gamma_z"] for b in rows]))}
    print(json.dumps(rec), flush=True)
    out.append(rec)
ks = np.array([r["K_free_field"] for r in out])
print("K over seeds: mean %.3f sd %.3f n %d" % (ks.mean(), ks.std(ddof=1) if len(ks) > 1 else 0, len(ks)))

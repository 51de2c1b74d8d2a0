"""``python twin_compare.py BEDS.jsonl TWINS.jsonl``: each bed's loads beside its twin's, mirrored back."""
import json, sys
import numpy as np
orig = {json.loads(l)["seed"]: json.loads(l) for l in open(sys.argv[1])}
for l in open(sys.argv[2]):
    t = json.loads(l); o = orig[t["seed"]]
    a = np.array(o["sector_pressure_kpa"]); b = np.array(t["sector_pressure_kpa"])
    bm = np.r_[b[0], b[1:][::-1]]   # the twin's loads mirrored back: sector k <- sector 12-k
    print("seed", t["seed"], "uplift orig %.0f twin %.0f" % (o["tunnel_uplift_N_per_m"], t["tunnel_uplift_N_per_m"]))
    print(" original        ", " ".join("%5.2f" % v for v in a))
    print(" twin, mirrored  ", " ".join("%5.2f" % v for v in bm))
    print(" corr %.2f" % np.corrcoef(a, bm)[0, 1], "right-left orig %.2f twin %.2f kPa-sum" % (a[1:6].sum() - a[7:12].sum(), b[1:6].sum() - b[7:12].sum()))

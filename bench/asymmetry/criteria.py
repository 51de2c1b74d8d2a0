import json, sys
import numpy as np
from cavein.coupling.study.ensemble_stats import at_rest_statistics, bed_criteria
rows = [json.loads(l) for l in open(sys.argv[1])]
seeds = [int(s) for s in sys.argv[2].split(",")] if len(sys.argv) > 2 else [r["seed"] for r in rows]
rows = [r for r in rows if r["seed"] in seeds]
L = np.array([r["sector_pressure_kpa"] for r in rows]); G = np.array([r["geostatic_kpa"] for r in rows])
s = at_rest_statistics(L, G); c = bed_criteria(s)
print("seeds", [r["seed"] for r in rows], "n", s.n)
print("sector   " + " ".join("%6d" % a for a in range(0, 360, 30)))
print("geostat  " + " ".join("%6.2f" % v for v in s.geostatic))
print("mean     " + " ".join("%6.2f" % v for v in s.mean))
print("se       " + " ".join("%6.2f" % v for v in s.standard_error))
print("ratio    " + " ".join("%6.2f" % v for v in s.ratio))
for k, q in c["quarters"].items(): print(k, round(q["over_geostatic"], 3), q["holds"])
for m in c["mirrors"]: print(m["pair_deg"], [round(x, 2) for x in m["mean_kpa"]], "rel %.2f" % m["relative_difference"], "SE %.2f" % (m["difference_in_standard_errors"] or 0), m["holds"])
print("invert/crown %.3f" % c["invert_over_crown"], c["invert_holds"], "ALL", c["holds"])
print("uplift", [round(r["tunnel_uplift_N_per_m"]) for r in rows], "build_s", [round(r["build_s"]) for r in rows])

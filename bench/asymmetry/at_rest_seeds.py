"""``python at_rest_seeds.py CONFIG BED_CACHE OUT.jsonl SEEDS``: build the preset's bed at rest for seeds given on the command line; one JSON line per seed."""
import json, sys, pathlib, time
import cavein.coupling
from cavein.coupling.config.study import load_study_config
from cavein.coupling.study.bed_ensemble import bed_member
study = load_study_config(pathlib.Path(sys.argv[1]))
cache = pathlib.Path(sys.argv[2])
out = pathlib.Path(sys.argv[3])
for seed in [int(s) for s in sys.argv[4].split(",")]:
    m = bed_member(study, seed, cache)
    with out.open("a") as fh:
        fh.write(json.dumps(m.to_dict()) + "\n")
    print(seed, round(m.build_s, 1), flush=True)

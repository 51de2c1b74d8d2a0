"""``python mirror_twin.py SEEDS TWIN_CACHE OUT.jsonl``: one-change check of the packing: the quick bed of a seed built from its loose cloud
mirrored about the box's middle (x -> W - x), else as build_bed does. If the preparation is
left-right symmetric, the twin's loads are (statistically) the mirror of the original's."""
import json, sys, pathlib, dataclasses
import numpy as np
import cavein.coupling
import cavein.coupling.strata.bed as bedmod
from cavein.coupling.strata.packing import loose_cloud
from cavein.coupling.config.study import load_study_config
from cavein.coupling.study.bed_ensemble import bed_member

def mirrored_cloud(config, **kw):
    c = loose_cloud(config, **kw)
    return dataclasses.replace(c, x=config.domain.width - c.x)

bedmod.loose_cloud = mirrored_cloud
study = load_study_config(pathlib.Path(__file__).resolve().parents[2] / "examples" / "quick.toml")
for seed in [int(s) for s in sys.argv[1].split(",")]:
    m = bed_member(study, seed, pathlib.Path(sys.argv[2]))
    with open(sys.argv[3], "a") as fh:
        fh.write(json.dumps(m.to_dict()) + "\n")
    print(seed, round(m.build_s), flush=True)

#!/bin/bash
# examples/paper.toml (the paper's 0.25-2.5 mm disks, about 228 000 of them) on a Slurm
# cluster, in as many sittings as the wall-time limit needs. `cavein plan examples/paper.toml`
# prints its size and cost (about 21 core-hours per simulated second by the cost model, from
# the lean step's throughput measured on 2026-12-17; a slower host costs more).
#
#   sbatch examples/cluster/paper.slurm          # from the repository root, once
#
# How a sitting ends: ten minutes before the time limit Slurm sends SIGTERM to every rank
# (--signal). cavein finishes the coupling interval it is in, writes a checkpoint, closes
# series.h5 and exits with code 5 ("stopped, resumable"); the script then requeues the job,
# and the next sitting goes on with --resume. An interval of paper.toml takes about
# 43 000 steps: at 64 ranks well under a minute, so ten minutes is ample. The bed is built
# in the first sittings and kept in ./beds: SIGTERM there ends the sitting at once (exit 5,
# or 143 from an older cavein), the script requeues it too, and --resume continues the build. The level bed's settling and
# the bonded bed's rest write a checkpoint every 0.02 s and go on from the last one; the cut
# and the floor servo between them start again from the level bed, so that stage must fit
# in one sitting (the whole build is at most 54 core-hours by the cost model: under an hour
# on 64 ranks).
#SBATCH --job-name=cavein-paper
#SBATCH --ntasks=64
#SBATCH --time=24:00:00
#SBATCH --signal=TERM@600
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=cavein-paper.%j.log

set -u
out=runs/paper
resume=()
if [ -f "$out/run.json" ]; then
  # An earlier sitting started this run: go on from its checkpoint, or from where its bed
  # build stopped when it had none yet.
  resume=(--resume)
fi
srun cavein run examples/paper.toml --out "$out" --cache beds "${resume[@]}"
status=$?
if [ "$status" -eq 5 ] || [ "$status" -eq 143 ]; then
  echo "stopped at the time limit (exit $status); requeued"
  scontrol requeue "$SLURM_JOB_ID"
  exit 0
fi
exit "$status"

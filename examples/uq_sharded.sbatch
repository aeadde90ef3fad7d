#!/bin/bash
# A sharded bifur UQ study as a Slurm job array: one shard per array task.
#
#   bifur uq plan --method scm --order 6 --uncertain k6,k4,D2 --out plan.json
#   sbatch --array=1-16 examples/uq_sharded.sbatch          # 16 shards
#   bifur uq merge part-*.json --json result.json          # after all tasks finished
#
# Each task checkpoints its finished points, so a preempted or failed task resubmitted
# with the same array index resumes where it stopped.
#
# The default build is portable (README, "Set-up"): one binary built on the login node
# runs on every compute node.
#SBATCH --job-name=bifur-uq
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --output=bifur-uq-%A_%a.log
set -euo pipefail
N=${SLURM_ARRAY_TASK_COUNT:?run as a job array}
I=${SLURM_ARRAY_TASK_ID:?run as a job array}
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
bifur uq eval --plan plan.json --shard "$I/$N" --out "part-$I.json" --checkpoint "checkpoint-$I"

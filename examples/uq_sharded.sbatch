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
# bifur is built for the CPU of the machine that builds it (.cargo/config.toml). Build it
# on a compute node, or for all of them with RUSTFLAGS="-C target-cpu=x86-64-v3" (or
# x86-64) where the login node's CPU is newer than the nodes' (README, "Set-up").
#SBATCH --job-name=bifur-uq
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --output=bifur-uq-%A_%a.log
set -euo pipefail
N=${SLURM_ARRAY_TASK_COUNT:?run as a job array}
I=${SLURM_ARRAY_TASK_ID:?run as a job array}
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
bifur uq eval --plan plan.json --shard "$I/$N" --out "part-$I.json" --checkpoint "checkpoint-$I"

#!/bin/bash
# A SLURM job array that runs one shard of a gaitopt sweep per array task.
#   sbatch --array=1-10 experiments/slurm/sweep-array.sh              # submit (10 shards)
#   target/release/gait merge results/shards/shard-* --out results/study   # then merge
# RUN (the run file) and OUT (the shards' parent folder) may be overridden with --export.
#SBATCH --job-name=gaitopt-sweep
#SBATCH --array=1-10
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=01:00:00
#SBATCH --output=gaitopt-%A_%a.log
set -euo pipefail
RUN=${RUN:-experiments/parameter-study.json}
OUT=${OUT:-results/shards}
K=${SLURM_ARRAY_TASK_ID:?run this as a job array}
# The number of shards is the array's size (tasks numbered 1..N), or SHARDS when only some of
# the tasks are submitted (a failed task resubmitted alone: --array=2 --export=ALL,SHARDS=10).
N=${SHARDS:-${SLURM_ARRAY_TASK_COUNT:-${SLURM_ARRAY_TASK_MAX:?}}}
cd "${SLURM_SUBMIT_DIR:-.}"
[ -x target/release/gait ] || cargo build --release --locked --bin gait
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
target/release/gait sweep "$RUN" --shard "$K/$N" --out "$OUT/shard-$K"

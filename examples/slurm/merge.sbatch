#!/usr/bin/env bash
# Joins the N shards of a sweep into RESULTS_DIR/merged; submit it after the array:
#   sbatch --dependency=afterok:ARRAY_JOB_ID examples/slurm/merge.sbatch RESULTS_DIR N
# `bugnav merge` checks that the shards come from one study and hold every episode once.
#SBATCH --job-name=bugnav-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
results=${1:?usage: sbatch merge.sbatch RESULTS_DIR N}
shards=${2:?usage: sbatch merge.sbatch RESULTS_DIR N}
bugnav=${BUGNAV:-bugnav}
dirs=()
for k in $(seq 1 "$shards"); do dirs+=("$results/shard_$k"); done
exec "$bugnav" merge --out "$results/merged" "${dirs[@]}"

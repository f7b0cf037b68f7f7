#!/usr/bin/env bash
# One shard of a bugnav sweep per Slurm array task. Submit as a job array 1..N:
#   sbatch --array=1-N examples/slurm/sweep.sbatch STUDY.toml RESULTS_DIR
# Task K runs `bugnav sweep STUDY --shard K/N --out RESULTS_DIR/shard_K`. A task that is
# killed, preempted or requeued resumes where it stopped when it runs again; a task whose
# shard is already complete (the array submitted again) does nothing (--if-incomplete).
# Set BUGNAV to the bugnav binary if it is not on the PATH (sbatch exports the environment).
#SBATCH --job-name=bugnav-sweep
#SBATCH --cpus-per-task=2
#SBATCH --requeue
set -euo pipefail
study=${1:?usage: sbatch --array=1-N sweep.sbatch STUDY.toml RESULTS_DIR}
results=${2:?usage: sbatch --array=1-N sweep.sbatch STUDY.toml RESULTS_DIR}
: "${SLURM_ARRAY_TASK_ID:?submit as a job array: sbatch --array=1-N ...}"
bugnav=${BUGNAV:-bugnav}
shards=${SLURM_ARRAY_TASK_COUNT:?submit as a job array: sbatch --array=1-N ...}
k=${SLURM_ARRAY_TASK_ID}
exec "$bugnav" sweep "$study" --shard "$k/$shards" --out "$results/shard_$k" --jobs "${SLURM_CPUS_PER_TASK:-1}" --if-incomplete

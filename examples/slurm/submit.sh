#!/usr/bin/env bash
# Runs a bugnav study on a Slurm cluster: a job array of N shards, then a merge job that
# starts when all of them have succeeded. Prints the merge job's id.
#   examples/slurm/submit.sh STUDY.toml RESULTS_DIR [N=8]
# The results are in RESULTS_DIR/merged, byte for byte what `bugnav sweep` writes alone.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
study=${1:?usage: submit.sh STUDY.toml RESULTS_DIR [N]}
results=${2:?usage: submit.sh STUDY.toml RESULTS_DIR [N]}
shards=${3:-8}
mkdir -p "$results"
array=$(sbatch --parsable --array=1-"$shards" --chdir="$PWD" --output="$results/slurm-%A_%a.out" \
    "$here/sweep.sbatch" "$study" "$results")
sbatch --parsable --dependency=afterok:"${array%%;*}" --chdir="$PWD" --output="$results/slurm-merge-%j.out" \
    "$here/merge.sbatch" "$results" "$shards"

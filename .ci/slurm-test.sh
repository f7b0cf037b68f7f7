#!/usr/bin/env bash
# The example Slurm job array, run by a real one-node Slurm: the smoke study in 3 shards
# plus a dependent merge job; the merged files must equal the unsharded sweep's.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/slurm-up.sh
trap 'bash .ci/slurm-down.sh' EXIT
export BUGNAV="$PWD/target/debug/bugnav"
work=$(mktemp -d)
merge_job=$(bash examples/slurm/submit.sh examples/studies/smoke.toml "$work/slurm" 3)
for _ in $(seq 1 600); do
    squeue -h | grep -q . || break
    sleep 1
done
if squeue -h | grep -q .; then
    echo "slurm jobs did not finish in 10 minutes:" >&2; squeue >&2; exit 1
fi
cat "$work"/slurm/slurm-*.out
test -f "$work/slurm/merged/runs.csv" || { echo "merge job $merge_job wrote no results" >&2; exit 1; }
"$BUGNAV" sweep examples/studies/smoke.toml --out "$work/plain" --jobs 2 > /dev/null
for f in runs.csv runs.parquet study.toml provenance.json; do
    cmp "$work/slurm/merged/$f" "$work/plain/$f"
done
echo "slurm: a 3-task job array and its merge job gave files identical to the unsharded sweep (runs.csv, runs.parquet, study.toml, provenance.json)"
rm -rf "$work"

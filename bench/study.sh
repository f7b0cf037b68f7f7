#!/usr/bin/env bash
# Benchmark of a whole `bugnav study PRESET` command, sweep and report: prints the wall
# time, the peak resident memory, the episode rate and simulated seconds per wall second.
# Usage: bash bench/study.sh PRESET [JOBS]   (PRESET: paper, smoke, survey-quick, survey;
# JOBS default: all cores). `bash bench/study_paper.sh [JOBS]` is the paper preset.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p bugnav-cli
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
preset=${1:?usage: bash bench/study.sh PRESET [JOBS]}
jobs=()
[ $# -ge 2 ] && jobs=(--jobs "$2")
python3 - "$out" "$preset" "${jobs[@]}" <<'PY'
import resource, subprocess, sys, time
out, preset, extra = sys.argv[1], sys.argv[2], sys.argv[3:]
cmd = ["target/release/bugnav", "study", preset, "--out", out + "/" + preset, *extra]
t0 = time.monotonic()
p = subprocess.run(cmd, capture_output=True, text=True)
wall = time.monotonic() - t0
if p.returncode != 0:
    sys.exit(p.stderr)
peak_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
lines = p.stdout.strip().splitlines()
sweep = next((l for l in lines if " episodes in " in l), "")
last = lines[-1]
print(f"command:        {' '.join(cmd)}")
print(f"wall time:      {wall:.1f} s")
print(f"peak memory:    {peak_mb:.0f} MB (max resident set size)")
print(f"bugnav says:    {sweep}")
print(f"                {last}")
PY

#!/usr/bin/env bash
# Instructions per 120-ray omnidirectional scan, counted by callgrind (repeatable whatever
# the machine's load): the scans of `cargo bench -p bugnav-study --bench ring`, 10 000
# random free poses in generated maps 0-19, each cast once; only `RingSensors::scan` (and
# what it calls) is counted.
# Usage: bash bench/ring_instructions.sh   (needs valgrind)
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
need_valgrind bench/ring_instructions.sh
bin=$(bench_binary bugnav-study ring) && [ -n "$bin" ] || { echo "bench/ring_instructions.sh: the benchmark did not build" >&2; exit 1; }
out=$(mktemp)
trap 'rm -f "$out"' EXIT
scans=$(valgrind --tool=callgrind --callgrind-out-file="$out" \
  --toggle-collect='bugnav_sim::sensors::RingSensors::scan' "$bin" --scans-once 2>/dev/null | awk '{print $1}')
total=$(callgrind_annotate "$out" | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}')
echo "120-ray scan, generated maps 0-19: $((total / scans)) instructions per scan ($scans scans, callgrind)"

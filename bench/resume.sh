#!/usr/bin/env bash
# Benchmark of the resume bookkeeping: the `study paper` preset run whole, then run again
# into a fresh folder, killed (SIGKILL) half-way and resumed. Prints the time spent on
# bookkeeping (recovering, reordering and writing rows) as a share of the sweep.
# Usage: bash bench/resume.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p bugnav-cli
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
b=target/release/bugnav
echo "whole run:   $($b study paper --out "$out/whole" | tail -1)"
$b study paper --out "$out/killed" > /dev/null &
pid=$!
for _ in $(seq 1 600); do
    rows=$( (wc -l < "$out/killed/runs.csv.part") 2>/dev/null || echo 0)
    [ "$rows" -gt 5000 ] && break
    sleep 0.02
done
kill -9 "$pid"; wait "$pid" 2>/dev/null || true
echo "killed after $rows rows"
echo "resumed run: $($b study paper --out "$out/killed" | tail -2 | tr '\n' ' ')"
for f in runs.csv runs.parquet study.toml provenance.json; do cmp "$out/whole/$f" "$out/killed/$f"; done
echo "the resumed folder equals the whole run's, byte for byte"

#!/usr/bin/env bash
# Instructions per tick, counted by callgrind: the same figures on a loaded machine as on
# an idle one (valgrind counts instructions, not seconds). Runs the fixed episodes of
# `cargo bench -p bugnav-study --bench ticks` (crates/bugnav-study/benches/ticks.rs):
#
# 1. the wall follower (wf), 300 s episodes, no noise: in the mirrored G, and in the
#    paper's generated environments 0-19; per tick, the whole tick, the simulation alone
#    (the tick less the controller's step) and the controller's step;
# 2. every behaviour, each on its own robot, in the G and generated environments 0-4: the
#    instructions of each controller step on its own (callgrind's counters zeroed before
#    and dumped after every step), as mean, median, 99th percentile and worst.
#
# First, on x86-64, `bench/avx_mixing.py` checks that no function compiled for AVX holds
# SSE instructions (they stall it, whatever the count says).
#
# Usage: bash bench/instructions.sh [--no-steps]   (needs valgrind; part 2 takes ~2 min)
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
need_valgrind bench/instructions.sh
bin=$(bench_binary bugnav-study ticks) && [ -n "$bin" ] || { echo "bench/instructions.sh: the benchmark did not build" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Instruction counts say nothing of an SSE instruction stalling among AVX ones (libm's
# square root in the AVX scans did): refuse a build that has one.
[ "$(uname -m)" = x86_64 ] && python3 bench/avx_mixing.py "$bin"
echo "== simulation only: wf, 300 s episodes, no noise (callgrind)"
for group in G generated; do
  fn=$([ "$group" = G ] && echo sim_g || echo sim_generated)
  ticks=$(valgrind --tool=callgrind --callgrind-out-file="$work/$group" --toggle-collect="ticks::$fn" \
    "$bin" --sim-once "$group" 2>/dev/null)
  total=$(callgrind_annotate "$work/$group" | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}')
  step=$(callgrind_annotate --inclusive=yes "$work/$group" |
    awk '/Controller>::step/ {gsub(",", "", $1); if (/behaviour::Behaviour as/) b += $1; else s += $1}
         END {print (b > 0 ? b : s) + 0}')
  # (The registry's controllers are a `Behaviour`, whose step wraps the behaviour's own:
  # counting both would count each step twice.)
  what=$([ "$group" = G ] && echo "the mirrored G" || echo "generated 0-19")
  printf '%-16s %7d ticks: %6d instructions per tick = simulation %6d + controller %4d\n' \
    "$what" "$ticks" $((total / ticks)) $(((total - step) / ticks)) $((step / ticks))
done
[ "${1:-}" = --no-steps ] && exit 0
echo "== controller steps: each behaviour on its own robot, the G and generated 0-4, 300 s each (callgrind)"
valgrind --tool=callgrind --callgrind-out-file="$work/steps" --combine-dumps=yes --compress-strings=yes \
  --compress-pos=yes "$bin" --steps > /dev/null 2>&1
python3 - "$work/steps" <<'PY'
import collections, sys
steps = collections.defaultdict(list)
who = None
with open(sys.argv[1]) as f:
    for line in f:
        if line.startswith("desc: Trigger: Client Request: step:"):
            who = line.strip().split("step:", 1)[1]
        elif line.startswith("summary:") and who:
            steps[who].append(int(line.split()[1]))
            who = None
print(f"{'behaviour':<16} {'steps':>6} {'mean':>7} {'median':>7} {'p99':>7} {'worst':>7}")
for name, v in steps.items():
    v.sort()
    n = len(v)
    print(f"{name:<16} {n:>6} {sum(v) / n:>7.0f} {v[n // 2]:>7} {v[min(n - 1, int(n * 0.99))]:>7} {v[-1]:>7}")
print("(each count includes about 20 instructions of the dump's own call)")
PY

#!/usr/bin/env bash
# Does the single-precision build (the feature `f32`: the controllers compute in f32, the
# simulator stays f64; bugnav_core::real) succeed as often as the default double-precision
# build? Builds `bugnav` both ways, runs the same study with each (the same maps, seeds and
# noise: only the controllers' arithmetic differs), and prints one row per (experiment,
# noise axis, noise level, algorithm) cell: the two success rates, the default build's
# 95 % Wilson interval (the report's, bugnav_report::stats::wilson) and PASS when the f32
# rate lies inside it, else FAIL. Exits 1 if any cell fails.
#
# Usage: bash bench/f32_agreement.sh [PRESET [ARGS...]]   (default: paper; ARGS go to
# `bugnav study`, e.g. `paper --scale 5`). Set KEEP=DIR to keep both results folders.
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-paper}
[ $# -ge 1 ] && shift
target=${CARGO_TARGET_DIR:-target}
out=${KEEP:-$(mktemp -d)}
[ -z "${KEEP:-}" ] && trap 'rm -rf "$out"' EXIT
mkdir -p "$out"

# One binary path for both builds: copy each away before the other overwrites it.
cargo build --release --locked -q -p bugnav-cli
cp "$target/release/bugnav" "$out/bugnav-f64"
cargo build --release --locked -q -p bugnav-cli --features f32
cp "$target/release/bugnav" "$out/bugnav-f32"

for build in f64 f32; do
    start=$(date +%s)
    "$out/bugnav-$build" study "$preset" "$@" --out "$out/$build" > "$out/$build.log" 2>&1 \
        || { cat "$out/$build.log"; exit 1; }
    echo "$build: study $preset $* in $(($(date +%s) - start)) s"
done

python3 - "$out/f64/runs.csv" "$out/f32/runs.csv" <<'PY'
import csv, math, sys
from collections import defaultdict

Z95 = 1.959963984540054  # bugnav_report::stats::Z95

def wilson(k, n):
    """bugnav_report::stats::wilson: the 95 % Wilson score interval of k / n."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    z2 = Z95 * Z95
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = Z95 / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return max(centre - half, 0.0), min(centre + half, 1.0)

def cells(path):
    counts = defaultdict(lambda: [0, 0])
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            key = (row["experiment"], row["noise_axis"], row["noise_level"], row["algorithm"])
            counts[key][0] += row["success"].lower() in ("true", "1")
            counts[key][1] += 1
    return counts

wide, narrow = cells(sys.argv[1]), cells(sys.argv[2])
if wide.keys() != narrow.keys():
    sys.exit("the two studies have different cells")
print("| experiment | noise | level | algorithm | f64 success % | f32 success % | f64 95 % interval | f32 inside |")
print("|---|---|---|---|---:|---:|---|---|")
failed, same, margin = 0, 0, []
for key in sorted(wide):
    (k64, n), (k32, n32) = wide[key], narrow[key]
    assert n == n32, key
    lo, hi = wilson(k64, n)
    p32 = k32 / n
    ok = lo <= p32 <= hi
    failed += not ok
    same += k32 == k64
    margin.append((min(p32 - lo, hi - p32) / (hi - lo), key, k64, k32, n, lo, hi))
    print(f"| {key[0]} | {key[1]} | {key[2]} | {key[3]} | {100 * k64 / n:.1f} | {100 * p32:.1f} "
          f"| {100 * lo:.1f} to {100 * hi:.1f} | {'PASS' if ok else 'FAIL'} |")
total64 = sum(v[0] for v in wide.values())
total32 = sum(v[0] for v in narrow.values())
episodes = sum(v[1] for v in wide.values())
print()
print(f"{len(wide)} cells, {episodes} episodes: {len(wide) - failed} PASS, {failed} FAIL; "
      f"{same} cells with the same count; successes f64 {total64}, f32 {total32}")
print("closest to the interval's edge (share of its width left on the nearer side):")
for m, key, k64, k32, n, lo, hi in sorted(margin)[:5]:
    print(f"  {' / '.join(key)}: f64 {k64}/{n}, f32 {k32}/{n}, interval {100 * lo:.1f} to {100 * hi:.1f} %, {m:.2f}")
sys.exit(1 if failed else 0)
PY

#!/usr/bin/env bash
# How long `bugnav run` takes to run a 300 s episode and write its files (trajectory.csv
# with the ray columns, replay.html, run.svg, summary.json): the wall time of the whole
# process, 30 runs each into a fresh folder and 30 with --force over the run before
# (median and min), on disk and in tmpfs, and the instructions of one
# run counted by callgrind (repeatable whatever the machine's load), with the share of
# the simulation and of each file's writing. It prints figures and asserts nothing.
# Usage: bash bench/run_output.sh   (callgrind figures need valgrind; honours CARGO_TARGET_DIR)
#        BUGNAV_BIN=path/to/bugnav bash bench/run_output.sh   (measures that binary, say an
#        older build to compare with, instead of building this tree's)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${BUGNAV_BIN:-}
[ -n "$bin" ] || bin=$(cargo build --release --locked -p bugnav-cli --bin bugnav --message-format=json 2>/dev/null |
  python3 -c 'import json,sys
for l in sys.stdin:
    m = json.loads(l)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == "bugnav" and m.get("executable"):
        print(m["executable"])') || true
[ -x "$bin" ] || { echo "bench/run_output.sh: the release build failed" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
args=(run --map examples/maps/mirrored_g.toml --algo wf)

echo "bugnav run ${args[*]:1} ($(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg))"
wall() { # wall WHAT OUT: 30 runs, each into a fresh folder under OUT, then 30 with --force
  # into one folder, over the files of the run before (replacing a file costs the kernel
  # its old blocks and pages: some 0.6 ms for a 1 MB trajectory)
  python3 - "$1" "$bin" "$2" "${args[@]}" <<'EOF'
import os, statistics, subprocess, sys, time
what, binary, out, args = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
def timed(cmd):
    start = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return (time.perf_counter() - start) * 1000
subprocess.run([binary, *args, "--out", os.path.join(out, "warm")], check=True,
               stdout=subprocess.DEVNULL)  # warm the caches
for mode in ("a fresh folder each", "--force over the run before"):
    if mode.startswith("a fresh"):
        times = [timed([binary, *args, "--out", os.path.join(out, f"run{k}")]) for k in range(30)]
    else:
        times = [timed([binary, *args, "--force", "--out", os.path.join(out, "again")])
                 for _ in range(30)]
    print(f"wall time, 30 runs, {what}, {mode}: median {statistics.median(times):.2f} ms, "
          f"min {min(times):.2f} ms")
EOF
}
wall "files in $(dirname "$tmp")" "$tmp/out"
# The files are synced to the disk (each file, and the folder before summary.json is
# renamed into place and after): on a busy disk that wait varies from run to run. In memory (tmpfs) a sync costs nothing, which
# leaves the process's own time.
if [ -d /dev/shm ] && [ -w /dev/shm ]; then
  shm=$(mktemp -d -p /dev/shm)
  trap 'rm -rf "$tmp" "$shm"' EXIT
  wall "files in /dev/shm (tmpfs: no disk syncs)" "$shm/out"
fi

if ! command -v valgrind >/dev/null; then
  echo "instructions: valgrind is not installed"
  exit 0
fi
valgrind --tool=callgrind --callgrind-out-file="$tmp/cg" "$bin" "${args[@]}" --out "$tmp/cg-out" \
  >/dev/null 2>&1
callgrind_annotate --inclusive=yes "$tmp/cg" 2>/dev/null | python3 -c '
import re, sys
incl = {}
for line in sys.stdin:
    m = re.match(r"\s*([\d,]+)\s+\([^)]*\)\s+(?:\*\s+)?\S*?:(.*?) \[", line)
    if m:
        incl.setdefault(m.group(2), int(m.group(1).replace(",", "")))
    m = re.match(r"\s*([\d,]+)\s+\([^)]*\)\s+PROGRAM TOTALS", line)
    if m:
        incl["TOTAL"] = int(m.group(1).replace(",", ""))
total = incl["TOTAL"]
def get(name):
    return incl.get(name)
episode = get("bugnav_sim::episode::episode")
observer = (get("bugnav_study::output::stream_trajectory_beside::{{closure}}::{{closure}}")
            or get("bugnav_study::output::stream_trajectory_beside::{{closure}}")
            or get("bugnav_study::output::stream_trajectory_unsynced::{{closure}}")
            or get("bugnav_study::output::stream_trajectory_with_rays::{{closure}}"))
parts = [
    ("simulation (the episode, less its observer)",
     episode - observer if episode is not None and observer is not None else None),
    ("trajectory.csv rows (on their own thread)",
     get("bugnav_study::output::Rows::push") or get("bugnav_study::output::TrajectorySink::push")),
    # Its floats: zmij and the layout (before zmij: float_field, through Display).
    ("  of which their floats",
     get("bugnav_study::numtext::push_float_field") or get("bugnav_study::output::float_field")),
    ("replay.html", get("bugnav_viz::replay::Replay::render")),
    ("run.svg", get("bugnav_cli::run::PictureData::render")),
]
print(f"instructions, one run (callgrind): {total:,}")
for name, n in parts:
    if n is None:
        print(f"  {name}: not found (inlined?)")
    else:
        print(f"  {name}: {n:,} ({100 * n / total:.1f} %)")
'

#!/usr/bin/env bash
# What each behaviour costs on a Cortex-M4F (thumbv7em-none-eabihf; docs/embedded.md,
# "Footprint"): the size of its state; the code (.text) and constants (.rodata) it adds
# to a firmware that links it alone, at opt-level z and 3; the most stack one step takes
# (the stack below the step's call painted before each step);
# the instructions per step, mean and worst, under QEMU's mps2-an386 with
# `-icount shift=6` (deterministic: the same counts on a loaded machine); and each
# build's largest stack frame, the function and its bytes, read from the disassembly
# (bench/stack_frames.py; the harness's `main`, which holds the episodes' buffers, is
# left out); and beside the M4F's the same steps' instructions on this machine (x86-64),
# mean and worst, counted by callgrind (the same episodes stepped the same way by
# crates/bugnav-ffi/examples/step_counts.rs, one callgrind dump per step). Last, the same
# figures as the README's table ("On a microcontroller") in Markdown.
#
# Each behaviour is built into firmware/src/bin/footprint.rs alone (BUGNAV_ONLY=name),
# and a build with no behaviour (the same harness) is subtracted. The steps are those of
# the C test's nine episodes, recorded in the simulator first, each behaviour on the
# episodes of its robot (the seven of the paper's robot, or the two of the ring robot).
#
# Usage: bash bench/footprint.sh   (needs qemu-system-arm, arm-none-eabi-objdump and
# valgrind, i.e. Debian's qemu-system-arm, binutils-arm-none-eabi and valgrind; 50
# firmware builds, ~10 min)
#
# Environment: BUGNAV_FEATURES, features of the firmware crate to build with (`f32`: the
# controllers compute in single precision, bugnav_core::real; default none);
# BUGNAV_FOOTPRINT_ONLY, the behaviours to measure, separated by spaces (default all;
# the baseline and the build of every behaviour are always made).
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
need_valgrind bench/footprint.sh
command -v qemu-system-arm > /dev/null || { echo "bench/footprint.sh: qemu-system-arm is not installed" >&2; exit 1; }
command -v arm-none-eabi-objdump > /dev/null || { echo "bench/footprint.sh: arm-none-eabi-objdump is not installed (binutils-arm-none-eabi)" >&2; exit 1; }
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cargo run --locked --quiet -p bugnav-ffi --example record -- --long "$work/episodes.bin" > /dev/null
export BUGNAV_EPISODES="$work/episodes.bin"
# The built-in behaviours, as the C header numbers them.
algorithms=$(sed -n 's/^\/\*\* The behaviour registered as "\(.*\)"\. \*\/$/\1/p' crates/bugnav-ffi/include/bugnav.h)
[ -n "$algorithms" ] || { echo "bench/footprint.sh: no behaviour found in bugnav.h" >&2; exit 1; }
algorithms=${BUGNAV_FOOTPRINT_ONLY:-$algorithms}
features=()
[ -n "${BUGNAV_FEATURES:-}" ] && features=(--features "$BUGNAV_FEATURES")

# sections ELF: the sizes of .text and .rodata, bytes (an ELF32 little-endian's
# section headers, read directly: no size tool needed).
sections() {
  python3 - "$1" <<'PY'
import struct, sys
d = open(sys.argv[1], "rb").read()
shoff, = struct.unpack_from("<I", d, 0x20)
shentsize, shnum, shstrndx = struct.unpack_from("<HHH", d, 0x2E)
def sh(i):
    return struct.unpack_from("<IIIIIIIIII", d, shoff + i * shentsize)
names = sh(shstrndx)[4]
size = {}
for i in range(shnum):
    name_off, _, _, _, _, sz, *_ = sh(i)
    end = d.index(b"\0", names + name_off)
    size[d[names + name_off:end].decode()] = sz
print(size.get(".text", 0), size.get(".rodata", 0))
PY
}

# build PROFILE ONLY: builds the footprint program and prints its ELF's path.
build() {
  (cd firmware && BUGNAV_ONLY="$2" cargo build --locked --quiet --profile "$1" --bin footprint "${features[@]}")
  echo "$CARGO_TARGET_DIR/thumbv7em-none-eabihf/$1/footprint"
}

# frame ELF: the largest stack frame of ELF's functions but the harness's entry,
# "BYTES<tab>NAME".
frame() {
  python3 bench/stack_frames.py --exclude '__cortex_m_rt_main$' "$1" |
    sed -n 's/^largest frame: \([0-9]*\) \(.*\)$/\1\t\2/p'
}

run() {
  timeout 600 qemu-system-arm -machine mps2-an386 -nographic -icount shift=6 \
    -semihosting-config enable=on,target=native -kernel "$1"
}

for only in "" all $algorithms; do
  name=${only:-baseline}
  elf_z=$(build size "$only")
  z=$(sections "$elf_z")
  frame_z=$(frame "$elf_z")
  elf=$(build release "$only")
  o3=$(sections "$elf")
  echo "size $name $z $o3" >> "$work/sizes"
  printf '%s\t%s\t%s\n' "$name" "$frame_z" "$(frame "$elf")" >> "$work/frames"
  [ "$only" = all ] || run "$elf" >> "$work/runs"
done

# The same steps on this machine, each counted on its own by callgrind.
cargo build --locked --quiet --release -p bugnav-ffi --example step_counts "${features[@]}"
host="$CARGO_TARGET_DIR/release/examples/step_counts"
for name in $algorithms; do
  valgrind --tool=callgrind --callgrind-out-file="$work/cg" --zero-before='step_counts::step_of' \
    --dump-after='step_counts::step_of' --combine-dumps=yes --compress-strings=yes --compress-pos=yes \
    "$host" "$work/episodes.bin" "$name" > "$work/host-steps" 2> /dev/null
  python3 - "$name" "$work/cg" "$work/host-steps" >> "$work/x86" <<'PY'
import sys
name, cg, printed = sys.argv[1:]
counts, step = [], False
for line in open(cg):
    if line.startswith("desc: Trigger:"):
        step = "--dump-after=" in line
    elif line.startswith("summary:") and step:
        counts.append(int(line.split()[1]))
steps = int(open(printed).read().split("steps=")[1])
if len(counts) != steps:
    sys.exit(f"bench/footprint.sh: {name}: {len(counts)} callgrind dumps for {steps} steps")
print(name, sum(counts) / steps, max(counts))
PY
done

python3 - "$work/sizes" "$work/runs" "$work/frames" "$work/x86" <<'PY'
import sys
sizes = {}
for line in open(sys.argv[1]):
    _, name, tz, rz, t3, r3 = line.split()
    sizes[name] = tuple(map(int, (tz, rz, t3, r3)))
runs = {}
calibration = None
for line in open(sys.argv[2]):
    f = dict(kv.split("=") for kv in line.split()[1:])
    if line.startswith("calibration"):
        calibration = (int(f["insns"]), int(f["ticks"]))
    else:
        runs[(f["algorithm"], f["ring"])] = f
# Timer ticks per instruction, measured on a loop of known length (the harness's own
# two timer reads subtracted); -icount shift=6 and the 25 MHz clock make it 64 / 40.
b0 = runs[("baseline", "0")]
harness0 = int(b0["ticks_total"]) / int(b0["steps"])
PER_INSN = (calibration[1] - harness0) / calibration[0]
if abs(PER_INSN - 1.6) > 0.01:
    sys.exit(f"bench/footprint.sh: {PER_INSN:.4f} timer ticks per instruction, not 1.6: is -icount in effect?")
x86 = {}
for line in open(sys.argv[4]):
    name, mean, worst = line.split()
    x86[name] = (float(mean), int(worst))
base = sizes["baseline"]
print(f"calibration: {calibration[0]} instructions took {calibration[1]} timer ticks ({PER_INSN:.4f} per instruction)")
print(f"baseline firmware (harness, no behaviour): .text {base[0]} / {base[2]} bytes at opt-level z / 3, "
      f".rodata {base[1]} / {base[3]}")
print(f"every behaviour linked (run-time choice): .text +{sizes['all'][0] - base[0]} / +{sizes['all'][2] - base[2]}, "
      f".rodata +{sizes['all'][1] - base[1]} / +{sizes['all'][3] - base[3]}")
print()
print(f"{'behaviour':<16} {'state':>5} {'.text z':>8} {'.rodata z':>9} {'.text 3':>8} {'.rodata 3':>9} "
      f"{'stack':>6} {'steps':>6} {'insn/step':>9} {'worst':>7} {'x86 mean':>8} {'x86 worst':>9}")
rows = []
for name, s in sizes.items():
    if name in ("baseline", "all"):
        continue
    r = next(v for (n, _), v in runs.items() if n == name)
    b = runs[("baseline", r["ring"])]
    steps = int(r["steps"])
    harness = int(b["ticks_total"]) / int(b["steps"])
    mean = (int(r["ticks_total"]) / steps - harness) / PER_INSN
    worst = (int(r["ticks_worst"]) - harness) / PER_INSN
    stack = int(r["stack"])
    rows.append((name, int(r["state"]), s[0] - base[0], s[1] - base[1], s[2] - base[2], s[3] - base[3], stack,
                 mean, worst, x86[name][0], x86[name][1]))
    print(f"{name:<16} {r['state']:>5} {s[0] - base[0]:>8} {s[1] - base[1]:>9} {s[2] - base[2]:>8} "
          f"{s[3] - base[3]:>9} {stack:>6} {steps:>6} {mean:>9.0f} {worst:>7.0f} {x86[name][0]:>8.0f} {x86[name][1]:>9}")
print()
print("state: size_of the behaviour on the target, bytes; .text, .rodata: bytes added to the baseline firmware;")
print("stack: the most stack one step took, from the stack pointer at its call; insn/step: instructions per")
print("control step, the harness's own (the timer reads, the loop) subtracted; worst: the longest step. Opt-level 3")
print("for stack and instructions.")
print("x86 mean, x86 worst: the same steps on this machine (release build), instructions counted by callgrind.")
print()
print("Largest stack frame of each build: bytes, function (the harness's main left out; * for 512 bytes or more)")
print(f"{'build':<16} {'z':>5}  {'function at z':<56} {'3':>5}  function at 3")
short = lambda f: f.replace("bugnav_core::", "").replace("controller::Controller", "Controller")
frames = {}
for line in open(sys.argv[3]):
    name, bz, fz, b3, f3 = line.rstrip("\n").split("\t")
    mark = lambda b: f"{b}{'*' if int(b) >= 512 else ' '}"
    print(f"{name:<16} {mark(bz):>6} {short(fz):<56} {mark(b3):>6} {short(f3)}")
    frames[name] = max(int(bz), int(b3))

# The README's table (section "On a microcontroller"), as it is pasted there.
n = lambda v: f"{round(v):,}".replace(",", " ")
print()
print("| behaviour | state (B) | .text / .rodata at `z` (B) | .text / .rodata at 3 (B) | stack (B) | largest frame (B) "
      "| M4F instructions per step, mean / worst | x86-64, mean / worst |")
print("|---|---:|---:|---:|---:|---:|---:|---:|")
for name, state, tz, rz, t3, r3, stack, mean, worst, xm, xw in rows:
    print(f"| `{name}` | {state} | {n(tz)} / {n(rz)} | {n(t3)} / {n(r3)} | {n(stack)} | {frames[name]} "
          f"| {n(mean)} / {n(worst)} | {n(xm)} / {n(xw)} |")
PY

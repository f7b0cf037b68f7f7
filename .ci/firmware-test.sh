#!/usr/bin/env bash
# The controllers on a Cortex-M4F give the host's results bit for bit (docs/embedded.md):
# episodes freshly recorded in the simulator (9 episodes, RANSAC, recognition failures,
# the ring robot) are embedded in the firmware (firmware/), which replays them through
# the C interface under QEMU's mps2-an386 board (a Cortex-M4 with an FPU) for every
# behaviour that runs on each robot; its result lines must equal those of the same
# replay on this machine, byte for byte, and every recorded behaviour must reproduce
# the simulator's commands. Installs qemu-system-arm if it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
# One target directory for the host and the firmware builds (the firmware is a
# workspace of its own, which would otherwise build in firmware/target).
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"
out="$CARGO_TARGET_DIR/firmware-test"
mkdir -p "$out"

if ! command -v qemu-system-arm > /dev/null; then
    apt-get update -qq > /dev/null
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq qemu-system-arm > /dev/null
fi
qemu-system-arm --version | sed -n 1p

echo "-- recording the episodes in the simulator"
cargo run --locked --quiet -p bugnav-ffi --example record -- --long "$out/episodes.bin"

echo "-- building the firmware (thumbv7em-none-eabihf, release)"
(cd firmware && BUGNAV_EPISODES="$out/episodes.bin" cargo build --locked --release --quiet --bin bugnav-firmware)
elf="$CARGO_TARGET_DIR/thumbv7em-none-eabihf/release/bugnav-firmware"

echo "-- the same replay on this machine"
cargo run --locked --quiet -p bugnav-ffi --example replay -- "$out/episodes.bin" > "$out/host.txt"

echo "-- the firmware under QEMU (mps2-an386)"
status=0
timeout 600 qemu-system-arm -machine mps2-an386 -nographic \
    -semihosting-config enable=on,target=native -kernel "$elf" \
    > "$out/qemu.txt" 2> "$out/qemu-stderr.txt" || status=$?
if [ "$status" -eq 124 ]; then
    echo "FAILED: the firmware did not finish within 600 s (a panic stops it in a loop)" >&2
    exit 1
fi
grep '^episode ' "$out/qemu.txt" > "$out/qemu-results.txt" || true
lines=$(wc -l < "$out/host.txt")
if [ "$lines" -eq 0 ] || ! cmp -s "$out/host.txt" "$out/qemu-results.txt"; then
    echo "FAILED: the firmware's results differ from the host's (< host, > firmware):" >&2
    diff "$out/host.txt" "$out/qemu-results.txt" | head -n 20 >&2 || true
    exit 1
fi
if [ "$status" -ne 0 ]; then
    echo "FAILED: the firmware exited with status $status:" >&2
    grep -E 'recording=differs|^done|^error|^panic' "$out/qemu.txt" | tail -n 20 >&2 || true
    cat "$out/qemu-stderr.txt" >&2
    exit 1
fi
reproduced=$(grep -c 'recording=equal' "$out/host.txt" || true)
episodes=$(sed -n 's/^done: \([0-9]*\) episodes.*/\1/p' "$out/qemu.txt")
if [ "$reproduced" != "$episodes" ]; then
    echo "FAILED: $reproduced of $episodes recordings reproduced" >&2
    exit 1
fi
deepest=$(sed -n 's/^stack .* bytes=\([0-9]*\)$/\1/p' "$out/qemu.txt" | sort -n | tail -n 1)
echo "firmware under QEMU: $lines result lines equal to the host's bit for bit;" \
    "$reproduced of $episodes recordings reproduced; deepest stack ${deepest} bytes"

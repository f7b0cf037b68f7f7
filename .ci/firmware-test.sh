#!/usr/bin/env bash
# The controllers on a Cortex-M4F give the host's results bit for bit (docs/embedded.md):
# episodes freshly recorded in the simulator (9 episodes, RANSAC, recognition failures,
# the ring robot) are embedded in the firmware (firmware/), which replays them through
# the C interface under QEMU's mps2-an386 board (a Cortex-M4 with an FPU) for every
# behaviour that runs on each robot; its result lines must equal those of the same
# replay on this machine, byte for byte, and every recorded behaviour must reproduce
# the simulator's commands; and all of it again with the controllers in single precision
# (the feature f32), recorded and replayed with them. Then the same from C: tests/c/m4f.c of bugnav-ffi, compiled
# with arm-none-eabi-gcc against bugnav.h and the bare-metal static library, replays the
# episodes under QEMU and must reproduce every recording bit for bit. Both programs must
# be free of libm's large-argument reduction (the core's sines are bugnav_core::trig),
# and no function of the replay firmware (in either precision) or of the footprint
# program at opt-level z and 3 may have a stack frame of 512 bytes or more (bench/stack_frames.py; the programs'
# own `main`, which holds the episodes' buffers, left out). Installs qemu-system-arm
# and gcc-arm-none-eabi if they are missing.
set -euo pipefail
cd "$(dirname "$0")/.."
# One target directory for the host and the firmware builds (the firmware is a
# workspace of its own, which would otherwise build in firmware/target).
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"
out="$CARGO_TARGET_DIR/firmware-test"
mkdir -p "$out"

if ! command -v qemu-system-arm > /dev/null || ! command -v arm-none-eabi-gcc > /dev/null; then
    apt-get update -qq > /dev/null
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
        qemu-system-arm gcc-arm-none-eabi > /dev/null
fi
qemu-system-arm --version | sed -n 1p
arm-none-eabi-gcc --version | sed -n 1p

# large_reduction ELF: true (naming what it found) if ELF links libm's rem_pio2, whose
# large-argument path rem_pio2_large (Payne-Hanek) the optimiser inlines into it, or the
# bits of 2/pi of that path's table.
large_reduction() {
    arm-none-eabi-nm -C "$1" | grep rem_pio2 >&2 ||
        LC_ALL=C grep -qaP '\x83\xf9\xa2\x00\x44\x4e\x6e\x00' "$1"
}

# replay_on_m4f TAG FEATURES...: records the episodes with the controllers built with
# FEATURES (none: the default double precision), replays them on this machine and in the
# firmware under QEMU, and fails unless both give the same lines and every recording is
# reproduced. Its files in $out carry TAG; $elf is the firmware and $episodes the number
# of episodes.
replay_on_m4f() {
    local tag=$1
    shift
    local features="$*"
    local what=${features:+ ($features)}
    echo "-- recording the episodes in the simulator$what"
    cargo run --locked --quiet -p bugnav-ffi $features --example record -- --long "$out/episodes$tag.bin"

    echo "-- building the firmware (thumbv7em-none-eabihf, release)$what"
    (cd firmware && BUGNAV_EPISODES="$out/episodes$tag.bin" cargo build --locked --release --quiet $features --bin bugnav-firmware)
    elf="$out/firmware$tag.elf"
    cp "$CARGO_TARGET_DIR/thumbv7em-none-eabihf/release/bugnav-firmware" "$elf"

    if large_reduction "$elf"; then echo "FAILED: the firmware links libm's large-argument reduction (rem_pio2_large and its 2/pi table): some sine or cosine calls libm instead of bugnav_core::trig" >&2; exit 1; fi

    echo "-- the same replay on this machine$what"
    cargo run --locked --quiet -p bugnav-ffi $features --example replay -- "$out/episodes$tag.bin" > "$out/host$tag.txt"

    echo "-- the firmware under QEMU (mps2-an386)$what"
    status=0
    timeout 600 qemu-system-arm -machine mps2-an386 -nographic \
        -semihosting-config enable=on,target=native -kernel "$elf" \
        > "$out/qemu$tag.txt" 2> "$out/qemu-stderr$tag.txt" || status=$?
    if [ "$status" -eq 124 ]; then
        echo "FAILED: the firmware did not finish within 600 s (a panic stops it in a loop)" >&2
        exit 1
    fi
    grep '^episode ' "$out/qemu$tag.txt" > "$out/qemu-results$tag.txt" || true
    lines=$(wc -l < "$out/host$tag.txt")
    if [ "$lines" -eq 0 ] || ! cmp -s "$out/host$tag.txt" "$out/qemu-results$tag.txt"; then
        echo "FAILED: the firmware's results differ from the host's (< host, > firmware):" >&2
        diff "$out/host$tag.txt" "$out/qemu-results$tag.txt" | head -n 20 >&2 || true
        exit 1
    fi
    if [ "$status" -ne 0 ]; then
        echo "FAILED: the firmware exited with status $status:" >&2
        grep -E 'recording=differs|^done|^error|^panic' "$out/qemu$tag.txt" | tail -n 20 >&2 || true
        cat "$out/qemu-stderr$tag.txt" >&2
        exit 1
    fi
    reproduced=$(grep -c 'recording=equal' "$out/host$tag.txt" || true)
    episodes=$(sed -n 's/^done: \([0-9]*\) episodes.*/\1/p' "$out/qemu$tag.txt")
    if [ "$reproduced" != "$episodes" ]; then
        echo "FAILED: $reproduced of $episodes recordings reproduced" >&2
        exit 1
    fi
    deepest=$(sed -n 's/^stack .* bytes=\([0-9]*\)$/\1/p' "$out/qemu$tag.txt" | sort -n | tail -n 1)
    echo "firmware under QEMU$what: $lines result lines equal to the host's bit for bit;" \
        "$reproduced of $episodes recordings reproduced; deepest stack ${deepest} bytes"
}

replay_on_m4f ""
default_elf=$elf
default_episodes=$episodes
echo "-- the same in single precision, the feature f32 (docs/embedded.md, \"Single precision\")"
replay_on_m4f -f32 --features f32
f32_elf=$elf
episodes=$default_episodes

echo "-- no stack frame of 512 bytes or more (the replay firmware, in double and single precision; the footprint program, every behaviour linked, at opt-level z and 3)"
for profile in size release; do
    (cd firmware && BUGNAV_ONLY=all BUGNAV_EPISODES="$out/episodes.bin" cargo build --locked --quiet --profile "$profile" --bin footprint)
    cp "$CARGO_TARGET_DIR/thumbv7em-none-eabihf/$profile/footprint" "$out/footprint-$profile.elf"
done
if ! python3 bench/stack_frames.py --limit 512 --exclude '__cortex_m_rt_main$' \
    "$default_elf" "$f32_elf" "$out/footprint-size.elf" "$out/footprint-release.elf"; then
    echo "FAILED: a stack frame of 512 bytes or more on the M4F (above; docs/embedded.md, \"Footprint\")" >&2
    exit 1
fi

echo "-- the C interface from C on the M4F (arm-none-eabi-gcc, the bare-metal static library)"
cargo build --locked --quiet --release -p bugnav-ffi --target thumbv7em-none-eabihf
arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -std=c11 -O2 \
    -ffreestanding -nostdlib -Wall -Wextra -Werror -pedantic -I crates/bugnav-ffi/include \
    -DEPISODES="\"$out/episodes.bin\"" crates/bugnav-ffi/tests/c/m4f.c \
    "$CARGO_TARGET_DIR/thumbv7em-none-eabihf/release/libbugnav_ffi.a" \
    -T crates/bugnav-ffi/tests/c/m4f.ld -Wl,--gc-sections -Wl,--no-warn-execstack -o "$out/m4f.elf"
if large_reduction "$out/m4f.elf"; then echo "FAILED: the C program links libm's large-argument reduction (rem_pio2_large and its 2/pi table): some sine or cosine calls libm instead of bugnav_core::trig" >&2; exit 1; fi
status=0
timeout 600 qemu-system-arm -machine mps2-an386 -nographic \
    -semihosting-config enable=on,target=native -kernel "$out/m4f.elf" \
    > "$out/c-qemu.txt" 2>&1 || status=$?
c_done=$(sed -n 's/^c done: \(.*\)$/\1/p' "$out/c-qemu.txt")
if [ "$status" -ne 0 ] || [ "$c_done" != "$episodes of $episodes recordings reproduced" ]; then
    echo "FAILED: the C program on the M4F (status $status):" >&2
    grep -v 'bit for bit$' "$out/c-qemu.txt" | tail -n 20 >&2 || true
    exit 1
fi
echo "C on the M4F under QEMU: $c_done, bit for bit"

#!/usr/bin/env python3
"""Fails if a function compiled for AVX also holds legacy SSE floating-point instructions.

An SSE (non-VEX) instruction among AVX ones stalls the CPU on the development machine:
one `libm::sqrt` (SSE2 assembly) in the ring scan's AVX build made it take 4.3 against
1.9 us a scan. The scans take their square roots from `bugnav_sim::geometry::norm`
instead; this check keeps it so.

Usage: python3 bench/avx_mixing.py BINARY...   (x86-64 executables; needs objdump)
Prints each function that uses ymm registers and what SSE instructions it holds; exits 1
if any, 0 otherwise (and says how many AVX functions it read, so that an empty check shows).
"""
import re
import subprocess
import sys

# Scalar and packed double/single arithmetic, moves, compares and conversions in their
# SSE form: the AVX forms start with a `v`.
LEGACY = re.compile(r"^(sqrt|mul|add|sub|div|min|max|cvt\w*|u?comi|movs|movap|movup|and|andn|or|xor|round)[sp][sd]\s")


def check(binary):
    text = subprocess.run(["objdump", "-d", "--no-show-raw-insn", "-C", binary],
                          capture_output=True, text=True, check=True).stdout
    functions, name = {}, None
    for line in text.splitlines():
        m = re.match(r"^[0-9a-f]+ <(.*)>:$", line)
        if m:
            name = m.group(1)
            functions[name] = []
        elif name and "\t" in line:
            functions[name].append(line.split("\t", 1)[1].strip())
    avx, bad = 0, []
    for f, instructions in functions.items():
        if not any("%ymm" in i for i in instructions):
            continue
        avx += 1
        legacy = [i for i in instructions if LEGACY.match(i) and "%xmm" in i]
        if legacy:
            bad.append((f, legacy))
    return avx, bad


def main():
    failed = False
    for binary in sys.argv[1:]:
        avx, bad = check(binary)
        for f, legacy in bad:
            print(f"{binary}: {f}: SSE among AVX: {', '.join(legacy[:4])}")
        print(f"{binary}: {avx} functions use AVX registers; {len(bad)} of them hold SSE instructions")
        failed |= bool(bad) or avx == 0
    sys.exit(1 if failed else 0)


main()

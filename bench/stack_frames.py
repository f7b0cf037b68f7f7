#!/usr/bin/env python3
"""The stack frame of every function of a Cortex-M (Thumb-2) ELF, read from its disassembly.

Usage: python3 bench/stack_frames.py [--top N] [--limit BYTES] [--exclude NAME]... ELF...

A function's frame is what it takes from the stack pointer itself: the registers its
prologue saves (`push`, `stmdb sp!`, `str rX, [sp, #-4]!`, `vpush`/`vstmdb sp!`: 4 bytes a
core or single-precision register, 8 a double one) plus the room it reserves for its locals
(`sub sp, #N`, `sub.w sp, sp, #N`, `subw`, or `sub sp, rX` with rX set by `movw`/`movt`).
The instructions are followed in address order from the function's symbol, sp's depth
tracked (an `add sp`, `pop`, `vpop` gives it back; `mov sp, r7` and `sub sp, r7, #N`
restore it from the frame pointer), and the frame is the deepest point. LLVM keeps one
prologue per function (shrink-wrapping may put it after an early exit, which this
follows), so that is the frame a call to the function adds, without its callees'.
Inlined code counts in its caller's frame, as it does on the target.

For each ELF it prints its largest frame, `largest frame: BYTES NAME`, and with --top N
the N largest (`frame: BYTES NAME`). With --limit it exits with status 1, naming them,
if any function not excluded (--exclude takes a regular expression searched in the
demangled name; repeatable) has a frame of BYTES or more. Functions of one name (the
instances of a generic function) count separately, under that name.
Needs arm-none-eabi-objdump (Debian's binutils-arm-none-eabi).
"""

import argparse
import re
import subprocess
import sys

SYMBOL = re.compile(r"^([0-9a-f]+) <(.+)>:$")
INSN = re.compile(r"^\s*[0-9a-f]+:\s+(\S+)\s*(.*?)\s*(?:@.*)?$")
IMM = r"#(-?(?:0x[0-9a-f]+|\d+))"
SUB_SP_IMM = re.compile(r"^sp, (?:sp, )?" + IMM + "$")
SUB_SP_REG = re.compile(r"^sp, (?:sp, )?(r\d+|sl|fp|ip|lr)$")
FROM_FP = re.compile(r"^sp, (r7|fp)(?:, " + IMM + ")?$")
SET_FP = re.compile(r"^(r7|fp), sp(?:, " + IMM + ")?$")
MOV_IMM = re.compile(r"^(r\d+|sl|fp|ip|lr), " + IMM + "$")
PUSH_ONE = re.compile(r"^(\S+), \[sp, #-(\d+)\]!$")
POP_ONE = re.compile(r"^(\S+), \[sp\], #(\d+)$")


def registers(operands):
    """Bytes of a register list such as `{r4, r5, r6, r7, lr}` or `{d8-d15}`."""
    inner = operands[operands.index("{") + 1 : operands.index("}")]
    total = 0
    for part in inner.split(","):
        part = part.strip()
        size = 8 if part.startswith("d") else 4
        if "-" in part:
            lo, hi = part.split("-")
            total += size * (int(hi[1:]) - int(lo[1:]) + 1)
        else:
            total += size
    return total


def number(text):
    return int(text, 0)


def frames(elf):
    """[(frame bytes, demangled function name)] of every function of ELF."""
    dis = subprocess.run(
        ["arm-none-eabi-objdump", "-d", "-C", "--no-show-raw-insn", elf],
        check=True, capture_output=True, text=True,
    ).stdout
    result = []
    name = None
    depth = deepest = 0
    fp_depth = 0
    constant = {}

    def close():
        if name is not None:
            result.append((deepest, name))

    for line in dis.splitlines():
        m = SYMBOL.match(line)
        if m:
            close()
            name = m.group(2)
            depth = deepest = fp_depth = 0
            constant = {}
            continue
        m = INSN.match(line)
        if not m or name is None:
            continue
        op, args = m.group(1), m.group(2)
        base = op.split(".")[0]
        if base in ("push", "vpush") or (base in ("stmdb", "stmfd", "vstmdb") and args.startswith("sp!")):
            depth += registers(args)
        elif base in ("pop", "vpop") or (base in ("ldmia", "ldm", "ldmfd", "vldmia") and args.startswith("sp!")):
            depth -= registers(args)
        elif base in ("str", "vstr") and PUSH_ONE.match(args):
            depth += int(PUSH_ONE.match(args).group(2))
        elif base in ("ldr", "vldr") and POP_ONE.match(args):
            depth -= int(POP_ONE.match(args).group(2))
        elif base in ("sub", "subw") and SUB_SP_IMM.match(args):
            depth += number(SUB_SP_IMM.match(args).group(1))
        elif base in ("add", "addw") and SUB_SP_IMM.match(args):
            depth -= number(SUB_SP_IMM.match(args).group(1))
        elif base == "sub" and SUB_SP_REG.match(args):
            depth += constant.get(SUB_SP_REG.match(args).group(1), 0)
        elif base == "add" and SUB_SP_REG.match(args):
            depth -= constant.get(SUB_SP_REG.match(args).group(1), 0)
        elif base in ("mov", "sub") and FROM_FP.match(args):
            depth = fp_depth + (number(FROM_FP.match(args).group(2) or "0") if base == "sub" else 0)
        elif base in ("mov", "add") and SET_FP.match(args):
            fp_depth = depth - number(SET_FP.match(args).group(2) or "0")
        elif base in ("movw", "mov") and MOV_IMM.match(args):
            reg, value = MOV_IMM.match(args).groups()
            constant[reg] = number(value)
        elif base == "movt" and MOV_IMM.match(args):
            reg, value = MOV_IMM.match(args).groups()
            constant[reg] = (constant.get(reg, 0) & 0xFFFF) | (number(value) << 16)
        deepest = max(deepest, depth)
    close()
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("elf", nargs="+")
    parser.add_argument("--top", type=int, default=1, help="print the N largest frames")
    parser.add_argument("--limit", type=int, help="fail on a frame of this many bytes or more")
    parser.add_argument("--exclude", action="append", default=[], metavar="REGEX",
                        help="leave out the functions whose name matches")
    args = parser.parse_args()
    failed = False
    for elf in args.elf:
        ranked = sorted(
            ((b, n) for b, n in frames(elf) if not any(re.search(e, n) for e in args.exclude)),
            reverse=True,
        )
        if not ranked:
            sys.exit(f"stack_frames.py: no function found in {elf}")
        where = f"  ({elf})" if len(args.elf) > 1 else ""
        print(f"largest frame: {ranked[0][0]} {ranked[0][1]}{where}")
        for b, n in ranked[1 : args.top]:
            print(f"frame: {b} {n}{where}")
        if args.limit is not None:
            for b, n in ranked:
                if b >= args.limit:
                    print(f"stack_frames.py: {elf}: {n} has a {b}-byte stack frame "
                          f"(limit: under {args.limit})", file=sys.stderr)
                    failed = True
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()

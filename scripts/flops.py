#!/usr/bin/env python3
"""Flops actually executed, and what the other instructions are, from two callgrind runs.

    flops.py SHORT LONG N [TOP]

SHORT and LONG are callgrind outputs (`--dump-instr=yes`) of the same program doing N and 2N
repetitions of the measured work, so that the set-up cancels in their difference. Every
executed instruction's mnemonic comes from `objdump -d` of the object it belongs to; an
addition, subtraction, multiplication, division, square root, min or max counts one flop per
lane (two for a packed double `pd` instruction, two for a fused multiply-add). Prints, per
repetition: the instructions, the flops, and the instructions by kind (floating-point
arithmetic; floating-point loads, stores, moves, shuffles and masks; the rest: integer,
address, compare, branch and call), then the TOP functions (default 15) by instructions with their flops.

This is what examples/floor.rs's flop count is checked against: the floor counts the flops an
evaluation must do; this counts the ones the code does, and how many instructions it spends
around each. Standard library only; needs objdump (binutils).
"""

import collections
import re
import subprocess
import sys

ARITH = re.compile(r"^v?(add|sub|mul|div|sqrt|max|min)(sd|pd)$")
FMA = re.compile(r"^vf(n?)m(add|sub)(132|213|231)(sd|pd)$")
MOVES = re.compile(
    r"^v?(mov(sd|apd|upd|hpd|lpd|q|d|ddup)|unpck[lh]pd|shufpd|blendv?pd|"
    r"permilpd|broadcastsd|insertf128|extractf128|xorpd|andpd|andnpd|orpd)$"
)


def flops_of(mnemonic):
    """Flops of one execution of an instruction (0 for anything but arithmetic)."""
    m = ARITH.match(mnemonic)
    if m:
        return 2 if m.group(2) == "pd" else 1
    m = FMA.match(mnemonic)
    if m:
        return 4 if m.group(4) == "pd" else 2
    return 0


def kind_of(mnemonic):
    """'arithmetic'; 'moves' (floating-point loads, stores, register moves, shuffles, sign and
    zero masks); or 'other' (integer, address, compare, branch, call)."""
    if flops_of(mnemonic):
        return "arithmetic"
    if MOVES.match(mnemonic):
        return "moves"
    return "other"


def parse_callgrind(lines):
    """Self instruction counts keyed by (object, function, address) from a callgrind output
    written with `--dump-instr=yes` (positions `instr` or `instr line`). The cost line after
    a `calls=` line is the call's inclusive cost and is skipped."""
    names = {}
    cost = collections.Counter()
    obj = fn = None
    addr = 0
    after_call = False
    for line in lines:
        line = line.rstrip("\n")
        if line.startswith("positions:") and "instr" not in line.split():
            raise ValueError("no instruction addresses: run callgrind with --dump-instr=yes")
        m = re.match(r"^(c?)(ob|fn|fl|fi|fe)=\((\d+)\)(?: (.*))?$", line)
        if m:
            called, key, ident, name = m.groups()
            key = "fl" if key in ("fl", "fi", "fe") else key
            if name is not None:
                names[(key, ident)] = name
            if not called and key == "ob":
                obj = names[(key, ident)]
            elif not called and key == "fn":
                fn = names[(key, ident)]
            continue
        if line.startswith("calls="):
            after_call = True
            continue
        if not line or not (line[0] in "+-*" or line.startswith("0x")):
            continue
        fields = line.split()
        pos = fields[0]
        if pos.startswith("+"):
            addr += int(pos[1:], 0)
        elif pos.startswith("-"):
            addr -= int(pos[1:], 0)
        elif pos != "*":
            addr = int(pos, 0)
        if after_call:
            after_call = False
            continue
        cost[(obj, fn, addr)] += int(fields[-1])
    return cost


def parse_objdump(text):
    """Mnemonic of every instruction address in `objdump -d` output."""
    out = {}
    for line in text.splitlines():
        m = re.match(r"^\s*([0-9a-f]+):\s+([a-z][a-z0-9.]*)", line)
        if m:
            out[int(m.group(1), 16)] = m.group(2)
    return out


def tally(short, long, n, mnemonics):
    """Per repetition: totals by kind, flops, and per-function (instructions, flops)."""
    kinds = collections.Counter()
    per_fn = collections.defaultdict(lambda: [0.0, 0.0])
    flops = 0.0
    for key, c in long.items():
        d = (c - short.get(key, 0)) / n
        if d == 0:
            continue
        obj, fn, addr = key
        mn = mnemonics.get(obj, {}).get(addr)
        if mn is None:
            kinds["unknown"] += d
            continue
        f = flops_of(mn) * d
        kinds[kind_of(mn)] += d
        flops += f
        name = re.sub(r"::h[0-9a-f]{16}$", "", fn or "?")
        per_fn[name][0] += d
        per_fn[name][1] += f
    return kinds, flops, per_fn


def main(argv):
    if len(argv) not in (4, 5):
        sys.exit(__doc__)
    with open(argv[1]) as f:
        short = parse_callgrind(f)
    with open(argv[2]) as f:
        long = parse_callgrind(f)
    n = float(argv[3])
    top = int(argv[4]) if len(argv) == 5 else 15
    mnemonics = {}
    for obj in {k[0] for k in long}:
        try:
            text = subprocess.run(
                ["objdump", "-d", "--no-show-raw-insn", obj],
                capture_output=True, text=True, check=True,
            ).stdout
        except (OSError, subprocess.CalledProcessError):
            continue
        mnemonics[obj] = parse_objdump(text)
    kinds, flops, per_fn = tally(short, long, n, mnemonics)
    total = sum(kinds.values())
    if kinds["unknown"] > 0.01 * total:
        sys.exit(
            f"{kinds['unknown'] / total:.0%} of the instructions are at addresses objdump does "
            "not list: was the program rebuilt after the runs?"
        )
    total -= kinds["unknown"]
    print(f"instructions: {total:.0f}; flops: {flops:.0f} ({total / flops:.2f} instructions a flop)")
    for k in ("arithmetic", "moves", "other"):
        print(f"  {k}: {kinds[k]:.0f} instructions ({100 * kinds[k] / total:.0f} %)")
    print()
    print("| function | instructions | flops | instructions a flop |")
    print("|---|---|---|---|")
    for name, (i, f) in sorted(per_fn.items(), key=lambda kv: -kv[1][0])[:top]:
        ratio = f"{i / f:.2f}" if f else "-"
        print(f"| `{name}` | {i:.0f} | {f:.0f} | {ratio} |")


if __name__ == "__main__":
    main(sys.argv)

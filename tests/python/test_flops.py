"""scripts/flops.py, the count of executed flops behind docs/performance.md: its callgrind and
objdump parsers and its accounting, on small inputs whose answers are known by hand."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("flops", ROOT / "scripts" / "flops.py")
flops = importlib.util.module_from_spec(spec)
spec.loader.exec_module(flops)

# Two functions of one object. In `f`: an instruction at 0x10 run 3 times, then +4 (0x14) 5
# times, the call at 0x14 (whose inclusive cost 100 must not count), then * (0x14 again) once
# more; in `g`: 0x20 twice, then -8 (0x18) once. Names are compressed as callgrind does.
CALLGRIND = """\
positions: instr line
events: Ir
ob=(1) /bin/x
fl=(1) x.rs
fn=(1) f::h0123456789abcdef
0x10 1 3
+4 2 5
cob=(1)
cfn=(2) g
calls=1 0x20 3
* 2 100
* 2 1
fn=(2)
0x20 3 2
-8 +1 1
"""

OBJDUMP = """\
/bin/x:     file format elf64-x86-64

0000000000000010 <f>:
  10:\tmulpd  %xmm1,%xmm0
  14:\tcall   20 <g>
  18:\tvfmadd213sd %xmm2,%xmm1,%xmm0
  20:\tmovapd %xmm0,%xmm1
"""


def test_callgrind_costs_are_self_costs_at_their_addresses():
    cost = flops.parse_callgrind(CALLGRIND.splitlines())
    assert cost == {
        ("/bin/x", "f::h0123456789abcdef", 0x10): 3,
        ("/bin/x", "f::h0123456789abcdef", 0x14): 6,
        ("/bin/x", "g", 0x20): 2,
        ("/bin/x", "g", 0x18): 1,
    }


def test_mnemonics_flops_and_kinds():
    assert flops.parse_objdump(OBJDUMP) == {
        0x10: "mulpd", 0x14: "call", 0x18: "vfmadd213sd", 0x20: "movapd",
    }
    assert [flops.flops_of(m) for m in ("addsd", "mulpd", "vdivsd", "vfmadd231pd", "vfnmsub132sd", "movsd", "ucomisd")] == [1, 2, 1, 4, 2, 0, 0]
    assert [flops.kind_of(m) for m in ("subpd", "movupd", "unpcklpd", "xorpd", "cmp", "jne", "ucomisd")] == [
        "arithmetic", "moves", "moves", "moves", "other", "other", "other",
    ]


def test_the_difference_of_two_runs_is_counted_per_repetition():
    short = flops.parse_callgrind(CALLGRIND.splitlines())
    # The long run did everything twice over (N = 1 more repetition's worth: 2N - N).
    long = {k: 2 * v for k, v in short.items()}
    kinds, total_flops, per_fn = flops.tally(short, long, 1.0, {"/bin/x": flops.parse_objdump(OBJDUMP)})
    # 3 mulpd (2 flops each), 1 fma (2 flops): 8 flops; 6 calls and 2 moves besides.
    assert total_flops == 8
    assert kinds == {"arithmetic": 4, "other": 6, "moves": 2}
    assert dict(per_fn) == {"f": [9.0, 6.0], "g": [3.0, 2.0]}


def test_a_run_without_instruction_addresses_is_refused():
    import pytest

    with pytest.raises(ValueError, match="--dump-instr=yes"):
        flops.parse_callgrind(["positions: line", "events: Ir", "fn=(1) f", "15 3"])

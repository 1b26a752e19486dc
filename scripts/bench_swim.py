#!/usr/bin/env python3
"""What a model second of swimming costs through the compiled master, against the fin library
alone: wall times of `lamfin-swim target/ssp/swim.ssp --set fin.k_A=K --t-end T --run-to-end`
(servo, fin and hull FMUs stepped at 1 ms) and `lamfin run --ei-gfcm2 31.4 --k-a K --t-end T` (the
same film, fin and servo in the library, still water), for a short and a long horizon,
interleaved, the median of --repeat runs each. The cost per model second is the difference of
the two horizons' medians over the difference of the horizons, so that start-up (unpacking and
loading the FMUs, ~40 ms) drops out; the ratio of the two is the figure docs/performance.md
quotes (issue goal: at most 1.3). Expects target/release/lamfin, target/release/lamfin-swim and
target/ssp/swim.ssp (scripts/bench.sh builds them; or scripts/swim.sh once). Standard library
only.

K, the added-mass factor of the outer water, is 0 on both sides by default (--k-a), although
the parameter set swims with k_A = 1: the drag-only fin swims slowly (59 mm/s) and moves much as
in still water, so both commands do the same work and the ratio is the master's overhead. With
k_A = 1 the swimming fin (at 0.27 m/s) and the still-water one move differently, and the ratio
compares two different runs.

--instructions counts instructions instead (valgrind's callgrind, one run of each: the measure
that a shared machine's noise does not move; some 50 times slower than the run).

    python3 scripts/bench_swim.py [--repeat 7] [--short 2] [--long 20] [--instructions] [--k-a 0]
"""

import argparse
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RELEASE = ROOT / "target" / "release"


def commands(t_end, k_a=0.0):
    return {
        "swim (lamfin-swim)": [str(RELEASE / "lamfin-swim"), str(ROOT / "target" / "ssp" / "swim.ssp"),
                               f"--set=fin.k_A={k_a!r}", f"--t-end={t_end}", "--run-to-end"],
        "fin alone (lamfin run)": [str(RELEASE / "lamfin"), "run", "--ei-gfcm2", "31.4", f"--k-a={k_a!r}",
                                   f"--t-end={t_end}"],
    }


def wall(cmd):
    start = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def instructions(cmd):
    """Instructions the command executes (callgrind's total)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", *cmd], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return int(re.search(r"^summary: (\d+)", out.read_text(), re.M).group(1))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--repeat", type=int, default=7, help="runs of each command (default: %(default)s)")
    p.add_argument("--short", type=float, default=2.0, help="short horizon [s] (default: %(default)s)")
    p.add_argument("--long", type=float, default=20.0, help="long horizon [s] (default: %(default)s)")
    p.add_argument("--instructions", action="store_true", help="count instructions (valgrind) instead of timing")
    p.add_argument("--k-a", type=float, default=0.0,
                   help="the fin's added-mass factor k_A on both sides (default: %(default)s, the drag-only fin)")
    args = p.parse_args(argv)
    if args.instructions and shutil.which("valgrind") is None:
        p.error("--instructions needs valgrind (Debian: apt-get install valgrind)")
    if not args.long > args.short >= 1.0:
        p.error("--long must exceed --short, and --short hold two stroke cycles (1 s)")
    for path in (RELEASE / "lamfin-swim", RELEASE / "lamfin", ROOT / "target" / "ssp" / "swim.ssp"):
        if not path.exists():
            print(f"bench_swim.py: {path} is missing: run scripts/swim.sh --t-end 2 once (it builds all three)",
                  file=sys.stderr)
            return 2
    times = {}
    for _ in range(1 if args.instructions else args.repeat):
        for t_end in (args.short, args.long):
            for name, cmd in commands(t_end, args.k_a).items():
                measure = instructions(cmd) if args.instructions else wall(cmd)
                times.setdefault((name, t_end), []).append(measure)
    span = args.long - args.short
    what = "instructions [1e6]" if args.instructions else f"wall time, median of {args.repeat} [s]"
    print(f"k_A = {args.k_a:g} on both sides")
    print(f"{what:<28}{args.short:>6g} s{args.long:>6g} s   per model second")
    per = {}
    for name in commands(0):
        short, long = (statistics.median(times[(name, t)]) for t in (args.short, args.long))
        per[name] = (long - short) / span
        if args.instructions:
            print(f"{name:<28}{short / 1e6:>8.0f}{long / 1e6:>8.0f}{per[name] / 1e6:>12.1f} M")
        else:
            print(f"{name:<28}{short:>8.3f}{long:>8.3f}{per[name] * 1e3:>12.1f} ms")
    swim_cost, fin_cost = per.values()
    print(f"ratio swim / fin alone, per model second: {swim_cost / fin_cost:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

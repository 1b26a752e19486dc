#!/usr/bin/env python3
"""Prints the benchmark table from criterion's results (run `cargo bench --bench model` first;
`scripts/bench.sh` does both).

Table 1: one derivative evaluation, one RK-Gill step and 10 s of the chapter's experiment for
film refinements m = 1..16, as criterion's median, with the ratio to m = 1 and the
real-time factor (simulated seconds per wall-clock second) of the 10 s run.
"""

import json
import os
import platform
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CRITERION = os.path.join(ROOT, "target", "criterion")
REFINEMENTS = [1, 2, 4, 8, 16]


def median_ns(group, m):
    path = os.path.join(CRITERION, group, str(m), "new", "estimates.json")
    try:
        with open(path) as f:
            return json.load(f)["median"]["point_estimate"]
    except FileNotFoundError:
        return None


def fmt_time(ns):
    if ns is None:
        return "-"
    if ns < 1e3:
        return f"{ns:.0f} ns"
    if ns < 1e6:
        return f"{ns / 1e3:.2f} us"
    if ns < 1e9:
        return f"{ns / 1e6:.2f} ms"
    return f"{ns / 1e9:.2f} s"


def cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def model_table():
    rows = []
    base = {g: median_ns(g, 1) for g in ("evaluation", "rk_gill_step", "experiment_10s")}
    if base["evaluation"] is None:
        sys.exit("no criterion results: run `cargo bench --bench model` first")
    print(f"Machine: {cpu_name()}, {os.cpu_count()} cores; criterion medians.")
    print()
    print("| m | joints | evaluation | ratio | RK-Gill step | ratio | 10 s experiment | ratio | real-time factor |")
    print("|---|---|---|---|---|---|---|---|---|")
    for m in REFINEMENTS:
        ev, st, ex = (median_ns(g, m) for g in ("evaluation", "rk_gill_step", "experiment_10s"))

        def ratio(v, g):
            return f"{v / base[g]:.1f}x" if v is not None and base[g] else "-"

        rtf = f"{10.0 / (ex * 1e-9):.0f}x" if ex else "-"
        print(
            f"| {m} | {40 * m + 1} | {fmt_time(ev)} | {ratio(ev, 'evaluation')} | {fmt_time(st)} | "
            f"{ratio(st, 'rk_gill_step')} | {fmt_time(ex)} | {ratio(ex, 'experiment_10s')} | {rtf} |"
        )
        rows.append((m, ev, st, ex))
    return rows


if __name__ == "__main__":
    model_table()

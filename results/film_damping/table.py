#!/usr/bin/env python3
"""Per-seed outcomes of tape across a raised crease: before (the lift-drag world), A and B.

Usage: python3 results/film_damping/table.py   (from the repository root)
"""
import collections
import glob
import re

DIR = "results/film_damping/"


def outcomes(paths):
    out = {}
    for path in paths:
        for line in open(path):
            m = re.match(r"seed (\d+) crease/tape: (\w+)", line)
            if m:
                out[int(m.group(1))] = m.group(2)
    return out


runs = {
    "before (lift drag, c 0.0005 / 0.00034375 in the lift)": outcomes([DIR + "before_crease_tape_verbose.log"]),
    "A: c = 0.0005 N s/m": outcomes([DIR + "crease_tape_c0.0005_verbose.log"]),
    "B: c = 0.00034375 N s/m": outcomes(sorted(glob.glob(DIR + "crease_tape_c0.00034375*_verbose.log"))),
}
seeds = sorted(set().union(*[set(r) for r in runs.values()]))
print("| seed | " + " | ".join(runs) + " |")
print("|---|" + "---|" * len(runs))
for s in seeds:
    print(f"| {s} | " + " | ".join(r.get(s, "-") for r in runs.values()) + " |")
# Totals over the seeds every run has.
common = sorted(set.intersection(*[set(r) for r in runs.values()]))
print(f"\nSeeds every run has: {common[0]}-{common[-1]} ({len(common)})" if common else "\nNo common seeds")
for name, r in runs.items():
    c = collections.Counter(r[s] for s in common)
    print(f"- {name}: " + ", ".join(f"{k} {v}" for k, v in sorted(c.items())))

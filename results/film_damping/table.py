#!/usr/bin/env python3
"""Per-seed pinch outcomes of the film-damping runs against the lift-drag world's calibration.

Usage (from the repository root): python3 results/film_damping/table.py
Prints the crease/tape table (before, A, B, C), totals, and for the other cells the seeds where
A's outcome differs from before's.
"""
import collections
import glob
import re

DIR = "results/film_damping/"


def outcomes(paths, cell=None):
    """{(cell, seed): outcome} from verbose calibration logs."""
    out = {}
    for path in paths:
        for line in open(path):
            m = re.match(r"seed (\d+) (\w+/\w+): (\w+)", line)
            if m and (cell is None or m.group(2) == cell):
                out[(m.group(2), int(m.group(1)))] = m.group(3)
    return out


before = outcomes([DIR + "before_verbose.log"])
crease = {
    "before (lift drag)": {k[1]: v for k, v in before.items() if k[0] == "crease/tape"},
    "A: c = 0.0005 N s/m": {k[1]: v for k, v in outcomes([DIR + "crease_tape_c0.0005_verbose.log"]).items()},
    "B: c = 0.00034375 N s/m": {
        k[1]: v for k, v in outcomes(sorted(glob.glob(DIR + "crease_tape_c0.00034375*_verbose.log"))).items()},
    "C: A, tape fold share 0.0184": {
        k[1]: v for k, v in outcomes([DIR + "crease_tape_c0.0005_share0.0184_verbose.log"]).items()},
}
seeds = sorted(set().union(*[set(r) for r in crease.values()]))
print("Tape across a raised crease, per seed:\n")
print("| seed | " + " | ".join(crease) + " |")
print("|---|" + "---|" * len(crease))
for s in seeds:
    print(f"| {s} | " + " | ".join(r.get(s, "-") for r in crease.values()) + " |")
print()
for name, r in crease.items():
    c = collections.Counter(r.values())
    print(f"- {name}, seeds {min(r)}-{max(r)}: " + ", ".join(f"{k} {v}" for k, v in sorted(c.items())))
    common = [s for s in r if s in crease["C: A, tape fold share 0.0184"] and s in crease["B: c = 0.00034375 N s/m"]]
    if common:
        c = collections.Counter(r[s] for s in common)
        print(f"  on seeds {min(common)}-{max(common)} (every run has them): " +
              ", ".join(f"{k} {v}" for k, v in sorted(c.items())))

other = outcomes(glob.glob(DIR + "other_cells_c0.0005_verbose.log"))
if other:
    print("\nOther cells, A against before (same settled states), per cell:")
    cells = sorted({k[0] for k in other})
    for cell in cells:
        keys = [k for k in other if k[0] == cell and k in before]
        diff = [(k[1], before[k], other[k]) for k in keys if before[k] != other[k]]
        a = collections.Counter(other[k] for k in keys)
        print(f"- {cell}: {len(keys)} seeds, A " + ", ".join(f"{k} {v}" for k, v in sorted(a.items())) +
              (f"; differs on {diff}" if diff else "; every outcome as before"))


def fisher(a, n1, b, n2):
    """Two-sided Fisher exact test of a/n1 against b/n2 (sum of tables no likelier than the one seen)."""
    from math import comb
    k_total, n_total = a + b, n1 + n2
    p = lambda k: comb(n1, k) * comb(n2, k_total - k) / comb(n_total, k_total)
    p0 = p(a)
    return sum(p(k) for k in range(max(0, k_total - n2), min(n1, k_total) + 1) if p(k) <= p0 * (1 + 1e-9))


def held(r):
    spots = [v for v in r.values() if v != "no_spot"]
    return sum(v == "success" for v in spots), len(spots)


print("\nFisher exact, two-sided, crease/tape held:")
ha, na = held(crease["A: c = 0.0005 N s/m"])
hb, nb = held(crease["before (lift drag)"])
print(f"- A {ha}/{na} against before {hb}/{nb}: p = {fisher(ha, na, hb, nb):.2f}")
# The paper's classical + tape on crumpled bags: 3 of 9 held, good choices similar to rubber's 4
# of 5, so about 7 of the 9 were good (crease) grasps, of which at most 3 held.
print(f"- A {ha}/{na} against the paper's at most 3 of about 7: p = {fisher(ha, na, 3, 7):.2f}")
print(f"- before {hb}/{nb} against the paper's at most 3 of about 7: p = {fisher(hb, nb, 3, 7):.2f}")

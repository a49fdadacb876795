#!/usr/bin/env python3
"""Success rates of several sweep folders on the same seeds, side by side, with paired tests.

Usage: scripts/seed_table.py [--seeds A-B] [--paired] [--ranges] NAME=DIR/trials.jsonl [NAME=...] ...

For each NAME (a label: the planner name alone cannot tell two models of `learned` apart) and each
planner, tips and bag in its records, restricted to seeds A..B (default: all): successes / trials,
the Wilson 95 % interval, unstable trials and the failure modes, as a markdown table (unstable
trials counted apart, as `summarize` does: in neither the trials nor the failure modes). With
`--paired`, for every two rows of the same tips and bag, the seeds that succeed in one row only and
the exact two-sided sign test on them (seeds present in both rows and stable in both). With
`--ranges` (each NAME a world, e.g. a parameter set of the consistent region, given with one file
or several): for every planner, tips and bag, its rate under each NAME and the range they span;
and for every two planners of the same tips and bag, the least margin of the first over the second across the NAMEs and whether
their ranges lie apart (the lowest rate of one above the highest of the other).
"""
import json
import math
import sys
from collections import Counter, defaultdict


def wilson(k, n, z=1.959964):
    if n == 0:
        return 0.0, 0.0
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def sign_test(a, b):
    """Exact two-sided binomial test of a successes against b at p = 1/2."""
    n = a + b
    if n == 0:
        return 1.0
    k = min(a, b)
    p = sum(math.comb(n, i) for i in range(k + 1)) / 2 ** n
    return min(1.0, 2 * p)


def stable_records(records):
    """One row's records less its unstable trials, which `summarize` (src/trials/stats.cpp)
    counts apart: neither trials nor failures."""
    return [r for r in records.values() if r["failure"] != "unstable"]


def count(records):
    """(successes, trials) of one row's records, unstable trials apart."""
    recs = stable_records(records)
    return sum(bool(r["success"]) for r in recs), len(recs)


def print_ranges(rows, names):
    cells = sorted({key[1:] for key in rows}, key=lambda c: (c[1], c[2], c[0]))
    print()
    print("| planner | tips | bag | " + " | ".join(names) + " | range |")
    print("|---|---|---|" + "---|" * len(names) + "---|")
    spans = {}
    for cell in cells:
        counts = [count(rows[(n,) + cell]) if (n,) + cell in rows else None for n in names]
        rates = [k / n for k, n in (c for c in counts if c) if n]
        text = [f"{c[0]} / {c[1]}" if c else "-" for c in counts]
        span = f"{100 * min(rates):.0f}-{100 * max(rates):.0f} %" if rates else "-"
        print(f"| {cell[0]} | {cell[1]} | {cell[2]} | " + " | ".join(text) + f" | {span} |")
        if all(c and c[1] for c in counts):
            spans[cell] = [k / n for k, n in counts]
    print()
    for a in spans:
        for b in spans:
            if a[0] >= b[0] or a[1:] != b[1:]:
                continue
            # The first is the one with the higher mean rate; a negative margin: the second is
            # above it in at least one world.
            first, second = (a, b) if sum(spans[a]) >= sum(spans[b]) else (b, a)
            margin = min(x - y for x, y in zip(spans[first], spans[second]))
            apart = min(spans[first]) > max(spans[second])
            print(f"{a[1]} {a[2]}: {first[0]} over {second[0]}: least margin {100 * margin:.0f} "
                  f"points across {len(names)} worlds; ranges apart: {'yes' if apart else 'no'}")


def main(argv):
    lo, hi, paired, ranges, inputs = None, None, False, False, []
    args = argv[1:]
    while args:
        a = args.pop(0)
        if a == "--seeds":
            lo, hi = (int(x) for x in args.pop(0).split("-"))
        elif a == "--paired":
            paired = True
        elif a == "--ranges":
            ranges = True
        elif "=" in a:
            inputs.append(a.split("=", 1))
        else:
            sys.exit(__doc__)
    if not inputs:
        sys.exit(__doc__)
    rows = defaultdict(dict)  # (name, planner, tips, bag) -> {seed: record}
    for name, path in inputs:
        for line in open(path):
            if not line.strip():
                continue
            r = json.loads(line)
            if lo is not None and not lo <= r["seed"] <= hi:
                continue
            rows[(name, r["planner"], r["tips"], r["bag"])][r["seed"]] = r
    print("| name | planner | tips | bag | successes / trials | rate | Wilson 95 % | unstable | failure modes |")
    print("|---|---|---|---|---|---|---|---|---|")
    for key in sorted(rows, key=lambda k: (k[2], k[3], k[0], k[1])):
        unstable = sum(r["failure"] == "unstable" for r in rows[key].values())
        recs = stable_records(rows[key])
        k, n = count(rows[key])
        modes = Counter(r["failure"] for r in recs if not r["success"])
        lo_ci, hi_ci = wilson(k, n)
        modes_s = ", ".join(f"{m} {c}" for m, c in modes.most_common()) or "-"
        rate = f"{100 * k / n:.0f} % | {100 * lo_ci:.0f}-{100 * hi_ci:.0f} %" if n else "- | -"
        print(f"| {key[0]} | {key[1]} | {key[2]} | {key[3]} | {k} / {n} | {rate} | {unstable} | {modes_s} |")
    if ranges:
        # A NAME given with several files is one world (its planners' records in separate folders).
        print_ranges(rows, list(dict.fromkeys(name for name, _ in inputs)))
    if not paired:
        return
    print()
    keys = sorted(rows, key=lambda k: (k[2], k[3], k[0], k[1]))
    for i, a in enumerate(keys):
        for b in keys[i + 1:]:
            if a[2:] != b[2:]:
                continue
            seeds = [s for s in rows[a] if s in rows[b] and rows[a][s]["failure"] != "unstable"
                     and rows[b][s]["failure"] != "unstable"]
            only_a = sum(bool(rows[a][s]["success"]) and not rows[b][s]["success"] for s in seeds)
            only_b = sum(bool(rows[b][s]["success"]) and not rows[a][s]["success"] for s in seeds)
            print(f"{a[2]} {a[3]}: {a[0]} ({a[1]}) vs {b[0]} ({b[1]}) on {len(seeds)} seeds: "
                  f"only the first {only_a}, only the second {only_b}, sign test p = {sign_test(only_a, only_b):.3g}")


if __name__ == "__main__":
    main(sys.argv)

#!/usr/bin/env python3
"""Where a sweep's grasps landed, and a paired crumpled-vs-flat comparison, from trials.jsonl.

Usage: scripts/landings.py DIR/trials.jsonl [...]

Per planner, tips and bag: for each ground-truth landing (`landed_on`), the successes and trials,
and the film height between the faces at the catch (`details.ridge_height_m`: min, median, max in
mm) for the successes and for the failures. Then, per planner and tips with both bags on the same
seeds, the seeds that succeed on one bag only and the exact two-sided sign test on them (unstable
trials left out with their seed).
"""
import json
import math
import statistics
import sys
from collections import defaultdict


def mm_stats(values):
    if not values:
        return "-"
    v = [1000 * x for x in values]
    return f"{min(v):.1f} / {statistics.median(v):.1f} / {max(v):.1f} mm"


def main(paths):
    recs = [json.loads(l) for p in paths for l in open(p) if l.strip()]
    cells = defaultdict(list)
    for r in recs:
        cells[(r["planner"], r["tips"], r["bag"], r["landed_on"])].append(r)
    print("planner tips bag landed_on: successes/trials, ridge min/median/max of successes | of failures")
    for (planner, tips, bag, landed), rs in sorted(cells.items()):
        ok = [r["details"].get("ridge_height_m", 0.0) for r in rs if r["success"]]
        bad = [r["details"].get("ridge_height_m", 0.0) for r in rs if not r["success"]]
        print(f"{planner} {tips} {bag} {landed}: {len(ok)}/{len(rs)}, {mm_stats(ok)} | {mm_stats(bad)}")
    by = {(r["planner"], r["tips"], r["bag"], r["seed"]): r for r in recs}
    for planner, tips in sorted({(r["planner"], r["tips"]) for r in recs}):
        seeds = sorted({s for (p, t, b, s) in by if (p, t) == (planner, tips)})
        pairs = [(by.get((planner, tips, "crumpled", s)), by.get((planner, tips, "flat", s))) for s in seeds]
        pairs = [(c, f) for c, f in pairs if c and f and "unstable" not in (c["failure"], f["failure"])]
        if not pairs:
            continue
        only_c = sum(c["success"] and not f["success"] for c, f in pairs)
        only_f = sum(f["success"] and not c["success"] for c, f in pairs)
        n, k = only_c + only_f, min(only_c, only_f)
        p = min(1.0, 2 * sum(math.comb(n, i) for i in range(k + 1)) / 2**n) if n else 1.0
        print(f"{planner} {tips}: {len(pairs)} paired seeds, only crumpled {only_c}, only flat {only_f}, "
              f"two-sided sign test p = {p:.3f}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])

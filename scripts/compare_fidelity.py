#!/usr/bin/env python3
"""Compare two sweeps' outcomes on the seeds both ran (pinch vs full fidelity).

Usage: scripts/compare_fidelity.py A/trials.jsonl B/trials.jsonl
Per file: successes / trials with the Wilson 95 % interval (unstable trials apart), failure modes and
the trial thread's CPU seconds (median, max; details.cpu_s) and wall seconds; then the paired
comparison on the common (planner, tips, bag, seed): agreements and the discordant pairs (only A
succeeded / only B succeeded), and whether each rate lies within the other's interval.
"""
import json
import math
import statistics
import sys
from collections import Counter


def wilson(k, n, z=1.959964):
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def load(path):
    rows = {}
    for line in open(path):
        if line.strip():
            r = json.loads(line)
            rows[(r["planner"], r["tips"], r["bag"], r["seed"])] = r
    return rows


a_path, b_path = sys.argv[1], sys.argv[2]
a, b = load(a_path), load(b_path)
common = sorted(set(a) & set(b))
print("common trials: %d (%s: %d, %s: %d)" % (len(common), a_path, len(a), b_path, len(b)))
rates = {}
for name, rows in ((a_path, a), (b_path, b)):
    sel = [rows[k] for k in common]
    stable = [r for r in sel if r["failure"] != "unstable"]
    k = sum(1 for r in stable if r["success"])
    lo, hi = wilson(k, len(stable))
    rates[name] = (k / max(1, len(stable)), lo, hi)
    cpu = [r["details"]["cpu_s"] for r in sel if "cpu_s" in r["details"]]
    wall = [r["wall_time_s"] for r in sel]
    modes = Counter(r["failure"] for r in sel if not r["success"])
    print("%s: %d / %d = %.0f %% (Wilson 95 %% %.0f-%.0f %%), unstable %d, failures %s" %
          (name, k, len(stable), 100 * k / max(1, len(stable)), 100 * lo, 100 * hi, len(sel) - len(stable), dict(modes)))
    if cpu:
        print("    cpu s per trial: median %.1f, max %.1f; wall s: median %.1f, max %.1f" %
              (statistics.median(cpu), max(cpu), statistics.median(wall), max(wall)))
both = sum(1 for k in common if a[k]["success"] and b[k]["success"])
neither = sum(1 for k in common if not a[k]["success"] and not b[k]["success"])
only_a = [k[3] for k in common if a[k]["success"] and not b[k]["success"]]
only_b = [k[3] for k in common if b[k]["success"] and not a[k]["success"]]
print("paired: both succeed %d, both fail %d, only %s: %d %s, only %s: %d %s" %
      (both, neither, a_path, len(only_a), only_a, b_path, len(only_b), only_b))
(ra, la, ha), (rb, lb, hb) = rates[a_path], rates[b_path]
print("rate of A within B's interval: %s; rate of B within A's interval: %s" %
      (lb <= ra <= hb, la <= rb <= ha))

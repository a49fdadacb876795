#!/usr/bin/env python3
"""Rebuild a calibration table (the JSON of `clearbag lab calibrate --json`) from --verbose logs.

Usage: scripts/calibration_table.py [--drop-incomplete] LOG [LOG ...] > table.json

Reads every per-pinch line ("seed S SPOT/TIPS: OUTCOME ridge R mm, ...") of the logs and counts
them per spot and tips, as run_calibration does: a bag without the spot is `no_spot` (printed as
"no_spot", or, in logs made before that fix, as "unstable ... sim 0.0 s, wall 0.0 s" without a
reason) and is not a trial; the median ridge is the upper median (sorted[n / 2]) of the trials'
ridges, here from the lines' 0.1 mm. A success whose line says "ball held" counts
in successes_through_ball too. Runs over disjoint seeds on the same physics (for example
`--seeds 8` and `--first-seed 8 --seeds 12`) merge into one table. Exit 1 with a message when a
(seed, spot, tips) occurs twice or a cell misses seeds that another cell has; with
--drop-incomplete such seeds (a run stopped within a seed) are left out instead, and named on stderr.
"""
import json
import re
import sys

LINE = re.compile(r"^seed (\d+) (\w+)/(\w+): (\w+) ridge ([-\d.]+) mm, .*sim ([\d.]+) s, wall ([\d.]+) s(.*)$")
SPOTS = ["flat", "crease", "edge", "ball"]
TIPS = ["rubber", "tape"]


def main(paths, drop_incomplete=False):
    pinches = {}
    for path in paths:
        for line in open(path):
            m = LINE.match(line.strip())
            if not m:
                continue
            seed, spot, tips, outcome = int(m[1]), m[2], m[3], m[4]
            ridge, sim_s, wall_s, rest = float(m[5]), float(m[6]), float(m[7]), m[8]
            if outcome == "unstable" and sim_s == 0.0 and wall_s == 0.0 and "(" not in rest:
                outcome = "no_spot"  # the old --verbose line of a bag without the spot
            key = (seed, spot, tips)
            if key in pinches:
                sys.exit(f"{path}: seed {seed} {spot}/{tips} occurs twice")
            pinches[key] = (outcome, ridge, ", ball held," in line)
    cells = sorted({(s, t) for _, s, t in pinches}, key=lambda c: (SPOTS.index(c[0]), TIPS.index(c[1])))
    seeds = sorted({k[0] for k in pinches})
    if drop_incomplete:
        partial = [s for s in seeds if any((s, c, t) not in pinches for c, t in cells)]
        if partial:
            print(f"left out incomplete seeds {partial}", file=sys.stderr)
        pinches = {k: v for k, v in pinches.items() if k[0] not in partial}
        seeds = [s for s in seeds if s not in partial]
    out = []
    for spot, tips in cells:
        mine = {k[0]: v for k, v in pinches.items() if k[1:] == (spot, tips)}
        if sorted(mine) != seeds:
            sys.exit(f"{spot}/{tips}: seeds {sorted(mine)} differ from the run's {seeds}")
        counts = {"success": 0, "unstable": 0, "slipped_closing": 0, "slipped_lifting": 0, "ball_only": 0,
                  "no_spot": 0}
        ridges = []
        through_ball = 0
        for outcome, ridge, ball_held in mine.values():
            counts[outcome] += 1
            through_ball += outcome == "success" and ball_held
            if outcome != "no_spot":
                ridges.append(ridge)
        ridges.sort()
        out.append({"spot": spot, "tips": tips, "trials": len(ridges), "successes": counts["success"],
                    "unstable": counts["unstable"], "slipped_closing": counts["slipped_closing"],
                    "slipped_lifting": counts["slipped_lifting"], "ball_only": counts["ball_only"],
                    "successes_through_ball": through_ball, "no_spot": counts["no_spot"], "median_ridge_mm": ridges[len(ridges) // 2] if ridges else 0.0,
                    "h_min_m": 0.004, "seeds": [seeds[0], seeds[-1]], "seed_list": seeds})
    json.dump(out, sys.stdout, indent=2)
    print()


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--drop-incomplete"]
    if not args:
        sys.exit(__doc__)
    main(args, drop_incomplete="--drop-incomplete" in sys.argv[1:])

#!/usr/bin/env python3
"""Which pinches of a `clearbag lab calibrate --verbose` log would catch a different set of film
particles with h_min scaled (0.75, 1.25)? A pinch whose catch set is unchanged replays bit for bit
(the simulation is deterministic and h_min enters only the catch), so only the others need a rerun
with --h-min-scale. Values printed with 0.1 mm resolution: within 0.1 mm of a threshold counts as
changed (conservative)."""
import re, sys
h_min = 4.0
rx = re.compile(r"seed (\d+) (\w+)/(\w+): (\w+) ridge ([-\d.]+) mm, fold ([-\d.]+) mm.*zone heights mm \[([^\]]*)\]")
for line in open(sys.argv[1]):
    m = rx.search(line)
    if not m: continue
    seed, spot, tips, outcome, ridge, fold, zone = m.groups()
    hs = [float(v) for v in zone.split()] + ([float(fold)] if float(fold) > 0 else [])
    for scale in (0.75, 1.25):
        lo, hi = sorted((h_min, scale * h_min))
        if any(lo - 0.1 <= h <= hi + 0.1 for h in hs):
            print(f"rerun: --h-min-scale {scale} --spots {spot} --tips {tips} --first-seed {seed} --seeds 1   (was {outcome}; heights {hs})")

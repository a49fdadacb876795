#!/usr/bin/env python3
"""The fastest DoF per run (WorldStatus::peak_speed), behind the figures in docs/sim.md "Stability".

Usage: scripts/peak_speeds.py FILE [...]

A FILE is a sweep's trials.jsonl (`details.peak_speed`; records without it
are counted as missing) or a `clearbag lab calibrate --verbose` log ("peak speed X at dof N"; no_spot lines are no pinch).
Prints, per FILE, the runs read, the median, the five fastest, and how many passed 4 and 5 m/s.
"""
import json
import re
import statistics
import sys

LOG = re.compile(r"peak speed ([\d.]+) at dof")


def speeds(path):
    out, missing = [], 0
    for line in open(path):
        line = line.strip()
        if not line:
            continue
        if line.startswith("{"):
            v = json.loads(line).get("details", {}).get("peak_speed")
            if v is None:
                missing += 1
            else:
                out.append(v)
        elif ": no_spot" not in line and (m := LOG.search(line)):  # a bag without the spot: no pinch
            out.append(float(m.group(1)))
    return out, missing


def main(paths):
    if not paths:
        print(__doc__)
        return 2
    for path in paths:
        v, missing = speeds(path)
        if not v:
            print(f"{path}: no peak speeds ({missing} records without one)")
            continue
        v.sort()
        print(f"{path}: {len(v)} runs ({missing} without a peak speed), median {statistics.median(v):.2f} m/s, "
              f"fastest {' '.join(f'{x:.2f}' for x in v[-5:])}, over 4 m/s {sum(x > 4 for x in v)}, "
              f"over 5 m/s {sum(x > 5 for x in v)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

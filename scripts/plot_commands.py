#!/usr/bin/env python3
"""Plot the joint velocity commands of a recorded dry run (or any run).

  scripts/plot_commands.py RUN.bag [--topic /clearbag/dry_run/joint_command] [--out commands.svg]

Reads intera_core_msgs/JointCommand messages from the bag (python3-rosbag; the message classes come
from the bag itself), writes an SVG with one line per joint (velocity [rad/s] against time [s]), and
prints per joint the peak |velocity|, its share of Sawyer's velocity limit, and the largest gap
between commands. Standard library + rosbag only (no matplotlib).
"""
import argparse
import json
import sys

# Sawyer's joint velocity limits [rad/s] (../shared/reference/sawyer.md).
LIMITS = {"right_j0": 1.74, "right_j1": 1.328, "right_j2": 1.957, "right_j3": 1.957,
          "right_j4": 3.485, "right_j5": 3.485, "right_j6": 4.545}
COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2"]


def read(bag_path, topic):
    import rosbag  # python3-rosbag
    t, rows, names = [], [], None
    with rosbag.Bag(bag_path) as bag:
        for _, msg, stamp in bag.read_messages(topics=[topic]):
            if names is None:
                names = list(msg.names)
            if list(msg.names) != names or len(msg.velocity) != len(names):
                continue
            t.append(stamp.to_sec())
            rows.append(list(msg.velocity))
    return names or [], t, rows


def svg(names, t, rows, path):
    w, h, m = 900, 420, 50
    t0, t1 = t[0], max(t[-1], t[0] + 1e-6)
    vmax = max(1e-6, max(abs(v) for r in rows for v in r))
    def x(s): return m + (s - t0) / (t1 - t0) * (w - 2 * m)
    def y(v): return h / 2 - v / vmax * (h / 2 - m)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}">',
           f'<line x1="{m}" y1="{h/2}" x2="{w-m}" y2="{h/2}" stroke="#888"/>',
           f'<text x="{m}" y="20" font-size="12">joint velocity commands, +-{vmax:.3f} rad/s, '
           f'{t1 - t0:.1f} s</text>']
    for j, name in enumerate(names):
        pts = " ".join(f"{x(s):.1f},{y(r[j]):.1f}" for s, r in zip(t, rows))
        out.append(f'<polyline fill="none" stroke="{COLOURS[j % 7]}" points="{pts}"/>')
        out.append(f'<text x="{w - m + 2}" y="{40 + 14 * j}" font-size="11" fill="{COLOURS[j % 7]}">{name}</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out))


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bag")
    ap.add_argument("--topic", default="/clearbag/dry_run/joint_command")
    ap.add_argument("--out", default="commands.svg")
    a = ap.parse_args(argv)
    names, t, rows = read(a.bag, a.topic)
    if not rows:
        print(f"{a.bag}: no JointCommand messages on {a.topic}", file=sys.stderr)
        return 2
    svg(names, t, rows, a.out)
    gaps = [b - a_ for a_, b in zip(t, t[1:])]
    summary = {"messages": len(rows), "duration_s": t[-1] - t[0],
               "max_gap_s": max(gaps) if gaps else 0.0, "svg": a.out, "joints": {}}
    for j, name in enumerate(names):
        peak = max(abs(r[j]) for r in rows)
        summary["joints"][name] = {"peak_rad_s": peak,
                                   "share_of_limit": peak / LIMITS[name] if name in LIMITS else None}
    print(json.dumps(summary, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

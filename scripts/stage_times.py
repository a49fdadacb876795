#!/usr/bin/env python3
"""Per-stage wall times of a sweep's trials.jsonl: one line per trial and the medians.

Usage: scripts/stage_times.py DIR/trials.jsonl [...]
Columns: wall (the whole trial), model (World), perceive (noise + planner + de-noiser), planner,
noise = perceive - planner - render, ik, execute (control cycles and physics), sim s executed,
and the trial thread's CPU seconds: cpu (the whole trial, details.cpu_s), p_cpu (perceive), x_cpu
(execute); nan in records made before they existed. On a loaded machine the CPU columns are the
one-core cost, the wall columns are not.
"""
import json
import statistics
import sys

for path in sys.argv[1:]:
    rows = [json.loads(l) for l in open(path) if l.strip()]
    cols = ["wall", "model", "perceive", "planner", "noise", "ik", "execute", "exec_sim", "cpu", "p_cpu", "x_cpu"]
    table = []
    print(path)
    print("  %-22s" % "trial" + "".join("%9s" % c for c in cols) + "   frames")
    for r in rows:
        d = r["details"]
        perc, plan, rend = d.get("perceive_wall_s", 0), d.get("planner_wall_s", 0), d.get("render_wall_s", 0)
        v = [r["wall_time_s"], d.get("model_wall_s", 0), perc, plan, perc - plan - rend, d.get("ik_wall_s", float("nan")),
             d.get("execute_wall_s", 0), d.get("execute_sim_s", 0), d.get("cpu_s", float("nan")),
             d.get("perceive_cpu_s", float("nan")), d.get("execute_cpu_s", float("nan"))]
        table.append(v)
        name = "%s/%s/%s/%d" % (r["planner"], r["tips"], r["bag"], r["seed"])
        print("  %-22s" % name + "".join("%9.2f" % x for x in v) + "   %d" % d.get("frames", 0))
    med = [statistics.median(c) for c in zip(*table)]
    print("  %-22s" % "median" + "".join("%9.2f" % x for x in med))

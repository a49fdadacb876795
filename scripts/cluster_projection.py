#!/usr/bin/env python3
"""Throughput of a sweep and the projected wall time of a bigger matrix on a cluster.

Usage: scripts/cluster_projection.py SWEEP_DIR [SWEEP_DIR ...] [--trials 10000] [--cores 8,64,512]
           [--cpus-per-task 1] [--tasks N] [--startup-s S] [--repeats 200] [--seed 1]

Reads every trials.jsonl in the folders (a sweep folder, or its shards/*), per fidelity:
  trials per CPU-hour = 3600 / mean(details.cpu_s)   (the trial's thread CPU: one core's cost)
  the one-time model build per process = model_cpu_s (else model_wall_s) of a folder's first
    record (a process's first trial compiles the MJCF) minus the median of the others
  the settled-state cache: median prepare_wall_s of trials that settled vs. loaded it.
Then the makespan of --trials trials on each core count P, as an array of T tasks with C CPUs
each (docs/cluster.md, "Sizing a job"):
  - task i holds the trials j with j % T == i (clearbag's --shard i/T);
  - a task lasts S (start-up: --startup-s, process start and model build) plus the time its C
    workers need for its trials, each worker taking the next trial when free (list scheduling);
  - P / C tasks run at once; tasks start in index order on the first free slot;
  - trial times are drawn from the measured cpu_s (bootstrap); the makespan's median and 95th
    percentile over --repeats draws are printed, beside the ideal N * mean / P.
T defaults to P / C (one task per slot: one wave) and the --slurm default min(N, 100) is printed
too. Exit 2 for bad arguments or folders without records.
"""
import glob
import heapq
import json
import os
import random
import statistics
import sys


def usage(msg):
    print("cluster_projection.py: " + msg, file=sys.stderr)
    print("\n".join(__doc__.splitlines()[2:4]), file=sys.stderr)
    sys.exit(2)


def read_folder(d):
    """Records of each trials.jsonl under d (d itself and d/shards/*), one list per file."""
    files = [os.path.join(d, "trials.jsonl")] if os.path.exists(os.path.join(d, "trials.jsonl")) else []
    files += sorted(glob.glob(os.path.join(d, "shards", "*", "trials.jsonl")))
    if os.path.exists(os.path.join(d, "trials.jsonl")) and files[1:]:
        files = files[1:]  # the merged file repeats the shards: read each process's own file
    out = []
    for f in files:
        recs = []
        with open(f) as fh:
            for line in fh:
                if line.endswith("\n") and line.strip():
                    recs.append(json.loads(line))
        out.append(recs)
    return out


def task_duration(times, workers, startup_s):
    """Start-up plus list scheduling of `times` on `workers` (each takes the next when free)."""
    free = [0.0] * workers
    for t in times:
        heapq.heapreplace(free, free[0] + t)
    return startup_s + max(free)


def makespan(trial_times, tasks, slots, workers, startup_s):
    """trial_times[j] of trial j; task i holds j % tasks == i; tasks start in order on free slots."""
    durations = [task_duration(trial_times[i::tasks], workers, startup_s) for i in range(tasks)]
    slot_free = [0.0] * min(slots, tasks)
    end = 0.0
    for dur in durations:
        start = heapq.heappop(slot_free)
        heapq.heappush(slot_free, start + dur)
        end = max(end, start + dur)
    return end


def project(samples, n, cores, cpus, tasks, startup_s, repeats, rng):
    slots = max(1, cores // cpus)
    spans = sorted(makespan([rng.choice(samples) for _ in range(n)], tasks, slots, cpus, startup_s)
                   for _ in range(repeats))
    return statistics.median(spans), spans[min(len(spans) - 1, int(0.95 * len(spans)))]


def hms(s):
    return "%d:%02d:%02d" % (s // 3600, (s % 3600) // 60, s % 60)


def main(argv):
    opts = {"--trials": 10000, "--cores": "8,64,512", "--cpus-per-task": 1, "--tasks": 0,
            "--startup-s": None, "--repeats": 200, "--seed": 1}
    dirs = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if a in opts:
            if i + 1 >= len(argv):
                usage(a + " needs a value")
            opts[a] = argv[i + 1]
            i += 2
            continue
        if a.startswith("--"):
            usage("unknown option " + a)
        dirs.append(a)
        i += 1
    if not dirs:
        usage("no sweep folder given")
    try:
        n = int(opts["--trials"])
        cores = [int(c) for c in str(opts["--cores"]).split(",")]
        cpus = int(opts["--cpus-per-task"])
        tasks_opt = int(opts["--tasks"])
        repeats = int(opts["--repeats"])
        rng = random.Random(int(opts["--seed"]))
        startup_given = None if opts["--startup-s"] is None else float(opts["--startup-s"])
    except ValueError as e:
        usage("bad number: %s" % e)
    if n < 1 or cpus < 1 or repeats < 1 or any(c < cpus for c in cores):
        usage("need --trials >= 1, --repeats >= 1 and every core count >= --cpus-per-task >= 1")

    by_fidelity = {}
    first_model, other_model = {}, {}
    for d in dirs:
        if not os.path.isdir(d):
            usage(d + ": not a folder")
        for recs in read_folder(d):
            for k, r in enumerate(recs):
                det = r.get("details", {})
                if "cpu_s" not in det or r.get("failure") == "unstable":
                    continue
                f = r.get("fidelity", "pinch")
                by_fidelity.setdefault(f, []).append(r)
                # The thread CPU of the build where recorded (a loaded machine stretches wall time).
                key = "model_cpu_s" if "model_cpu_s" in det else "model_wall_s"
                if key in det:
                    (first_model if k == 0 else other_model).setdefault(f, []).append((key, det[key]))
    if not by_fidelity:
        usage("no trial records with details.cpu_s in " + ", ".join(dirs))

    for f, recs in sorted(by_fidelity.items()):
        cpu = [r["details"]["cpu_s"] for r in recs]
        wall = [r["wall_time_s"] for r in recs if "wall_time_s" in r]
        mean = statistics.mean(cpu)
        print("fidelity %s: %d trials, cpu_s mean %.2f median %.2f min %.2f max %.2f; wall_time_s median %.2f"
              % (f, len(cpu), mean, statistics.median(cpu), min(cpu), max(cpu), statistics.median(wall or [0])))
        print("  trials per CPU-hour: %.0f" % (3600.0 / mean))
        build = None
        if first_model.get(f) and other_model.get(f):
            key = first_model[f][0][0]
            first = statistics.median(v for _, v in first_model[f])
            others = statistics.median(v for _, v in other_model[f])
            build = max(0.0, first - others)
            print("  one-time model build per process: %.2f s (first record's %s %.2f - others' median %.2f)"
                  % (build, key, first, others))
        settled = [r["details"]["prepare_wall_s"] for r in recs
                   if "prepare_wall_s" in r["details"] and not r["details"].get("settled_from_cache")]
        loaded = [r["details"]["prepare_wall_s"] for r in recs
                  if "prepare_wall_s" in r["details"] and r["details"].get("settled_from_cache")]
        if settled or loaded:
            print("  settled bag: %s settling, %s loading from the cache (median prepare_wall_s)"
                  % ("%.2f s" % statistics.median(settled) if settled else "-",
                     "%.2f s" % statistics.median(loaded) if loaded else "-"))
        startup = startup_given if startup_given is not None else (build or 0.0)
        print("  projected wall time of %d trials (start-up %.1f s per task, %d CPU(s) per task):" % (n, startup, cpus))
        for p in cores:
            for t in sorted({tasks_opt or max(1, p // cpus), min(n, 100)}):
                t = min(t, n)
                med, p95 = project(cpu, n, p, cpus, t, startup, repeats, rng)
                print("    %4d cores, %4d tasks: median %s, 95th percentile %s (ideal %s)"
                      % (p, t, hms(med), hms(p95), hms(n * mean / p)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

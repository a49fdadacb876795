#!/usr/bin/env python3
"""Join `clearbag sim dataset` folders made side by side into one, for `clearbag train --data`.

Usage: scripts/join_datasets.py OUT DIR1 DIR2 ...

`sim dataset` numbers its samples 0..n-1 within its folder (rgb_frames_K.npy, depth_frames_K.npy,
grasp_targets_K.npy, labels_K.json, full_K.png), so two runs on two cores (`--first-seed` apart)
write into two folders. This copies them into OUT in the order given, renumbering each folder's
samples after the previous folder's highest K, and prints what it joined: per bag, where the best
labels landed (and how many held the bag through the ball), and per candidate source (planner,
crease) how many of its pinches succeeded. Only finished samples (those with labels_K.json,
written last) are taken. OUT must not exist yet; folders that share a seed are refused before
anything is written.
"""
import json
import os
import re
import shutil
import sys
from collections import Counter

PATTERN = re.compile(r"^(rgb_frames|depth_frames|grasp_targets|labels|full)_(\d+)\.(npy|json|png)$")


def samples(folder):
    """{K: [file names]} of the finished samples in folder."""
    by_k = {}
    for name in os.listdir(folder):
        m = PATTERN.match(name)
        if m:
            by_k.setdefault(int(m.group(2)), []).append(name)
    return {k: v for k, v in by_k.items() if f"labels_{k}.json" in v}


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    out, folders = argv[1], argv[2:]
    if os.path.exists(out):
        sys.exit(f"{out}: exists already; give a new folder")
    for f in folders:
        if not os.path.isdir(f):
            sys.exit(f"{f}: not a folder")
    # Read every folder's labels and check their seeds before writing anything, so that a refusal
    # leaves no half-joined OUT.
    found, labels_of, seeds = {}, {}, set()
    for f in folders:
        found[f] = samples(f)
        for k in sorted(found[f]):
            labels = json.load(open(os.path.join(f, f"labels_{k}.json")))
            if labels["seed"] in seeds:
                sys.exit(f"{f}: seed {labels['seed']} is already in an earlier folder; the folders overlap")
            seeds.add(labels["seed"])
            labels_of[(f, k)] = labels
    os.makedirs(out)
    offset, total, labelled = 0, 0, 0
    best, through_ball, tried, won = Counter(), 0, Counter(), Counter()
    for f in folders:
        s = found[f]
        for k in sorted(s):
            labels = labels_of[(f, k)]
            ranked = labels.get("labels_ranked", [])
            if ranked:
                best[(labels["bag"], ranked[0]["landed_on"])] += 1
                through_ball += bool(ranked[0].get("ball_held", False))
            for c in labels.get("candidates", []):
                source = c["source"].split(":")[0]
                tried[source] += 1
                won[source] += c["outcome"] == "success"
            for name in s[k]:
                m = PATTERN.match(name)
                shutil.copyfile(os.path.join(f, name),
                                os.path.join(out, f"{m.group(1)}_{k + offset}.{m.group(3)}"))
            total += 1
            labelled += f"rgb_frames_{k}.npy" in s[k]
        print(f"{f}: {len(s)} samples as {offset}..{offset + max(s, default=-1)}")
        offset += max(s, default=-1) + 1
    print(f"{out}: {total} samples, {labelled} with a verified label (a session each)")
    for bag in sorted({b for b, _ in best}):
        spots = ", ".join(f"{spot} {n}" for (b, spot), n in sorted(best.items()) if b == bag)
        print(f"best labels on {bag} bags, by landing: {spots}")
    print(f"best labels that held the bag through the ball: {through_ball}")
    for source in sorted(tried):
        print(f"{source} candidates: {won[source]} of {tried[source]} succeeded")


if __name__ == "__main__":
    main(sys.argv)

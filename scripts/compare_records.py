#!/usr/bin/env python3
"""Compare two sweeps' trials.jsonl trial by trial, ignoring times: prints the keys that differ.

Usage: scripts/compare_records.py A/trials.jsonl B/trials.jsonl [--ignore KEY ...]
Measured times (wall_time_s, keys ending in wall_s or cpu_s: details.cpu_s, details.*_cpu_s,
details.reachability.wall_s, ...) are always ignored; --ignore KEY drops a key (a bare name, at
any depth), e.g. one that only the newer records have.
Exit 0 when every common trial's record is equal, 1 otherwise, 2 for bad arguments or when the
two files share no trial (nothing was compared, so nothing is known to be equal).
"""
import json
import sys


def load(path):
    out = {}
    for line in open(path):
        line = line.strip()
        if not line:
            continue
        r = json.loads(line)
        out[(r["planner"], r["tips"], r["bag"], r["seed"], r.get("fidelity", "pinch"))] = r
    return out


def strip(x, ignore, path=""):
    if isinstance(x, dict):
        return {k: strip(v, ignore, path + "." + k) for k, v in x.items()
                if not (k.endswith("wall_s") or k.endswith("cpu_s") or k == "wall_time_s" or k in ignore)}
    if isinstance(x, list):
        return [strip(v, ignore, path) for v in x]
    return x


def diff(a, b, path=""):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                yield path + "." + k + (" (only in B)" if k not in a else " (only in A)")
            else:
                yield from diff(a[k], b[k], path + "." + k)
    elif a != b:
        yield f"{path}: {json.dumps(a)[:80]} != {json.dumps(b)[:80]}"


def main():
    args = sys.argv[1:]
    ignore = set()
    while "--ignore" in args:
        i = args.index("--ignore")
        if i + 1 >= len(args):
            print("compare_records.py: --ignore needs a KEY", file=sys.stderr)
            return 2
        ignore.add(args[i + 1])
        del args[i:i + 2]
    if len(args) != 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    a, b = load(args[0]), load(args[1])
    common = sorted(set(a) & set(b))
    if not common:
        print(f"compare_records.py: {args[0]} and {args[1]} share no trial "
              "(planner, tips, bag, seed, fidelity)", file=sys.stderr)
        return 2
    same = 0
    for k in common:
        d = list(diff(strip(a[k], ignore), strip(b[k], ignore)))
        if d:
            print("/".join(map(str, k)), "differs:", "; ".join(d[:6]))
        else:
            same += 1
    print(f"{same} of {len(common)} common trials equal (ignoring times{', ' + ', '.join(sorted(ignore)) if ignore else ''})")
    return 0 if same == len(common) else 1


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Coordinate search over film-look fields, scored by `clearbag lab realism` on search states.

Usage (from the repository root, after a build):
  scripts/look_search.py [--clearbag build/clearbag] [--real ../shared/data/real_bags]
                         [--first-seed 1000] [--n 8] [--cache out/sim_cache] [--sweeps 3]
                         [--work out/look_search]

Starting from the configured look, each sweep tries every value of every field in GRID (one field
at a time, the fields in a seeded shuffled order) and keeps a change when it raises the score:
the number of 64x36 texture statistics within the real sessions' range, less 0.1 x the summed
distance of the others outside it (each in units of its real range, at most 3), less 100 x the
HSV distance's excess over 0.25. The states it scores on are search data: judge the look it finds
on other seeds (`clearbag lab realism --first-seed 1100 --n 16 --look ...`), as
docs/design/film_texture.md does. Prints one line per improvement and the final look.
"""
import argparse
import hashlib
import json
import os
import random
import subprocess
import sys

GRID = {
    "crinkle_floor": [0.02, 0.05, 0.08, 0.12],
    "bend_full_rad": [1.0, 1.3, 1.6, 2.0, 2.5],
    "crease_amplitude": [0.7, 1.0, 1.3, 1.6],
    "crease_half_width_m": [0.0015, 0.0025, 0.0035],
    "long_creases": [40, 80, 120],
    "medium_creases": [0, 60, 120, 180],
    "specular": [0.3, 0.45, 0.6],
    "shininess_max": [150, 280, 500],
    "fold_shade": [0, 0.1, 0.2, 0.3],
    "ball_taut_m": [0, 0.01, 0.02, 0.04],
    "ball_emission": [0.15, 0.3, 0.45],
    "zip_edge_m": [0.004, 0.008, 0.012],
    "zip_haze": [0.3, 0.5, 0.7],
    "blur_sigma_px": [0.6, 0.8, 1.0],
    "haze_variation": [0.6, 0.9],
    "crinkle_scale": [2.0, 2.5, 3.5],
    "noise_sigma": [0.013, 0.016, 0.019, 0.022],
    "mat_shading": [0.1, 0.2, 0.3],
    "mat_shading_wavelength_m": [0.01, 0.02, 0.04, 0.08],
    "fold_line_dark": [0.3, 0.5, 0.7],
    "fold_line_width_m": [0.003, 0.005, 0.008],
    "key_light_shadow": [0.3, 0.6, 0.9],
}
# Diagnostics that no look should be chosen by (the ball's size is the camera's and the ball's).
NOT_SCORED = {"planner.ball_radius_ref_px"}
HSV_TARGET = 0.25


def score(report):
    """(score, statistics within the real range, HSV distance) of one `lab realism --json`."""
    stats = report["texture"]["64x36"]["stats"]
    within, excess = 0, 0.0
    for name, s in stats.items():
        if name in NOT_SCORED or "real_min" not in s:
            continue
        lo, hi, x = s["real_min"], s["real_max"], s["sim"]
        if lo <= x <= hi:
            within += 1
        else:
            excess += min(3.0, (lo - x if x < lo else x - hi) / max(1e-9, hi - lo))
    hsv = report["hsv_bhattacharyya"]
    return within - 0.1 * excess - 100.0 * max(0.0, hsv - HSV_TARGET), within, hsv


def look_spec(look):
    return ",".join(f"{k}={v}" for k, v in sorted(look.items()))


def realism(args, spec):
    """The realism report of one look (cached in --work by the look and the states), or None."""
    key = hashlib.sha1(f"{spec}|{args.first_seed}|{args.n}".encode()).hexdigest()[:12]
    path = os.path.join(args.work, f"realism_{key}.json")
    if not os.path.exists(path):
        cmd = [args.clearbag, "lab", "realism", "--real", args.real, "--n", str(args.n),
               "--first-seed", str(args.first_seed), "--json", "--cache", args.cache]
        if spec:
            cmd += ["--look", spec]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            print(f"failed: {spec}: {p.stderr.strip()[-300:]}", file=sys.stderr)
            return None
        with open(path, "w") as f:
            f.write(p.stdout)
    with open(path) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clearbag", default="build/clearbag")
    ap.add_argument("--real", default="../shared/data/real_bags")
    ap.add_argument("--first-seed", type=int, default=1000)
    ap.add_argument("--n", type=int, default=8)
    ap.add_argument("--cache", default="out/sim_cache")
    ap.add_argument("--sweeps", type=int, default=3)
    ap.add_argument("--work", default="out/look_search")
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    first = realism(args, "")
    if first is None:
        return 2
    best, look = score(first), {}
    print(f"start: score {best[0]:.3f}, {best[1]} within, HSV {best[2]:.3f}", flush=True)
    for sweep in range(args.sweeps):
        improved = False
        fields = list(GRID)
        random.Random(sweep).shuffle(fields)
        for field in fields:
            for value in GRID[field]:
                trial = dict(look, **{field: value})
                report = realism(args, look_spec(trial))
                if report is None:
                    continue
                s = score(report)
                if s[0] > best[0] + 1e-9:
                    best, look, improved = s, trial, True
                    print(f"better: score {s[0]:.3f}, {s[1]} within, HSV {s[2]:.3f}: "
                          f"{look_spec(look)}", flush=True)
        if not improved:
            break
    print(f"final: score {best[0]:.3f}, {best[1]} within, HSV {best[2]:.3f}: {look_spec(look)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

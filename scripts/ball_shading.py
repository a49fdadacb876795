#!/usr/bin/env python3
"""How the ball is lit, in 64x36 data frames: real sessions against simulated frames.

Usage (from the repository root):
  scripts/ball_shading.py ../shared/data/real_bags    # one line per real session
  scripts/ball_shading.py DIR                         # DIR: `clearbag lab realism --sim-frames DIR`

Every folder is read as the recordings' format (rgb_frames_K.npy, (N, 36, 64, 3) uint8 BGR): `lab
realism --sim-frames` writes its simulated 64x36 frames there as session 0. Per frame, the ball's
pixels by the realism report's colour rule (H < 22 or > 172, S > 90, V > 90 in OpenCV's HSV) within
1.2 radii of their centroid (a frame with fewer than 8 is skipped); printed per session are the
means over its frames of: the ball's pixels, its grey level's standard deviation, its upper half's
grey level less its lower half's (the image's top is the table's far side), and the same for the
film and mat in the ring 1.4-2.6 radii around it, above the centre less below (a shadow below the
ball makes it positive). Grey is BT.601 luma, as cv2.cvtColor's BGR2GRAY. Standard library only.
"""
import argparse
import glob
import math
import os
import re
import sys

import npy_file


def hsv_opencv(b, g, r):
    """OpenCV's 8-bit HSV of one BGR pixel: H in [0, 180), S and V in [0, 255]."""
    mx, mn = max(b, g, r), min(b, g, r)
    s = 0 if mx == 0 else round(255 * (mx - mn) / mx)
    if mx == mn:
        h = 0.0
    elif mx == r:
        h = 60 * (g - b) / (mx - mn)
    elif mx == g:
        h = 120 + 60 * (b - r) / (mx - mn)
    else:
        h = 240 + 60 * (r - g) / (mx - mn)
    return round((h + 360 if h < 0 else h) / 2) % 180, s, mx


def is_ball(b, g, r):
    h, s, v = hsv_opencv(b, g, r)
    return (h < 22 or h > 172) and s > 90 and v > 90


def ball_shading(frame):
    """(pixels, sd, top_less_bottom, ring_top_less_bottom) of one frame (rows of BGR tuples), or
    None when the ball is not seen."""
    H, W = len(frame), len(frame[0])
    grey = [[0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2] for p in row] for row in frame]
    ball = [(x, y) for y in range(H) for x in range(W) if is_ball(*frame[y][x])]
    if len(ball) < 8:
        return None
    cx = sum(p[0] for p in ball) / len(ball)
    cy = sum(p[1] for p in ball) / len(ball)
    rad = math.sqrt(len(ball) / math.pi)
    core = [(x, y) for x, y in ball if math.hypot(x - cx, y - cy) <= 1.2 * rad]
    upper = [grey[y][x] for x, y in core if y < cy]
    lower = [grey[y][x] for x, y in core if y > cy]
    if len(core) < 8 or not upper or not lower:
        return None
    g = [grey[y][x] for x, y in core]
    m = sum(g) / len(g)
    sd = math.sqrt(sum((v - m) ** 2 for v in g) / len(g))
    ring_up, ring_down = [], []
    for y in range(H):
        for x in range(W):
            if 1.4 * rad <= math.hypot(x - cx, y - cy) <= 2.6 * rad:
                if y < cy - 0.5 * rad:
                    ring_up.append(grey[y][x])
                elif y > cy + 0.5 * rad:
                    ring_down.append(grey[y][x])
    mean = lambda a: sum(a) / len(a)
    ring = mean(ring_up) - mean(ring_down) if ring_up and ring_down else float("nan")
    return len(ball), sd, mean(upper) - mean(lower), ring


def summary(frames):
    """(frames seen, mean of each ball_shading value over them; the ring over the frames that
    have one)."""
    rows = [r for r in map(ball_shading, frames) if r]
    if not rows:
        return 0, None
    means = [sum(r[k] for r in rows) / len(rows) for k in range(3)]
    rings = [r[3] for r in rows if not math.isnan(r[3])]
    means.append(sum(rings) / len(rings) if rings else float("nan"))
    return len(rows), means


def npy_frames(path):
    """The (N, H, W, 3) uint8 frames of an rgb_frames_K.npy (BGR), as rows of BGR tuples."""
    header, raw = npy_file.read(path)
    shape = header["shape"]
    if header["descr"] != "|u1" or len(shape) != 4 or shape[3] != 3:
        raise SystemExit(f"ball_shading: {path}: expected uint8 frames (N, H, W, 3) in C order")
    n, h, w, _ = shape
    return [[[tuple(raw[((k * h + y) * w + x) * 3:((k * h + y) * w + x) * 3 + 3]) for x in range(w)]
             for y in range(h)] for k in range(n)]


def line(name, n, means):
    if not means:
        return f"{name}: no frame shows the ball"
    return (f"{name}: {n} frames, ball {means[0]:.1f} px, grey sd {means[1]:.1f}, "
            f"upper less lower {means[2]:.1f}, ring above less below {means[3]:.1f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("folders", nargs="+", help="folders of rgb_frames_K.npy")
    for folder in ap.parse_args().folders:
        paths = sorted(glob.glob(os.path.join(folder, "rgb_frames_*.npy")),
                       key=lambda p: int(re.search(r"(\d+)\.npy$", p).group(1)))
        if not paths:
            raise SystemExit(f"ball_shading: no rgb_frames_K.npy in {folder}")
        for p in paths:
            session = re.search(r"(\d+)\.npy$", p).group(1)
            print(line(f"{folder} session {session}", *summary(npy_frames(p))))


if __name__ == "__main__":
    sys.exit(main())

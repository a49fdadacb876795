#!/usr/bin/env bash
# Full vs pinch fidelity on the same seeds ("both give the same outcome rates within their
# intervals"), then the comparison (scripts/compare_fidelity.py).
# Usage: scripts/fidelity_check.sh [OUT]    (default out/fidelity_check)
# Environment: FIRST (first seed, default 0), N (seeds, default 40), CHUNK (5), PLANNER (border), TIPS (tape), BAG (crumpled),
# CACHE (settled states, default OUT/sim_cache), CLEARBAG (default build/clearbag).
# Seeds run in chunks, pinch then full, so a run stopped early still compares the same seeds; one
# worker (--jobs 1), resumable: rerun the same command after an interruption.
set -euo pipefail
OUT=${1:-out/fidelity_check}
FIRST=${FIRST:-0}
N=${N:-40}
CHUNK=${CHUNK:-5}
PLANNER=${PLANNER:-border}
TIPS=${TIPS:-tape}
BAG=${BAG:-crumpled}
CACHE=${CACHE:-$OUT/sim_cache}
CLEARBAG=${CLEARBAG:-build/clearbag}
for ((s = FIRST; s < FIRST + N; s += CHUNK)); do
  n=$((FIRST + N - s < CHUNK ? FIRST + N - s : CHUNK))
  for fid in pinch full; do
    "$CLEARBAG" sim sweep --planners "$PLANNER" --tips "$TIPS" --bag "$BAG" --first-seed "$s" -n "$n" --jobs 1 \
      --fidelity "$fid" --cache "$CACHE" --out "$OUT/$fid" --quiet >/dev/null
    echo "$(date -u +%H:%M:%S) $fid seeds $s-$((s + n - 1)) done"
  done
done
python3 "$(dirname "$0")/compare_fidelity.py" "$OUT/pinch/trials.jsonl" "$OUT/full/trials.jsonl"

#!/usr/bin/env bash
# Each planner's tape rates across the tape shares of the consistent region
# (docs/design/trial_fit.md), from the committed sweeps of seeds 0-11: the classical planner's from
# the fit's points (results/fit/points/), border, classical-depth and learned from
# results/trials/region/ and, at the default share, results/trials/defaults/.
#   scripts/region_table.sh            the table, the ranges and each pair's least margin
#   scripts/region_table.sh --paired   and the paired sign tests
set -euo pipefail
cd "$(dirname "$0")/.."
fit=results/fit/points
region=results/trials/region
defaults=results/trials/defaults
worlds=()
for s in 0.0125 0.015; do
  worlds+=("$s=$fit/tape-share_$s/trials.jsonl" "$s=$region/share_$s/trials.jsonl")
done
worlds+=("0.0175=$fit/tape-share_0.0175/trials.jsonl" "0.0175=$region/share_0.0175/trials.jsonl"
  "0.0175=$defaults/border/trials.jsonl" "0.0175=$defaults/learned/trials.jsonl")
exec python3 scripts/seed_table.py --seeds 0-11 --ranges "$@" "${worlds[@]}"

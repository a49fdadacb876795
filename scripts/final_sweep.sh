#!/usr/bin/env bash
# The results table's sweep, resumable: rerun the same command after an interruption and
# only the missing trials run (trials.jsonl is appended and flushed per trial).
#
#   scripts/final_sweep.sh [OUT]          # default OUT = out/final_sweep
#
#   1. border on tape x {crumpled, flat}, N_BORDER seeds per cell (default 200)   -> OUT/border
#   2. classical on {rubber, tape} x {flat, crumpled}, N_CLASSICAL (default 50)   -> OUT/classical
#   3. both merged (summary.md, summary.json, chart.png)                         -> OUT/merged
# Seeds 0 .. N-1 in every cell (both planners see the same bags, renders and sensor noise where
# their seeds overlap); one settled-state cache for all (OUT/sim_cache). Environment:
#   N_BORDER=200 N_CLASSICAL=50 JOBS=2 CLEARBAG=build/clearbag
# Estimate on a 2-core machine: a pinch trial takes about 13 s of one core and 2 workers run
# 1.83x one (docs/trials.md), so the 600 trials take about 1.2 h.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/final_sweep}
N_BORDER=${N_BORDER:-200}
N_CLASSICAL=${N_CLASSICAL:-50}
JOBS=${JOBS:-2}
CLEARBAG=${CLEARBAG:-build/clearbag}
if [[ ! -x "$CLEARBAG" ]]; then
  echo "final_sweep: $CLEARBAG not found: build it first (cmake --build build --target clearbag)" >&2
  exit 2
fi
mkdir -p "$OUT"
echo "final_sweep: $(date -u +%FT%TZ) $(git rev-parse --short HEAD 2>/dev/null || echo '?') load: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$OUT/log.txt"
"$CLEARBAG" sim sweep --planners border --tips tape --bag crumpled,flat -n "$N_BORDER" --jobs "$JOBS" \
  --cache "$OUT/sim_cache" --out "$OUT/border"
"$CLEARBAG" sim sweep --planners classical --tips rubber,tape --bag flat,crumpled -n "$N_CLASSICAL" --jobs "$JOBS" \
  --cache "$OUT/sim_cache" --out "$OUT/classical"
"$CLEARBAG" sim merge "$OUT/border" "$OUT/classical" --out "$OUT/merged"
echo "final_sweep: done $(date -u +%FT%TZ) load: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$OUT/log.txt"
cat "$OUT/merged/summary.md"
python3 scripts/stage_times.py "$OUT/border/trials.jsonl" | tail -1 || true

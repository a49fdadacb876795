#!/usr/bin/env bash
# Runs each classical planner over a data set in the paper's npy format (default: the real frames)
# and summarises: frames, grasps found, no-grasp reasons, and the distance of the chosen target to
# the human label (64x36 px) next to the trivial baseline "always the image centre".
# scripts/vision_real_summary.sh [DATA_DIR] [CLEARBAG_BINARY]      (needs jq)
set -euo pipefail
cd "$(dirname "$0")/.."
data="${1:-../shared/data/real_bags}"
bin="${2:-build/clearbag}"
[[ -d "$data" ]] || { echo "no data set at $data" >&2; exit 2; }
command -v jq >/dev/null || { echo "needs jq (apt-get install jq)" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
for planner in classical classical-exact classical-depth; do
  "$bin" detect --dataset "$data" --planner "$planner" --json >"$tmp/$planner.jsonl" 2>/dev/null || true
  jq -s --arg p "$planner" '
    def median: sort | if length == 0 then null else .[length / 2 | floor] end;
    def dist(u; v): ((u - .label.u) * (u - .label.u) + (v - .label.v) * (v - .label.v)) | sqrt;
    (map(select(.status == "ok"))) as $ok
    | {planner: $p, frames: length, found: ($ok | length),
       no_grasp: (map(select(.status != "ok") | .status) | group_by(.) | map({(.[0]): length}) | add // {}),
       median_px_to_label: ($ok | map(dist(.u; .v)) | median),
       within_5px_of_label: ($ok | map(select(dist(.u; .v) <= 5)) | length),
       median_px_nearest_of_proposals: ($ok | map(. as $f | [.proposals[] | (((.u - $f.label.u) * (.u - $f.label.u) + (.v - $f.label.v) * (.v - $f.label.v)) | sqrt)] | min) | median),
       centre_baseline_median_px: (map(dist(32; 18)) | median),
       centre_baseline_within_5px: (map(select(dist(32; 18) <= 5)) | length)}' "$tmp/$planner.jsonl"
done
# How often the planners pick different targets.
diff_fast_exact=$(paste -d' ' <(jq -c '[.u, .v]' "$tmp/classical.jsonl") <(jq -c '[.u, .v]' "$tmp/classical-exact.jsonl") | awk '$1 != $2' | wc -l)
diff_fast_depth=$(paste -d' ' <(jq -c '[.u, .v]' "$tmp/classical.jsonl") <(jq -c '[.u, .v]' "$tmp/classical-depth.jsonl") | awk '$1 != $2' | wc -l)
echo "{\"frames_where_classical_and_exact_differ\": $diff_fast_exact, \"frames_where_depth_reranks\": $diff_fast_depth}"

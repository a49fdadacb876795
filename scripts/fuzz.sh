#!/usr/bin/env bash
# Runs every fuzz target (build-asan/fuzz/, built by scripts/sanitize.sh) from its committed corpus
# tests/fuzz/corpus/<target>/, under ASan + UBSan, and prints per target the executions, the
# executions per second and the crashes. Fails when any target crashes; the crashing input is in
# build-asan/fuzz-artifacts/<target>/ (add it to the corpus as regress-NAME once fixed).
#   scripts/fuzz.sh [SECONDS]         each target for SECONDS (default 60)
#   scripts/fuzz.sh --runs N          each target until N executions (e.g. 1000000)
#   scripts/fuzz.sh SECONDS --runs N  whichever comes first
#   CLEARBAG_FUZZ_TARGETS="fuzz_npy fuzz_sim_state" scripts/fuzz.sh 30   only those targets
#   CLEARBAG_FUZZ_JOBS=2 scripts/fuzz.sh 600                       two targets at a time
# New inputs the fuzzer finds go to build-asan/fuzz-work/<target>/, never into the committed
# corpus.
set -euo pipefail
cd "$(dirname "$0")/.."
limit=()
mode=""
while [[ $# -gt 0 ]]; do
  case $1 in
    --runs)
      limit+=(-runs="${2:?--runs needs a number}")
      mode+="${mode:+, at most }$2 executions"
      shift 2
      ;;
    *)
      limit+=(-max_total_time="$1")
      mode+="${mode:+, at most }$1 s"
      shift
      ;;
  esac
done
if [[ ${#limit[@]} -eq 0 ]]; then
  limit=(-max_total_time=60)
  mode="60 s"
fi
bin=build-asan/fuzz
[[ -d $bin ]] || { echo "fuzz.sh: $bin not found: run scripts/sanitize.sh first" >&2; exit 2; }
source scripts/sanitizer_env.sh
# libFuzzer reports leaks itself; each report aborts (abort_on_error) and is saved as a crash.
targets=${CLEARBAG_FUZZ_TARGETS:-$(cd $bin && ls fuzz_* | sort)}
jobs=${CLEARBAG_FUZZ_JOBS:-1}
mkdir -p build-asan/fuzz-logs

# Inputs of up to this many bytes (the image and data set targets need room for a PNG or a
# session; the others are small files).
max_len() {
  case $1 in
    fuzz_rgbd_image | fuzz_paper_dataset) echo 16384 ;;
    fuzz_ros_conversions) echo 8192 ;;
    *) echo 4096 ;;
  esac
}

# JSON targets get a dictionary of JSON tokens.
dict() {
  case $1 in
    fuzz_*_config | fuzz_trial_records | fuzz_model_file) echo "-dict=tests/fuzz/json.dict" ;;
  esac
}

run_one() {
  local t=$1
  local work=build-asan/fuzz-work/$t art=build-asan/fuzz-artifacts/$t/
  mkdir -p "$work" "$art"
  local start=$SECONDS rc=0
  # The target's scratch files (tests/fuzz/fuzz_util.hpp), in memory where possible, removed after.
  local scratch
  scratch=$(mktemp -d "$([[ -d /dev/shm ]] && echo /dev/shm || echo /tmp)/clearbag_fuzz_$t.XXXXXX")
  TMPDIR=$scratch "$bin/$t" "${limit[@]}" -max_len="$(max_len "$t")" -timeout=30 -rss_limit_mb=3072 \
    -print_final_stats=1 $(dict "$t") -artifact_prefix="$art" "$work" "tests/fuzz/corpus/$t" \
    >"build-asan/fuzz-logs/$t.log" 2>&1 || rc=$?
  rm -rf "$scratch"
  local execs
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "build-asan/fuzz-logs/$t.log" | grep -o '[0-9]*$' | tail -1)
  local crashes
  crashes=$(find "$art" -type f | wc -l)
  local secs=$((SECONDS - start))
  printf '%-24s %12s executions %8s /s %4d s  crashes %d  rc %d\n' "$t" "${execs:-?}" \
    "$(( ${execs:-0} / (secs > 0 ? secs : 1) ))" "$secs" "$crashes" "$rc"
  [[ $rc -eq 0 && $crashes -eq 0 ]]
}

echo "fuzz.sh: $mode per target, up to $jobs at a time; logs in build-asan/fuzz-logs/"
failed=0
pids=()
for t in $targets; do
  run_one "$t" &
  pids+=($!)
  if [[ ${#pids[@]} -ge $jobs ]]; then
    wait "${pids[0]}" || failed=1
    pids=("${pids[@]:1}")
  fi
done
for p in "${pids[@]}"; do wait "$p" || failed=1; done
if [[ $failed -ne 0 ]]; then
  echo "fuzz.sh: FAILED: crashing inputs in build-asan/fuzz-artifacts/ (logs in build-asan/fuzz-logs/)"
  exit 1
fi
echo "fuzz.sh: no crashes"

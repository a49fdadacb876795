#!/usr/bin/env bash
# The sanitizer build: clang-15 with AddressSanitizer + UndefinedBehaviorSanitizer, in build-asan/,
# with libFuzzer's coverage instrumentation so that the same build holds the fuzz targets
# (tests/fuzz, scripts/fuzz.sh). By default (and in CI, .ci/run) it runs the unit tests of core,
# io, vision, control, planners and pipeline, the trials tests of the record, log, sweep and
# observation parsers, and every fuzz target over its corpus, failing on any sanitizer report: a
# leak, a memory error or undefined behaviour aborts the test (scripts/sanitizer_env.sh).
# docs/reliability.md says why this subset.
#   scripts/sanitize.sh                          build and run that subset
#   scripts/sanitize.sh -L '^(learn|trials)$'    other ctest arguments replace the selection
#                                                (and the learn tests and the CLI are built too)
#   CLEARBAG_SANITIZE_LEAKS=0 scripts/sanitize.sh -L '^trials$'   without the leak check (the
#                                                tests that render: the GL driver's leaks)
#   CLEARBAG_SANITIZE_BUILD_ONLY=1 scripts/sanitize.sh   build only
set -euo pipefail
cd "$(dirname "$0")/.."
CLEARBAG_WITH_FUZZ=1 scripts/setup.sh
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++-15 \
  -DCLEARBAG_FUZZ=ON -DCLEARBAG_WITH_ROS=ON "${launcher[@]}" >/dev/null
# Only what the tests below need: the ros module's library and nodes are left out (their fuzz
# target builds the conversions from source), and LibTorch's tests and the CLI unless asked for.
targets=(test_core test_io test_vision test_control test_planners test_pipeline test_trials fuzz)
[[ $# -gt 0 ]] && targets+=(clearbag test_learn)
cmake --build build-asan -j "$(nproc)" --target "${targets[@]}"
[[ "${CLEARBAG_SANITIZE_BUILD_ONLY:-0}" == "1" ]] && exit 0
source scripts/sanitizer_env.sh
[[ "${CLEARBAG_SANITIZE_LEAKS:-1}" == "0" ]] && ASAN_OPTIONS+=":detect_leaks=0"
cd build-asan
if [[ $# -gt 0 ]]; then
  exec ctest --output-on-failure -j "$(nproc)" "$@"
fi
ctest --output-on-failure -j "$(nproc)" -L '^(core|io|vision|control|planners|pipeline|fuzz)$'
# Of the trials tests, those of the readers and writers of records, logs and observation counts
# and the sweeps over stand-in trials; the closed-loop and simulated trials (which render and run
# MuJoCo) are left to the full trials label.
ctest --output-on-failure -j "$(nproc)" -L '^trials$' \
  -R '^(OutcomeRecord|TrialLog|Sweep|WilsonInterval|Summarize|Observations|OutcomeClassification)\.'

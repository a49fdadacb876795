#!/usr/bin/env bash
# The sanitizer build: clang-15 with AddressSanitizer + UndefinedBehaviorSanitizer, in build-asan/,
# with libFuzzer's coverage instrumentation so that the same build holds the fuzz targets
# (tests/fuzz, scripts/fuzz.sh). Runs the unit tests of core, io, vision, control, learn and trials
# and the fuzz targets over their corpora, failing on any sanitizer report: a leak, a memory error
# or undefined behaviour aborts the test (scripts/sanitizer_env.sh).
#   scripts/sanitize.sh                          build and run those tests
#   scripts/sanitize.sh -L sim                   other ctest arguments replace the selection
#   CLEARBAG_SANITIZE_BUILD_ONLY=1 scripts/sanitize.sh   build only
set -euo pipefail
cd "$(dirname "$0")/.."
CLEARBAG_WITH_FUZZ=1 scripts/setup.sh
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++-15 \
  -DCLEARBAG_FUZZ=ON -DCLEARBAG_WITH_ROS=ON "${launcher[@]}" >/dev/null
# Only what the tests below need: the ros module's library and nodes are left out (their fuzz
# target builds the conversions from source).
targets=(clearbag test_core test_io test_vision test_control test_learn test_trials fuzz)
cmake --build build-asan -j "$(nproc)" --target "${targets[@]}"
[[ "${CLEARBAG_SANITIZE_BUILD_ONLY:-0}" == "1" ]] && exit 0
source scripts/sanitizer_env.sh
cd build-asan
if [[ $# -gt 0 ]]; then
  exec ctest --output-on-failure -j "$(nproc)" "$@"
fi
ctest --output-on-failure -j "$(nproc)" -L '^(core|io|vision|control|learn|fuzz)$'
# The trials tests render: the GL driver leaks a few hundred bytes that LeakSanitizer reports
# from an unloaded module (Mesa is unloaded at eglTerminate), where tests/sanitizers/lsan.supp
# cannot match it by name. They run with ASan and UBSan fatal but without the leak check.
ASAN_OPTIONS="${ASAN_OPTIONS}:detect_leaks=0" ctest --output-on-failure -j "$(nproc)" -L '^trials$'

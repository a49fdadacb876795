#!/usr/bin/env bash
# The sanitizer build: clang-15 with AddressSanitizer + UndefinedBehaviorSanitizer, in build-asan/,
# with libFuzzer's coverage instrumentation so that the same build holds the fuzz targets
# (tests/fuzz, scripts/fuzz.sh). By default (and in CI, .ci/run) it runs the unit tests of core,
# io, vision, control, planners, pipeline and learn, every fuzz target over its corpus, and the
# whole trials label (closed-loop and simulated trials included, with the GL driver preloaded so
# that its own allocations can be told apart), failing on any sanitizer report: a leak, a memory
# error or undefined behaviour aborts the test (scripts/sanitizer_env.sh). docs/reliability.md
# says why this subset.
#   scripts/sanitize.sh                          build and run that subset
#   scripts/sanitize.sh -L '^sim$'               other ctest arguments replace the selection
#   CLEARBAG_SANITIZE_BUILD_ONLY=1 scripts/sanitize.sh   build only
set -euo pipefail
cd "$(dirname "$0")/.."
CLEARBAG_WITH_FUZZ=1 scripts/setup.sh
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++-15 \
  -DCLEARBAG_FUZZ=ON -DCLEARBAG_WITH_ROS=ON "${launcher[@]}" >/dev/null
# Only what the tests below need: the CLI (with the ros module's library it links) for the learn
# tests that run it; the ROS nodes and the ros and sim test programs are left out.
targets=(test_core test_io test_vision test_control test_planners test_pipeline test_learn
  test_trials clearbag fuzz)
[[ $# -gt 0 ]] && targets+=(test_sim)
cmake --build build-asan -j "$(nproc)" --target "${targets[@]}"
[[ "${CLEARBAG_SANITIZE_BUILD_ONLY:-0}" == "1" ]] && exit 0
source scripts/sanitizer_env.sh
cd build-asan
if [[ $# -gt 0 ]]; then
  LD_PRELOAD=$CLEARBAG_GL_PRELOAD exec ctest --output-on-failure -j "$(nproc)" "$@"
fi
ctest --output-on-failure -j "$(nproc)" -L '^(core|io|vision|control|planners|pipeline|learn|fuzz)$'
# The trials tests render (a camera stream, settled-bag frames) and run MuJoCo.
LD_PRELOAD=$CLEARBAG_GL_PRELOAD ctest --output-on-failure -j "$(nproc)" -L '^trials$'

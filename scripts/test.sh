#!/usr/bin/env bash
# The README's test command: installs what is missing (scripts/setup.sh), builds, runs every test.
# Extra arguments go to ctest (e.g. scripts/test.sh -L vision, or -R Npy).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
# The ros module is ON: it skips itself (with a CMake warning) when the ROS 1 packages are absent.
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCLEARBAG_WITH_ROS=ON ${CLEARBAG_CMAKE_ARGS:-} >/dev/null
cmake --build build -j "$(nproc)"
cd build
ctest --output-on-failure -j "$(nproc)" "$@"

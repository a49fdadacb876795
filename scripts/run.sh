#!/usr/bin/env bash
# The README's main command: builds what is missing, then runs clearbag (default: the demo).
# scripts/run.sh [clearbag arguments...]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh >/dev/null
if [[ ! -x build/clearbag ]] || [[ -n "$(find src include CMakeLists.txt -newer build/clearbag -print -quit)" ]]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release ${CLEARBAG_CMAKE_ARGS:-} >/dev/null
  cmake --build build -j "$(nproc)" --target clearbag
fi
if [[ $# -eq 0 ]]; then set -- demo; fi
exec build/clearbag "$@"

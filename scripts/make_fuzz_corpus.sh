#!/usr/bin/env bash
# Regenerates the fuzz targets' seed inputs (tests/fuzz/corpus/<target>/seed-*) with the
# project's own writers (tests/fuzz/make_corpus.cpp), in the sanitizer build (build-asan/, made by
# scripts/sanitize.sh). The regression inputs (regress-*) are kept.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --build build-asan --target clearbag_fuzz_corpus
find tests/fuzz/corpus -name 'seed-*' -delete 2>/dev/null || true
source scripts/sanitizer_env.sh
build-asan/tests/fuzz/clearbag_fuzz_corpus tests/fuzz/corpus

#!/usr/bin/env bash
# Checks that every C++ file of the tree is formatted as .clang-format says (100 columns), without
# changing any: clang-format --dry-run -Werror over src, include, tests and bench. Exit 0 when all
# are formatted, 1 otherwise (clang-format names each file and line). scripts/format_check.sh [FILE...]
# checks only the files given.
set -euo pipefail
cd "$(dirname "$0")/.."
CLANG_FORMAT=${CLANG_FORMAT:-clang-format}
if ! command -v "$CLANG_FORMAT" >/dev/null; then
  echo "format_check.sh: $CLANG_FORMAT not found (Debian: apt-get install clang-format)" >&2
  exit 2
fi
if [[ $# -gt 0 ]]; then
  files=("$@")
else
  mapfile -t files < <(git ls-files -- 'src/*.cpp' 'src/*.hpp' 'include/*.hpp' 'tests/*.cpp' 'tests/*.hpp' \
                                      'bench/*.cpp' 'bench/*.hpp')
fi
if [[ ${#files[@]} -eq 0 ]]; then
  echo "format_check.sh: no files" >&2
  exit 2
fi
if "$CLANG_FORMAT" --dry-run -Werror "${files[@]}"; then
  echo "format_check.sh: ${#files[@]} files formatted"
else
  echo "format_check.sh: files above are not formatted: clang-format -i FILE" >&2
  exit 1
fi

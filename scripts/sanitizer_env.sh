# Sourced by scripts/sanitize.sh and scripts/fuzz.sh: every sanitizer report aborts the process
# with a stack trace; leaks count, except those inside the GL driver (tests/sanitizers/lsan.supp).
_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=${_root}/tests/sanitizers/lsan.supp:print_suppressions=0"
unset _root

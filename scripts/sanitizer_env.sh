# Sourced by scripts/sanitize.sh and scripts/fuzz.sh: every sanitizer report aborts the process
# with a stack trace; leaks count, except those inside the GL driver (tests/sanitizers/lsan.supp).
_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=${_root}/tests/sanitizers/lsan.supp:print_suppressions=0"
# The GL driver that the renderer opens and closes again (EGL's Mesa vendor library and the
# software driver): preloaded, it stays mapped until the leak check at exit, so that lsan.supp can
# name its once-per-process allocations (the frames of an unloaded library have no name). Only for
# the processes that render: `LD_PRELOAD=$CLEARBAG_GL_PRELOAD`.
_multiarch=$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || echo x86_64-linux-gnu)
CLEARBAG_GL_PRELOAD=""
for _lib in "/usr/lib/${_multiarch}/libEGL_mesa.so.0" "/usr/lib/${_multiarch}/dri/swrast_dri.so"; do
  [[ -e $_lib ]] && CLEARBAG_GL_PRELOAD+="${CLEARBAG_GL_PRELOAD:+:}${_lib}"
done
export CLEARBAG_GL_PRELOAD
unset _root _multiarch _lib

#!/usr/bin/env bash
# Installs what ModelView needs, builds it and runs every test.
#   scripts/test.sh             Release build in build/
#   scripts/test.sh --sanitize  ASan + UBSan build in build-sanitize/ (any finding fails)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
build=build; flags=(-DCMAKE_BUILD_TYPE=Release)
if [[ "${1:-}" == "--sanitize" ]]; then
  build=build-sanitize
  flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DMODELVIEW_SANITIZE=ON -DMODELVIEW_BENCH=OFF)
  # intercept_tls_get_addr=0: GCC 12's __tls_get_addr interceptor can mistake a malloc'd
  # dynamic-TLS block (Mesa's, dlopen'd) for a pre-2.25 glibc header, and LeakSanitizer's
  # tracer then segfaults at exit after a passing test (CI, session 8; google/sanitizers#1353).
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:halt_on_error=1:intercept_tls_get_addr=0:suppressions=$PWD/scripts/asan.supp"
  export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0:intercept_tls_get_addr=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
fi
cmake -S . -B "$build" "${flags[@]}" >/dev/null
cmake --build "$build" -j"$(nproc)"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)"

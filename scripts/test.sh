#!/usr/bin/env bash
# Installs what ModelView needs, builds it and runs every test.
#   scripts/test.sh             Release build in build/
#   scripts/test.sh --sanitize  ASan + UBSan build in build-sanitize/ (any finding fails)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
build=build; flags=(-DCMAKE_BUILD_TYPE=Release); ctest_skip=()
if [[ "${1:-}" == "--sanitize" ]]; then
  build=build-sanitize
  # -g1 (functions and lines, enough for the sanitizers' stack traces) rather than -g:
  # full debug info made this build a third slower to compile and its binaries 5.7 GB,
  # and CI must finish within 90 minutes on a 2-core machine (session 12).
  flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DMODELVIEW_SANITIZE=ON -DMODELVIEW_BENCH=OFF
         "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG")
  # Left out here, run by the Release build: the kill tests (they time kills against
  # whole CLI runs, which ASan makes 5-10x longer: 270 s, and memory faults there are
  # the CLI's, which the other CLI tests cover) and three searches that repeat, whole,
  # the pipeline Search.StartingAtTheTruthStaysWithinNoise already runs under ASan.
  ctest_skip=(-E '^(KilledRuns\.|Search\.(VehicleAbsentGivesAClearlyWorseBestError|IsDeterministicForASeed|OffsetScanNeverRaisesTheMatchError)$)')
  # intercept_tls_get_addr=0: GCC 12's __tls_get_addr interceptor can mistake a malloc'd
  # dynamic-TLS block (Mesa's, dlopen'd) for a pre-2.25 glibc header, and LeakSanitizer's
  # tracer then segfaults at exit after a passing test (CI, session 8; google/sanitizers#1353).
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:halt_on_error=1:intercept_tls_get_addr=0:suppressions=$PWD/scripts/asan.supp"
  export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0:intercept_tls_get_addr=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
fi
cmake -S . -B "$build" "${flags[@]}" >/dev/null
cmake --build "$build" -j"$(nproc)"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" "${ctest_skip[@]}"

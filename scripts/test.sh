#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite through ctest. With CI=true (or
# --sanitize) it also builds and runs everything under AddressSanitizer and
# UndefinedBehaviorSanitizer, runs the threaded link, device and session tests under
# ThreadSanitizer, and fuzzes
# the parsers of outside bytes for a bounded time (scripts/fuzz.sh).
# Warnings are errors in every build made here.
set -euo pipefail
cd "$(dirname "$0")/.."
sanitize=0
[ "${CI:-}" = "true" ] && sanitize=1
[ "${1:-}" = "--sanitize" ] && sanitize=1
bash scripts/setup.sh
# No include crosses the layers' matrix (docs/architecture.md, Layers) beyond the known list.
bash scripts/check_layers.sh

jobs=$(nproc)
run_suite() {  # build-dir, extra cmake args...
  local dir=$1
  shift
  cmake -S . -B "$dir" -G Ninja -DVISTA_WERROR=ON -DVISTA_BUILD_TESTS=ON "$@"
  cmake --build "$dir" -j "$jobs"
  ctest --test-dir "$dir" -j "$jobs" --output-on-failure --timeout 900
}

echo "== release build (warnings are errors) =="
run_suite build-test -DCMAKE_BUILD_TYPE=RelWithDebInfo
if [ $sanitize -eq 1 ]; then
  # The benchmarks are built (warnings as errors) and timed in the release build only.
  echo "== AddressSanitizer + UndefinedBehaviorSanitizer build =="
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    run_suite build-asan -DCMAKE_BUILD_TYPE=Debug -DVISTA_SANITIZE=ON -DVISTA_KERNEL_TIER=OFF \
    -DVISTA_BUILD_BENCH=OFF
  echo "== ThreadSanitizer: the dose link, device threads, real-time primitives, the session, the reconstruction thread =="
  cmake -S . -B build-tsan -G Ninja -DVISTA_WERROR=ON -DVISTA_BUILD_TESTS=ON -DVISTA_BUILD_BENCH=OFF \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVISTA_TSAN=ON
  cmake --build build-tsan -j "$jobs" --target link_tests session_tests recon_tests
  TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 build-tsan/tests/link_tests
  TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 build-tsan/tests/session_tests
  TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 build-tsan/tests/recon_tests
  echo "== fuzzing the parsers of outside bytes (libFuzzer, bounded time) =="
  bash scripts/fuzz.sh
fi

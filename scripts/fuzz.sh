#!/usr/bin/env bash
# Builds the libFuzzer targets with clang and runs each for a bounded time (FUZZ_SECONDS,
# default 45) from the seed corpus in tests/fuzz/corpus; a crash, leak or an input that takes
# over 2 GiB fails the run and leaves the input in build-fuzz/findings.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-45}
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DVISTA_FUZZ=ON -DVISTA_BUILD_BENCH=OFF -DVISTA_BUILD_TESTS=ON > /dev/null
cmake --build build-fuzz -j "$(nproc)" --target metaimage_fuzzer nrrd_fuzzer scene_file_fuzzer igtl_fuzzer hid_fuzzer y4m_fuzzer plus_config_fuzzer
mkdir -p build-fuzz/findings
for f in metaimage nrrd scene_file igtl hid y4m plus_config; do
  corpus=$(mktemp -d)
  [ -d "tests/fuzz/corpus/$f" ] && cp "tests/fuzz/corpus/$f"/* "$corpus"/
  echo "== fuzzing $f for ${seconds} s =="
  build-fuzz/tests/${f}_fuzzer "$corpus" -max_total_time="$seconds" -max_len=65536 \
    -rss_limit_mb=2048 -artifact_prefix=build-fuzz/findings/${f}- -print_final_stats=1 2>&1 |
    grep -E "^#|stat::|ERROR|SUMMARY|Done" | tail -8
  rm -rf "$corpus"
done

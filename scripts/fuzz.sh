#!/usr/bin/env bash
# Builds the libFuzzer targets with clang and runs each for a bounded time (FUZZ_SECONDS,
# default 45) from the seed corpus in tests/fuzz/corpus, as many at once as there are cores;
# a crash, leak, an input that takes over 2 GiB or over 25 s fails the run and leaves the input in
# build-fuzz/findings.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-45}
targets=(metaimage nrrd scene_file igtl hid y4m plus_config)
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DVISTA_FUZZ=ON -DVISTA_BUILD_BENCH=OFF -DVISTA_BUILD_TESTS=ON > /dev/null
cmake --build build-fuzz -j "$(nproc)" --target "${targets[@]/%/_fuzzer}"
out=build-fuzz/findings
mkdir -p "$out"

fuzz_one() {  # target; leaves its log in $out/target.log and its exit status in $out/target.rc
  local f=$1 corpus rc=0
  corpus=$(mktemp -d)
  [ -d "tests/fuzz/corpus/$f" ] && cp "tests/fuzz/corpus/$f"/* "$corpus"/
  build-fuzz/tests/${f}_fuzzer "$corpus" -max_total_time="$seconds" -max_len=65536 \
    -rss_limit_mb=2048 -timeout=25 -artifact_prefix="$out/${f}-" -print_final_stats=1 > "$out/$f.log" 2>&1 ||
    rc=$?
  rm -rf "$corpus"
  echo "$rc" > "$out/$f.rc"
}

echo "== fuzzing ${#targets[@]} targets for ${seconds} s each, $(nproc) at a time =="
for f in "${targets[@]}"; do
  rm -f "$out/$f.rc"
  while [ "$(jobs -rp | wc -l)" -ge "$(nproc)" ]; do wait -n || true; done
  fuzz_one "$f" &
done
wait
failed=0
for f in "${targets[@]}"; do
  rc=$(cat "$out/$f.rc" 2>/dev/null || echo "no status")
  echo "== $f: exit $rc =="
  if [ "$rc" = 0 ]; then
    grep -E "^#|stat::|Done" "$out/$f.log" | tail -8
  else
    tail -40 "$out/$f.log"
    failed=1
  fi
done
exit $failed

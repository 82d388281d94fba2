#!/usr/bin/env bash
# The benchmark suite in one command: sets up, builds optimised, and writes every table and
# plot into docs/benchmarks/ (frame times, accuracy against time, the VTK comparison).
# Speed is measured here, never asserted by tests. Takes about 15 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --bench
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build --target vista render_bench accuracy_knobs vtk_comparison dose_bench dose_knobs link_bench device_bench session_bench recon_bench recon_accuracy
out=docs/benchmarks
mkdir -p "$out"

echo "== vista bench (CThead when ../shared/data has it, else the demo)"
scene=demo
if [ -d ../shared/data/ct/cthead ] || [ -n "${VISTA_DATA_DIR:-}" ]; then scene=scenes/cthead.toml; fi
./build/firmware-host/vista bench "$scene" --table --stats --frames 5 | tee "$out/vista_bench.md"
echo "== the same scene with each feature switched off in turn: what a scene does not ask for costs"
./build/firmware-host/vista bench "$scene" --features --frames 5 | tee "$out/features.md"

have_cthead=0
if [ -d ../shared/data/ct/cthead ] || [ -n "${VISTA_DATA_DIR:-}" ]; then have_cthead=1; fi
if [ $have_cthead -eq 1 ]; then
  echo "== vista bench --orbit: the peers' scene, 24 views, every pixel, with what the rays cost"
  ./build/firmware-host/vista bench scenes/orbit.toml --orbit 24 --stats | tee "$out/orbit_bench.md"
  echo "== cost growth: the isosurface on 8 views, then on the anatomy 2x finer per axis (8x voxels)"
  {
    ./build/firmware-host/vista bench scenes/orbit.toml --orbit 8 --mode isosurface
    ./build/firmware-host/vista bench scenes/orbit.toml --orbit 8 --mode isosurface --upsample 2
  } | tee "$out/orbit_growth.md"
  echo "== load and peak memory of the 8x volume (the orbit scene with upsample = 2)"
  mkdir -p build/bench_tmp
  awk '{print} /^\[anatomy\]/{print "upsample = 2"}' scenes/orbit.toml >build/bench_tmp/orbit_8x.toml
  /usr/bin/time -f "peak_kb %M" -o build/bench_tmp/peak.txt ./build/firmware-host/vista render \
    build/bench_tmp/orbit_8x.toml -o build/bench_tmp/orbit_8x.png --width 64 --height 64 2>&1 \
    | tee build/bench_tmp/render.txt
  load=$(sed -n 's/.*load \([0-9.]*\) s.*/\1/p' build/bench_tmp/render.txt)
  echo "$(cat build/bench_tmp/peak.txt) voxels $((511 * 511 * 225)) load_s $load" \
    | tee "$out/memory_load.txt"
  echo "== the same with every ray on the general walk (no anatomy-only variants): what they gain"
  ./build/firmware-host/vista bench scenes/orbit.toml --orbit 24 --stats --general \
    | tee "$out/orbit_bench_general.md"
fi

echo "== Google Benchmark"
./build/bench/render_bench --benchmark_out="$out/render_bench.json" --benchmark_out_format=json \
  | tee "$out/render_bench.txt"

echo "== dose engine and the NIU dose link"
./build/bench/dose_bench | tee "$out/dose_bench.txt"
./build/bench/dose_knobs | tee "$out/dose_knobs.md"
./build/bench/link_bench | tee "$out/link_bench.md"

echo "== device threads: per-report decoding, fusion, pose history, V4L2 frames"
./build/bench/device_bench | tee "$out/device_bench.txt"

echo "== the interactive session: frame rate, motion-to-photon, joystick and dose latency"
./build/bench/session_bench | tee "$out/session_bench.md"

echo "== the default session writing PNGs (--frames-dir): presentation must not wait for the sink"
rm -rf build/bench_tmp/frames && mkdir -p build/bench_tmp/frames
./build/firmware-host/vista run --headless --quiet --frames-dir build/bench_tmp/frames \
  | tee "$out/session_frames_dir.txt"
rm -rf build/bench_tmp/frames

echo "== freehand ultrasound reconstruction: frames per second, 820 x 616 into 0.5 mm"
./build/bench/recon_bench | tee "$out/recon_bench.txt"
./build/bench/recon_accuracy | tee "$out/recon_accuracy.md"

echo "== accuracy against time"
./build/bench/accuracy_knobs "$out"

if [ $have_cthead -eq 1 ]; then
  echo "== VTK 9.1 comparison: the same 24 orbit views, every mode, in this run"
  work=build/vtk_comparison
  ./build/bench/vtk_comparison "$work" scenes/orbit.toml 24
  xvfb-run -a /usr/bin/python3 bench/vtk_reference.py "$work" | tee "$out/vtk_comparison.md"
  for m in iso dvr mip; do
    cp "$work/vtk_${m}_0.png" "$out/vtk_${m}.png"
    cp "$work/vista_${m}_0.png" "$out/vista_${m}.png"
    cp "$work/reference_${m}_0.png" "$out/reference_${m}.png"
  done
else
  echo "== VTK 9.1 comparison skipped: it needs CThead (../shared/data/ct/cthead or VISTA_DATA_DIR)"
fi
echo "== issue 17's targets from this run's tables"
python3 bench/targets.py "$out"
echo "results in $out/"

#!/usr/bin/env bash
# Sets up, builds, and runs the main job: renders the built-in demo scene to demo.png (and
# shows it in a window when a display is present), then the demo with its dose computed by
# the dose engine, started on loopback and streamed over the NIU link, to engine.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVISTA_BUILD_TESTS=OFF
cmake --build build --target vista
window=()
if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then window=(--window); fi
./build/firmware-host/vista render demo -o demo.png "${window[@]}" "$@"
echo "demo image: $(pwd)/demo.png"
./build/firmware-host/vista render scenes/engine_demo.toml -o engine.png
echo "engine dose over the NIU link: $(pwd)/engine.png"

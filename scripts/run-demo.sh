#!/usr/bin/env bash
# Sets up, builds, and runs the main job: renders the built-in demo scene to demo.png, then runs
# the interactive session with no hardware (`vista run`): the demo patient, the dose engine on
# loopback, a scripted joystick steering a beam, a simulated head tracker, stereo side by side;
# in a window when a display is present, else headless to vista-run/ (PNG frames and a Y4M
# video). Extra arguments go to `vista run` (for example --seconds 30 or --view hmd).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVISTA_BUILD_TESTS=OFF
cmake --build build --target vista
./build/firmware-host/vista render demo -o demo.png
echo "demo image: $(pwd)/demo.png"
sinks=()
if [ -z "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then
  rm -rf vista-run
  sinks=(--frames-dir vista-run --video vista-run/session.y4m)
fi
./build/firmware-host/vista run "${sinks[@]}" "$@"

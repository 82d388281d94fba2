#!/usr/bin/env bash
# Installs every Debian package Vista needs to build, test and run; safe to re-run.
# --bench adds what the benchmarks need: the VTK comparison (VTK 9.1's Python bindings, NumPy)
# and GNU time for peak memory.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libgtest-dev libgmock-dev libbenchmark-dev
  libglm-dev libeigen3-dev libtomlplusplus-dev libcli11-dev
  libspng-dev libtinyxml2-dev zlib1g-dev libsdl2-dev libimgui-dev libhwy-dev libdcmtk-dev
  dcmtk plastimatch clang libclang-rt-14-dev libopenigtlink-dev
  xvfb xauth
  libhidapi-dev libusb-1.0-0-dev libv4l-dev
  qemu-system-x86 busybox-static kmod
)
if [ "${1:-}" = "--bench" ]; then packages+=(python3-vtk9 python3-numpy time); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi
echo "setup: installing ${missing[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
$sudo apt-get update -q
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"

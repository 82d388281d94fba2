#!/usr/bin/env bash
# The real-kernel test tier: boots Debian's own kernel under qemu (TCG) with uhid, vivid and
# dummy_hcd loaded, and runs the kernel-tier test binary inside it, chrooted into the host's
# root (shared read-only over 9p) so it uses the host's libraries; a second, writable 9p share
# brings its log and exit status back. Exits 77 (skipped) with the reason when qemu, busybox,
# kmod or the kernel package cannot be had. Usage: run_kernel_tier.sh TEST_BINARY [ARGS...]
set -euo pipefail
binary=$(realpath "$1")
shift
here=$(cd "$(dirname "$0")" && pwd)
skip() { echo "kernel tier skipped: $*"; exit 77; }

command -v qemu-system-x86_64 > /dev/null || skip "qemu-system-x86_64 is missing (scripts/setup.sh installs qemu-system-x86)"
busybox=$(command -v busybox || true)
[ -n "$busybox" ] || skip "busybox is missing (scripts/setup.sh installs busybox-static)"
ldd "$busybox" > /dev/null 2>&1 && skip "$busybox is not static (install busybox-static)"
command -v depmod > /dev/null || skip "depmod is missing (scripts/setup.sh installs kmod)"
[ -d /mnt ] || skip "the host has no /mnt to mount the result share on inside the guest"

# The kernel: the version linux-image-amd64 points at, fetched once with apt-get download and
# trimmed to the modules the tier needs.
package=$(apt-cache depends linux-image-amd64 2> /dev/null | awk '/Depends: linux-image-[0-9]/ {print $2; exit}')
[ -n "$package" ] || skip "apt knows no linux-image-amd64 package"
cache=${VISTA_KERNEL_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/vista/kernel}/$package
modules="uhid hid-generic hid-logitech usbhid vivid dummy_hcd libcomposite usb_f_hid virtio_pci 9pnet_virtio 9p"
if [ ! -f "$cache/vmlinuz" ] || [ "$(cat "$cache/modules.list" 2> /dev/null)" != "$modules" ]; then
  echo "kernel tier: fetching $package (once; cached in $cache)"
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  (cd "$work" && apt-get download "$package" > /dev/null 2>&1) || skip "apt-get download $package failed (no network or mirror)"
  dpkg -x "$work"/*.deb "$work/root"
  version=$(ls "$work/root/lib/modules")
  depmod -b "$work/root" "$version"
  rm -rf "$cache"
  mkdir -p "$cache/tree/lib/modules/$version"
  for m in $modules; do
    modprobe -d "$work/root" -S "$version" --show-depends "$m"
  done | awk '/^insmod/ {print $2}' | sort -u | while read -r ko; do
    rel=${ko#"$work/root/"}
    mkdir -p "$cache/tree/$(dirname "$rel")"
    cp "$ko" "$cache/tree/$rel"
  done
  cp "$work/root/lib/modules/$version"/modules.{order,builtin,builtin.modinfo} "$cache/tree/lib/modules/$version/"
  depmod -b "$cache/tree" "$version"
  cp "$work/root/boot/vmlinuz-$version" "$cache/vmlinuz"
  echo "$modules" > "$cache/modules.list"
  rm -rf "$work"
  trap - EXIT
fi

# The initramfs: busybox, the modules and the guest's init script.
stage=$(mktemp -d)
results=$(mktemp -d)
trap 'rm -rf "$stage" "$results"' EXIT
mkdir -p "$stage"/{bin,dev,proc,sys,tmp,h}
cp "$busybox" "$stage/bin/busybox"
cp -r "$cache/tree/lib" "$stage/"
cp "$here/guest_init.sh" "$stage/init"
chmod +x "$stage/init"
(cd "$stage" && find . | "$busybox" cpio -o -H newc 2> /dev/null | gzip -1 > "$results/initrd.gz")

# What the guest runs, inside the chroot; the result share is /mnt there.
{
  echo "cd / && mkdir -p /mnt/tmp && export TMPDIR=/mnt/tmp VISTA_KERNEL_GUEST=1"
  printf '%q ' "$binary" "$@"
  echo "> /mnt/log 2>&1"
  echo "echo \$? > /mnt/rc"
} > "$results/run.sh"

echo "kernel tier: booting $package under qemu (TCG) to run $(basename "$binary")"
set +e
# -cpu max: the builds assume x86-64-v2 (SSE4.2, POPCNT), which TCG's default CPU lacks.
timeout "${VISTA_KERNEL_TIMEOUT:-400}" qemu-system-x86_64 -accel tcg -cpu max -m 1024 -smp 1 -nographic -no-reboot \
  -kernel "$cache/vmlinuz" -initrd "$results/initrd.gz" \
  -append "console=ttyS0 quiet panic=-1" \
  -virtfs local,path=/,mount_tag=hostroot,security_model=none,id=hostroot,readonly=on,multidevs=remap \
  -virtfs "local,path=$results,mount_tag=results,security_model=none,id=results" \
  > "$results/console" 2>&1
qemu_rc=$?
set -e
[ -f "$results/log" ] && cat "$results/log"
if [ ! -f "$results/rc" ]; then
  echo "kernel tier: the guest did not finish the tests (qemu exit $qemu_rc); its console:"
  tail -40 "$results/console"
  exit 1
fi
rc=$(cat "$results/rc")
echo "kernel tier: tests exited $rc"
exit "$rc"

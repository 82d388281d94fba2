#!/bin/busybox sh
# /init of the kernel tier's initramfs: loads the virtual device drivers, mounts the host's root
# (read-only) and the result share over 9p, runs /mnt/run.sh chrooted into the host root, and
# powers off. hid-logitech is the kernel driver of the Logitech reference devices; without it
# hid-generic leaves them unbound (a specific driver exists) and no hidraw node appears.
/bin/busybox --install -s /bin
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
mount -t tmpfs tmp /tmp
for m in virtio_pci 9pnet_virtio 9p uhid hid-generic hid-logitech usbhid; do
  modprobe "$m" || echo "guest: modprobe $m failed"
done
# Two nodes (capture, output) of one vivid instance for the V4L2 loop tests.
modprobe vivid n_devs=1 node_types=0x101 || echo "guest: modprobe vivid failed"
for m in dummy_hcd libcomposite usb_f_hid; do modprobe "$m" || echo "guest: modprobe $m failed"; done
mount -t configfs none /sys/kernel/config 2> /dev/null
mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144,ro hostroot /h || { echo "guest: no host root"; poweroff -f; }
mount --bind /proc /h/proc
mount -o rbind /sys /h/sys
mount --bind /dev /h/dev
mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144 results /h/mnt || { echo "guest: no result share"; poweroff -f; }
chroot /h /bin/sh /mnt/run.sh
sync
umount /h/mnt
poweroff -f

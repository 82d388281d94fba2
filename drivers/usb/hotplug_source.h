// The USB hotplug seam: arrivals and removals of USB devices and hidraw nodes, from the
// kernel's uevent netlink socket (no udev daemon needed), from libusb's hotplug callbacks
// (which need udevd with Debian's libusb), or from a fake in tests.
#pragma once

#include <cstdint>
#include <memory>

namespace vista::usb {

struct HotplugEvent {
  enum class Kind : uint8_t { arrived, left } kind = Kind::arrived;
  enum class Node : uint8_t { usb_device, hidraw } node = Node::usb_device;
  uint16_t vendor_id = 0, product_id = 0;  // usb_device only
  int busnum = 0, devnum = 0;              // usb_device only
  char name[64] = {};                      // "hidraw3", or the sysfs name ("1-1") of a USB device
  int64_t t_ns = 0;
};

class HotplugSource {
 public:
  virtual ~HotplugSource() = default;
  // Waits at most timeout_ms for the next event; false on timeout. Allocation-free.
  virtual bool next(HotplugEvent* out, int timeout_ms) = 0;
};

// Throws InputError if the netlink socket cannot be opened.
std::unique_ptr<HotplugSource> open_uevent_hotplug();
// Throws InputError if libusb has no hotplug support or cannot start.
std::unique_ptr<HotplugSource> open_libusb_hotplug();

}  // namespace vista::usb

// Kernel uevents (the NETLINK_KOBJECT_UEVENT messages udev itself listens to) parsed into the
// device arrivals and removals that hotplug handling needs. Pure and allocation-free.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

namespace vista::usb {

enum class UeventAction : uint8_t { other, add, remove, bind, unbind };

// Views into the message buffer; valid while it is.
struct Uevent {
  UeventAction action = UeventAction::other;
  std::string_view devpath, subsystem, devtype, devname;
  uint16_t vendor_id = 0, product_id = 0;  // from PRODUCT=vid/pid/bcd (usb devices)
  int busnum = 0, devnum = 0;
  bool is_usb_device() const { return subsystem == "usb" && devtype == "usb_device"; }
};

// A kernel message: "ACTION@DEVPATH\0KEY=VALUE\0..."; false for anything else (including
// udevd's own "libudev" messages). Unknown keys are ignored; malformed numbers read as 0.
bool parse_uevent(std::span<const char> message, Uevent* out);

}  // namespace vista::usb

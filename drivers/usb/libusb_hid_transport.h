// USB HID interfaces read directly through libusb: the HID transport's libusb backend.
// Written here rather than taken from hidapi-libusb because that library allocates each report
// with malloc and hands it over under a mutex, which the device threads may not do; this one
// preallocates its transfer and report ring at open and fills them on the caller's thread.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "drivers/hid/hid_transport.h"

namespace vista::usb {

// Where a USB interface sits: "BUS-PORT[.PORT...]:CONFIG.INTERFACE", which is also its name in
// /sys/bus/usb/devices and the path hidapi-libusb uses.
struct UsbInterfacePath {
  int bus = 0;
  std::vector<uint8_t> ports;
  int config = 0, interface_number = 0;
};
// Throws InputError on a malformed path.
UsbInterfacePath parse_usb_interface_path(const std::string& path);

struct UsbHidInterface {
  hid::HidDeviceInfo info;
  int interface_number = 0;
};
// Every HID-class interface on the USB buses (0 matches any id).
std::vector<UsbHidInterface> enumerate_usb_hid(uint16_t vendor_id = 0, uint16_t product_id = 0);

// Opens, detaches a kernel driver if one holds the interface (it is re-attached on close),
// claims it and reads its report descriptor with GET_DESCRIPTOR. Throws InputError naming the
// path and libusb's reason.
std::unique_ptr<hid::HidTransport> open_usb_hid(const std::string& path);

}  // namespace vista::usb

// A USB HID interface's report descriptor read over libusb (GET_DESCRIPTOR, type 0x22), for
// devices opened through hidapi's libusb backend, which has no call for it before 0.14.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vista::usb {

// Where a USB interface sits: hidapi-libusb's path "BUS-PORT[.PORT...]:CONFIG.INTERFACE".
struct UsbInterfacePath {
  int bus = 0;
  std::vector<uint8_t> ports;
  int config = 0, interface_number = 0;
};
// Throws InputError on a malformed path.
UsbInterfacePath parse_usb_interface_path(const std::string& path);

// Throws InputError naming the path and libusb's reason.
std::vector<uint8_t> read_hid_report_descriptor(const std::string& hidapi_libusb_path);

}  // namespace vista::usb

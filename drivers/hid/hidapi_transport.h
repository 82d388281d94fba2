// Real HID devices through hidapi, with the hidraw or libusb backend chosen at run time (both
// are loaded with dlopen because the two libraries export the same symbols).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "drivers/hid/hid_transport.h"

namespace vista::hid {

enum class HidBackend : uint8_t { hidraw, libusb };
const char* hid_backend_name(HidBackend b);

struct HidEnumerated {
  HidDeviceInfo info;
  uint16_t usage_page = 0, usage = 0;  // 0 from the libusb backend
  int interface_number = -1;
};

// Throws InputError naming the library if it cannot be loaded.
std::vector<HidEnumerated> enumerate_hid(HidBackend backend, uint16_t vendor_id = 0,
                                         uint16_t product_id = 0);

// Opens a device by its hidapi path and reads its report descriptor (HIDIOCGRDESC for hidraw;
// a GET_DESCRIPTOR control transfer through libusb for the libusb backend; hidapi's own
// hid_get_report_descriptor when the library is 0.14 or newer). Throws InputError naming the
// path and the reason.
std::unique_ptr<HidTransport> open_hid(HidBackend backend, const std::string& path);

// The report descriptor of a hidraw node, through the HIDIOCGRDESC ioctl.
std::vector<uint8_t> read_hidraw_descriptor(const std::string& hidraw_path);

}  // namespace vista::hid

// Finding and opening real HID devices: through hidapi's hidraw backend (/dev/hidrawN), or
// through Vista's own libusb transport (drivers/usb), chosen per device.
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
  uint16_t usage_page = 0, usage = 0;  // from hidapi's descriptor scan; 0 from libusb
  int interface_number = -1;
};

// hidraw: what hidapi lists; libusb: every HID-class USB interface. 0 matches any id.
std::vector<HidEnumerated> enumerate_hid(HidBackend backend, uint16_t vendor_id = 0,
                                         uint16_t product_id = 0);

// Opens a device by path (/dev/hidrawN, or BUS-PORT:CONFIG.INTERFACE for libusb) and reads
// its report descriptor: HIDIOCGRDESC for hidraw (hidapi 0.13 has no call for it; 0.14's
// hid_get_report_descriptor is used when built against it), GET_DESCRIPTOR over libusb.
// Throws InputError naming the path and the reason.
std::unique_ptr<HidTransport> open_hid(HidBackend backend, const std::string& path);

// The report descriptor of a hidraw node, through the HIDIOCGRDESC ioctl.
std::vector<uint8_t> read_hidraw_descriptor(const std::string& hidraw_path);

}  // namespace vista::hid

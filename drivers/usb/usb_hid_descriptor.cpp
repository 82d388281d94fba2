// Reads HID report descriptors with a libusb control transfer.
#include "drivers/usb/usb_hid_descriptor.h"

#include <libusb.h>

#include <algorithm>
#include <memory>

#include "core/error.h"

namespace vista::usb {

UsbInterfacePath parse_usb_interface_path(const std::string& path) {
  UsbInterfacePath p;
  auto fail = [&] {
    throw InputError(path,
                     "not a libusb interface path (expected BUS-PORT[.PORT]:CONFIG.INTERFACE)");
  };
  size_t pos = 0;
  auto number = [&](char end) {
    size_t k = pos;
    int v = 0;
    while (k < path.size() && path[k] >= '0' && path[k] <= '9' && v < 100000)
      v = v * 10 + (path[k++] - '0');
    if (k == pos || (end && (k >= path.size() || path[k] != end))) fail();
    pos = k + (end ? 1 : 0);
    return v;
  };
  p.bus = number('-');
  for (;;) {
    size_t k = pos;
    while (k < path.size() && path[k] >= '0' && path[k] <= '9') ++k;
    if (k >= path.size()) fail();
    const char end = path[k];
    if (end != '.' && end != ':') fail();
    const int port = number(end);
    if (port > 255 || p.ports.size() >= 7) fail();
    p.ports.push_back(uint8_t(port));
    if (end == ':') break;
  }
  p.config = number('.');
  p.interface_number = number(0);
  if (pos != path.size()) fail();
  return p;
}

std::vector<uint8_t> read_hid_report_descriptor(const std::string& path) {
  const UsbInterfacePath where = parse_usb_interface_path(path);
  libusb_context* ctx = nullptr;
  if (int e = libusb_init(&ctx); e != 0)
    throw InputError(path, std::string("libusb_init: ") + libusb_strerror(e));
  std::unique_ptr<libusb_context, void (*)(libusb_context*)> guard(ctx, libusb_exit);
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx, &list);
  libusb_device* found = nullptr;
  for (ssize_t k = 0; k < n; ++k) {
    uint8_t ports[8];
    const int np = libusb_get_port_numbers(list[k], ports, 8);
    if (libusb_get_bus_number(list[k]) == where.bus && np == int(where.ports.size()) &&
        std::equal(where.ports.begin(), where.ports.end(), ports)) {
      found = libusb_ref_device(list[k]);
    }
  }
  if (n >= 0) libusb_free_device_list(list, 1);
  if (!found) throw InputError(path, "no such USB device");
  libusb_device_handle* h = nullptr;
  const int oe = libusb_open(found, &h);
  libusb_unref_device(found);
  if (oe != 0) throw InputError(path, std::string("libusb_open: ") + libusb_strerror(oe));
  std::vector<uint8_t> d(4096);
  // Standard request, recipient interface: the HID class descriptor of type Report (0x22).
  const int got =
      libusb_control_transfer(h, uint8_t(int(LIBUSB_ENDPOINT_IN) | int(LIBUSB_RECIPIENT_INTERFACE)),
                              LIBUSB_REQUEST_GET_DESCRIPTOR, 0x2200,
                              uint16_t(where.interface_number), d.data(), uint16_t(d.size()), 2000);
  libusb_close(h);
  if (got <= 0) {
    throw InputError(path, std::string("GET_DESCRIPTOR (report) failed: ") +
                               (got < 0 ? libusb_strerror(got) : "empty"));
  }
  d.resize(size_t(got));
  return d;
}

}  // namespace vista::usb

// hidraw devices through hidapi behind the HID transport seam; libusb devices through
// drivers/usb.
#include "drivers/hid/hid_devices.h"

#include <fcntl.h>
#include <hidapi/hidapi.h>
#include <linux/hidraw.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>

#include "core/error.h"
#include "core/monotonic_clock.h"
#include "drivers/usb/libusb_hid_transport.h"

namespace vista::hid {
namespace {

std::string narrow(const wchar_t* w) {
  std::string s;
  if (!w) return s;
  for (; *w; ++w) s += (*w < 128) ? char(*w) : '?';
  return s;
}

void init_hidapi() {
  static std::once_flag once;
  static int result = 0;
  std::call_once(once, [] { result = hid_init(); });
  if (result != 0) throw InputError("hidapi", "hid_init failed");
}

// hidapi-hidraw's read is a poll and a read into the caller's buffer: nothing allocated or
// locked, so device threads may call it.
class HidrawTransport final : public HidTransport {
 public:
  HidrawTransport(hid_device* dev, HidDeviceInfo info, std::vector<uint8_t> descriptor)
      : dev_(dev), info_(std::move(info)), descriptor_(std::move(descriptor)) {}
  ~HidrawTransport() override { hid_close(dev_); }

  const HidDeviceInfo& info() const override { return info_; }
  std::span<const uint8_t> report_descriptor() const override { return descriptor_; }

  HidRead read(std::span<uint8_t> buffer, int timeout_ms) override {
    HidRead r;
    const int n = hid_read_timeout(dev_, buffer.data(), buffer.size(), timeout_ms);
    r.t_ns = monotonic_ns();
    if (n > 0) {
      r.status = HidIo::ok;
      r.size = size_t(n);
    } else if (n < 0) {
      // hidraw fails a read only once its device is gone (POLLERR|POLLHUP, then EIO). Asking
      // sysfs instead races the kernel's teardown; should it be anything else, reopening
      // succeeds and the reader carries on.
      r.status = HidIo::lost;
    }
    return r;
  }
  int write(std::span<const uint8_t> report) override {
    return hid_write(dev_, report.data(), report.size());
  }
  int send_feature(std::span<const uint8_t> report) override {
    return hid_send_feature_report(dev_, report.data(), report.size());
  }
  int get_feature(std::span<uint8_t> report) override {
    return hid_get_feature_report(dev_, report.data(), report.size());
  }
  std::string last_error() const override {
    const std::string e = narrow(hid_error(dev_));
    return e.empty() ? std::strerror(errno) : e;
  }

 private:
  hid_device* dev_;
  HidDeviceInfo info_;
  std::vector<uint8_t> descriptor_;
};

}  // namespace

const char* hid_backend_name(HidBackend b) {
  return b == HidBackend::hidraw ? "hidraw" : "libusb";
}

const char* hid_io_name(HidIo s) {
  switch (s) {
    case HidIo::ok:
      return "ok";
    case HidIo::timeout:
      return "timeout";
    case HidIo::lost:
      return "device lost";
    case HidIo::error:
      return "error";
    case HidIo::ended:
      return "recording ended";
  }
  return "?";
}

std::vector<uint8_t> read_hidraw_descriptor(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError(path, std::string("cannot open: ") + std::strerror(errno));
  int size = 0;
  hidraw_report_descriptor d{};
  bool ok = ioctl(fd, HIDIOCGRDESCSIZE, &size) == 0 && size > 0 && size <= HID_MAX_DESCRIPTOR_SIZE;
  if (ok) {
    d.size = uint32_t(size);
    ok = ioctl(fd, HIDIOCGRDESC, &d) == 0;
  }
  const int e = errno;
  ::close(fd);
  if (!ok) throw InputError(path, std::string("HIDIOCGRDESC failed: ") + std::strerror(e));
  return {d.value, d.value + d.size};
}

std::vector<HidEnumerated> enumerate_hid(HidBackend backend, uint16_t vendor_id,
                                         uint16_t product_id) {
  std::vector<HidEnumerated> out;
  if (backend == HidBackend::libusb) {
    for (const auto& u : usb::enumerate_usb_hid(vendor_id, product_id)) {
      HidEnumerated e;
      e.info = u.info;
      e.interface_number = u.interface_number;
      out.push_back(std::move(e));
    }
    return out;
  }
  init_hidapi();
  hid_device_info* head = hid_enumerate(vendor_id, product_id);
  for (hid_device_info* d = head; d; d = d->next) {
    HidEnumerated e;
    e.info.path = d->path ? d->path : "";
    e.info.vendor_id = d->vendor_id;
    e.info.product_id = d->product_id;
    e.info.name = narrow(d->product_string);
    e.info.serial = narrow(d->serial_number);
    e.info.bus = d->bus_type == HID_API_BUS_USB ? 3 : d->bus_type == HID_API_BUS_BLUETOOTH ? 5 : 0;
    e.usage_page = d->usage_page;
    e.usage = d->usage;
    e.interface_number = d->interface_number;
    out.push_back(std::move(e));
  }
  hid_free_enumeration(head);
  return out;
}

std::unique_ptr<HidTransport> open_hid(HidBackend backend, const std::string& path) {
  if (backend == HidBackend::libusb) return usb::open_usb_hid(path);
  HidDeviceInfo info;
  info.path = path;
  for (const HidEnumerated& e : enumerate_hid(backend)) {
    if (e.info.path == path) info = e.info;
  }
  init_hidapi();
  hid_device* dev = hid_open_path(path.c_str());
  if (!dev) throw InputError(path, "hid_open_path failed: " + narrow(hid_error(nullptr)));
#if HID_API_VERSION >= HID_API_MAKE_VERSION(0, 14, 0)
  std::vector<uint8_t> descriptor(HID_API_MAX_REPORT_DESCRIPTOR_SIZE);
  const int n = hid_get_report_descriptor(dev, descriptor.data(), descriptor.size());
  if (n <= 0) {
    hid_close(dev);
    throw InputError(path, "hid_get_report_descriptor failed");
  }
  descriptor.resize(size_t(n));
#else
  std::vector<uint8_t> descriptor;
  try {
    descriptor = read_hidraw_descriptor(path);
  } catch (...) {
    hid_close(dev);
    throw;
  }
#endif
  return std::make_unique<HidrawTransport>(dev, std::move(info), std::move(descriptor));
}

}  // namespace vista::hid

// hidapi behind the HID transport seam: the library is loaded with dlopen so one program can
// use either backend, and newer calls are looked up rather than linked.
#include "drivers/hid/hidapi_transport.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <hidapi/hidapi.h>
#include <linux/hidraw.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <cwchar>
#include <mutex>

#include "core/error.h"
#include "core/monotonic_clock.h"
#include "drivers/usb/usb_hid_descriptor.h"

namespace vista::hid {
namespace {

std::string narrow(const wchar_t* w) {
  std::string s;
  if (!w) return s;
  for (; *w; ++w) s += (*w < 128) ? char(*w) : '?';
  return s;
}

// The functions used, from one backend library.
struct HidapiLibrary {
  void* handle = nullptr;
  int (*init)() = nullptr;
  hid_device_info* (*enumerate)(unsigned short, unsigned short) = nullptr;
  void (*free_enumeration)(hid_device_info*) = nullptr;
  hid_device* (*open_path)(const char*) = nullptr;
  void (*close)(hid_device*) = nullptr;
  int (*read_timeout)(hid_device*, unsigned char*, size_t, int) = nullptr;
  int (*write)(hid_device*, const unsigned char*, size_t) = nullptr;
  int (*send_feature)(hid_device*, const unsigned char*, size_t) = nullptr;
  int (*get_feature)(hid_device*, unsigned char*, size_t) = nullptr;
  const wchar_t* (*error)(hid_device*) = nullptr;
  // hidapi 0.14 and newer; null with Debian 12's 0.13.
  int (*get_report_descriptor)(hid_device*, unsigned char*, size_t) = nullptr;
};

const HidapiLibrary& library(HidBackend backend) {
  static HidapiLibrary libs[2];
  static std::once_flag once[2];
  static std::string failure[2];
  const int k = int(backend);
  std::call_once(once[k], [&] {
    const char* name =
        backend == HidBackend::hidraw ? "libhidapi-hidraw.so.0" : "libhidapi-libusb.so.0";
    HidapiLibrary& l = libs[k];
    l.handle = dlopen(name, RTLD_NOW | RTLD_LOCAL);
    if (!l.handle) {
      failure[k] = std::string(name) + ": " + dlerror() + " (Debian package libhidapi-dev)";
      return;
    }
    auto get = [&](auto& fn, const char* sym) {
      fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(l.handle, sym));
      if (!fn && failure[k].empty()) failure[k] = std::string(name) + " has no " + sym;
    };
    get(l.init, "hid_init");
    get(l.enumerate, "hid_enumerate");
    get(l.free_enumeration, "hid_free_enumeration");
    get(l.open_path, "hid_open_path");
    get(l.close, "hid_close");
    get(l.read_timeout, "hid_read_timeout");
    get(l.write, "hid_write");
    get(l.send_feature, "hid_send_feature_report");
    get(l.get_feature, "hid_get_feature_report");
    get(l.error, "hid_error");
    l.get_report_descriptor = reinterpret_cast<decltype(l.get_report_descriptor)>(
        dlsym(l.handle, "hid_get_report_descriptor"));
    if (failure[k].empty() && l.init() != 0) failure[k] = std::string(name) + ": hid_init failed";
  });
  if (!failure[k].empty()) throw InputError("hidapi", failure[k]);
  return libs[k];
}

class HidapiTransport final : public HidTransport {
 public:
  HidapiTransport(const HidapiLibrary& lib, hid_device* dev, HidDeviceInfo info,
                  std::vector<uint8_t> descriptor)
      : lib_(lib), dev_(dev), info_(std::move(info)), descriptor_(std::move(descriptor)) {}
  ~HidapiTransport() override { lib_.close(dev_); }

  const HidDeviceInfo& info() const override { return info_; }
  std::span<const uint8_t> report_descriptor() const override { return descriptor_; }

  HidRead read(std::span<uint8_t> buffer, int timeout_ms) override {
    HidRead r;
    const int n = lib_.read_timeout(dev_, buffer.data(), buffer.size(), timeout_ms);
    r.t_ns = monotonic_ns();
    if (n > 0) {
      r.status = HidIo::ok;
      r.size = size_t(n);
    } else if (n == 0) {
      r.status = HidIo::timeout;
    } else {
      // With either backend hidapi's read fails only once the device is gone: hidraw polls
      // POLLERR|POLLHUP and reads EIO when its device no longer exists, hidapi-libusb when its
      // transfer reports NO_DEVICE. (Asking sysfs instead races the kernel's teardown.) If it
      // was something else, reopening succeeds and the reader carries on.
      r.status = HidIo::lost;
    }
    return r;
  }
  int write(std::span<const uint8_t> report) override {
    return lib_.write(dev_, report.data(), report.size());
  }
  int send_feature(std::span<const uint8_t> report) override {
    return lib_.send_feature(dev_, report.data(), report.size());
  }
  int get_feature(std::span<uint8_t> report) override {
    return lib_.get_feature(dev_, report.data(), report.size());
  }
  std::string last_error() const override {
    const std::string e = narrow(lib_.error(dev_));
    return e.empty() ? std::strerror(errno) : e;
  }

 private:
  const HidapiLibrary& lib_;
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
  const bool ok = ioctl(fd, HIDIOCGRDESCSIZE, &size) == 0 && size > 0 &&
                  size <= HID_MAX_DESCRIPTOR_SIZE &&
                  (d.size = uint32_t(size), ioctl(fd, HIDIOCGRDESC, &d) == 0);
  const int e = errno;
  ::close(fd);
  if (!ok) throw InputError(path, std::string("HIDIOCGRDESC failed: ") + std::strerror(e));
  return {d.value, d.value + d.size};
}

std::vector<HidEnumerated> enumerate_hid(HidBackend backend, uint16_t vendor_id,
                                         uint16_t product_id) {
  const HidapiLibrary& lib = library(backend);
  std::vector<HidEnumerated> out;
  hid_device_info* head = lib.enumerate(vendor_id, product_id);
  for (hid_device_info* d = head; d; d = d->next) {
    HidEnumerated e;
    e.info.path = d->path ? d->path : "";
    e.info.vendor_id = d->vendor_id;
    e.info.product_id = d->product_id;
    e.info.name = narrow(d->product_string);
    e.info.serial = narrow(d->serial_number);
#if HID_API_VERSION >= HID_API_MAKE_VERSION(0, 13, 0)
    e.info.bus = d->bus_type == HID_API_BUS_USB ? 3 : d->bus_type == HID_API_BUS_BLUETOOTH ? 5 : 0;
#endif
    e.usage_page = d->usage_page;
    e.usage = d->usage;
    e.interface_number = d->interface_number;
    out.push_back(std::move(e));
  }
  lib.free_enumeration(head);
  return out;
}

std::unique_ptr<HidTransport> open_hid(HidBackend backend, const std::string& path) {
  const HidapiLibrary& lib = library(backend);
  HidDeviceInfo info;
  info.path = path;
  for (const HidEnumerated& e : enumerate_hid(backend)) {
    if (e.info.path == path) info = e.info;
  }
  // The libusb backend claims the interface on open, so the descriptor is read before it.
  std::vector<uint8_t> descriptor;
  if (!lib.get_report_descriptor) {
    descriptor = backend == HidBackend::hidraw ? read_hidraw_descriptor(path)
                                               : usb::read_hid_report_descriptor(path);
  }
  hid_device* dev = lib.open_path(path.c_str());
  if (!dev) {
    throw InputError(path, std::string("hid_open_path failed (") + hid_backend_name(backend) +
                               " backend): " + narrow(lib.error(nullptr)));
  }
  if (lib.get_report_descriptor) {
    descriptor.resize(HID_API_MAX_REPORT_DESCRIPTOR_SIZE);
    const int n = lib.get_report_descriptor(dev, descriptor.data(), descriptor.size());
    if (n <= 0) {
      lib.close(dev);
      throw InputError(path, "hid_get_report_descriptor failed");
    }
    descriptor.resize(size_t(n));
  }
  return std::make_unique<HidapiTransport>(lib, dev, std::move(info), std::move(descriptor));
}

}  // namespace vista::hid

// libusb HID transport: an interrupt-IN transfer kept in flight, completed reports copied into a
// fixed ring, control transfers for feature reports.
#include "drivers/usb/libusb_hid_transport.h"

#include <libusb.h>

#include <algorithm>
#include <cstring>

#include "core/error.h"
#include "core/monotonic_clock.h"

namespace vista::usb {
namespace {

constexpr int kRingReports = 32;
constexpr uint8_t kHidGetReport = 0x01, kHidSetReport = 0x09;
constexpr uint16_t kInputReport = 1 << 8, kOutputReport = 2 << 8, kFeatureReport = 3 << 8;

std::string usb_error(const char* what, int e) {
  return std::string(what) + ": " + libusb_strerror(e);
}

std::string path_of(libusb_device* dev, int config, int interface_number) {
  uint8_t ports[8];
  const int np = libusb_get_port_numbers(dev, ports, 8);
  std::string p = std::to_string(libusb_get_bus_number(dev)) + "-";
  for (int k = 0; k < np; ++k) p += (k ? "." : "") + std::to_string(ports[k]);
  return p + ":" + std::to_string(config) + "." + std::to_string(interface_number);
}

std::string ascii_string(libusb_device_handle* h, uint8_t index) {
  if (!h || index == 0) return {};
  unsigned char buf[256];
  const int n = libusb_get_string_descriptor_ascii(h, index, buf, sizeof buf);
  return n > 0 ? std::string(reinterpret_cast<char*>(buf), size_t(n)) : std::string();
}

struct Context {
  libusb_context* ctx = nullptr;
  Context() {
    if (int e = libusb_init(&ctx); e != 0) throw InputError("libusb", usb_error("libusb_init", e));
  }
  ~Context() { libusb_exit(ctx); }
};

class LibusbHidTransport final : public hid::HidTransport {
 public:
  explicit LibusbHidTransport(const std::string& path) {
    info_.path = path;
    const UsbInterfacePath where = parse_usb_interface_path(path);
    interface_ = where.interface_number;
    libusb_device** list = nullptr;
    const ssize_t n = libusb_get_device_list(ctx_.ctx, &list);
    libusb_device* found = nullptr;
    for (ssize_t k = 0; k < n; ++k) {
      uint8_t ports[8];
      const int np = libusb_get_port_numbers(list[k], ports, 8);
      if (libusb_get_bus_number(list[k]) == where.bus && np == int(where.ports.size()) &&
          std::equal(where.ports.begin(), where.ports.end(), ports)) {
        found = list[k];
      }
    }
    int e = found ? libusb_open(found, &handle_) : LIBUSB_ERROR_NO_DEVICE;
    libusb_device_descriptor dd{};
    if (e == 0) e = libusb_get_device_descriptor(found, &dd);
    libusb_config_descriptor* config = nullptr;
    if (e == 0) e = libusb_get_active_config_descriptor(found, &config);
    if (n >= 0) libusb_free_device_list(list, 1);
    if (e != 0) fail(usb_error("open", e));
    info_.bus = 3;
    info_.vendor_id = dd.idVendor;
    info_.product_id = dd.idProduct;
    info_.name = ascii_string(handle_, dd.iProduct);
    info_.serial = ascii_string(handle_, dd.iSerialNumber);
    for (int i = 0; i < config->bNumInterfaces; ++i) {
      const libusb_interface_descriptor& alt = config->interface[i].altsetting[0];
      if (alt.bInterfaceNumber != interface_) continue;
      for (int k = 0; k < alt.bNumEndpoints; ++k) {
        const libusb_endpoint_descriptor& ep = alt.endpoint[k];
        if ((ep.bmAttributes & 3) != LIBUSB_TRANSFER_TYPE_INTERRUPT) continue;
        if (ep.bEndpointAddress & LIBUSB_ENDPOINT_IN) {
          if (!ep_in_) ep_in_ = ep.bEndpointAddress, max_packet_ = ep.wMaxPacketSize;
        } else if (!ep_out_) {
          ep_out_ = ep.bEndpointAddress;
        }
      }
    }
    libusb_free_config_descriptor(config);
    if (!ep_in_ || max_packet_ == 0)
      fail("interface " + std::to_string(interface_) + " has no interrupt IN endpoint");
    libusb_set_auto_detach_kernel_driver(handle_, 1);
    if ((e = libusb_claim_interface(handle_, interface_)) != 0)
      fail(usb_error("claim interface", e));
    claimed_ = true;
    descriptor_.resize(4096);
    const int got = libusb_control_transfer(
        handle_, uint8_t(int(LIBUSB_ENDPOINT_IN) | int(LIBUSB_RECIPIENT_INTERFACE)),
        LIBUSB_REQUEST_GET_DESCRIPTOR, 0x2200, uint16_t(interface_), descriptor_.data(),
        uint16_t(descriptor_.size()), 2000);
    if (got <= 0)
      fail(got < 0 ? usb_error("GET_DESCRIPTOR (report)", got) : "empty report descriptor");
    descriptor_.resize(size_t(got));
    ring_.resize(size_t(kRingReports) * max_packet_);
    transfer_buffer_.resize(max_packet_);
    transfer_ = libusb_alloc_transfer(0);
    libusb_fill_interrupt_transfer(transfer_, handle_, ep_in_, transfer_buffer_.data(),
                                   int(max_packet_), &LibusbHidTransport::completed, this, 0);
    if ((e = libusb_submit_transfer(transfer_)) != 0) fail(usb_error("submit", e));
    in_flight_ = true;
  }

  ~LibusbHidTransport() override { close(); }

  const hid::HidDeviceInfo& info() const override { return info_; }
  std::span<const uint8_t> report_descriptor() const override { return descriptor_; }

  hid::HidRead read(std::span<uint8_t> buffer, int timeout_ms) override {
    hid::HidRead r;
    const int64_t deadline = monotonic_ns() + int64_t(std::max(timeout_ms, 0)) * 1'000'000;
    for (;;) {
      if (head_ != tail_) {
        const Slot& s = slots_[tail_ % kRingReports];
        r.size = std::min(buffer.size(), s.size);
        std::memcpy(buffer.data(), &ring_[(tail_ % kRingReports) * max_packet_], r.size);
        r.t_ns = s.t_ns;
        r.status = hid::HidIo::ok;
        ++tail_;
        return r;
      }
      if (lost_) {
        r.status = hid::HidIo::lost;
        return r;
      }
      const int64_t left_ns = timeout_ms < 0 ? 100'000'000 : deadline - monotonic_ns();
      if (left_ns <= 0) return r;  // timeout
      timeval tv{time_t(left_ns / 1'000'000'000), suseconds_t((left_ns % 1'000'000'000) / 1000)};
      const int e = libusb_handle_events_timeout_completed(ctx_.ctx, &tv, nullptr);
      if (e == LIBUSB_ERROR_NO_DEVICE) lost_ = true;
    }
  }

  int write(std::span<const uint8_t> report) override {
    if (report.empty()) return -1;
    if (ep_out_) {
      // Interrupt OUT carries the ID byte only when the device uses IDs.
      const auto data = report[0] == 0 ? report.subspan(1) : report;
      int done = 0;
      const int e = libusb_interrupt_transfer(handle_, ep_out_, const_cast<uint8_t*>(data.data()),
                                              int(data.size()), &done, 1000);
      return e == 0 ? done + (report[0] == 0 ? 1 : 0) : -1;
    }
    return set_report(kOutputReport, report);
  }
  int send_feature(std::span<const uint8_t> report) override {
    return set_report(kFeatureReport, report);
  }
  int get_feature(std::span<uint8_t> report) override {
    return report_request(LIBUSB_ENDPOINT_IN, kHidGetReport, kFeatureReport, report.data(),
                          report.size());
  }
  std::string last_error() const override {
    return lost_ ? "USB device gone" : last_error_ == 0 ? "no error" : libusb_strerror(last_error_);
  }

 private:
  struct Slot {
    size_t size = 0;
    int64_t t_ns = 0;
  };

  [[noreturn]] void fail(const std::string& what) {
    close();
    throw InputError(info_.path, what);
  }

  int note(int e) {
    last_error_ = e;
    if (e == LIBUSB_ERROR_NO_DEVICE) lost_ = true;
    return -1;
  }

  int set_report(uint16_t type, std::span<const uint8_t> report) {
    // libusb takes a mutable buffer for either direction; OUT transfers only read it.
    return report_request(LIBUSB_ENDPOINT_OUT, kHidSetReport, type,
                          const_cast<uint8_t*>(report.data()), report.size());
  }

  // HID class GET_REPORT / SET_REPORT on the interface. The report's first byte is its ID, sent in
  // wValue and, when non-zero, also as the first data byte (HID 1.11, 7.2.1).
  int report_request(int direction, uint8_t request, uint16_t type, uint8_t* report, size_t size) {
    if (size == 0) return -1;
    const uint8_t id = report[0];
    uint8_t* data = id == 0 ? report + 1 : report;
    const size_t length = id == 0 ? size - 1 : size;
    const int n = libusb_control_transfer(
        handle_,
        uint8_t(direction | int(LIBUSB_REQUEST_TYPE_CLASS) | int(LIBUSB_RECIPIENT_INTERFACE)),
        request, uint16_t(type | id), uint16_t(interface_), data, uint16_t(length), 1000);
    if (n < 0) return note(n);
    return n + (id == 0 ? 1 : 0);
  }

  static void LIBUSB_CALL completed(libusb_transfer* t) {
    auto* self = static_cast<LibusbHidTransport*>(t->user_data);
    switch (t->status) {
      case LIBUSB_TRANSFER_COMPLETED:
        // A HID report is never empty, but a device may end a full-packet report with a
        // zero-length packet (the Linux HID gadget does): skip those.
        if (t->actual_length == 0) break;
        if (self->head_ - self->tail_ < kRingReports) {  // full: the newest is dropped and counted
          const size_t k = self->head_ % kRingReports;
          std::memcpy(&self->ring_[k * self->max_packet_], t->buffer, size_t(t->actual_length));
          self->slots_[k] = {size_t(t->actual_length), monotonic_ns()};
          ++self->head_;
        } else {
          ++self->dropped_;
        }
        break;
      case LIBUSB_TRANSFER_NO_DEVICE:
        self->lost_ = true;
        break;
      case LIBUSB_TRANSFER_CANCELLED:
        self->in_flight_ = false;
        return;
      default:
        break;  // stall or error: try again
    }
    if (self->lost_ || libusb_submit_transfer(t) != 0) {
      self->in_flight_ = false;
      self->lost_ = true;
    }
  }

  void close() {
    if (transfer_) {
      if (in_flight_ && libusb_cancel_transfer(transfer_) == 0) {
        for (int k = 0; k < 100 && in_flight_; ++k) {
          timeval tv{0, 10000};
          libusb_handle_events_timeout_completed(ctx_.ctx, &tv, nullptr);
        }
      }
      if (!in_flight_) libusb_free_transfer(transfer_);  // else leaked rather than freed in flight
      transfer_ = nullptr;
    }
    if (claimed_) libusb_release_interface(handle_, interface_);  // re-attaches the kernel driver
    claimed_ = false;
    if (handle_) libusb_close(handle_);
    handle_ = nullptr;
  }

  Context ctx_;
  hid::HidDeviceInfo info_;
  libusb_device_handle* handle_ = nullptr;
  int interface_ = 0;
  uint8_t ep_in_ = 0, ep_out_ = 0;
  size_t max_packet_ = 0;
  bool claimed_ = false, in_flight_ = false, lost_ = false;
  int last_error_ = 0;
  std::vector<uint8_t> descriptor_, ring_, transfer_buffer_;
  Slot slots_[kRingReports];
  uint64_t head_ = 0, tail_ = 0, dropped_ = 0;
  libusb_transfer* transfer_ = nullptr;
};

}  // namespace

UsbInterfacePath parse_usb_interface_path(const std::string& path) {
  UsbInterfacePath p;
  auto fail = [&] {
    throw InputError(path, "not a USB interface path (expected BUS-PORT[.PORT]:CONFIG.INTERFACE)");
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

std::vector<UsbHidInterface> enumerate_usb_hid(uint16_t vendor_id, uint16_t product_id) {
  Context ctx;
  std::vector<UsbHidInterface> out;
  libusb_device** list = nullptr;
  const ssize_t n = libusb_get_device_list(ctx.ctx, &list);
  for (ssize_t k = 0; k < n; ++k) {
    libusb_device_descriptor dd{};
    if (libusb_get_device_descriptor(list[k], &dd) != 0) continue;
    if ((vendor_id && dd.idVendor != vendor_id) || (product_id && dd.idProduct != product_id))
      continue;
    libusb_config_descriptor* config = nullptr;
    if (libusb_get_active_config_descriptor(list[k], &config) != 0) continue;
    libusb_device_handle* h = nullptr;
    if (libusb_open(list[k], &h) != 0) h = nullptr;  // names need access; ids do not
    for (int i = 0; i < config->bNumInterfaces; ++i) {
      const libusb_interface_descriptor& alt = config->interface[i].altsetting[0];
      if (alt.bInterfaceClass != LIBUSB_CLASS_HID) continue;
      UsbHidInterface u;
      u.interface_number = alt.bInterfaceNumber;
      u.info.path = path_of(list[k], config->bConfigurationValue, alt.bInterfaceNumber);
      u.info.bus = 3;
      u.info.vendor_id = dd.idVendor;
      u.info.product_id = dd.idProduct;
      u.info.name = ascii_string(h, dd.iProduct);
      u.info.serial = ascii_string(h, dd.iSerialNumber);
      out.push_back(std::move(u));
    }
    if (h) libusb_close(h);
    libusb_free_config_descriptor(config);
  }
  if (n >= 0) libusb_free_device_list(list, 1);
  return out;
}

std::unique_ptr<hid::HidTransport> open_usb_hid(const std::string& path) {
  return std::make_unique<LibusbHidTransport>(path);
}

}  // namespace vista::usb

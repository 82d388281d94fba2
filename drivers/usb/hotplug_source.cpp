// Hotplug sources: the kernel's uevent netlink socket and libusb's hotplug callbacks.
#include "drivers/usb/hotplug_source.h"

#include <libusb.h>
#include <linux/netlink.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/error.h"
#include "core/monotonic_clock.h"
#include "drivers/usb/uevent.h"

namespace vista::usb {
namespace {

void set_name(HotplugEvent* e, std::string_view s) {
  const size_t n = std::min(s.size(), sizeof e->name - 1);
  std::memcpy(e->name, s.data(), n);
  e->name[n] = 0;
}

class UeventHotplugSource final : public HotplugSource {
 public:
  UeventHotplugSource() {
    fd_ = socket(AF_NETLINK, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, NETLINK_KOBJECT_UEVENT);
    if (fd_ < 0) throw InputError("uevent netlink socket", std::strerror(errno));
    sockaddr_nl addr{};
    addr.nl_family = AF_NETLINK;
    addr.nl_groups = 1;  // the kernel's own broadcasts (udevd re-broadcasts on group 2)
    if (bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      const int e = errno;
      ::close(fd_);
      throw InputError("uevent netlink socket", std::string("bind: ") + std::strerror(e));
    }
  }
  ~UeventHotplugSource() override { ::close(fd_); }

  bool next(HotplugEvent* out, int timeout_ms) override {
    const int64_t deadline = monotonic_ns() + int64_t(timeout_ms) * 1'000'000;
    for (;;) {
      const ssize_t n = recv(fd_, buffer_.data(), buffer_.size(), 0);
      if (n > 0) {
        Uevent u;
        if (parse_uevent(std::span(buffer_.data(), size_t(n)), &u) && to_event(u, out)) return true;
        continue;
      }
      const int64_t left_ms = (deadline - monotonic_ns()) / 1'000'000;
      if (left_ms <= 0) return false;
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, int(left_ms)) <= 0) return false;
    }
  }

 private:
  static bool to_event(const Uevent& u, HotplugEvent* out) {
    HotplugEvent e;
    if (u.action == UeventAction::add)
      e.kind = HotplugEvent::Kind::arrived;
    else if (u.action == UeventAction::remove)
      e.kind = HotplugEvent::Kind::left;
    else
      return false;
    if (u.is_usb_device()) {
      e.node = HotplugEvent::Node::usb_device;
      e.vendor_id = u.vendor_id;
      e.product_id = u.product_id;
      e.busnum = u.busnum;
      e.devnum = u.devnum;
      set_name(&e, u.devpath.substr(u.devpath.rfind('/') + 1));
    } else if (u.subsystem == "hidraw") {
      e.node = HotplugEvent::Node::hidraw;
      set_name(&e, u.devpath.substr(u.devpath.rfind('/') + 1));
    } else {
      return false;
    }
    e.t_ns = monotonic_ns();
    *out = e;
    return true;
  }

  int fd_ = -1;
  std::array<char, 8192> buffer_{};
};

class LibusbHotplugSource final : public HotplugSource {
 public:
  LibusbHotplugSource() {
    if (int e = libusb_init(&ctx_); e != 0) throw InputError("libusb", libusb_strerror(e));
    if (!libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)) {
      libusb_exit(ctx_);
      throw InputError("libusb", "this libusb has no hotplug support");
    }
    const int e = libusb_hotplug_register_callback(
        ctx_, LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED | LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT,
        LIBUSB_HOTPLUG_ENUMERATE, LIBUSB_HOTPLUG_MATCH_ANY, LIBUSB_HOTPLUG_MATCH_ANY,
        LIBUSB_HOTPLUG_MATCH_ANY, &LibusbHotplugSource::callback, this, &handle_);
    if (e != LIBUSB_SUCCESS) {
      libusb_exit(ctx_);
      throw InputError("libusb", std::string("hotplug registration: ") + libusb_strerror(e));
    }
  }
  ~LibusbHotplugSource() override {
    libusb_hotplug_deregister_callback(ctx_, handle_);
    libusb_exit(ctx_);
  }

  bool next(HotplugEvent* out, int timeout_ms) override {
    if (head_ == tail_) {
      timeval tv{timeout_ms / 1000, (timeout_ms % 1000) * 1000};
      libusb_handle_events_timeout_completed(ctx_, &tv, nullptr);
    }
    if (head_ == tail_) return false;
    *out = queue_[tail_++ % queue_.size()];
    return true;
  }

 private:
  static int callback(libusb_context*, libusb_device* dev, libusb_hotplug_event event, void* self) {
    auto* s = static_cast<LibusbHotplugSource*>(self);
    HotplugEvent e;
    e.kind = event == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED ? HotplugEvent::Kind::arrived
                                                          : HotplugEvent::Kind::left;
    libusb_device_descriptor d{};
    if (libusb_get_device_descriptor(dev, &d) == 0) {
      e.vendor_id = d.idVendor;
      e.product_id = d.idProduct;
    }
    e.busnum = libusb_get_bus_number(dev);
    e.devnum = libusb_get_device_address(dev);
    uint8_t ports[8];
    const int np = libusb_get_port_numbers(dev, ports, 8);
    int len = std::snprintf(e.name, sizeof e.name, "%d-", e.busnum);
    for (int k = 0; k < np && len < int(sizeof e.name) - 5; ++k) {
      len += std::snprintf(e.name + len, sizeof e.name - size_t(len), k ? ".%d" : "%d", ports[k]);
    }
    e.t_ns = monotonic_ns();
    if (s->head_ - s->tail_ < s->queue_.size()) s->queue_[s->head_++ % s->queue_.size()] = e;
    return 0;  // stay registered
  }

  libusb_context* ctx_ = nullptr;
  libusb_hotplug_callback_handle handle_{};
  // Filled by the callback inside libusb_handle_events on the caller's own thread.
  std::array<HotplugEvent, 64> queue_{};
  size_t head_ = 0, tail_ = 0;
};

}  // namespace

std::unique_ptr<HotplugSource> open_uevent_hotplug() {
  return std::make_unique<UeventHotplugSource>();
}
std::unique_ptr<HotplugSource> open_libusb_hotplug() {
  return std::make_unique<LibusbHotplugSource>();
}

}  // namespace vista::usb

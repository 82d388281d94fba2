// A hotplug source whose events a test (or a replay) injects: arrivals and removals reach the
// device threads exactly as the kernel's would.
#pragma once

#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>

#include "core/monotonic_clock.h"
#include "core/rt/spsc_ring.h"
#include "drivers/usb/hotplug_source.h"

namespace vista::mocks {

class FakeHotplugSource final : public usb::HotplugSource {
 public:
  // Producer side (one thread).
  void arrive(const char* name, uint16_t vendor = 0, uint16_t product = 0) {
    inject(usb::HotplugEvent::Kind::arrived, name, vendor, product);
  }
  void leave(const char* name) { inject(usb::HotplugEvent::Kind::left, name, 0, 0); }

  // Consumer side (the device thread): waits in short steps up to the timeout.
  bool next(usb::HotplugEvent* out, int timeout_ms) override {
    const int64_t until = monotonic_ns() + int64_t(timeout_ms) * 1'000'000;
    do {
      if (events_.pop(out)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    } while (monotonic_ns() < until);
    return false;
  }

 private:
  void inject(usb::HotplugEvent::Kind kind, const char* name, uint16_t vendor, uint16_t product) {
    usb::HotplugEvent e;
    e.kind = kind;
    e.node = usb::HotplugEvent::Node::hidraw;
    e.vendor_id = vendor;
    e.product_id = product;
    std::strncpy(e.name, name, sizeof e.name - 1);
    e.t_ns = monotonic_ns();
    events_.push(e);
  }
  rt::SpscRing<usb::HotplugEvent, 64> events_;
};

}  // namespace vista::mocks

// A uhid pose tracker for the kernel tier that reports one pose every 4 ms until destroyed, and
// the opener a reader uses to find any named uhid device through hidraw.
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "core/pose.h"
#include "drivers/hid/hid_transport.h"
#include "tests/kernel/uhid_device.h"

namespace vista::kernel_tier {

// Opens the hidraw node of the uhid device called `name`; InputError while it is absent.
std::function<std::unique_ptr<hid::HidTransport>()> hidraw_opener(std::string name);

class PoseTrackerFeed {
 public:
  // Creates the device and waits for its hidraw node (std::runtime_error if none comes).
  PoseTrackerFeed(const std::string& name, uint16_t product, const Pose& pose);
  ~PoseTrackerFeed();

 private:
  UhidDevice device_;
  std::array<uint8_t, 64> report_{};
  size_t size_ = 0;
  std::atomic<bool> feeding_{true};
  std::thread feeder_;
};

}  // namespace vista::kernel_tier

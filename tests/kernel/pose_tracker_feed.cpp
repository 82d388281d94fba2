// The pose is encoded once; the feeder only writes it.
#include "tests/kernel/pose_tracker_feed.h"

#include <chrono>
#include <stdexcept>

#include "core/error.h"
#include "drivers/hid/hid_devices.h"
#include "drivers/hid/pose_tracker_report.h"

namespace vista::kernel_tier {

std::function<std::unique_ptr<hid::HidTransport>()> hidraw_opener(std::string name) {
  return [name = std::move(name)]() -> std::unique_ptr<hid::HidTransport> {
    const std::string node = find_hidraw_by_name(name);
    if (node.empty()) throw InputError(name, "not plugged in");
    return hid::open_hid(hid::HidBackend::hidraw, node);
  };
}

PoseTrackerFeed::PoseTrackerFeed(const std::string& name, uint16_t product, const Pose& pose)
    : device_(name, 0x1209, product, hid::pose_tracker_report_descriptor()) {
  if (device_.wait_for_hidraw(5000).empty())
    throw std::runtime_error(name + ": no hidraw node appeared");
  const hid::PoseTrackerDecoder codec(
      hid::parse_report_descriptor(hid::pose_tracker_report_descriptor()));
  hid::PoseReport r;
  r.pose = pose;
  size_ = codec.encode(r, true, report_);
  if (size_ == 0) throw std::runtime_error(name + ": the pose does not encode");
  feeder_ = std::thread([this] {
    while (feeding_) {
      device_.send_input(std::span(report_.data(), size_));
      std::this_thread::sleep_for(std::chrono::milliseconds(4));
    }
  });
}

PoseTrackerFeed::~PoseTrackerFeed() {
  feeding_ = false;
  feeder_.join();
}

}  // namespace vista::kernel_tier

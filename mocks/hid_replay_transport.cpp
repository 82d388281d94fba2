// Replay of hid-recorder files behind the HID transport seam.
#include "mocks/hid_replay_transport.h"

#include <algorithm>
#include <cstring>
#include <thread>

#include "core/monotonic_clock.h"

namespace vista::mocks {

bool wait_until_due(Pacing pacing, int64_t due_ns, int timeout_ms) {
  if (pacing == Pacing::fastest) return true;
  const int64_t now = monotonic_ns();
  const int64_t limit = timeout_ms < 0 ? INT64_MAX : now + int64_t(timeout_ms) * 1'000'000;
  if (due_ns > limit) {
    std::this_thread::sleep_for(std::chrono::nanoseconds(limit - now));
    return false;
  }
  if (due_ns > now) std::this_thread::sleep_for(std::chrono::nanoseconds(due_ns - now));
  return true;
}

HidReplayTransport::HidReplayTransport(const HidRecording& recording, int device, Pacing pacing,
                                       int64_t start_ns)
    : recording_(recording), device_(device), pacing_(pacing), start_ns_(start_ns) {
  const HidRecordedDevice& d = recording_.devices.at(size_t(device));
  info_.path = "replay:" + (d.phys.empty() ? d.name : d.phys);
  info_.bus = d.bus;
  info_.vendor_id = d.vendor_id;
  info_.product_id = d.product_id;
  info_.name = d.name;
}

hid::HidRead HidReplayTransport::read(std::span<uint8_t> buffer, int timeout_ms) {
  hid::HidRead r;
  while (next_ < recording_.events.size() && recording_.events[next_].device != device_) ++next_;
  if (lost_ || next_ >= unplug_at_) {
    lost_ = true;
    r.status = hid::HidIo::lost;
    return r;
  }
  if (next_ >= recording_.events.size()) {
    r.status = hid::HidIo::ended;
    return r;
  }
  const HidRecordedEvent& e = recording_.events[next_];
  const int64_t due = start_ns_ + e.t_ns;
  if (!wait_until_due(pacing_, due, timeout_ms)) {
    r.t_ns = monotonic_ns();
    return r;  // timeout
  }
  // Like hidraw, a report longer than the buffer is truncated.
  r.size = std::min(buffer.size(), e.report.size());
  std::memcpy(buffer.data(), e.report.data(), r.size);
  r.status = hid::HidIo::ok;
  r.t_ns = due;
  ++next_;
  ++played_;
  return r;
}

int HidReplayTransport::write(std::span<const uint8_t> report) {
  return lost_ ? -1 : int(report.size());
}

int HidReplayTransport::send_feature(std::span<const uint8_t> report) {
  if (lost_) return -1;
  ++features_sent_;
  last_feature_size_ = std::min(report.size(), last_feature_.size());
  std::memcpy(last_feature_.data(), report.data(), last_feature_size_);
  return int(report.size());
}

int HidReplayTransport::get_feature(std::span<uint8_t>) {
  return -1;
}

std::string HidReplayTransport::last_error() const {
  return lost_ ? "replayed device unplugged" : "recordings carry no feature reports to read";
}

}  // namespace vista::mocks

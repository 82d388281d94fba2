// The HID device classes wired to the real-time primitives: a joystick or 6-DoF controller
// into a latest-value triple buffer, pose trackers and IMU head trackers into pose histories.
// Bad reports (wrong length, unknown ID, zero quaternion, time going backwards) are counted and
// dropped; the last good values stay.
#pragma once

#include <array>
#include <atomic>
#include <optional>

#include "core/rt/pose_history.h"
#include "core/rt/triple_buffer.h"
#include "drivers/hid/axis_device.h"
#include "drivers/hid/imu_fusion.h"
#include "drivers/hid/pose_tracker_report.h"
#include "firmware-host/devices/hid_reader.h"

namespace vista::devices {

struct SinkCounters {
  std::atomic<uint64_t> decoded{0}, bad{0}, backwards{0};
  std::atomic<const char*> last_problem{""};
  void reject(const char* why, bool backwards_in_time = false) {
    (backwards_in_time ? backwards : bad).fetch_add(1, std::memory_order_relaxed);
    last_problem.store(why, std::memory_order_relaxed);
  }
};

class JoystickSink final : public HidReportSink {
 public:
  explicit JoystickSink(double dead_zone = 0.05) : dead_zone_(dead_zone) {}
  void opened(hid::HidTransport& t) override;
  void report(std::span<const uint8_t> bytes, int64_t t_ns) override;
  // Reader side (control thread): true when a newer state was taken.
  bool latest(hid::AxisState* out);
  const SinkCounters& counters() const { return counters_; }
  uint64_t bad_reports() const override { return counters_.bad + counters_.backwards; }
  const char* last_problem() const override { return counters_.last_problem; }
  hid::DeviceClass device_class() const { return class_.load(); }

 private:
  double dead_zone_;
  std::optional<hid::AxisDevice> device_;
  hid::AxisState state_;
  int64_t last_t_ = 0;
  rt::TripleBuffer<hid::AxisState> out_;
  SinkCounters counters_;
  std::atomic<hid::DeviceClass> class_{hid::DeviceClass::unknown};
};

// Sensor k's samples go to histories[k] (null: ignored).
class PoseTrackerSink final : public HidReportSink {
 public:
  static constexpr int kMaxSensors = 8;
  explicit PoseTrackerSink(std::array<rt::PoseHistory*, kMaxSensors> histories)
      : histories_(histories) {}
  void opened(hid::HidTransport& t) override;
  void report(std::span<const uint8_t> bytes, int64_t t_ns) override;
  const SinkCounters& counters() const { return counters_; }
  uint64_t bad_reports() const override { return counters_.bad + counters_.backwards; }
  const char* last_problem() const override { return counters_.last_problem; }

 private:
  std::array<rt::PoseHistory*, kMaxSensors> histories_;
  std::optional<hid::PoseTrackerDecoder> decoder_;
  SinkCounters counters_;
};

// A DK1-style IMU: samples fused into an orientation pushed per report (position zero), and a
// keep-alive feature report every few seconds so the tracker keeps streaming.
class ImuTrackerSink final : public HidReportSink {
 public:
  explicit ImuTrackerSink(rt::PoseHistory& history, hid::ImuFusionSettings s = {})
      : history_(history), fusion_(s) {}
  void opened(hid::HidTransport& t) override;
  void report(std::span<const uint8_t> bytes, int64_t t_ns) override;
  void tick(hid::HidTransport& t, int64_t now_ns) override;
  const SinkCounters& counters() const { return counters_; }
  uint64_t bad_reports() const override { return counters_.bad + counters_.backwards; }
  const char* last_problem() const override { return counters_.last_problem; }
  uint64_t lost_samples() const { return lost_samples_.load(); }
  uint64_t keep_alives() const { return keep_alives_.load(); }

 private:
  void send_keep_alive(hid::HidTransport& t);

  rt::PoseHistory& history_;
  hid::ImuFusion fusion_;
  bool have_timestamp_ = false;
  uint16_t last_timestamp_ = 0;
  int64_t last_keep_alive_ = 0;
  uint16_t command_id_ = 0;
  SinkCounters counters_;
  std::atomic<uint64_t> lost_samples_{0}, keep_alives_{0};
};

// A head tracker of either kind, chosen from the device's ids or descriptor each time it
// opens: Vista's pose tracker (sensor 0) or a DK1-style IMU, both into one pose history.
class HeadTrackerSink final : public HidReportSink {
 public:
  explicit HeadTrackerSink(rt::PoseHistory& history)
      : pose_({&history, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr}),
        imu_(history) {}
  void opened(hid::HidTransport& t) override;
  void report(std::span<const uint8_t> bytes, int64_t t_ns) override {
    if (active_) active_->report(bytes, t_ns);
  }
  void tick(hid::HidTransport& t, int64_t now_ns) override {
    if (active_) active_->tick(t, now_ns);
  }
  uint64_t bad_reports() const override { return pose_.bad_reports() + imu_.bad_reports(); }
  const char* last_problem() const override {
    return active_ ? active_->last_problem() : "not a head tracker";
  }
  // False for an IMU: its poses carry orientation only (position zero).
  bool positional() const { return positional_.load(std::memory_order_relaxed); }

 private:
  PoseTrackerSink pose_;
  ImuTrackerSink imu_;
  HidReportSink* active_ = nullptr;
  std::atomic<bool> positional_{true};
};

}  // namespace vista::devices

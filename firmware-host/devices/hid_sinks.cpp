// HID sinks: decode on the device thread, publish through lock-free primitives.
#include "firmware-host/devices/hid_sinks.h"

#include "core/error.h"
#include "core/monotonic_clock.h"
#include "drivers/hid/imu_tracker_packet.h"
#include "drivers/hid/known_devices.h"

namespace vista::devices {

void JoystickSink::opened(hid::HidTransport& t) {
  device_.emplace(hid::parse_report_descriptor(t.report_descriptor(), t.info().path),
                  t.info().path);
  device_->set_dead_zone(dead_zone_);
  class_ = device_->device_class();
  state_ = {};
  last_t_ = 0;
}

void JoystickSink::report(std::span<const uint8_t> bytes, int64_t t_ns) {
  if (!device_) return;
  if (t_ns < last_t_) {
    counters_.reject("time went backwards", true);
    return;
  }
  if (const hid::ReportStatus s = device_->decode(bytes, t_ns, &state_);
      s != hid::ReportStatus::ok) {
    counters_.reject(hid::report_status_name(s));
    return;
  }
  last_t_ = t_ns;
  counters_.decoded.fetch_add(1, std::memory_order_relaxed);
  out_.back() = state_;
  out_.publish();
}

bool JoystickSink::latest(hid::AxisState* out) {
  if (!out_.acquire()) return false;
  *out = out_.front();
  return true;
}

void PoseTrackerSink::opened(hid::HidTransport& t) {
  decoder_.emplace(hid::parse_report_descriptor(t.report_descriptor(), t.info().path),
                   t.info().path);
}

void PoseTrackerSink::report(std::span<const uint8_t> bytes, int64_t t_ns) {
  if (!decoder_) return;
  hid::PoseReport r;
  const hid::PoseReportStatus s = decoder_->decode(bytes, &r);
  if (s != hid::PoseReportStatus::ok && s != hid::PoseReportStatus::not_seen) {
    counters_.reject(hid::pose_report_status_name(s));
    return;
  }
  if (r.sensor >= kMaxSensors) {
    counters_.reject("sensor number above 7");
    return;
  }
  rt::PoseHistory* h = histories_[r.sensor];
  if (!h) return;
  if (!h->push({t_ns, r.pose, s == hid::PoseReportStatus::ok})) {
    counters_.reject("time went backwards", true);
    return;
  }
  counters_.decoded.fetch_add(1, std::memory_order_relaxed);
}

void ImuTrackerSink::opened(hid::HidTransport& t) {
  have_timestamp_ = false;
  send_keep_alive(t);  // start the stream at once
  last_keep_alive_ = monotonic_ns();
}

void ImuTrackerSink::report(std::span<const uint8_t> bytes, int64_t t_ns) {
  hid::ImuSensorReport r;
  if (const auto st = hid::decode_imu_sensor_report(bytes, &r); st != hid::ImuPacketStatus::ok) {
    counters_.reject(hid::imu_packet_status_name(st));
    return;
  }
  if (r.sample_count == 0) {
    counters_.reject("sensor report with no samples");
    return;
  }
  // The device clock counts milliseconds, one per sample; a count above three means samples
  // were lost, and the elapsed time is spread over the samples that arrived.
  const int n = r.valid_samples();
  double dt = 0.001;
  if (have_timestamp_) {
    const uint16_t elapsed = uint16_t(r.timestamp - last_timestamp_);
    if (elapsed == 0 || elapsed > 1000) {
      counters_.reject("device clock repeated or jumped", true);
      last_timestamp_ = r.timestamp;
      return;
    }
    dt = double(elapsed) * 0.001 / n;
  }
  if (r.sample_count > 3) lost_samples_.fetch_add(r.sample_count - 3u, std::memory_order_relaxed);
  have_timestamp_ = true;
  last_timestamp_ = r.timestamp;
  for (int k = 0; k < n; ++k) fusion_.update(dt, r.samples[k].gyro, r.samples[k].accel);
  Pose p;
  p.orientation = fusion_.orientation();
  if (!history_.push({t_ns, p, true})) {
    counters_.reject("time went backwards", true);
    return;
  }
  counters_.decoded.fetch_add(1, std::memory_order_relaxed);
}

void ImuTrackerSink::tick(hid::HidTransport& t, int64_t now_ns) {
  constexpr int64_t kEvery = 3'000'000'000;  // well inside the 10 s asked for
  if (now_ns - last_keep_alive_ < kEvery) return;
  send_keep_alive(t);
  last_keep_alive_ = now_ns;
}

void ImuTrackerSink::send_keep_alive(hid::HidTransport& t) {
  uint8_t ka[hid::kImuKeepAliveSize];
  hid::encode_keep_alive(++command_id_, 10000, ka);
  if (t.send_feature(ka) == int(sizeof ka)) keep_alives_.fetch_add(1, std::memory_order_relaxed);
}

void HeadTrackerSink::opened(hid::HidTransport& t) {
  const hid::DeviceKind k =
      hid::device_kind(t.info().vendor_id, t.info().product_id, t.report_descriptor());
  active_ = k == hid::DeviceKind::imu_tracker    ? static_cast<HidReportSink*>(&imu_)
            : k == hid::DeviceKind::pose_tracker ? static_cast<HidReportSink*>(&pose_)
                                                 : nullptr;
  if (!active_)
    throw InputError(t.info().path, std::string("a ") + hid::device_kind_name(k) +
                                        ", not a head tracker (pose tracker or IMU)");
  positional_ = active_ == &pose_;
  active_->opened(t);
}

}  // namespace vista::devices

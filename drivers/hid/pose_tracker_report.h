// Vista's own HID report layout for 6-DoF pose trackers that have none (docs/devices.md):
// one input report per sensor sample with position, orientation, status and device time,
// declared by a real report descriptor and decoded through it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "core/pose.h"
#include "drivers/hid/report_descriptor.h"

namespace vista::hid {

constexpr uint16_t kPoseTrackerPage = 0xFF56;  // vendor-defined ("V")
constexpr uint8_t kPoseReportId = 0x50;
constexpr double kPoseMmPerCount = 0.01;  // position resolution
constexpr double kQuatScale = 16384.0;    // orientation counts per unit
namespace pose_usage {                    // usage IDs on kPoseTrackerPage
constexpr uint16_t tracker = 0x01, sensor = 0x02, status = 0x03, device_time = 0x04,
                   position_x = 0x10, position_y = 0x11, position_z = 0x12, quat_w = 0x20,
                   quat_x = 0x21, quat_y = 0x22, quat_z = 0x23;
}
constexpr uint8_t kPoseStatusValid = 1;  // status bit 0: the sensor was seen

// The descriptor: report 0x50, 26 data bytes (sensor u8, status u8, device time us u32,
// position 3 x i32 in 0.01 mm, orientation w, x, y, z as i16 / 16384).
std::span<const uint8_t> pose_tracker_report_descriptor();

enum class PoseReportStatus : uint8_t {
  ok,
  not_seen,         // the device flagged the sample invalid (kept as an invalid sample)
  bad_orientation,  // zero or far-from-unit quaternion
  wrong_report,     // other report ID or too short
};
const char* pose_report_status_name(PoseReportStatus s);

struct PoseReport {
  uint8_t sensor = 0;
  uint32_t device_time_us = 0;
  Pose pose;  // T_tracker_sensor, mm
};

class PoseTrackerDecoder {
 public:
  // Throws InputError if the descriptor lacks any of the usages above.
  explicit PoseTrackerDecoder(const ReportDescriptor& d, const std::string& where = "pose tracker");
  // Allocation-free. The orientation is renormalised when its norm is within 10 % of 1.
  PoseReportStatus decode(std::span<const uint8_t> report, PoseReport* out) const;
  // The inverse, for fakes and uhid tests; returns the report length or 0.
  size_t encode(const PoseReport& r, bool valid, std::span<uint8_t> out) const;

 private:
  enum { kSensor, kStatus, kTime, kPx, kPy, kPz, kQw, kQx, kQy, kQz, kCount };
  struct Ref {
    int field = -1;
    int element = 0;
  };
  const ReportField& field(int k) const { return descriptor_.fields[size_t(refs_[k].field)]; }
  ReportDescriptor descriptor_;
  Ref refs_[kCount];
  size_t data_bytes_ = 0;
};

}  // namespace vista::hid

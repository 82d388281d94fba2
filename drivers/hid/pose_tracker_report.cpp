// The pose tracker report layout, decoded field by field through its own descriptor.
#include "drivers/hid/pose_tracker_report.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace vista::hid {

std::span<const uint8_t> pose_tracker_report_descriptor() {
  static const uint8_t d[] = {
      0x06, 0x56, 0xFF,                                // Usage Page (Vendor 0xFF56)
      0x09, 0x01,                                      // Usage (tracker)
      0xA1, 0x01,                                      // Collection (Application)
      0x85, 0x50,                                      //   Report ID (0x50)
      0x15, 0x00, 0x26, 0xFF, 0x00,                    //   Logical 0..255
      0x75, 0x08, 0x95, 0x02,                          //   8 bits x 2
      0x09, 0x02, 0x09, 0x03,                          //   Usage (sensor), Usage (status)
      0x81, 0x02,                                      //   Input (Data, Variable, Absolute)
      0x17, 0x00, 0x00, 0x00, 0x00,                    //   Logical Minimum (0)
      0x27, 0xFF, 0xFF, 0xFF, 0xFF,                    //   Logical Maximum (2^32 - 1): wraps
      0x75, 0x20, 0x95, 0x01,                          //   32 bits x 1
      0x66, 0x01, 0x10,                                //   Unit (SI linear, seconds)
      0x55, 0x0A,                                      //   Unit Exponent (-6)
      0x09, 0x04,                                      //   Usage (device time)
      0x81, 0x02,                                      //   Input
      0x17, 0x00, 0x00, 0x00, 0x80,                    //   Logical Minimum (-2^31)
      0x27, 0xFF, 0xFF, 0xFF, 0x7F,                    //   Logical Maximum (2^31 - 1)
      0x95, 0x03,                                      //   32 bits x 3
      0x65, 0x11,                                      //   Unit (SI linear, centimetres)
      0x55, 0x0D,                                      //   Unit Exponent (-3): 0.01 mm
      0x09, 0x10, 0x09, 0x11, 0x09, 0x12, 0x81, 0x02,  //   Input
      0x65, 0x00, 0x55, 0x00,                          //   no unit
      0x16, 0x00, 0xC0,                                //   Logical Minimum (-16384)
      0x26, 0x00, 0x40,                                //   Logical Maximum (16384)
      0x75, 0x10, 0x95, 0x04,                          //   16 bits x 4
      0x09, 0x20, 0x09, 0x21, 0x09, 0x22, 0x09, 0x23, 0x81, 0x02,  //   Input
      0xC0,                                                        // End Collection
  };
  return d;
}

const char* pose_report_status_name(PoseReportStatus s) {
  switch (s) {
    case PoseReportStatus::ok:
      return "ok";
    case PoseReportStatus::not_seen:
      return "sensor not seen";
    case PoseReportStatus::bad_orientation:
      return "zero or non-unit quaternion";
    case PoseReportStatus::wrong_report:
      return "not a pose report";
  }
  return "?";
}

PoseTrackerDecoder::PoseTrackerDecoder(const ReportDescriptor& d, const std::string& where)
    : descriptor_(d) {
  const uint16_t ids[kCount] = {pose_usage::sensor,      pose_usage::status,
                                pose_usage::device_time, pose_usage::position_x,
                                pose_usage::position_y,  pose_usage::position_z,
                                pose_usage::quat_w,      pose_usage::quat_x,
                                pose_usage::quat_y,      pose_usage::quat_z};
  for (int k = 0; k < kCount; ++k) {
    const uint32_t u = usage(kPoseTrackerPage, ids[k]);
    for (const ReportField& f : descriptor_.fields) {
      if (f.kind != ReportKind::input || f.report_id != kPoseReportId || !f.is_variable()) continue;
      for (int e = 0; e < f.count && refs_[k].field < 0; ++e) {
        if (f.usage_of_element(e) == u) refs_[k] = {int(&f - descriptor_.fields.data()), e};
      }
    }
    if (refs_[k].field < 0) {
      throw InputError(where, "report descriptor has no input usage 0xFF56:" +
                                  std::to_string(ids[k]) + " in report 0x50 (see docs/devices.md)");
    }
  }
  data_bytes_ = descriptor_.report_bytes(ReportKind::input, kPoseReportId);
}

PoseReportStatus PoseTrackerDecoder::decode(std::span<const uint8_t> report,
                                            PoseReport* out) const {
  const ReportView v = split_report(report, descriptor_.uses_report_ids);
  if (!v.ok || v.report_id != kPoseReportId || v.data.size() < data_bytes_) {
    return PoseReportStatus::wrong_report;
  }
  int64_t x[kCount];
  for (int k = 0; k < kCount; ++k) {
    if (!field_value(v.data, field(k), refs_[k].element, &x[k]))
      return PoseReportStatus::wrong_report;
  }
  PoseReport r;
  r.sensor = uint8_t(x[kSensor]);
  r.device_time_us = uint32_t(x[kTime]);
  r.pose.position = glm::dvec3(double(x[kPx]), double(x[kPy]), double(x[kPz])) * kPoseMmPerCount;
  glm::dquat q(double(x[kQw]) / kQuatScale, double(x[kQx]) / kQuatScale,
               double(x[kQy]) / kQuatScale, double(x[kQz]) / kQuatScale);
  const double norm = glm::length(q);
  const bool seen = (x[kStatus] & kPoseStatusValid) != 0;
  if (seen && !(norm > 0.9 && norm < 1.1)) return PoseReportStatus::bad_orientation;
  r.pose.orientation = norm > 0 ? q / norm : glm::dquat(1, 0, 0, 0);
  *out = r;
  return seen ? PoseReportStatus::ok : PoseReportStatus::not_seen;
}

size_t PoseTrackerDecoder::encode(const PoseReport& r, bool valid, std::span<uint8_t> out) const {
  const size_t prefix = descriptor_.uses_report_ids ? 1 : 0;
  if (out.size() < data_bytes_ + prefix) return 0;
  std::fill(out.begin(), out.begin() + std::ptrdiff_t(data_bytes_ + prefix), uint8_t(0));
  if (prefix) out[0] = kPoseReportId;
  const auto data = out.subspan(prefix, data_bytes_);
  auto counts = [](double v, double scale) { return int64_t(std::llround(v * scale)); };
  const int64_t x[kCount] = {r.sensor,
                             valid ? kPoseStatusValid : 0,
                             r.device_time_us,
                             counts(r.pose.position.x, 1 / kPoseMmPerCount),
                             counts(r.pose.position.y, 1 / kPoseMmPerCount),
                             counts(r.pose.position.z, 1 / kPoseMmPerCount),
                             counts(r.pose.orientation.w, kQuatScale),
                             counts(r.pose.orientation.x, kQuatScale),
                             counts(r.pose.orientation.y, kQuatScale),
                             counts(r.pose.orientation.z, kQuatScale)};
  for (int k = 0; k < kCount; ++k) put_field_value(data, field(k), refs_[k].element, x[k]);
  return data_bytes_ + prefix;
}

}  // namespace vista::hid

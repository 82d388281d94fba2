// Vista's pose tracker report layout: bytes assembled by hand from the documented layout decode
// to the pose they describe; encode/decode round trip; zero quaternions and invalid samples.
#include <gtest/gtest.h>

#include <cmath>

#include "drivers/hid/pose_tracker_report.h"

namespace vista::hid {
namespace {

PoseTrackerDecoder decoder() {
  return PoseTrackerDecoder(parse_report_descriptor(pose_tracker_report_descriptor()));
}

void put32(uint8_t* p, int32_t v) {
  for (int k = 0; k < 4; ++k) p[k] = uint8_t(uint32_t(v) >> (8 * k));
}
void put16(uint8_t* p, int16_t v) {
  p[0] = uint8_t(v);
  p[1] = uint8_t(uint16_t(v) >> 8);
}

// The documented layout: ID 0x50, sensor, status, time (u32 us), x, y, z (i32, 0.01 mm),
// w, x, y, z (i16 / 16384), all little-endian.
std::array<uint8_t, 27> handmade(uint8_t sensor, uint8_t status, uint32_t t_us, const int32_t p[3],
                                 const int16_t q[4]) {
  std::array<uint8_t, 27> r{};
  r[0] = 0x50;
  r[1] = sensor;
  r[2] = status;
  put32(&r[3], int32_t(t_us));
  for (int k = 0; k < 3; ++k) put32(&r[7 + 4 * k], p[k]);
  for (int k = 0; k < 4; ++k) put16(&r[19 + 2 * k], q[k]);
  return r;
}

TEST(PoseTrackerReport, HandAssembledBytesDecodeToTheirPose) {
  const PoseTrackerDecoder d = decoder();
  const int32_t p[3] = {12345, -250000, 7};   // 123.45 mm, -2500 mm, 0.07 mm
  const int16_t q[4] = {11585, 0, 0, 11585};  // 90 degrees about z (cos 45 = 0.70709)
  const auto r = handmade(2, 1, 4000000000u, p, q);
  PoseReport out;
  ASSERT_EQ(d.decode(r, &out), PoseReportStatus::ok);
  EXPECT_EQ(out.sensor, 2);
  EXPECT_EQ(out.device_time_us, 4000000000u);
  EXPECT_NEAR(out.pose.position.x, 123.45, 1e-9);
  EXPECT_NEAR(out.pose.position.y, -2500.0, 1e-9);
  EXPECT_NEAR(out.pose.position.z, 0.07, 1e-9);
  EXPECT_NEAR(glm::length(out.pose.orientation), 1.0, 1e-12);
  const glm::dvec3 x_axis = out.pose.orientation * glm::dvec3(1, 0, 0);
  EXPECT_NEAR(x_axis.y, 1.0, 1e-8);
}

TEST(PoseTrackerReport, RoundTrip) {
  const PoseTrackerDecoder d = decoder();
  PoseReport in;
  in.sensor = 1;
  in.device_time_us = 123456;
  in.pose.position = {-10.5, 0.25, 999.99};
  in.pose.orientation = glm::normalize(glm::dquat(0.3, -0.5, 0.7, 0.1));
  uint8_t buf[32];
  const size_t n = d.encode(in, true, buf);
  ASSERT_EQ(n, 27u);
  PoseReport out;
  ASSERT_EQ(d.decode(std::span(buf, n), &out), PoseReportStatus::ok);
  EXPECT_NEAR(glm::length(out.pose.position - in.pose.position), 0, 0.01);
  EXPECT_LT(angle_between(out.pose.orientation, in.pose.orientation), 2e-4);
}

TEST(PoseTrackerReport, ZeroQuaternionAndInvalidSamples) {
  const PoseTrackerDecoder d = decoder();
  const int32_t p[3] = {0, 0, 0};
  const int16_t zero[4] = {0, 0, 0, 0};
  const int16_t unit[4] = {16384, 0, 0, 0};
  const int16_t long_q[4] = {16384, 16384, 0, 0};  // norm 1.41
  PoseReport out;
  EXPECT_EQ(d.decode(handmade(0, 1, 0, p, zero), &out), PoseReportStatus::bad_orientation);
  EXPECT_EQ(d.decode(handmade(0, 1, 0, p, long_q), &out), PoseReportStatus::bad_orientation);
  // Not seen: decoded (sensor and time are still useful) but flagged; a zero quaternion there
  // is normal and becomes the identity.
  EXPECT_EQ(d.decode(handmade(0, 0, 0, p, zero), &out), PoseReportStatus::not_seen);
  EXPECT_EQ(out.pose.orientation, glm::dquat(1, 0, 0, 0));
  auto r = handmade(0, 1, 0, p, unit);
  r[0] = 0x51;
  EXPECT_EQ(d.decode(r, &out), PoseReportStatus::wrong_report);
  const auto full = handmade(0, 1, 0, p, unit);
  EXPECT_EQ(d.decode(std::span(full).first(20), &out), PoseReportStatus::wrong_report);
}

}  // namespace
}  // namespace vista::hid

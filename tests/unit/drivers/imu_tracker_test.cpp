// DK1-style IMU reports (packed 21-bit samples checked bit by bit) and the sensor fusion:
// exact integration of a constant rate, no norm drift over a million steps, gravity pulling
// the tilt back without touching yaw, and refusal of NaN and stalled samples.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/pose.h"
#include "drivers/hid/imu_fusion.h"
#include "drivers/hid/imu_tracker_packet.h"
#include "drivers/hid/report_descriptor.h"

namespace vista::hid {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(ImuPacket, TwentyOneBitTripletsMatchTheirBitPositions) {
  // x occupies bits 63..43, y 42..22, z 21..1 of the 8 bytes, big-endian.
  int32_t v[3] = {1, 0, 0};
  uint8_t b[8];
  pack_21bit_triplet(v, b);
  EXPECT_EQ(b[2], 0x08);  // bit 43
  v[0] = 0, v[1] = 1;
  pack_21bit_triplet(v, b);
  EXPECT_EQ(b[5], 0x40);  // bit 22
  v[1] = 0, v[2] = 1;
  pack_21bit_triplet(v, b);
  EXPECT_EQ(b[7], 0x02);  // bit 1
  const uint8_t all_ones[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFE};
  int32_t out[3];
  unpack_21bit_triplet(all_ones, out);
  EXPECT_EQ(out[0], -1);
  EXPECT_EQ(out[1], -1);
  EXPECT_EQ(out[2], -1);
  std::mt19937 rng(5);
  for (int k = 0; k < 10000; ++k) {
    int32_t in[3];
    for (auto& x : in) x = int32_t(rng() % (1 << 21)) - (1 << 20);
    if (k == 0) in[0] = -(1 << 20), in[1] = (1 << 20) - 1, in[2] = 0;
    pack_21bit_triplet(in, b);
    unpack_21bit_triplet(b, out);
    for (int c = 0; c < 3; ++c) ASSERT_EQ(out[c], in[c]);
  }
}

TEST(ImuPacket, SensorReportRoundTripAndLayout) {
  ImuSensorReport in;
  in.sample_count = 2;
  in.timestamp = 65535;
  in.last_command_id = 7;
  in.temperature_c = 31.25;
  in.samples[0].accel = {0.1234, 9.80665, -0.5};
  in.samples[0].gyro = {0.001, -0.002, 1.5};
  in.samples[1].accel = {-100.0, 0, 0};
  in.magnetometer = {0.25, -0.5, 0.125};
  uint8_t buf[64];
  ASSERT_EQ(encode_imu_sensor_report(in, buf), kImuSensorReportSize);
  EXPECT_EQ(buf[0], 1);
  EXPECT_EQ(buf[1], 2);
  EXPECT_EQ(buf[2], 0xFF);  // timestamp, little-endian
  EXPECT_EQ(buf[6] | buf[7] << 8, 3125);
  ImuSensorReport out;
  ASSERT_EQ(decode_imu_sensor_report(std::span(buf, 62), &out), ImuPacketStatus::ok);
  EXPECT_EQ(out.sample_count, 2);
  EXPECT_EQ(out.timestamp, 65535);
  EXPECT_EQ(out.last_command_id, 7);
  EXPECT_DOUBLE_EQ(out.temperature_c, 31.25);
  for (int s = 0; s < 2; ++s) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(out.samples[s].accel[k], in.samples[s].accel[k], 0.5e-4);
      EXPECT_NEAR(out.samples[s].gyro[k], in.samples[s].gyro[k], 0.5e-4);
    }
  }
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(out.magnetometer[k], in.magnetometer[k], 0.5e-4);
  ASSERT_EQ(decode_imu_sensor_report(std::span(buf, 64), &out), ImuPacketStatus::ok);  // padded
}

TEST(ImuPacket, BadReportsAreNamed) {
  uint8_t buf[64] = {1};
  ImuSensorReport out;
  out.timestamp = 99;
  EXPECT_EQ(decode_imu_sensor_report(std::span(buf, 61), &out), ImuPacketStatus::wrong_length);
  EXPECT_EQ(decode_imu_sensor_report(std::span(buf, 63), &out), ImuPacketStatus::wrong_length);
  buf[0] = 2;
  EXPECT_EQ(decode_imu_sensor_report(std::span(buf, 62), &out), ImuPacketStatus::wrong_report_id);
  EXPECT_EQ(out.timestamp, 99);  // untouched
  // More than three samples since the last report: samples were lost; three are decoded.
  buf[0] = 1;
  buf[1] = 9;
  ASSERT_EQ(decode_imu_sensor_report(std::span(buf, 62), &out), ImuPacketStatus::ok);
  EXPECT_EQ(out.sample_count, 9);
  EXPECT_EQ(out.valid_samples(), 3);
}

TEST(ImuPacket, KeepAliveAndDescriptor) {
  uint8_t b[5];
  ASSERT_EQ(encode_keep_alive(0x1234, 10000, b), 5u);
  EXPECT_EQ(b[0], 8);
  EXPECT_EQ(b[1] | b[2] << 8, 0x1234);
  EXPECT_EQ(b[3] | b[4] << 8, 10000);
  const ReportDescriptor d = parse_report_descriptor(imu_tracker_report_descriptor());
  EXPECT_EQ(d.report_bytes(ReportKind::input, kImuSensorReportId) + 1, kImuSensorReportSize);
  EXPECT_EQ(d.report_bytes(ReportKind::feature, kImuKeepAliveReportId) + 1, kImuKeepAliveSize);
}

TEST(ImuFusion, ConstantRateIntegratesExactly) {
  ImuFusion f;
  const std::array<double, 3> gyro{0, 0, 1.0};      // 1 rad/s about z
  const std::array<double, 3> no_gravity{0, 0, 0};  // free fall: no correction
  for (int k = 0; k < 1000; ++k) ASSERT_TRUE(f.update(0.001, gyro, no_gravity));
  const glm::dquat want = glm::angleAxis(1.0, glm::dvec3(0, 0, 1));
  EXPECT_LT(vista::angle_between(f.orientation(), want), 1e-10);
}

TEST(ImuFusion, NormStaysOneOverAMillionSteps) {
  ImuFusion f;
  std::mt19937 rng(1);
  std::normal_distribution<double> w(0, 3.0);
  for (int k = 0; k < 1'000'000; ++k) {
    f.update(0.001, {w(rng), w(rng), w(rng)}, {0, 0, 0});
  }
  EXPECT_NEAR(glm::length(f.orientation()), 1.0, 1e-14);
}

TEST(ImuFusion, TinyRotationVectorsKeepTheirPrecision) {
  for (double a : {1e-9, 1e-6, 9.9e-5, 1.01e-4, 1e-2}) {
    const glm::dquat q = rotation_vector_to_quat(glm::dvec3(a, 0, 0));
    EXPECT_NEAR(q.x, std::sin(a / 2), 1e-18 + 1e-15 * a);
    EXPECT_NEAR(q.w, std::cos(a / 2), 1e-16);
  }
}

TEST(ImuFusion, GravityRemovesTiltButNotYaw) {
  ImuFusion f;
  // The filter starts 10 degrees tilted about x and 30 degrees turned about y (yaw); the
  // device is at rest and level, so the accelerometer reads +1 g along the device's y.
  const glm::dquat yaw = glm::angleAxis(30 * kPi / 180, glm::dvec3(0, 1, 0));
  f.set_orientation(glm::angleAxis(10 * kPi / 180, glm::dvec3(1, 0, 0)) * yaw);
  for (int k = 0; k < 20000; ++k) ASSERT_TRUE(f.update(0.001, {0, 0, 0}, {0, 9.80665, 0}));
  // Tilt: the device's y axis points up again.
  const glm::dvec3 up = f.orientation() * glm::dvec3(0, 1, 0);
  EXPECT_LT(std::acos(std::min(1.0, up.y)) * 180 / kPi, 0.01);
  EXPECT_LT(vista::angle_between(f.orientation(), yaw) * 180 / kPi, 0.05);
  // Strong acceleration is motion, not gravity: no correction.
  ImuFusion moving;
  moving.set_orientation(glm::angleAxis(10 * kPi / 180, glm::dvec3(1, 0, 0)));
  for (int k = 0; k < 1000; ++k) moving.update(0.001, {0, 0, 0}, {0, 15.0, 0});
  EXPECT_EQ(moving.corrections(), 0u);
}

TEST(ImuFusion, RefusesNonFiniteAndStalledSamples) {
  ImuFusion f;
  f.update(0.001, {0.1, 0.2, 0.3}, {0, 9.8, 0});
  const glm::dquat before = f.orientation();
  EXPECT_FALSE(f.update(0.001, {std::nan(""), 0, 0}, {0, 9.8, 0}));
  EXPECT_FALSE(f.update(0.001, {0, 0, 0}, {INFINITY, 0, 0}));
  EXPECT_FALSE(f.update(0.0, {0, 0, 0}, {0, 9.8, 0}));
  EXPECT_FALSE(f.update(-0.001, {0, 0, 0}, {0, 9.8, 0}));
  EXPECT_FALSE(f.update(0.5, {0, 0, 0}, {0, 9.8, 0}));
  EXPECT_EQ(f.rejected(), 5u);
  EXPECT_EQ(f.orientation(), before);
}

}  // namespace
}  // namespace vista::hid

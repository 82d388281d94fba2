// DK1-style IMU tracker reports: little-endian header fields, big-endian packed 21-bit samples.
#include "drivers/hid/imu_tracker_packet.h"

#include <algorithm>
#include <cmath>

namespace vista::hid {
namespace {

uint16_t get_u16(const uint8_t* p) {
  return uint16_t(p[0] | p[1] << 8);
}
void put_u16(uint8_t* p, uint32_t v) {
  p[0] = uint8_t(v);
  p[1] = uint8_t(v >> 8);
}
int32_t to_counts(double v) {
  constexpr double kMax = (1 << 20) - 1;
  const double c = std::isfinite(v) ? std::clamp(std::round(v / kImuUnit), -kMax - 1, kMax) : 0.0;
  return int32_t(c);
}

}  // namespace

const char* imu_packet_status_name(ImuPacketStatus s) {
  switch (s) {
    case ImuPacketStatus::ok:
      return "ok";
    case ImuPacketStatus::wrong_length:
      return "sensor report is not 62 bytes";
    case ImuPacketStatus::wrong_report_id:
      return "not a sensor report (ID 1)";
  }
  return "?";
}

void unpack_21bit_triplet(const uint8_t* b, int32_t out[3]) {
  // Assemble each value in the top 21 bits of a 32-bit word, then shift down arithmetically so
  // the sign comes out right.
  const uint32_t x = uint32_t(b[0]) << 24 | uint32_t(b[1]) << 16 | uint32_t(b[2] & 0xF8) << 8;
  const uint32_t y = uint32_t(b[2] & 0x07) << 29 | uint32_t(b[3]) << 21 | uint32_t(b[4]) << 13 |
                     uint32_t(b[5] & 0xC0) << 5;
  const uint32_t z = uint32_t(b[5] & 0x3F) << 26 | uint32_t(b[6]) << 18 | uint32_t(b[7]) << 10;
  out[0] = int32_t(x) >> 11;
  out[1] = int32_t(y) >> 11;
  out[2] = int32_t(z) >> 11;
}

void pack_21bit_triplet(const int32_t in[3], uint8_t* b) {
  const uint64_t bits = (uint64_t(uint32_t(in[0]) & 0x1FFFFF) << 43) |
                        (uint64_t(uint32_t(in[1]) & 0x1FFFFF) << 22) |
                        (uint64_t(uint32_t(in[2]) & 0x1FFFFF) << 1);
  for (int k = 0; k < 8; ++k) b[k] = uint8_t(bits >> (56 - 8 * k));
}

ImuPacketStatus decode_imu_sensor_report(std::span<const uint8_t> r, ImuSensorReport* out) {
  if (r.size() != 62 && r.size() != 64) return ImuPacketStatus::wrong_length;
  if (r[0] != kImuSensorReportId) return ImuPacketStatus::wrong_report_id;
  ImuSensorReport m;
  m.sample_count = r[1];
  m.timestamp = get_u16(&r[2]);
  m.last_command_id = get_u16(&r[4]);
  m.temperature_c = int16_t(get_u16(&r[6])) * 0.01;
  for (int s = 0; s < m.valid_samples(); ++s) {
    int32_t a[3], g[3];
    unpack_21bit_triplet(&r[8 + 16 * s], a);
    unpack_21bit_triplet(&r[16 + 16 * s], g);
    for (int k = 0; k < 3; ++k) {
      m.samples[s].accel[k] = a[k] * kImuUnit;
      m.samples[s].gyro[k] = g[k] * kImuUnit;
    }
  }
  for (int k = 0; k < 3; ++k) m.magnetometer[k] = int16_t(get_u16(&r[56 + 2 * k])) * kImuUnit;
  *out = m;
  return ImuPacketStatus::ok;
}

size_t encode_imu_sensor_report(const ImuSensorReport& m, std::span<uint8_t> out) {
  if (out.size() < kImuSensorReportSize) return 0;
  std::fill(out.begin(), out.begin() + kImuSensorReportSize, uint8_t(0));
  out[0] = kImuSensorReportId;
  out[1] = m.sample_count;
  put_u16(&out[2], m.timestamp);
  put_u16(&out[4], m.last_command_id);
  put_u16(&out[6], uint16_t(int16_t(std::lround(m.temperature_c * 100))));
  for (int s = 0; s < m.valid_samples(); ++s) {
    int32_t a[3], g[3];
    for (int k = 0; k < 3; ++k) {
      a[k] = to_counts(m.samples[s].accel[k]);
      g[k] = to_counts(m.samples[s].gyro[k]);
    }
    pack_21bit_triplet(a, &out[8 + 16 * s]);
    pack_21bit_triplet(g, &out[16 + 16 * s]);
  }
  for (int k = 0; k < 3; ++k) {
    put_u16(&out[56 + 2 * k],
            uint16_t(int16_t(std::clamp(to_counts(m.magnetometer[k]), -32768, 32767))));
  }
  return kImuSensorReportSize;
}

size_t encode_keep_alive(uint16_t command_id, uint16_t interval_ms, std::span<uint8_t> out) {
  if (out.size() < kImuKeepAliveSize) return 0;
  out[0] = kImuKeepAliveReportId;
  put_u16(&out[1], command_id);
  put_u16(&out[3], interval_ms);
  return kImuKeepAliveSize;
}

std::span<const uint8_t> imu_tracker_report_descriptor() {
  static const uint8_t d[] = {
      0x06, 0x00, 0xFF,  // Usage Page (Vendor 0xFF00)
      0x09, 0x01,        // Usage (1): head tracker
      0xA1, 0x01,        // Collection (Application)
      0x15, 0x00,        //   Logical Minimum (0)
      0x26, 0xFF, 0x00,  //   Logical Maximum (255)
      0x75, 0x08,        //   Report Size (8)
      0x85, 0x01,        //   Report ID (1): sensor samples
      0x09, 0x02,        //   Usage (2)
      0x95, 0x3D,        //   Report Count (61)
      0x81, 0x02,        //   Input (Data, Variable, Absolute)
      0x85, 0x08,        //   Report ID (8): keep-alive
      0x09, 0x03,        //   Usage (3)
      0x95, 0x04,        //   Report Count (4)
      0xB1, 0x02,        //   Feature (Data, Variable, Absolute)
      0xC0,              // End Collection
  };
  return d;
}

}  // namespace vista::hid

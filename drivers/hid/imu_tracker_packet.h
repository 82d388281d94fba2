// Sensor reports of IMU head trackers in the style of the Oculus Rift DK1 tracker: 62-byte
// input reports with up to three 1 kHz samples of packed 21-bit accelerometer and gyroscope
// values, and the keep-alive feature report that keeps the stream running. Pure functions.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace vista::hid {

constexpr uint8_t kImuSensorReportId = 1;
constexpr uint8_t kImuKeepAliveReportId = 8;
constexpr size_t kImuSensorReportSize = 62;  // with its ID byte
constexpr size_t kImuKeepAliveSize = 5;      // with its ID byte
constexpr int kImuSamplesPerReport = 3;
constexpr double kImuUnit = 1e-4;  // m/s^2, rad/s and gauss per count

struct ImuSample {
  std::array<double, 3> accel{};  // m/s^2, device frame
  std::array<double, 3> gyro{};   // rad/s, device frame
};

struct ImuSensorReport {
  // Samples the device took since its last report: above 3, samples were lost.
  uint8_t sample_count = 0;
  uint16_t timestamp = 0;  // device clock, 1 ms per count (wraps at 65536)
  uint16_t last_command_id = 0;
  double temperature_c = 0;
  std::array<ImuSample, kImuSamplesPerReport> samples{};
  std::array<double, 3> magnetometer{};  // gauss
  int valid_samples() const { return sample_count < 3 ? sample_count : 3; }
};

enum class ImuPacketStatus : uint8_t { ok, wrong_length, wrong_report_id };
const char* imu_packet_status_name(ImuPacketStatus s);

// Accepts 62 bytes (64 as some firmware pads). Values are in kImuUnit counts on the wire.
ImuPacketStatus decode_imu_sensor_report(std::span<const uint8_t> report, ImuSensorReport* out);
// The inverse, for simulated trackers and uhid tests: 62 bytes, or 0 if `out` is too small.
// Values are rounded to the nearest count and clamped to the 21-bit range.
size_t encode_imu_sensor_report(const ImuSensorReport& r, std::span<uint8_t> out);

// Three signed 21-bit values packed big-endian into 8 bytes (the last bit unused).
void unpack_21bit_triplet(const uint8_t* in, int32_t out[3]);
void pack_21bit_triplet(const int32_t in[3], uint8_t* out);

// Feature report asking the tracker to keep streaming for interval_ms more milliseconds.
size_t encode_keep_alive(uint16_t command_id, uint16_t interval_ms, std::span<uint8_t> out);

// The tracker's HID report descriptor (vendor-defined page 0xFF00): input report 1 of 61 data
// bytes, feature report 8 (keep-alive) of 4 data bytes. For uhid devices and fakes.
std::span<const uint8_t> imu_tracker_report_descriptor();

}  // namespace vista::hid

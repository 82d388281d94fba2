// libFuzzer target for the HID parsers of outside bytes: report descriptors (then reports
// decoded through every device class the descriptor allows), IMU tracker reports,
// hid-recorder text files, kernel uevents and joystick scripts. Nothing may crash, hang or read out
// of bounds.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "core/error.h"
#include "drivers/hid/axis_device.h"
#include "drivers/hid/imu_tracker_packet.h"
#include "drivers/hid/pose_tracker_report.h"
#include "drivers/usb/uevent.h"
#include "io/hid_recording.h"
#include "mocks/simulated_devices.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 3) return 0;
  const std::span<const uint8_t> all(data + 1, size - 1);
  switch (data[0] % 5) {
    case 0: {  // descriptor of length given by byte 1, then reports of 1..16 bytes
      const size_t n = std::min<size_t>(data[1] * 4u, all.size() - 1);
      const auto desc = all.subspan(1, n);
      auto reports = all.subspan(1 + n);
      try {
        const vista::hid::ReportDescriptor d = vista::hid::parse_report_descriptor(desc);
        (void)d.max_report_length(vista::hid::ReportKind::input);
        try {
          const vista::hid::AxisDevice dev(d);
          vista::hid::AxisState s;
          while (!reports.empty()) {
            const size_t len = std::min<size_t>(1 + reports[0] % 16, reports.size());
            (void)dev.decode(reports.first(len), 0, &s);
            uint8_t out[64];
            (void)dev.encode(s, reports[0], out);
            reports = reports.subspan(len);
          }
        } catch (const vista::InputError&) {
        }
        try {
          const vista::hid::PoseTrackerDecoder pose(d);
          vista::hid::PoseReport r;
          (void)pose.decode(reports, &r);
        } catch (const vista::InputError&) {
        }
      } catch (const vista::InputError&) {
      }
      break;
    }
    case 1: {
      vista::hid::ImuSensorReport r;
      (void)vista::hid::decode_imu_sensor_report(all, &r);
      break;
    }
    case 2:
      try {
        (void)vista::parse_hid_recording(
            std::string_view(reinterpret_cast<const char*>(all.data()), all.size()), "fuzz");
      } catch (const vista::InputError&) {
      }
      break;
    case 4:
      try {
        const auto script = vista::mocks::parse_joystick_script(
            std::string_view(reinterpret_cast<const char*>(all.data()), all.size()), "fuzz");
        (void)script.at(0.5);
      } catch (const vista::InputError&) {
      }
      break;
    case 3: {
      vista::usb::Uevent u;
      (void)vista::usb::parse_uevent(
          std::span(reinterpret_cast<const char*>(all.data()), all.size()), &u);
      break;
    }
  }
  return 0;
}

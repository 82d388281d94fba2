// Recordings of HID traffic in the text format of hid-recorder (Linux HID tools): per device
// a report descriptor ("R:"), name ("N:"), physical path ("P:") and ids ("I:"), then events
// ("E: seconds.microseconds size bytes"), with "D:" selecting the device when there are several.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace vista {

struct HidRecordedDevice {
  std::string name, phys;
  uint32_t bus = 3;
  uint16_t vendor_id = 0, product_id = 0;
  std::vector<uint8_t> descriptor;
};

struct HidRecordedEvent {
  int device = 0;
  int64_t t_ns = 0;  // since the start of the recording
  std::vector<uint8_t> report;
};

struct HidRecording {
  std::vector<HidRecordedDevice> devices;
  std::vector<HidRecordedEvent> events;  // in time order
};

// Throws InputError with "where:line" for malformed lines, sizes that disagree with the bytes
// given, events before any descriptor, and timestamps that go backwards.
HidRecording parse_hid_recording(std::string_view text, const std::string& where);
HidRecording read_hid_recording(const std::string& path);

std::string format_hid_recording(const HidRecording& r);
void write_hid_recording(const std::string& path, const HidRecording& r);

}  // namespace vista

// hid-recorder text files: a file in the format hid-recorder writes is read field by field,
// written back identically, and malformed lines are refused with their line number.
#include <gtest/gtest.h>

#include "core/error.h"
#include "io/hid_recording.h"

namespace vista {
namespace {

// In the layout hid-recorder prints (comments, R/N/P/I lines, then E lines).
const char* kRecording =
    "# Logitech Extreme 3D\n"
    "# 0x05, 0x01,  // Usage Page (Generic Desktop)  0\n"
    "R: 4 05 01 09 04\n"
    "N: Logitech Extreme 3D\n"
    "P: usb-0000:00:14.0-2/input0\n"
    "I: 3 046d c215\n"
    "# ReportID: 0 / X: 512\n"
    "E: 000000.000000 7 00 02 88 80 00 80 00\n"
    "E: 000000.010250 7 ff 03 88 80 01 80 08\r\n"
    "E: 000001.500000 7 00 00 80 00 00 00 00\n";

TEST(HidRecording, ReadsTheFieldsHidRecorderWrites) {
  const HidRecording r = parse_hid_recording(kRecording, "stick.hid");
  ASSERT_EQ(r.devices.size(), 1u);
  const HidRecordedDevice& d = r.devices[0];
  EXPECT_EQ(d.name, "Logitech Extreme 3D");
  EXPECT_EQ(d.phys, "usb-0000:00:14.0-2/input0");
  EXPECT_EQ(d.bus, 3u);
  EXPECT_EQ(d.vendor_id, 0x046D);
  EXPECT_EQ(d.product_id, 0xC215);
  EXPECT_EQ(d.descriptor, (std::vector<uint8_t>{0x05, 0x01, 0x09, 0x04}));
  ASSERT_EQ(r.events.size(), 3u);
  EXPECT_EQ(r.events[1].t_ns, 10'250'000);
  EXPECT_EQ(r.events[2].t_ns, 1'500'000'000);
  EXPECT_EQ(r.events[1].report, (std::vector<uint8_t>{0xff, 0x03, 0x88, 0x80, 0x01, 0x80, 0x08}));
}

TEST(HidRecording, WriteThenReadIsIdentical) {
  HidRecording r = parse_hid_recording(kRecording, "stick.hid");
  HidRecordedDevice second;
  second.name = "tracker";
  second.vendor_id = 0x2833;
  second.product_id = 0x0001;
  second.descriptor = {0x06, 0x00, 0xFF};
  r.devices.push_back(second);
  r.events.insert(r.events.begin() + 1, HidRecordedEvent{1, 5'000'000, {1, 2, 3}});
  const std::string text = format_hid_recording(r);
  const HidRecording back = parse_hid_recording(text, "again.hid");
  ASSERT_EQ(back.devices.size(), 2u);
  EXPECT_EQ(back.devices[1].vendor_id, 0x2833);
  ASSERT_EQ(back.events.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(back.events[k].device, r.events[k].device);
    EXPECT_EQ(back.events[k].t_ns, r.events[k].t_ns);
    EXPECT_EQ(back.events[k].report, r.events[k].report);
  }
  EXPECT_EQ(format_hid_recording(back), text);
}

void expect_error(const std::string& text, const std::string& fragment) {
  try {
    parse_hid_recording(text, "bad.hid");
    FAIL() << "accepted: " << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(HidRecording, MalformedLinesAreRefusedWithTheirLine) {
  const std::string head = "R: 2 05 01\nI: 3 046d c215\n";
  expect_error(head + "E: 000000.000000 3 00 01\n", "bad.hid:3: byte count 3 but 2 bytes given");
  expect_error(head + "E: 000000.000000 1 0g\n", "bad.hid:3: bad byte '0g'");
  expect_error(head + "E: 000001.000000 1 00\nE: 000000.500000 1 00\n",
               "bad.hid:4: timestamp goes backwards");
  expect_error(head + "E: 1.5 1 00\n", "bad timestamp");
  expect_error("E: 000000.000000 1 00\n", "bad.hid:1: event before");
  expect_error(head + "X: what\n", "unknown line type");
  expect_error(head + "E: 000000.000000 0\n", "empty report");
  expect_error("N: nothing else\n", "has no R: line");
  expect_error("", "no device");
}

}  // namespace
}  // namespace vista

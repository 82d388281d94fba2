// Recording and replay through the HID transport seam: a scripted joystick movement is
// recorded in hid-recorder format, written, read back and replayed into the descriptor-driven
// decoder, which must reproduce the script; an unplug mid-replay reads as lost, not a crash.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "core/monotonic_clock.h"
#include "drivers/hid/axis_device.h"
#include "io/hid_recording.h"
#include "mocks/hid_replay_transport.h"
#include "mocks/reference_descriptors.h"

namespace vista {
namespace {

using hid::Axis;

HidRecording scripted_stick(int reports) {
  const hid::AxisDevice dev(hid::parse_report_descriptor(mocks::extreme_3d_pro_descriptor()));
  HidRecording r;
  HidRecordedDevice d;
  d.name = "Logitech Extreme 3D";
  d.vendor_id = 0x046D;
  d.product_id = 0xC215;
  const auto desc = mocks::extreme_3d_pro_descriptor();
  d.descriptor.assign(desc.begin(), desc.end());
  r.devices.push_back(d);
  for (int k = 0; k < reports; ++k) {
    hid::AxisState s;
    s.raw[int(Axis::x)] = k * 1023 / (reports - 1);  // a sweep left to right
    s.raw[int(Axis::y)] = 512;
    s.raw[int(Axis::slider)] = 255 - k;
    s.hat = -1;
    s.buttons = k % 7 == 0 ? 1 : 0;
    uint8_t buf[8];
    const size_t n = dev.encode(s, 0, buf);
    r.events.push_back({0, int64_t(k) * 8'000'000, std::vector<uint8_t>(buf, buf + n)});
  }
  return r;
}

TEST(HidReplay, RecordedSweepReplaysIntoTheSameStates) {
  const auto path = std::filesystem::temp_directory_path() / "vista_hid_replay_test.hid";
  write_hid_recording(path.string(), scripted_stick(50));
  const HidRecording back = read_hid_recording(path.string());
  std::filesystem::remove(path);

  mocks::HidReplayTransport t(back, 0, mocks::Pacing::fastest, 1'000'000'000);
  EXPECT_EQ(t.info().vendor_id, 0x046D);
  const hid::AxisDevice dev(hid::parse_report_descriptor(t.report_descriptor()), t.info().path);
  hid::AxisState s;
  uint8_t buf[64];
  for (int k = 0; k < 50; ++k) {
    const hid::HidRead r = t.read(buf, 100);
    ASSERT_EQ(r.status, hid::HidIo::ok);
    EXPECT_EQ(r.t_ns, 1'000'000'000 + int64_t(k) * 8'000'000);
    ASSERT_EQ(dev.decode(std::span(buf, r.size), r.t_ns, &s), hid::ReportStatus::ok);
    EXPECT_EQ(s.raw[int(Axis::x)], k * 1023 / 49);
    EXPECT_EQ(s.raw[int(Axis::slider)], 255 - k);
    EXPECT_EQ(s.buttons, k % 7 == 0 ? 1u : 0u);
  }
  EXPECT_FLOAT_EQ(s.value[int(Axis::x)], 1.0f);
  EXPECT_EQ(t.read(buf, 100).status, hid::HidIo::ended);
}

TEST(HidReplay, RecordedPacingNeverDeliversEarly) {
  const HidRecording rec = scripted_stick(5);
  const int64_t start = monotonic_ns();
  mocks::HidReplayTransport t(rec, 0, mocks::Pacing::recorded, start);
  uint8_t buf[64];
  for (int k = 0; k < 5;) {
    const hid::HidRead r = t.read(buf, 2);
    if (r.status == hid::HidIo::timeout) continue;  // 2 ms timeouts while the next is not due
    ASSERT_EQ(r.status, hid::HidIo::ok);
    EXPECT_GE(monotonic_ns(), start + int64_t(k) * 8'000'000);
    ++k;
  }
}

TEST(HidReplay, UnplugReadsAsLostAndReplugResumes) {
  const HidRecording rec = scripted_stick(10);
  mocks::HidReplayTransport t(rec, 0, mocks::Pacing::fastest, 0);
  uint8_t buf[64];
  t.unplug_after(3);
  for (int k = 0; k < 3; ++k) ASSERT_EQ(t.read(buf, 0).status, hid::HidIo::ok);
  EXPECT_EQ(t.read(buf, 0).status, hid::HidIo::lost);
  EXPECT_EQ(t.send_feature(std::span<const uint8_t>(buf, 5)), -1);
  EXPECT_EQ(t.read(buf, 0).status, hid::HidIo::lost);
  t.replug();
  EXPECT_EQ(t.read(buf, 0).status, hid::HidIo::ok);
  EXPECT_EQ(t.reports_played(), 4u);
}

}  // namespace
}  // namespace vista

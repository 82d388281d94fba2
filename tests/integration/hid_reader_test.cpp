// Device threads on replayed devices: a joystick recording with malformed reports mixed in
// reaches the latest-value slot with the bad ones counted and dropped; unplugged mid-stream it
// reads as lost, the reader keeps trying, and it is picked up again when it returns; a pose
// tracker's sensors land in their pose histories; an IMU tracker is kept alive and its
// orientation integrates the recorded rotation.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "core/error.h"
#include "drivers/hid/imu_tracker_packet.h"
#include "firmware-host/devices/hid_sinks.h"
#include "mocks/fake_hotplug_source.h"
#include "mocks/hid_replay_transport.h"
#include "mocks/reference_descriptors.h"

namespace vista::devices {
namespace {

using hid::Axis;
constexpr double kPi = 3.14159265358979323846;

template <typename Pred>
bool eventually(Pred p, int ms = 5000) {
  for (int k = 0; k < ms / 5; ++k) {
    if (p()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return p();
}

HidRecording recording(std::span<const uint8_t> descriptor) {
  HidRecording r;
  r.devices.push_back({});
  r.devices[0].descriptor.assign(descriptor.begin(), descriptor.end());
  return r;
}

TEST(HidReader, JoystickBadReportsAreCountedAndTheLastGoodStateStays) {
  HidRecording rec = recording(mocks::extreme_3d_pro_descriptor());
  const hid::AxisDevice enc(hid::parse_report_descriptor(mocks::extreme_3d_pro_descriptor()));
  for (int k = 0; k < 20; ++k) {
    hid::AxisState s;
    s.raw[int(Axis::x)] = 50 * k;
    s.hat = -1;
    std::vector<uint8_t> b(7);
    enc.encode(s, 0, b);
    rec.events.push_back({0, k * 1'000'000, b});
    if (k == 10) rec.events.push_back({0, k * 1'000'000 + 1, {1, 2, 3}});  // too short
  }
  JoystickSink sink;
  HidReader reader({"joystick",
                    [&] {
                      return std::make_unique<mocks::HidReplayTransport>(rec, 0,
                                                                         mocks::Pacing::fastest, 0);
                    },
                    20, 5, true},
                   sink);
  reader.start();
  ASSERT_TRUE(eventually([&] { return reader.state() == DeviceState::ended; }));
  EXPECT_EQ(sink.counters().decoded.load(), 20u);
  EXPECT_EQ(sink.counters().bad.load(), 1u);
  hid::AxisState s;
  ASSERT_TRUE(sink.latest(&s));
  EXPECT_EQ(s.raw[int(Axis::x)], 950);
  EXPECT_EQ(sink.device_class(), hid::DeviceClass::joystick);
}

TEST(HidReader, UnpluggedDeviceIsLostThenPickedUpAgain) {
  HidRecording rec = recording(mocks::extreme_3d_pro_descriptor());
  for (int k = 0; k < 200; ++k)
    rec.events.push_back({0, k * 1'000'000, {uint8_t(k), 0, 0x80, 0, 0, 0, 0}});
  JoystickSink sink;
  std::atomic<int> attempts{0};
  HidReader reader({"joystick",
                    [&]() -> std::unique_ptr<hid::HidTransport> {
                      const int k = attempts++;
                      // Out for two attempts after it is pulled out.
                      if (k == 1 || k == 2) throw InputError("replay:stick", "no such device");
                      auto t = std::make_unique<mocks::HidReplayTransport>(
                          rec, 0, mocks::Pacing::fastest, 0);
                      if (k == 0) t->unplug_after(50);
                      return t;
                    },
                    20, 5, true},
                   sink);
  reader.start();
  ASSERT_TRUE(eventually([&] { return reader.state() == DeviceState::ended; }));
  EXPECT_EQ(reader.counters().losses.load(), 1u);
  EXPECT_EQ(reader.counters().failed_opens.load(), 2u);
  EXPECT_EQ(reader.counters().opens.load(), 2u);
  EXPECT_EQ(sink.counters().decoded.load(), 250u);  // 50 before the unplug, then all 200
}

TEST(HidReader, AHotplugArrivalBringsTheDeviceBackAtOnce) {
  HidRecording rec = recording(mocks::extreme_3d_pro_descriptor());
  for (int k = 0; k < 20; ++k)
    rec.events.push_back({0, k * 1'000'000, {uint8_t(k), 0, 0x80, 0, 0, 0, 0}});
  JoystickSink sink;
  mocks::FakeHotplugSource hotplug;
  std::atomic<bool> present{false};
  HidReaderOptions o{"joystick",
                     [&]() -> std::unique_ptr<hid::HidTransport> {
                       if (!present) throw InputError("replay:stick", "no such device");
                       return std::make_unique<mocks::HidReplayTransport>(
                           rec, 0, mocks::Pacing::fastest, 0);
                     },
                     60'000, 5, true};  // a minute between retries: only the arrival can bring it
  o.hotplug = &hotplug;
  HidReader reader(o, sink);
  reader.start();
  ASSERT_TRUE(eventually([&] { return reader.counters().failed_opens.load() == 1; }));
  present = true;
  hotplug.arrive("hidraw3", 0x046D, 0xC215);
  ASSERT_TRUE(eventually([&] { return reader.state() == DeviceState::ended; }, 2000));
  EXPECT_EQ(sink.counters().decoded.load(), 20u);
}

TEST(HidReader, PoseTrackerSensorsLandInTheirHistories) {
  HidRecording rec = recording(hid::pose_tracker_report_descriptor());
  const hid::PoseTrackerDecoder enc(
      hid::parse_report_descriptor(hid::pose_tracker_report_descriptor()));
  for (int k = 0; k < 100; ++k) {
    hid::PoseReport p;
    p.sensor = uint8_t(k % 2);
    p.pose.position = {double(k), 0, 0};
    std::vector<uint8_t> b(27);
    enc.encode(p, k != 51, b);
    rec.events.push_back({0, 1'000'000 + k * 1'000'000, b});
  }
  rec.events.push_back({0, 200'000'000, std::vector<uint8_t>(27, 0)});  // wrong report ID
  rt::PoseHistory probe(128), head(128);
  PoseTrackerSink sink({&probe, &head, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr});
  HidReader reader({"tracker",
                    [&] {
                      return std::make_unique<mocks::HidReplayTransport>(rec, 0,
                                                                         mocks::Pacing::fastest, 0);
                    },
                    20, 5, true},
                   sink);
  reader.start();
  ASSERT_TRUE(eventually([&] { return reader.state() == DeviceState::ended; }));
  EXPECT_EQ(sink.counters().bad.load(), 1u);
  EXPECT_EQ(probe.size(), 50u);
  EXPECT_EQ(head.size(), 50u);
  Pose p;
  ASSERT_EQ(probe.at(1'000'000 + 11'000'000, &p), rt::PoseLookup::ok);  // between samples 10 and 12
  EXPECT_NEAR(p.position.x, 11.0, 1e-9);
  EXPECT_EQ(head.at(1'000'000 + 50'000'000, &p), rt::PoseLookup::invalid);  // sample 51 not seen
}

TEST(HidReader, ImuTrackerIsKeptAliveAndIntegratesTheRecordedRotation) {
  HidRecording rec = recording(hid::imu_tracker_report_descriptor());
  // 2 s of 1 kHz samples, three per report, turning at 90 degrees per second about y.
  for (int k = 0; k < 667; ++k) {
    hid::ImuSensorReport r;
    r.sample_count = 3;
    r.timestamp = uint16_t(65000 + 3 * k);  // wraps on the way
    for (auto& s : r.samples) {
      s.gyro = {0, kPi / 2, 0};
      s.accel = {0, 0, 0};  // no gravity reading: no tilt correction
    }
    std::vector<uint8_t> b(hid::kImuSensorReportSize);
    hid::encode_imu_sensor_report(r, b);
    rec.events.push_back({0, k * 3'000'000, b});
  }
  rt::PoseHistory history(1024);
  ImuTrackerSink sink(history);
  HidReader reader({"head tracker",
                    [&] {
                      return std::make_unique<mocks::HidReplayTransport>(rec, 0,
                                                                         mocks::Pacing::fastest, 0);
                    },
                    20, 5, true},
                   sink);
  reader.start();
  ASSERT_TRUE(eventually([&] { return reader.state() == DeviceState::ended; }));
  EXPECT_GE(sink.keep_alives(), 1u);
  EXPECT_EQ(sink.counters().decoded.load(), 667u);
  TimedPose last;
  ASSERT_TRUE(history.latest(&last));
  // 2001 ms at 90 degrees per second (the first report's samples are 1 ms each).
  const double want = kPi / 2 * 2.001;
  const glm::dquat q = glm::angleAxis(want, glm::dvec3(0, 1, 0));
  EXPECT_LT(angle_between(last.pose.orientation, q), 2e-3);
}

}  // namespace
}  // namespace vista::devices

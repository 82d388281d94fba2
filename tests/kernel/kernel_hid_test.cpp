// Kernel tier, HID: devices made through uhid from the reference descriptors are read back
// through hidapi's hidraw backend and our descriptor-driven decoders, which must return
// exactly the values written; a device destroyed mid-read reads as lost and is found again
// when it returns. Runs inside the qemu guest (run_kernel_tier.sh); skips elsewhere.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <thread>

#include "core/error.h"
#include "drivers/hid/axis_device.h"
#include "drivers/hid/hid_devices.h"
#include "drivers/hid/imu_tracker_packet.h"
#include "drivers/hid/pose_tracker_report.h"
#include "drivers/usb/hotplug_source.h"
#include "firmware-host/devices/hid_sinks.h"
#include "mocks/reference_descriptors.h"
#include "tests/kernel/kernel_tier.h"
#include "tests/kernel/pose_tracker_feed.h"
#include "tests/kernel/uhid_device.h"

namespace vista::kernel_tier {
namespace {

using hid::Axis;

#define REQUIRE_UHID()                       \
  if (access("/dev/uhid", R_OK | W_OK) != 0) \
  GTEST_SKIP() << "no /dev/uhid: run through run_kernel_tier.sh"

// uhid devices are not USB devices, and since Linux 5.16 hid-logitech refuses to bind non-USB
// devices with Logitech ids while hid-generic leaves ids that have a specific driver alone, so
// a uhid device with 046D:C215 would get no hidraw node. The uhid copies of the Logitech
// reference devices therefore carry pid.codes test ids (1209:xxxx) and their real descriptors;
// the USB gadget tests use the real ids.
constexpr uint16_t kTestVendor = 0x1209;

struct Opened {
  std::unique_ptr<UhidDevice> uhid;
  std::unique_ptr<hid::HidTransport> transport;
};

Opened make(const std::string& name, uint16_t vid, uint16_t pid, std::span<const uint8_t> d) {
  Opened o;
  o.uhid = std::make_unique<UhidDevice>(name, vid, pid, d);
  const std::string node = o.uhid->wait_for_hidraw(5000);
  if (node.empty()) throw std::runtime_error("no hidraw node appeared for " + name);
  o.transport = hid::open_hid(hid::HidBackend::hidraw, node);
  if (!o.uhid->wait_open(5000)) throw std::runtime_error("uhid never saw the hidraw node opened");
  return o;
}

// Reads one report, waiting up to 2 s.
std::vector<uint8_t> next_report(hid::HidTransport& t) {
  uint8_t buf[256];
  const hid::HidRead r = t.read(buf, 2000);
  if (r.status != hid::HidIo::ok) return {};
  return {buf, buf + r.size};
}

TEST(KernelHid, Extreme3dProThroughHidraw) {
  REQUIRE_UHID();
  Opened o = make("vista-extreme", kTestVendor, 0xC215, mocks::extreme_3d_pro_descriptor());
  const auto want_desc = mocks::extreme_3d_pro_descriptor();
  ASSERT_TRUE(std::equal(want_desc.begin(), want_desc.end(),
                         o.transport->report_descriptor().begin(),
                         o.transport->report_descriptor().end()));
  bool listed = false;
  for (const auto& e : hid::enumerate_hid(hid::HidBackend::hidraw, kTestVendor, 0xC215)) {
    listed = listed || (e.info.path == o.transport->info().path && e.info.name == "vista-extreme");
  }
  EXPECT_TRUE(listed);
  const hid::AxisDevice dev(hid::parse_report_descriptor(o.transport->report_descriptor()));
  std::mt19937 rng(1);
  for (int k = 0; k < 40; ++k) {
    hid::AxisState in;
    in.raw[int(Axis::x)] = int32_t(rng() % 1024);
    in.raw[int(Axis::y)] = int32_t(rng() % 1024);
    in.raw[int(Axis::rz)] = int32_t(rng() % 256);
    in.raw[int(Axis::slider)] = int32_t(rng() % 256);
    in.hat = int(rng() % 9) - 1;
    in.buttons = rng() & 0xFFF;
    uint8_t buf[16];
    const size_t n = dev.encode(in, 0, buf);
    o.uhid->send_input(std::span(buf, n));
    const auto got = next_report(*o.transport);
    ASSERT_EQ(got.size(), n) << "report " << k;
    hid::AxisState out;
    ASSERT_EQ(dev.decode(got, 0, &out), hid::ReportStatus::ok);
    for (Axis a : {Axis::x, Axis::y, Axis::rz, Axis::slider})
      EXPECT_EQ(out.raw[int(a)], in.raw[int(a)]);
    EXPECT_EQ(out.hat, in.hat);
    EXPECT_EQ(out.buttons, in.buttons);
  }
}

TEST(KernelHid, SpaceNavigatorReportIds) {
  REQUIRE_UHID();
  Opened o = make("vista-spacenav", kTestVendor, 0xC626, mocks::space_navigator_descriptor());
  const hid::AxisDevice dev(hid::parse_report_descriptor(o.transport->report_descriptor()));
  hid::AxisState in;
  in.raw = {350, -350, 12, -1, 0, 175, 0, 0, 0};
  in.buttons = 2;
  for (int id = 1; id <= 3; ++id) {
    uint8_t buf[16];
    const size_t n = dev.encode(in, uint8_t(id), buf);
    o.uhid->send_input(std::span(buf, n));
  }
  hid::AxisState out;
  for (int k = 0; k < 3; ++k)
    ASSERT_EQ(dev.decode(next_report(*o.transport), 0, &out), hid::ReportStatus::ok);
  for (int a = 0; a < 6; ++a) EXPECT_EQ(out.raw[a], in.raw[a]) << a;
  EXPECT_EQ(out.buttons, 2u);
  EXPECT_FLOAT_EQ(hid::six_dof_motion(out).rotation[2], 0.5f);
}

TEST(KernelHid, ImuTrackerKeepAliveAndSamples) {
  REQUIRE_UHID();
  Opened o = make("vista-imu", kTestVendor, 0x2833, hid::imu_tracker_report_descriptor());
  uint8_t ka[hid::kImuKeepAliveSize];
  hid::encode_keep_alive(0x0102, 10000, ka);
  ASSERT_EQ(o.transport->send_feature(ka), int(sizeof ka)) << o.transport->last_error();
  const auto features = o.uhid->features_received();
  ASSERT_EQ(features.size(), 1u);
  EXPECT_EQ(features[0], std::vector<uint8_t>(ka, ka + sizeof ka));
  for (int k = 0; k < 10; ++k) {
    hid::ImuSensorReport in;
    in.sample_count = uint8_t(1 + k % 3);
    in.timestamp = uint16_t(65530 + 3 * k);  // wraps
    for (int s = 0; s < 3; ++s) {
      in.samples[s].accel = {0.0001 * k, 9.8066, -0.0001 * s};
      in.samples[s].gyro = {-104.8576, 104.8575, 0.0};  // the 21-bit extremes
    }
    uint8_t buf[hid::kImuSensorReportSize];
    hid::encode_imu_sensor_report(in, buf);
    o.uhid->send_input(buf);
    const auto got = next_report(*o.transport);
    ASSERT_EQ(got, std::vector<uint8_t>(buf, buf + sizeof buf));
    hid::ImuSensorReport out;
    ASSERT_EQ(hid::decode_imu_sensor_report(got, &out), hid::ImuPacketStatus::ok);
    EXPECT_EQ(out.timestamp, in.timestamp);
    EXPECT_NEAR(out.samples[0].gyro[0], -104.8576, 1e-9);
    EXPECT_NEAR(out.samples[0].gyro[1], 104.8575, 1e-9);
  }
}

TEST(KernelHid, PoseTrackerReports) {
  REQUIRE_UHID();
  Opened o = make("vista-pose", kTestVendor, 0x5650, hid::pose_tracker_report_descriptor());
  const hid::PoseTrackerDecoder dec(hid::parse_report_descriptor(o.transport->report_descriptor()));
  for (int k = 0; k < 10; ++k) {
    hid::PoseReport in;
    in.sensor = uint8_t(k % 3);
    in.device_time_us = uint32_t(1000 * k);
    in.pose.position = {k * 1.25, -k * 0.01, 1000.0};
    in.pose.orientation = glm::normalize(glm::dquat(1, 0.1 * k, 0, 0));
    uint8_t buf[32];
    const size_t n = dec.encode(in, k != 4, buf);
    o.uhid->send_input(std::span(buf, n));
    hid::PoseReport out;
    const auto status = dec.decode(next_report(*o.transport), &out);
    EXPECT_EQ(status, k != 4 ? hid::PoseReportStatus::ok : hid::PoseReportStatus::not_seen);
    EXPECT_EQ(out.sensor, in.sensor);
    EXPECT_EQ(out.device_time_us, in.device_time_us);
    EXPECT_NEAR(glm::length(out.pose.position - in.pose.position), 0, 0.006);
  }
}

TEST(KernelHid, DeviceVanishingMidReadIsLostThenFoundAgain) {
  REQUIRE_UHID();
  Opened o = make("vista-unplug", kTestVendor, 0xC215, mocks::extreme_3d_pro_descriptor());
  std::thread unplug([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    o.uhid->destroy();
  });
  uint8_t buf[64];
  hid::HidRead r;
  for (int k = 0; k < 50; ++k) {  // reads time out until the device goes
    r = o.transport->read(buf, 100);
    if (r.status != hid::HidIo::timeout) break;
  }
  unplug.join();
  EXPECT_EQ(r.status, hid::HidIo::lost)
      << hid::hid_io_name(r.status) << ": " << o.transport->last_error();
  // Plugged back: a new node, readable again.
  Opened again = make("vista-unplug", kTestVendor, 0xC215, mocks::extreme_3d_pro_descriptor());
  const uint8_t report[7] = {1, 2, 3, 4, 5, 6, 7};
  again.uhid->send_input(report);
  EXPECT_EQ(next_report(*again.transport), std::vector<uint8_t>(report, report + 7));
}

// The device thread on a real hidraw device: unplugged (uhid destroyed) it is marked lost, and
// the kernel's uevent for its return brings it back without waiting for a retry.
TEST(KernelHid, ReaderLosesAndRecoversAJoystickThroughUevents) {
  REQUIRE_UHID();
  auto hotplug = usb::open_uevent_hotplug();
  devices::JoystickSink sink;
  devices::HidReaderOptions o;
  o.name = "joystick";
  o.open = hidraw_opener("vista-reader");
  o.retry_ms = 60'000;  // only a hotplug arrival can bring it back in time
  o.quiet = true;
  o.hotplug = hotplug.get();
  devices::HidReader reader(o, sink);
  reader.start();
  auto until = [](auto pred) {
    for (int k = 0; k < 1000 && !pred(); ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return pred();
  };
  const uint8_t report[7] = {0xFF, 0x03, 0x80, 0, 0, 0, 0};
  for (int round = 0; round < 2; ++round) {
    UhidDevice stick("vista-reader", kTestVendor, 0xC215, mocks::extreme_3d_pro_descriptor());
    ASSERT_TRUE(until([&] { return reader.state() == devices::DeviceState::running; }))
        << "round " << round;
    ASSERT_TRUE(stick.wait_open(5000));
    const uint64_t before = sink.counters().decoded;
    stick.send_input(report);
    ASSERT_TRUE(until([&] { return sink.counters().decoded > before; }));
    stick.destroy();
    ASSERT_TRUE(until([&] { return reader.state() == devices::DeviceState::lost; }));
  }
  EXPECT_EQ(reader.counters().losses.load(), 2u);
  EXPECT_EQ(reader.counters().opens.load(), 2u);
  hid::AxisState s;
  ASSERT_TRUE(sink.latest(&s));
  EXPECT_EQ(s.raw[int(hid::Axis::x)], 1023);
}

}  // namespace
}  // namespace vista::kernel_tier

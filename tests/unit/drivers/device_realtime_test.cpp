// The device threads' work after start-up allocates nothing and takes no mutex: decoding
// joystick, 6-DoF, IMU and pose reports, sensor fusion, the pose history, HID replay reads and
// V4L2 capture (next, grey conversion, release), each with both traps armed.
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <filesystem>
#include <mutex>

#include "core/rt/pose_history.h"
#include "drivers/hid/axis_device.h"
#include "drivers/hid/imu_fusion.h"
#include "drivers/hid/imu_tracker_packet.h"
#include "drivers/hid/pose_tracker_report.h"
#include "drivers/v4l2/v4l2_capture.h"
#include "io/data_directory.h"
#include "mocks/fake_v4l2_device.h"
#include "mocks/hid_replay_transport.h"
#include "mocks/reference_descriptors.h"
#include "tests/support/allocation_trap.h"
#include "tests/support/shared_sequences.h"

namespace vista {
namespace {

TEST(DeviceRealtime, HidDecodingFusionAndPoseHistory) {
  const hid::AxisDevice stick(hid::parse_report_descriptor(mocks::extreme_3d_pro_descriptor()));
  const hid::AxisDevice nav(hid::parse_report_descriptor(mocks::space_navigator_descriptor()));
  const hid::PoseTrackerDecoder pose(
      hid::parse_report_descriptor(hid::pose_tracker_report_descriptor()));
  hid::ImuFusion fusion;
  rt::PoseHistory history(256);
  uint8_t stick_report[7] = {1, 2, 3, 4, 5, 6, 7}, nav_report[7] = {1, 10, 0, 20, 0, 30, 0};
  hid::PoseReport p_in;
  p_in.pose.position = {1, 2, 3};
  uint8_t pose_report[32];
  const size_t pose_n = pose.encode(p_in, true, pose_report);
  hid::ImuSensorReport imu_in;
  imu_in.sample_count = 3;
  uint8_t imu_report[hid::kImuSensorReportSize];
  hid::encode_imu_sensor_report(imu_in, imu_report);

  test::RealtimeTraps traps;
  hid::AxisState s, n;
  for (int k = 0; k < 1000; ++k) {
    stick_report[0] = uint8_t(k);
    ASSERT_EQ(stick.decode(stick_report, k, &s), hid::ReportStatus::ok);
    ASSERT_EQ(nav.decode(nav_report, k, &n), hid::ReportStatus::ok);
    hid::PoseReport out;
    ASSERT_EQ(pose.decode(std::span(pose_report, pose_n), &out), hid::PoseReportStatus::ok);
    hid::ImuSensorReport imu;
    ASSERT_EQ(hid::decode_imu_sensor_report(imu_report, &imu), hid::ImuPacketStatus::ok);
    for (int i = 0; i < imu.valid_samples(); ++i)
      fusion.update(0.001, imu.samples[i].gyro, imu.samples[i].accel);
    history.push({int64_t(k) * 1'000'000, out.pose, true});
    Pose at;
    if (k > 1) {
      ASSERT_EQ(history.at(int64_t(k) * 1'000'000 - 500'000, &at), rt::PoseLookup::ok);
    }
  }
  EXPECT_EQ(traps.allocations(), 0);
  EXPECT_EQ(traps.mutex_locks(), 0);
}

// The mutex trap itself sees a std::mutex (RenderPath.TheTrapCountsAllocations checks the
// allocation trap).
std::mutex shared_mutex;
[[gnu::noinline]] void lock_shared_mutex() {
  std::lock_guard lock(shared_mutex);
}

TEST(DeviceRealtime, TheMutexTrapSeesAStdMutex) {
  test::RealtimeTraps traps;
  lock_shared_mutex();
  EXPECT_EQ(traps.mutex_locks(), 1);
}

TEST(DeviceRealtime, HidReplayReads) {
  HidRecording rec;
  rec.devices.push_back({});
  const auto d = mocks::extreme_3d_pro_descriptor();
  rec.devices[0].descriptor.assign(d.begin(), d.end());
  for (int k = 0; k < 100; ++k) rec.events.push_back({0, int64_t(k) * 1000, {1, 2, 3, 4, 5, 6, 7}});
  mocks::HidReplayTransport t(rec, 0, mocks::Pacing::fastest, 0);
  uint8_t buf[64];
  test::RealtimeTraps traps;
  for (int k = 0; k < 100; ++k) ASSERT_EQ(t.read(buf, 0).status, hid::HidIo::ok);
  EXPECT_EQ(traps.allocations(), 0);
  EXPECT_EQ(traps.mutex_locks(), 0);
}

TEST(DeviceRealtime, V4l2CaptureLoop) {
  VISTA_REQUIRE_SPINE_PHANTOM();
  const PlusSequence& seq = *test::spine_phantom();
  for (uint32_t fourcc : {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_YUYV}) {
    mocks::FakeV4l2Device dev(seq, "/dev/video7", mocks::Pacing::fastest, 0);
    v4l2::V4l2Capture cap(dev, "/dev/video7", {0, 0, {fourcc}, 4});
    std::vector<uint8_t> grey(size_t(seq.width) * size_t(seq.height));
    test::RealtimeTraps traps;
    for (size_t k = 0; k < seq.frames.size(); ++k) {
      const v4l2::CapturedFrame f = cap.next(100);
      ASSERT_EQ(f.status, v4l2::FrameStatus::ok);
      ASSERT_TRUE(cap.to_grey(f, grey));
      ASSERT_TRUE(cap.release(f));
    }
    EXPECT_EQ(traps.allocations(), 0) << v4l2::fourcc_name(fourcc);
    EXPECT_EQ(traps.mutex_locks(), 0) << v4l2::fourcc_name(fourcc);
  }
}

}  // namespace
}  // namespace vista

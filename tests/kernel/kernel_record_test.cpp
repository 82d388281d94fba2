// Kernel tier, `vista record` on real kernel devices: a uhid joystick and pose tracker and
// vivid's looped video are recorded together; the hid-recorder file holds exactly the reports
// the devices sent, and the PLUS sequence holds the looped frames with the tracker's pose.
// Runs before the V4L2 tests, the last of which removes vivid.
#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

#include "drivers/hid/axis_device.h"
#include "drivers/hid/pose_tracker_report.h"
#include "firmware-host/session/recorder.h"
#include "io/hid_recording.h"
#include "io/plus_sequence.h"
#include "mocks/reference_descriptors.h"
#include "tests/kernel/kernel_tier.h"
#include "tests/kernel/uhid_device.h"
#include "tests/kernel/vivid_loop.h"

namespace vista::kernel_tier {
namespace {

TEST(KernelRecord, HidAndVideoFromRealDevices) {
  VISTA_REQUIRE_KERNEL_DEVICE(access("/dev/uhid", R_OK | W_OK) == 0, "/dev/uhid");
  const std::string cap_node = vivid_node(V4L2_CAP_VIDEO_CAPTURE),
                    out_node = vivid_node(V4L2_CAP_VIDEO_OUTPUT);
  VISTA_REQUIRE_KERNEL_DEVICE(!cap_node.empty() && !out_node.empty(),
                              "vivid capture and output nodes");
  ASSERT_TRUE(prepare_capture(cap_node));
  const std::vector<uint8_t> frame = pattern(V4L2_PIX_FMT_GREY);
  LoopWriter writer(out_node, V4L2_PIX_FMT_GREY, frame);

  UhidDevice stick("vista-rec-stick", 0x1209, 0xC215, mocks::extreme_3d_pro_descriptor());
  UhidDevice tracker("vista-rec-pose", 0x1209, 0x5650, hid::pose_tracker_report_descriptor());
  const std::string stick_node = stick.wait_for_hidraw(5000),
                    tracker_node = tracker.wait_for_hidraw(5000);
  ASSERT_FALSE(stick_node.empty());
  ASSERT_FALSE(tracker_node.empty());
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the loop carries our frame by now

  RecordOptions o;
  o.hid_paths = {stick_node, tracker_node};
  o.probe_tracker = tracker_node;
  o.video = cap_node;
  o.seconds = 2.5;  // ample for the 0.5 s of stick reports below even on a loaded machine
  o.output = "/mnt/tmp/record";
  o.progress = [](const std::string&) {};
  RecordSummary summary;
  std::atomic<bool> done{false};
  std::thread recording([&] {
    summary = record_session(o);
    done = true;
  });
  ASSERT_TRUE(stick.wait_open(5000));
  ASSERT_TRUE(tracker.wait_open(5000));

  const hid::AxisDevice enc(hid::parse_report_descriptor(mocks::extreme_3d_pro_descriptor()));
  const hid::PoseTrackerDecoder pose_enc(
      hid::parse_report_descriptor(hid::pose_tracker_report_descriptor()));
  std::vector<std::vector<uint8_t>> sent;
  hid::PoseReport still;
  still.pose.position = {10, 20, 30};
  still.pose.orientation = glm::angleAxis(0.5, glm::dvec3(0, 0, 1));
  // The stick sends 100 reports; the tracker keeps reporting until the recording ends, so
  // every frame has poses on both sides.
  for (int k = 0; !done; ++k) {
    if (k < 100) {
      hid::AxisState s;
      s.raw[int(hid::Axis::x)] = k * 6;
      s.hat = -1;
      std::vector<uint8_t> r(7);
      enc.encode(s, 0, r);
      stick.send_input(r);
      sent.push_back(r);
    }
    uint8_t p[32];
    still.device_time_us = uint32_t(k * 8000);
    tracker.send_input(std::span(p, pose_enc.encode(still, true, p)));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  recording.join();

  const HidRecording rec = read_hid_recording(summary.hid_file.string());
  ASSERT_EQ(rec.devices.size(), 2u);
  EXPECT_EQ(rec.devices[0].phys, stick_node);
  const auto want_desc = mocks::extreme_3d_pro_descriptor();
  EXPECT_TRUE(std::equal(want_desc.begin(), want_desc.end(), rec.devices[0].descriptor.begin(),
                         rec.devices[0].descriptor.end()));
  std::vector<std::vector<uint8_t>> got;
  for (const auto& e : rec.events)
    if (e.device == 0) got.push_back(e.report);
  EXPECT_EQ(got, sent);  // every report, in order, byte for byte

  const PlusSequence video = read_plus_sequence(summary.video_file);
  ASSERT_GT(video.frames.size(), 5u);
  EXPECT_EQ(video.width, kWidth);
  int matching = 0, with_pose = 0;
  for (size_t k = 0; k < video.frames.size(); ++k) {
    const auto px = video.frame_pixels(k);
    if (std::equal(frame.begin(), frame.end(), px.begin())) ++matching;
    const PlusTransform& t = video.frames[k].transforms.at("ProbeToTracker");
    if (!t.valid) continue;  // frames before the first pose report
    ++with_pose;
    EXPECT_NEAR(t.matrix[3][0], 10.0, 0.01);
    EXPECT_NEAR(t.matrix[3][2], 30.0, 0.01);
  }
  EXPECT_EQ(matching, int(video.frames.size()));
  EXPECT_GT(with_pose, int(video.frames.size()) / 2);
}

}  // namespace
}  // namespace vista::kernel_tier

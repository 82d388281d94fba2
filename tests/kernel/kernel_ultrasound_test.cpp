// Kernel tier, freehand ultrasound from real devices: vivid's loop video is the frame grabber
// (our GREY pattern written into its output node comes back on its capture node) and a uhid
// pose tracker, read through hidraw, holds the probe. With 0.5 mm pixels on a 0.5 mm grid and
// nearest-voxel pasting, the reconstructed plane is the pattern, voxel for pixel.
#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <unistd.h>

#include <chrono>
#include <optional>
#include <thread>

#include "core/monotonic_clock.h"
#include "drivers/v4l2/v4l2_system.h"
#include "firmware-host/devices/hid_reader.h"
#include "firmware-host/devices/hid_sinks.h"
#include "firmware-host/recon/live_reconstruction.h"
#include "tests/kernel/kernel_tier.h"
#include "tests/kernel/pose_tracker_feed.h"
#include "tests/kernel/vivid_loop.h"

namespace vista::kernel_tier {
namespace {

TEST(KernelUltrasound, VividGrabberAndUhidProbeTrackerReconstructThePattern) {
  if (access("/dev/uhid", R_OK | W_OK) != 0)
    GTEST_SKIP() << "no /dev/uhid: run through run_kernel_tier.sh";
  const std::string cap_node = vivid_node(V4L2_CAP_VIDEO_CAPTURE),
                    out_node = vivid_node(V4L2_CAP_VIDEO_OUTPUT);
  VISTA_REQUIRE_KERNEL_DEVICE(!cap_node.empty() && !out_node.empty(),
                              "vivid capture and output nodes");
  ASSERT_TRUE(prepare_capture(cap_node));
  const std::vector<uint8_t> want = pattern(V4L2_PIX_FMT_GREY);
  LoopWriter writer(out_node, V4L2_PIX_FMT_GREY, want);
  constexpr const char* kTracker = "vista-probe-tracker";
  // The probe's image plane at z = 0.5 mm, its pixels along x and y.
  Pose probe_pose;
  probe_pose.position = {0.0, 0.0, 0.5};
  std::optional<PoseTrackerFeed> tracker(std::in_place, kTracker, 0x5651, probe_pose);

  UltrasoundSetup setup;
  setup.description.source = UltrasoundDescription::Source::v4l2;
  setup.description.path = cap_node;
  setup.description.publish_hz = 30;
  setup.image_to_probe = glm::dmat4(glm::dvec4(0.5, 0, 0, 0), glm::dvec4(0, 0.5, 0, 0),
                                    glm::dvec4(0, 0, 0.5, 0), glm::dvec4(0, 0, 0, 1));
  setup.interpolation = recon::Interpolation::nearest;
  setup.grid.dims = {kWidth, kHeight, 3};
  setup.grid.spacing = glm::dvec3(0.5);
  rt::PoseHistory probe(4096, {200'000'000, 0});
  std::array<rt::PoseHistory*, devices::PoseTrackerSink::kMaxSensors> h{};
  h[0] = &probe;
  devices::PoseTrackerSink sink(h);
  devices::HidReaderOptions ro;
  ro.name = "probe tracker";
  ro.quiet = true;
  ro.open = hidraw_opener(kTracker);
  devices::HidReader reader(ro, sink);
  v4l2::CaptureSettings cs;
  cs.formats = {V4L2_PIX_FMT_GREY};
  cs.buffers = 8;
  VideoFrames grabber(
      std::make_unique<devices::VideoReader>(v4l2::kernel_v4l2(), cap_node, cs, true, 6));
  LiveReconstruction live(setup, grabber, probe, nullptr, {}, true);
  reader.start();
  grabber.start();
  live.start();
  const UltrasoundGeneration* g = nullptr;
  const int64_t deadline = monotonic_ns() + 30'000'000'000;
  while (monotonic_ns() < deadline) {
    g = live.latest();
    if (g && g->frames >= 10) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  live.stop();
  grabber.stop();
  reader.stop();
  tracker.reset();
  ASSERT_NE(g, nullptr) << "nothing reconstructed: " << live.stats().frames.load() << " frames, "
                        << live.stats().no_pose.load() << " without a pose, "
                        << live.stats().wrong_format.load() << " of another format";
  ASSERT_GE(g->frames, 10u);
  EXPECT_EQ(g->frame_size, glm::ivec2(kWidth, kHeight));
  size_t differ = 0, checked = 0;
  for (int y = 0; y < kHeight; y += 3)
    for (int x = 0; x < kWidth; x += 5, ++checked)
      differ += g->volume.at(x, y, 1) != float(want[size_t(y) * kWidth + size_t(x)]);
  EXPECT_EQ(differ, 0u) << "of " << checked << " voxels on the probe's plane";
  // Nothing was pasted off the plane.
  EXPECT_EQ(g->volume.at(100, 100, 0), 0.0f);
  EXPECT_EQ(g->volume.at(100, 100, 2), 0.0f);
}

}  // namespace
}  // namespace vista::kernel_tier

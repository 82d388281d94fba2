// Kernel tier, the interactive session: a joystick made through uhid steers a beam through
// hidraw; it is unplugged (the uhid device destroyed) and plugged in again mid-session, and the
// session goes on rendering throughout and is steered by it again once it is back. And video
// see-through with vivid as the camera and a uhid pose tracker on it.
#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <glm/gtc/quaternion.hpp>
#include <mutex>
#include <thread>

#include "core/error.h"
#include "core/monotonic_clock.h"
#include "drivers/hid/axis_device.h"
#include "drivers/hid/hid_devices.h"
#include "drivers/hid/pose_tracker_report.h"
#include "drivers/v4l2/v4l2_system.h"
#include "firmware-host/session/interactive_session.h"
#include "io/scene_file.h"
#include "mocks/reference_descriptors.h"
#include "tests/kernel/kernel_tier.h"
#include "tests/kernel/pose_tracker_feed.h"
#include "tests/kernel/uhid_device.h"
#include "tests/kernel/vivid_loop.h"

namespace vista::kernel_tier {
namespace {

constexpr const char* kName = "vista-session-stick";
constexpr const char* kScene = R"(
title = "kernel-tier session"
legend = false
[[beam]]
name = "A"
isocentre = [0.0, 0.0, 0.0]
gantry = 0
jaws = [-20, 20, -20, 20]
[camera]
eye = [0.0, -1500.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, 1.0]
)";

TEST(KernelSession, JoystickUnpluggedAndPluggedBackMidSession) {
  if (access("/dev/uhid", R_OK | W_OK) != 0)
    GTEST_SKIP() << "no /dev/uhid: run through run_kernel_tier.sh";
  LoadedScene scene = load_scene(parse_scene(kScene, "kernel_session.toml"));
  // The stick held hard right, as an Extreme 3D Pro reports it, from a feeder thread.
  const hid::AxisDevice codec(hid::parse_report_descriptor(mocks::extreme_3d_pro_descriptor()));
  hid::AxisState held;
  held.raw[int(hid::Axis::x)] = 1023;
  held.raw[int(hid::Axis::y)] = 512;
  held.raw[int(hid::Axis::rz)] = 128;
  held.raw[int(hid::Axis::slider)] = 128;
  std::array<uint8_t, 64> report{};
  const size_t size = codec.encode(held, 0, report);
  ASSERT_GT(size, 0u);
  std::mutex mutex;
  std::unique_ptr<UhidDevice> stick;
  auto plug = [&] {
    auto d =
        std::make_unique<UhidDevice>(kName, 0x1209, 0xC215, mocks::extreme_3d_pro_descriptor());
    ASSERT_FALSE(d->wait_for_hidraw(5000).empty());
    std::lock_guard<std::mutex> lock(mutex);
    stick = std::move(d);
  };
  plug();
  std::atomic<bool> feeding{true};
  std::thread feeder([&] {
    while (feeding) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (stick) stick->send_input(std::span(report.data(), size));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(8));
    }
  });

  SessionOptions o;
  o.view.width = 64;
  o.view.height = 64;
  o.controls = default_controls();
  o.quiet = true;
  o.seconds = 120;
  SessionDevices devices;
  devices.joystick = hidraw_opener(kName);
  std::atomic<double> gantry{0};
  std::atomic<uint64_t> frames{0};
  o.on_frame = [&](const SessionFrame& f, const RgbImage&) {
    gantry = f.gantry_deg;
    ++frames;
  };
  InteractiveSession session(scene, o, devices);
  auto turned_from = [&](double from) { return std::fmod(gantry - from + 360.0, 360.0); };
  uint64_t frames_unplugged = 0;
  double moved_after_replug = 0;
  std::thread director([&] {
    auto wait_for = [&](auto cond, int ms) {
      const int64_t end = monotonic_ns() + int64_t(ms) * 1'000'000;
      while (!cond() && monotonic_ns() < end)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      return cond();
    };
    if (!wait_for([&] { return turned_from(0) > 5.0; }, 30000)) return session.stop();
    {
      std::lock_guard<std::mutex> lock(mutex);
      stick->destroy();  // unplugged
      stick.reset();
    }
    const uint64_t at_unplug = frames;
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    frames_unplugged = frames - at_unplug;
    const double before = gantry;
    plug();
    wait_for([&] { return turned_from(before) > 5.0; }, 30000);
    moved_after_replug = turned_from(before);
    session.stop();
  });
  const SessionSummary sum = session.run();
  director.join();
  feeding = false;
  feeder.join();
  EXPECT_GT(frames_unplugged, 3u) << "the session stopped rendering while the stick was away";
  EXPECT_NE(sum.devices.find("lost 1 times"), std::string::npos) << sum.devices;
  EXPECT_GT(moved_after_replug, 5.0) << "the replugged stick does not steer";
}

// Video see-through on real kernel devices: vivid's loop video is the camera (our GREY pattern
// written into its output node comes back on its capture node), a uhid pose tracker reports the
// camera's pose. Every tracked frame's background is the pattern, pixel for pixel.
TEST(KernelSession, VideoSeeThroughFromVividWithAUhidPoseTracker) {
  if (access("/dev/uhid", R_OK | W_OK) != 0)
    GTEST_SKIP() << "no /dev/uhid: run through run_kernel_tier.sh";
  const std::string cap_node = vivid_node(V4L2_CAP_VIDEO_CAPTURE),
                    out_node = vivid_node(V4L2_CAP_VIDEO_OUTPUT);
  VISTA_REQUIRE_KERNEL_DEVICE(!cap_node.empty() && !out_node.empty(),
                              "vivid capture and output nodes");
  ASSERT_TRUE(prepare_capture(cap_node));
  const std::vector<uint8_t> want = pattern(V4L2_PIX_FMT_GREY);
  LoopWriter writer(out_node, V4L2_PIX_FMT_GREY, want);
  constexpr const char* kTracker = "vista-camera-tracker";
  // The camera far behind the beam, looking away from it: nothing rendered covers the video.
  Pose camera;
  camera.position = {0.0, 0.0, -5000.0};
  camera.orientation = glm::angleAxis(M_PI, glm::dvec3(0, 1, 0));  // camera z -> patient -z
  const PoseTrackerFeed tracker(kTracker, 0x5650, camera);

  SceneDescription desc = parse_scene(kScene, "kernel_see_through.toml");
  LoadedScene scene = load_scene(desc);
  SessionOptions o;
  o.view.view = SessionDescription::View::video;
  o.view.width = 160;
  o.view.height = 120;
  o.view.video.source = SessionDescription::Video::Source::v4l2;
  o.view.video.intrinsics = {500.0, 500.0, 319.5, 239.5};
  o.controls = default_controls();
  o.quiet = true;
  o.seconds = 60;
  o.still.sampling.start_spacing = o.still.sampling.final_spacing = 1;
  o.moving = o.still;
  SessionDevices devices;
  devices.video_system = &v4l2::kernel_v4l2();
  devices.video_path = cap_node;
  devices.camera_tracker = hidraw_opener(kTracker);
  int tracked = 0, matching = 0;
  InteractiveSession* self = nullptr;
  o.on_frame = [&](const SessionFrame& f, const RgbImage& img) {
    if (!f.camera_tracked || f.repeated) return;
    ++tracked;
    // Output pixel (x, y) shows source pixel (4x + 2, 4y + 2); the status line is at the bottom.
    bool same = true;
    for (int y = 0; y < 100; y += 7)
      for (int x = 0; x < 160; x += 5) {
        const uint8_t g = want[size_t(4 * y + 2) * kWidth + size_t(4 * x + 2)];
        const uint8_t* p = img.at(x, y);
        same = same && p[0] == g && p[1] == g && p[2] == g;
      }
    matching += same;
    if (matching >= 5) self->stop();
  };
  InteractiveSession session(scene, o, devices);
  self = &session;
  session.run();
  EXPECT_GE(tracked, 5) << "the camera's pose never reached the frames";
  EXPECT_GE(matching, 5) << "of " << tracked << " tracked frames, the background is not the video";
}

}  // namespace
}  // namespace vista::kernel_tier

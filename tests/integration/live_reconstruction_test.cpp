// The session's reconstruction stage against the offline one: a synthetic sweep played through
// the fake V4L2 device, its poses through pose histories as a tracker delivers them, pasted,
// hole-filled and published live, ends as `vista recon` reconstructs it.
#include <gtest/gtest.h>

#include <thread>

#include "core/monotonic_clock.h"
#include "firmware-host/devices/video_reader.h"
#include "firmware-host/recon/live_reconstruction.h"
#include "firmware-host/recon/sequence_reconstruction.h"
#include "mocks/fake_v4l2_device.h"
#include "mocks/sequence_tracker.h"
#include "tests/support/sweep_setup.h"
#include "tests/support/volume_difference.h"

#include <linux/videodev2.h>

namespace vista {
namespace {

// Plays the sweep through the live stage; returns how far it ends from the offline volume.
void live_against_offline(bool damaged, double* worst_out, double* mean_out, double* flips_out) {
  const UltrasoundSetup setup = test::sweep_setup(
      test::make_sweep(0.0, damaged, 41, 0.04), "vista_live_recon", damaged ? "damaged" : "clean");
  ASSERT_EQ(setup.hole_filling.size(), 1u);

  const int64_t start = monotonic_ns() + 50'000'000;
  mocks::FakeV4l2Device grabber(*setup.sequence, "/dev/video-us", mocks::Pacing::recorded, start);
  mocks::SequenceTracker probe(*setup.sequence, "ProbeToTracker", start),
      reference(*setup.sequence, "ReferenceToTracker", start);
  rt::PoseHistory probe_h(1024, {200'000'000, 0}), reference_h(1024, {200'000'000, 0});
  v4l2::CaptureSettings cs;
  cs.formats = {V4L2_PIX_FMT_GREY};
  cs.buffers = 8;
  VideoFrames video(std::make_unique<devices::VideoReader>(grabber, "/dev/video-us", cs, true, 6));
  LiveReconstruction live(setup, video, probe_h, &reference_h, {}, true);
  std::atomic<bool> run{true};
  std::thread tracker([&] {
    TimedPose p;
    while (run) {
      while (probe.next(monotonic_ns(), &p)) probe_h.push(p);
      while (reference.next(monotonic_ns(), &p)) reference_h.push(p);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  video.start();
  live.start();
  std::vector<uint64_t> seen;  // generations as a renderer polling at 100 Hz sees them
  const int64_t deadline = monotonic_ns() + 20'000'000'000;
  while (monotonic_ns() < deadline) {
    if (const UltrasoundGeneration* g = live.latest())
      if (seen.empty() || g->publication != seen.back()) seen.push_back(g->publication);
    if (grabber.frames_played() >= 41 && live.stats().frames.load() >= 41 && live.idle()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const UltrasoundGeneration* g = live.latest();
  live.stop();
  video.stop();
  run = false;
  tracker.join();
  ASSERT_NE(g, nullptr);
  if (!g) return;
  EXPECT_EQ(live.stats().frames.load(), 41u);
  EXPECT_EQ(live.stats().pasted.load(), damaged ? 40u : 41u);  // frame 20's is INVALID
  EXPECT_EQ(live.stats().pose_invalid.load(), damaged ? 1u : 0u);
  // The volume grew while the sweep went on: many generations, each newer than the last.
  EXPECT_GT(seen.size(), 10u);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  // Offline, the same frames at their recorded matrices.
  const std::unique_ptr<RenderVolume> offline = reconstruct_ultrasound(setup);
  ASSERT_EQ(offline->geometry().dims, g->volume.geometry().dims);
  const test::VolumeDifference diff =
      test::volume_difference(*offline, g->volume, damaged ? "damaged" : "clean");
  *worst_out = diff.worst;
  *mean_out = diff.mean;
  *flips_out = diff.one_only;
  EXPECT_GT(diff.held, size_t(offline->geometry().voxel_count()) / 2);
  EXPECT_EQ(g->frame_size, glm::ivec2(120, 100));
}

TEST(LiveReconstruction, EndsAsTheOfflineReconstructionOfTheSameSweep) {
  double worst = 0, mean = 0, flips = 0;
  live_against_offline(false, &worst, &mean, &flips);
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(mean, 1e-5);
  EXPECT_EQ(flips, 0.0);
}

// With the INVALID sample and tracker round-off: the live stage skips that frame as the offline
// one does, and orthonormalises the rotations the offline one uses as stored. That moves pixels
// by up to 3 micrometres (1e-4 of 30 mm): a few hundredths of a grey level where the phantom
// changes 10 per mm, more at frame edges where it shifts which voxels are pasted and which
// hole-filled, and at the edge of what the fill reaches a voxel may be held by one only.
TEST(LiveReconstruction, SkipsTheInvalidFrameAndAgreesDespiteRoundOff) {
  double worst = 0, mean = 0, flips = 0;
  live_against_offline(true, &worst, &mean, &flips);
  EXPECT_LT(worst, 5.0);  // measured 1.9: an edge voxel whose fill neighbours changed
  EXPECT_LT(mean, 0.05);
  EXPECT_LT(flips, 0.01);
}

}  // namespace
}  // namespace vista

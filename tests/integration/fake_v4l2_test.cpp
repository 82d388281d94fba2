// The V4L2 capture driver against the fake device playing a real PLUS recording: every frame
// comes back byte-exact with its recorded time, in GREY and YUYV; dropped frames are counted
// from sequence numbers; EIO and an unplug are reported, not fatal; a non-capture device is
// refused by name. The fake tracker's poses line up with the frames on the same clock.
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <filesystem>

#include "core/error.h"
#include "core/monotonic_clock.h"
#include "core/rt/pose_history.h"
#include "drivers/v4l2/v4l2_capture.h"
#include "mocks/fake_v4l2_device.h"
#include "mocks/sequence_tracker.h"
#include "tests/support/shared_sequences.h"

namespace vista {
namespace {

constexpr int64_t kStart = 5'000'000'000;

TEST(FakeV4l2, EveryFrameComesBackExactlyWithItsRecordedTime) {
  VISTA_REQUIRE_SPINE_PHANTOM();
  const PlusSequence& seq = *test::spine_phantom();
  for (uint32_t fourcc : {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_YUYV}) {
    mocks::FakeV4l2Device dev(seq, "/dev/video7", mocks::Pacing::fastest, kStart);
    v4l2::V4l2Capture cap(dev, "/dev/video7", {0, 0, {fourcc}, 4});
    EXPECT_EQ(cap.format().fourcc, fourcc);
    EXPECT_EQ(cap.format().width, 820);
    EXPECT_EQ(cap.format().height, 616);
    std::vector<uint8_t> grey(820 * 616);
    for (size_t k = 0; k < seq.frames.size(); ++k) {
      const v4l2::CapturedFrame f = cap.next(100);
      ASSERT_EQ(f.status, v4l2::FrameStatus::ok) << k;
      EXPECT_EQ(f.sequence, k);
      EXPECT_EQ(f.dropped, 0u);
      EXPECT_TRUE(f.driver_timestamp);
      // Independently of the fake's helper: the recorded offset, in the microseconds V4L2 carries.
      const int64_t want =
          kStart +
          int64_t(std::llround((seq.frames[k].timestamp_s - seq.frames[0].timestamp_s) * 1e6)) *
              1000;
      EXPECT_EQ(f.t_ns, want);
      ASSERT_TRUE(cap.to_grey(f, grey));
      const auto src = seq.frame_pixels(k);
      ASSERT_TRUE(std::equal(src.begin(), src.end(), grey.begin()))
          << v4l2::fourcc_name(fourcc) << " frame " << k;
      ASSERT_TRUE(cap.release(f));
    }
    EXPECT_EQ(cap.next(0).status, v4l2::FrameStatus::timeout);  // the recording is over
    EXPECT_EQ(cap.frames(), seq.frames.size());
  }
}

TEST(FakeV4l2, DroppedFramesEioAndUnplug) {
  VISTA_REQUIRE_SPINE_PHANTOM();
  mocks::FakeV4l2Device dev(*test::spine_phantom(), "/dev/video7", mocks::Pacing::fastest, kStart);
  dev.skip_frames_after(5, 3);
  v4l2::V4l2Capture cap(dev, "/dev/video7", {});
  for (int k = 0; k <= 6; ++k) {
    const v4l2::CapturedFrame f = cap.next(100);
    ASSERT_EQ(f.status, v4l2::FrameStatus::ok);
    EXPECT_EQ(f.dropped, k == 6 ? 3u : 0u);
    cap.release(f);
  }
  EXPECT_EQ(cap.dropped(), 3u);
  dev.fail_next_dequeue(EIO);
  const v4l2::CapturedFrame bad = cap.next(100);
  EXPECT_EQ(bad.status, v4l2::FrameStatus::error);
  EXPECT_EQ(bad.error, EIO);
  EXPECT_EQ(cap.next(100).status, v4l2::FrameStatus::ok);  // the stream goes on
  dev.unplug();
  const v4l2::CapturedFrame gone = cap.next(100);
  EXPECT_EQ(gone.status, v4l2::FrameStatus::lost);
  EXPECT_EQ(gone.error, ENODEV);
}

TEST(FakeV4l2, RefusesDevicesThatCannotCaptureByName) {
  VISTA_REQUIRE_SPINE_PHANTOM();
  mocks::FakeV4l2Device dev(*test::spine_phantom(), "/dev/video7", mocks::Pacing::fastest, kStart);
  dev.set_output_only();
  try {
    v4l2::V4l2Capture cap(dev, "/dev/video7", {});
    FAIL() << "opened an output device for capture";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/video7"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not a single-planar video capture"), std::string::npos);
  }
  EXPECT_THROW(v4l2::V4l2Capture(dev, "/dev/video9", {}), InputError);  // no such node
}

TEST(FakeV4l2, RecordedPacingAndTheTrackerShareOneClock) {
  VISTA_REQUIRE_SPINE_PHANTOM();
  const PlusSequence& seq = *test::spine_phantom();
  const int64_t start = monotonic_ns() / 1000 * 1000;  // a whole microsecond, as V4L2 carries
  mocks::FakeV4l2Device dev(seq, "/dev/video7", mocks::Pacing::recorded, start);
  mocks::SequenceTracker tracker(seq, "ProbeToTracker", start);
  rt::PoseHistory history(64);
  v4l2::V4l2Capture cap(dev, "/dev/video7", {});
  for (int k = 0; k < 5; ++k) {
    v4l2::CapturedFrame f;
    do f = cap.next(200);
    while (f.status == v4l2::FrameStatus::timeout);
    ASSERT_EQ(f.status, v4l2::FrameStatus::ok);
    EXPECT_GE(monotonic_ns(), f.t_ns);  // never delivered before its time
    TimedPose p;
    while (tracker.next(monotonic_ns(), &p)) history.push(p);
    Pose at;
    ASSERT_EQ(history.at(f.t_ns, &at), rt::PoseLookup::ok) << k;
    const Pose want =
        pose_from_matrix(seq.frames[size_t(k)].transforms.at("ProbeToTracker").matrix);
    EXPECT_LT(glm::length(at.position - want.position), 1e-3);
    EXPECT_LT(angle_between(at.orientation, want.orientation), 1e-6);
    cap.release(f);
  }
}

}  // namespace
}  // namespace vista

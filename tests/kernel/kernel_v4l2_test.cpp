// Kernel tier, V4L2: vivid's loop-video feeds frames written to its output node back into its
// capture node, so frames from our capture driver must equal the written pattern byte for byte,
// in YUYV and in GREY, with monotonic driver timestamps and sequence numbers that never go back;
// when the device is unbound mid-stream the driver reports it lost (ENODEV) instead of failing.
// Runs inside the qemu guest (run_kernel_tier.sh); skips elsewhere.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "core/monotonic_clock.h"
#include "drivers/v4l2/v4l2_capture.h"
#include "tests/kernel/kernel_tier.h"
#include "tests/kernel/vivid_loop.h"

namespace vista::kernel_tier {
namespace {

void expect_loop_frames(uint32_t fourcc) {
  const std::string cap_node = vivid_node(V4L2_CAP_VIDEO_CAPTURE),
                    out_node = vivid_node(V4L2_CAP_VIDEO_OUTPUT);
  VISTA_REQUIRE_KERNEL_DEVICE(!cap_node.empty() && !out_node.empty(),
                              "vivid capture and output nodes");
  ASSERT_TRUE(prepare_capture(cap_node));
  const std::vector<uint8_t> want = pattern(fourcc);
  LoopWriter writer(out_node, fourcc, want);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  v4l2::V4l2Capture cap(v4l2::kernel_v4l2(), cap_node, {kWidth, kHeight, {fourcc}, 4});
  ASSERT_EQ(cap.format().fourcc, fourcc) << v4l2::fourcc_name(cap.format().fourcc);
  ASSERT_EQ(cap.format().width, kWidth);
  EXPECT_EQ(cap.format().image_bytes, want.size());
  EXPECT_EQ(cap.format().field, uint32_t(V4L2_FIELD_NONE));
  int matching = 0, frames = 0;
  int64_t last_t = 0;
  uint32_t last_seq = 0;
  while (matching < 5 && frames < 60) {
    const v4l2::CapturedFrame f = cap.next(2000);
    ASSERT_EQ(f.status, v4l2::FrameStatus::ok)
        << v4l2::frame_status_name(f.status) << " " << std::strerror(f.error);
    ++frames;
    EXPECT_TRUE(f.driver_timestamp);
    // The driver's clock is ours (CLOCK_MONOTONIC, not the wall clock). vivid stamps a frame
    // with the end of its simulated frame period, which can lie a little ahead of now.
    EXPECT_LT(std::abs(f.t_ns - monotonic_ns()), 1'000'000'000);
    if (frames > 1) {
      EXPECT_GT(f.t_ns, last_t);
      // vivid's thread counts frames from elapsed jiffies, so one that wakes early on a loaded
      // machine stamps the same count twice; the count never goes back.
      EXPECT_GE(f.sequence, last_seq);
    }
    last_t = f.t_ns;
    last_seq = f.sequence;
    const auto px = cap.pixels(f);
    // Frames captured before the loop carries our pattern differ; after that, every one matches.
    const bool same = px.size() == want.size() && std::equal(want.begin(), want.end(), px.begin());
    if (matching > 0) {
      EXPECT_TRUE(same) << "frame " << frames << " differs after the loop began";
    }
    if (same) ++matching;
    cap.release(f);
  }
  EXPECT_EQ(matching, 5) << "of " << frames << " frames";
}

TEST(KernelV4l2, VividLoopYuyvComesBackByteExact) {
  expect_loop_frames(V4L2_PIX_FMT_YUYV);
}
TEST(KernelV4l2, VividLoopGreyComesBackByteExact) {
  expect_loop_frames(V4L2_PIX_FMT_GREY);
}

// Unbinds the vivid device mid-stream, then binds it again for the tests after this one.
void expect_unbound_stream_lost();
TEST(KernelV4l2, UnboundMidStreamReadsAsLost) {
  VISTA_REQUIRE_KERNEL_DEVICE(!vivid_node(V4L2_CAP_VIDEO_CAPTURE).empty(), "a vivid capture node");
  expect_unbound_stream_lost();
  std::ofstream("/sys/bus/platform/drivers/vivid/bind") << "vivid.0";
  for (int k = 0; k < 200 && vivid_node(V4L2_CAP_VIDEO_CAPTURE).empty(); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_FALSE(vivid_node(V4L2_CAP_VIDEO_OUTPUT).empty()) << "vivid did not come back";
}

void expect_unbound_stream_lost() {
  const std::string cap_node = vivid_node(V4L2_CAP_VIDEO_CAPTURE);
  v4l2::V4l2Capture cap(v4l2::kernel_v4l2(), cap_node, {0, 0, {V4L2_PIX_FMT_YUYV}, 4});
  const v4l2::CapturedFrame first = cap.next(2000);
  ASSERT_EQ(first.status, v4l2::FrameStatus::ok);
  cap.release(first);
  {
    std::ofstream unbind("/sys/bus/platform/drivers/vivid/unbind");
    unbind << "vivid.0";
  }
  v4l2::CapturedFrame f;
  for (int k = 0; k < 50; ++k) {
    f = cap.next(100);
    if (f.status == v4l2::FrameStatus::ok) cap.release(f);
    if (f.status == v4l2::FrameStatus::lost || f.status == v4l2::FrameStatus::error) break;
  }
  EXPECT_EQ(f.status, v4l2::FrameStatus::lost)
      << v4l2::frame_status_name(f.status) << " " << std::strerror(f.error);
  EXPECT_FALSE(cap.release(f));
}

}  // namespace
}  // namespace vista::kernel_tier

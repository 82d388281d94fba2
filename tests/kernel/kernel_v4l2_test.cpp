// Kernel tier, V4L2: vivid's loop-video feeds frames written to its output node back into its
// capture node, so frames from our capture driver must equal the written pattern byte for byte,
// in YUYV and in GREY, with monotonic driver timestamps and increasing sequence numbers; when
// the device is unbound mid-stream the driver reports it lost (ENODEV) instead of failing.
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

namespace vista::kernel_tier {
namespace {

constexpr uint32_t kLoopVideo = 0x00f0f025, kOsdTextMode = 0x00f0f001;  // vivid's controls
constexpr int kWidth = 640, kHeight = 480;

// The vivid node with the given capability, by asking each /dev/videoN.
std::string vivid_node(uint32_t capability) {
  for (int k = 0; k < 16; ++k) {
    const std::string path = "/dev/video" + std::to_string(k);
    const int fd = ::open(path.c_str(), O_RDWR);
    if (fd < 0) continue;
    v4l2_capability cap{};
    const bool ok = ioctl(fd, VIDIOC_QUERYCAP, &cap) == 0 &&
                    std::string(reinterpret_cast<char*>(cap.driver)) == "vivid" &&
                    (cap.device_caps & capability);
    ::close(fd);
    if (ok) return path;
  }
  return {};
}

bool xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do r = ioctl(fd, request, arg);
  while (r < 0 && errno == EINTR);
  return r == 0;
}

// The first DV timings (640x480p59.94) on a node.
bool set_dv_timings(int fd) {
  v4l2_enum_dv_timings e{};
  e.index = 0;
  if (!xioctl(fd, VIDIOC_ENUM_DV_TIMINGS, &e)) return false;
  return xioctl(fd, VIDIOC_S_DV_TIMINGS, &e.timings);
}

std::vector<uint8_t> pattern(uint32_t fourcc) {
  const size_t bpp = fourcc == V4L2_PIX_FMT_GREY ? 1 : 2;
  std::vector<uint8_t> p(size_t(kWidth) * kHeight * bpp);
  for (size_t k = 0; k < p.size(); ++k) p[k] = uint8_t((k * 7 + (k / 1280) * 3) & 0xFF);
  return p;
}

// Streams one frame over and over into vivid's output node until stopped.
class LoopWriter {
 public:
  LoopWriter(const std::string& path, uint32_t fourcc, std::vector<uint8_t> frame)
      : frame_(std::move(frame)) {
    fd_ = ::open(path.c_str(), O_RDWR | O_NONBLOCK);
    if (fd_ < 0) throw std::runtime_error("cannot open " + path);
    int output = 1;  // HDMI
    if (!xioctl(fd_, VIDIOC_S_OUTPUT, &output) || !set_dv_timings(fd_))
      throw std::runtime_error("vivid output setup");
    v4l2_format f{};
    f.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    xioctl(fd_, VIDIOC_G_FMT, &f);
    f.fmt.pix.width = kWidth;
    f.fmt.pix.height = kHeight;
    f.fmt.pix.pixelformat = fourcc;
    f.fmt.pix.bytesperline = 0;  // unpadded lines
    f.fmt.pix.sizeimage = 0;
    if (!xioctl(fd_, VIDIOC_S_FMT, &f)) throw std::runtime_error("vivid output format");
    v4l2_requestbuffers req{};
    req.count = 4;
    req.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    req.memory = V4L2_MEMORY_MMAP;
    if (!xioctl(fd_, VIDIOC_REQBUFS, &req)) throw std::runtime_error("vivid output buffers");
    for (uint32_t i = 0; i < req.count; ++i) {
      v4l2_buffer b{};
      b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
      b.memory = V4L2_MEMORY_MMAP;
      b.index = i;
      xioctl(fd_, VIDIOC_QUERYBUF, &b);
      void* p = mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, b.m.offset);
      maps_.push_back({p, b.length});
      std::memcpy(p, frame_.data(), std::min<size_t>(b.length, frame_.size()));
      b.bytesused = uint32_t(frame_.size());
      xioctl(fd_, VIDIOC_QBUF, &b);
    }
    int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    if (!xioctl(fd_, VIDIOC_STREAMON, &type)) throw std::runtime_error("vivid output stream");
    thread_ = std::thread([this] {
      while (!stop_) {
        pollfd p{fd_, POLLOUT, 0};
        if (::poll(&p, 1, 100) <= 0) continue;
        v4l2_buffer b{};
        b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        b.memory = V4L2_MEMORY_MMAP;
        if (!xioctl(fd_, VIDIOC_DQBUF, &b)) continue;
        b.bytesused = uint32_t(frame_.size());
        xioctl(fd_, VIDIOC_QBUF, &b);
      }
    });
  }
  ~LoopWriter() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    xioctl(fd_, VIDIOC_STREAMOFF, &type);
    for (auto [p, n] : maps_) munmap(p, n);
    ::close(fd_);
  }

 private:
  int fd_ = -1;
  std::vector<uint8_t> frame_;
  std::vector<std::pair<void*, size_t>> maps_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Capture side: HDMI input at the same timings, loop video on, no on-screen text.
void prepare_capture(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  int input = 3;  // HDMI
  ASSERT_TRUE(xioctl(fd, VIDIOC_S_INPUT, &input));
  ASSERT_TRUE(set_dv_timings(fd));
  v4l2_control loop{kLoopVideo, 1}, osd{kOsdTextMode, 2};
  ASSERT_TRUE(xioctl(fd, VIDIOC_S_CTRL, &loop));
  ASSERT_TRUE(xioctl(fd, VIDIOC_S_CTRL, &osd));
  ::close(fd);
}

void expect_loop_frames(uint32_t fourcc) {
  const std::string cap_node = vivid_node(V4L2_CAP_VIDEO_CAPTURE),
                    out_node = vivid_node(V4L2_CAP_VIDEO_OUTPUT);
  VISTA_REQUIRE_KERNEL_DEVICE(!cap_node.empty() && !out_node.empty(),
                              "vivid capture and output nodes");
  prepare_capture(cap_node);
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
      EXPECT_GT(f.sequence, last_seq);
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

// Last in this file: it removes the vivid device from the guest.
TEST(KernelV4l2, UnboundMidStreamReadsAsLost) {
  const std::string cap_node = vivid_node(V4L2_CAP_VIDEO_CAPTURE);
  VISTA_REQUIRE_KERNEL_DEVICE(!cap_node.empty(), "a vivid capture node");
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

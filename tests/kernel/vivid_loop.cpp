// vivid loop-video helpers for the kernel tier.
#include "tests/kernel/vivid_loop.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace vista::kernel_tier {
namespace {
constexpr uint32_t kLoopVideo = 0x00f0f025, kOsdTextMode = 0x00f0f001;  // vivid's controls
// The first DV timings (640x480p59.94) on a node.
bool set_dv_timings(int fd) {
  v4l2_enum_dv_timings e{};
  e.index = 0;
  if (!xioctl(fd, VIDIOC_ENUM_DV_TIMINGS, &e)) return false;
  return xioctl(fd, VIDIOC_S_DV_TIMINGS, &e.timings);
}
}  // namespace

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

std::vector<uint8_t> pattern(uint32_t fourcc) {
  const size_t bpp = fourcc == V4L2_PIX_FMT_GREY ? 1 : 2;
  std::vector<uint8_t> p(size_t(kWidth) * kHeight * bpp);
  for (size_t k = 0; k < p.size(); ++k) p[k] = uint8_t((k * 7 + (k / 1280) * 3) & 0xFF);
  return p;
}

// Capture side: HDMI input at the same timings, loop video on, no on-screen text.
bool prepare_capture(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR);
  if (fd < 0) return false;
  int input = 3;  // HDMI
  v4l2_control loop{kLoopVideo, 1}, osd{kOsdTextMode, 2};
  const bool ok = xioctl(fd, VIDIOC_S_INPUT, &input) && set_dv_timings(fd) &&
                  xioctl(fd, VIDIOC_S_CTRL, &loop) && xioctl(fd, VIDIOC_S_CTRL, &osd);
  ::close(fd);
  return ok;
}

LoopWriter::LoopWriter(const std::string& path, uint32_t fourcc, std::vector<uint8_t> frame)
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

LoopWriter::~LoopWriter() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  xioctl(fd_, VIDIOC_STREAMOFF, &type);
  for (auto [p, n] : maps_) munmap(p, n);
  ::close(fd_);
}

}  // namespace vista::kernel_tier

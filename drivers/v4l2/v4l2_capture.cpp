// V4L2 capture over the system-call seam.
#include "drivers/v4l2/v4l2_capture.h"

#include <fcntl.h>
#include <libv4l-plugin.h>
#include <libv4lconvert.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

#include "core/error.h"
#include "core/monotonic_clock.h"

namespace vista::v4l2 {
namespace {

class KernelV4l2 final : public V4l2System {
 public:
  int open(const char* path, int flags) override { return ::open(path, flags); }
  int close(int fd) override { return ::close(fd); }
  int ioctl(int fd, unsigned long request, void* arg) override {
    int r;
    do r = ::ioctl(fd, request, arg);
    while (r < 0 && errno == EINTR);
    return r;
  }
  void* mmap(size_t length, int prot, int flags, int fd, off_t offset) override {
    return ::mmap(nullptr, length, prot, flags, fd, offset);
  }
  int munmap(void* address, size_t length) override { return ::munmap(address, length); }
  int poll(pollfd* fds, nfds_t count, int timeout_ms) override {
    return ::poll(fds, count, timeout_ms);
  }
};

// libv4lconvert asks the device about its formats; route it through the seam too.
int convert_ioctl(void* priv, int fd, unsigned long request, void* arg) {
  return static_cast<V4l2System*>(priv)->ioctl(fd, request, arg);
}
libv4l_dev_ops make_convert_ops() {
  libv4l_dev_ops ops{};  // the reserved members must stay null
  ops.ioctl = convert_ioctl;
  return ops;
}
const libv4l_dev_ops kConvertOps = make_convert_ops();

std::string error_text(const char* what, int e) {
  return std::string(what) + ": " + std::strerror(e);
}

}  // namespace

V4l2System& kernel_v4l2() {
  static KernelV4l2 k;
  return k;
}

std::string fourcc_name(uint32_t f) {
  std::string s(4, ' ');
  for (int k = 0; k < 4; ++k) {
    const char c = char((f >> (8 * k)) & 0xFF);
    s[size_t(k)] = (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

const char* frame_status_name(FrameStatus s) {
  switch (s) {
    case FrameStatus::ok:
      return "ok";
    case FrameStatus::timeout:
      return "timeout";
    case FrameStatus::error:
      return "error";
    case FrameStatus::lost:
      return "device lost";
  }
  return "?";
}

V4l2Capture::V4l2Capture(V4l2System& system, const std::string& path,
                         const CaptureSettings& settings)
    : sys_(system), path_(path) {
  auto fail = [&](const std::string& what) {
    stop();
    throw InputError(path_, what);
  };
  fd_ = sys_.open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw InputError(path_, error_text("cannot open", errno));
  v4l2_capability cap{};
  if (sys_.ioctl(fd_, VIDIOC_QUERYCAP, &cap) != 0)
    fail(error_text("VIDIOC_QUERYCAP (not a V4L2 device?)", errno));
  card_.assign(reinterpret_cast<const char*>(cap.card),
               strnlen(reinterpret_cast<const char*>(cap.card), sizeof cap.card));
  const uint32_t caps =
      (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE))
    fail("'" + card_ + "' is not a single-planar video capture device");
  if (!(caps & V4L2_CAP_STREAMING)) fail("'" + card_ + "' cannot stream (no V4L2_CAP_STREAMING)");

  // The formats it offers, then the first of ours it has (or its first, to be converted).
  std::vector<uint32_t> offered;
  for (uint32_t i = 0; i < 64; ++i) {
    v4l2_fmtdesc d{};
    d.index = i;
    d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (sys_.ioctl(fd_, VIDIOC_ENUM_FMT, &d) != 0) break;
    offered.push_back(d.pixelformat);
  }
  if (offered.empty()) fail("offers no capture formats");
  uint32_t chosen = offered.front();
  std::vector<uint32_t> wanted = settings.formats;
  if (wanted.empty()) wanted = {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_YUYV};
  for (uint32_t w : wanted) {
    if (std::find(offered.begin(), offered.end(), w) != offered.end()) {
      chosen = w;
      break;
    }
  }
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (sys_.ioctl(fd_, VIDIOC_G_FMT, &fmt) != 0) fail(error_text("VIDIOC_G_FMT", errno));
  fmt.fmt.pix.pixelformat = chosen;
  if (settings.width > 0) fmt.fmt.pix.width = uint32_t(settings.width);
  if (settings.height > 0) fmt.fmt.pix.height = uint32_t(settings.height);
  fmt.fmt.pix.field = V4L2_FIELD_NONE;  // progressive when the device can; it may pick another
  // Left from the current format, these would ask for its line padding (drivers honour a
  // larger bytesperline); zero lets the driver size the new format.
  fmt.fmt.pix.bytesperline = 0;
  fmt.fmt.pix.sizeimage = 0;
  if (sys_.ioctl(fd_, VIDIOC_S_FMT, &fmt) != 0) fail(error_text("VIDIOC_S_FMT", errno));
  format_.fourcc = fmt.fmt.pix.pixelformat;  // what the driver settled on
  format_.width = int(fmt.fmt.pix.width);
  format_.height = int(fmt.fmt.pix.height);
  format_.bytes_per_line = int(fmt.fmt.pix.bytesperline);
  format_.image_bytes = fmt.fmt.pix.sizeimage;
  format_.field = fmt.fmt.pix.field;
  if (format_.width <= 0 || format_.height <= 0 || format_.image_bytes == 0)
    fail("driver set an empty format");

  v4l2_requestbuffers req{};
  req.count = uint32_t(std::clamp(settings.buffers, 2, 32));
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (sys_.ioctl(fd_, VIDIOC_REQBUFS, &req) != 0)
    fail(error_text("VIDIOC_REQBUFS (memory-mapped)", errno));
  if (req.count < 2) fail("driver granted fewer than 2 buffers");
  buffers_.resize(req.count);
  for (uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (sys_.ioctl(fd_, VIDIOC_QUERYBUF, &b) != 0) fail(error_text("VIDIOC_QUERYBUF", errno));
    void* p = sys_.mmap(b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, off_t(b.m.offset));
    if (p == MAP_FAILED) fail(error_text("mmap", errno));
    buffers_[i] = {p, b.length};
    if (sys_.ioctl(fd_, VIDIOC_QBUF, &b) != 0) fail(error_text("VIDIOC_QBUF", errno));
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (sys_.ioctl(fd_, VIDIOC_STREAMON, &type) != 0) fail(error_text("VIDIOC_STREAMON", errno));
  streaming_ = true;
  if (format_.fourcc != V4L2_PIX_FMT_GREY && format_.fourcc != V4L2_PIX_FMT_YUYV) {
    convert_ = v4lconvert_create_with_dev_ops(fd_, &sys_, &kConvertOps);
  }
}

V4l2Capture::~V4l2Capture() {
  stop();
}

void V4l2Capture::stop() noexcept {
  if (convert_) v4lconvert_destroy(convert_);
  convert_ = nullptr;
  if (streaming_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    sys_.ioctl(fd_, VIDIOC_STREAMOFF, &type);
    streaming_ = false;
  }
  for (const Buffer& b : buffers_) {
    if (b.start) sys_.munmap(b.start, b.length);
  }
  buffers_.clear();
  if (fd_ >= 0) sys_.close(fd_);
  fd_ = -1;
}

CapturedFrame V4l2Capture::next(int timeout_ms) {
  CapturedFrame f;
  pollfd p{fd_, POLLIN, 0};
  const int ready = sys_.poll(&p, 1, timeout_ms);
  if (ready == 0) return f;  // timeout
  if (ready < 0 || (p.revents & (POLLERR | POLLHUP | POLLNVAL))) {
    // A vanished device polls as an error; the dequeue below says which.
    if (ready < 0 && errno == EINTR) return f;
  }
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  if (sys_.ioctl(fd_, VIDIOC_DQBUF, &b) != 0) {
    f.error = errno;
    f.status = f.error == EAGAIN   ? FrameStatus::timeout
               : f.error == ENODEV ? FrameStatus::lost
                                   : FrameStatus::error;
    return f;
  }
  if (b.index >= buffers_.size()) {
    f.status = FrameStatus::error;
    f.error = EINVAL;
    return f;
  }
  f.status = FrameStatus::ok;
  f.buffer = int(b.index);
  f.bytes_used = std::min<size_t>(b.bytesused, buffers_[b.index].length);
  f.sequence = b.sequence;
  if (have_sequence_ && b.sequence > last_sequence_ + 1)
    f.dropped = b.sequence - last_sequence_ - 1;
  dropped_ += f.dropped;
  have_sequence_ = true;
  last_sequence_ = b.sequence;
  // Drivers stamp buffers with CLOCK_MONOTONIC, the clock steady_clock uses on Linux.
  if ((b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC &&
      (b.timestamp.tv_sec != 0 || b.timestamp.tv_usec != 0)) {
    f.t_ns = int64_t(b.timestamp.tv_sec) * 1'000'000'000 + int64_t(b.timestamp.tv_usec) * 1000;
    f.driver_timestamp = true;
  } else {
    f.t_ns = monotonic_ns();
  }
  ++frames_;
  return f;
}

std::span<const uint8_t> V4l2Capture::pixels(const CapturedFrame& f) const {
  if (f.buffer < 0 || size_t(f.buffer) >= buffers_.size()) return {};
  return {static_cast<const uint8_t*>(buffers_[size_t(f.buffer)].start), f.bytes_used};
}

bool V4l2Capture::release(const CapturedFrame& f) {
  if (f.buffer < 0 || size_t(f.buffer) >= buffers_.size()) return false;
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  b.index = uint32_t(f.buffer);
  return sys_.ioctl(fd_, VIDIOC_QBUF, &b) == 0;
}

bool V4l2Capture::to_grey(const CapturedFrame& f, std::span<uint8_t> out) {
  const size_t w = size_t(format_.width), h = size_t(format_.height);
  const std::span<const uint8_t> in = pixels(f);
  if (out.size() < w * h) return false;
  const size_t stride = format_.bytes_per_line > 0 ? size_t(format_.bytes_per_line) : 0;
  if (format_.fourcc == V4L2_PIX_FMT_GREY) {
    const size_t s = stride ? stride : w;
    if (in.size() < s * (h - 1) + w) return false;
    for (size_t y = 0; y < h; ++y) std::memcpy(&out[y * w], &in[y * s], w);
    return true;
  }
  if (format_.fourcc == V4L2_PIX_FMT_YUYV) {  // Y0 U Y1 V
    const size_t s = stride ? stride : 2 * w;
    if (in.size() < s * (h - 1) + 2 * w) return false;
    for (size_t y = 0; y < h; ++y)
      for (size_t x = 0; x < w; ++x) out[y * w + x] = in[y * s + 2 * x];
    return true;
  }
  if (!convert_) return false;
  v4l2_format src{}, dst{};
  src.type = dst.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  src.fmt.pix.width = dst.fmt.pix.width = uint32_t(w);
  src.fmt.pix.height = dst.fmt.pix.height = uint32_t(h);
  src.fmt.pix.pixelformat = format_.fourcc;
  src.fmt.pix.bytesperline = uint32_t(format_.bytes_per_line);
  src.fmt.pix.sizeimage = uint32_t(format_.image_bytes);
  src.fmt.pix.field = dst.fmt.pix.field = V4L2_FIELD_NONE;
  dst.fmt.pix.pixelformat = V4L2_PIX_FMT_YUV420;
  dst.fmt.pix.bytesperline = uint32_t(w);
  dst.fmt.pix.sizeimage = uint32_t(w * h * 3 / 2);
  // The luma plane is all we keep; the chroma planes land in a scratch tail of `out` when it is
  // big enough, else in a buffer made once here.
  static thread_local std::vector<uint8_t> scratch;
  if (scratch.size() < w * h * 3 / 2) scratch.resize(w * h * 3 / 2);
  const int n = v4lconvert_convert(convert_, &src, &dst, const_cast<uint8_t*>(in.data()),
                                   int(in.size()), scratch.data(), int(scratch.size()));
  if (n < int(w * h)) return false;
  std::memcpy(out.data(), scratch.data(), w * h);
  return true;
}

}  // namespace vista::v4l2

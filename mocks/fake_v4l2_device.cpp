// The fake V4L2 device: just enough of the V4L2 ioctl protocol for a streaming capture client.
#include "mocks/fake_v4l2_device.h"

#include <linux/videodev2.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <thread>

#include "core/monotonic_clock.h"
#include "mocks/sequence_tracker.h"

namespace vista::mocks {
namespace {
constexpr off_t kOffsetStep = 1 << 24;  // mmap offsets: buffer index * step
}

FakeV4l2Device::FakeV4l2Device(const PlusSequence& sequence, std::string path, Pacing pacing,
                               int64_t start_ns)
    : seq_(sequence),
      path_(std::move(path)),
      pacing_(pacing),
      start_ns_(start_ns),
      fourcc_(V4L2_PIX_FMT_GREY) {}

int64_t FakeV4l2Device::frame_time(size_t k) const {
  const size_t n = seq_.frames.size();
  const int64_t span = recorded_time_ns(seq_, n - 1, 0);
  const int64_t period = n > 1 ? span / int64_t(n - 1) : 50'000'000;
  const size_t lap = k / n;  // looping continues the clock
  return recorded_time_ns(seq_, k % n, start_ns_) + int64_t(lap) * (span + period);
}

int FakeV4l2Device::open(const char* path, int) {
  if (path_ != path) return errno = ENOENT, -1;
  if (unplugged_) return errno = ENODEV, -1;
  open_ = true;
  return kFd;
}

int FakeV4l2Device::close(int fd) {
  if (fd != kFd) return errno = EBADF, -1;
  open_ = streaming_ = false;
  return 0;
}

bool FakeV4l2Device::due(int64_t now) const {
  if (!loop_ && next_frame_ >= seq_.frames.size()) return false;
  return pacing_ == Pacing::fastest || frame_time(next_frame_) <= now;
}

void FakeV4l2Device::fill(size_t buffer, size_t frame) {
  const auto px = seq_.frame_pixels(frame % seq_.frames.size());
  std::vector<uint8_t>& b = buffers_[buffer];
  if (fourcc_ == V4L2_PIX_FMT_GREY) {
    std::copy(px.begin(), px.end(), b.begin());
  } else {  // YUYV with neutral chroma
    for (size_t k = 0; k < px.size(); ++k) {
      b[2 * k] = px[k];
      b[2 * k + 1] = 128;
    }
  }
}

int FakeV4l2Device::ioctl(int fd, unsigned long request, void* arg) {
  if (fd != kFd || !open_) return errno = EBADF, -1;
  if (unplugged_) return errno = ENODEV, -1;
  const uint32_t w = uint32_t(seq_.width), h = uint32_t(seq_.height);
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* c = static_cast<v4l2_capability*>(arg);
      *c = {};
      std::snprintf(reinterpret_cast<char*>(c->driver), sizeof c->driver, "vista-fake");
      std::snprintf(reinterpret_cast<char*>(c->card), sizeof c->card, "Vista sequence player");
      c->device_caps =
          (output_only_ ? V4L2_CAP_VIDEO_OUTPUT : V4L2_CAP_VIDEO_CAPTURE) | V4L2_CAP_STREAMING;
      c->capabilities = c->device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto* d = static_cast<v4l2_fmtdesc*>(arg);
      if (d->index > 1) return errno = EINVAL, -1;
      d->pixelformat = d->index == 0 ? V4L2_PIX_FMT_GREY : V4L2_PIX_FMT_YUYV;
      return 0;
    }
    case VIDIOC_S_FMT:
    case VIDIOC_G_FMT: {
      auto* f = static_cast<v4l2_format*>(arg);
      if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return errno = EINVAL, -1;
      if (request == VIDIOC_S_FMT) {
        if (streaming_) return errno = EBUSY, -1;
        fourcc_ =
            f->fmt.pix.pixelformat == V4L2_PIX_FMT_YUYV ? V4L2_PIX_FMT_YUYV : V4L2_PIX_FMT_GREY;
      }
      const uint32_t bpp = fourcc_ == V4L2_PIX_FMT_GREY ? 1 : 2;
      f->fmt.pix = {};
      f->fmt.pix.width = w;  // the recording's size, whatever was asked
      f->fmt.pix.height = h;
      f->fmt.pix.pixelformat = fourcc_;
      f->fmt.pix.field = V4L2_FIELD_NONE;
      f->fmt.pix.bytesperline = w * bpp;
      f->fmt.pix.sizeimage = w * h * bpp;
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto* r = static_cast<v4l2_requestbuffers*>(arg);
      if (r->memory != V4L2_MEMORY_MMAP) return errno = EINVAL, -1;
      r->count = std::min<uint32_t>(r->count, 8);
      buffers_.assign(r->count,
                      std::vector<uint8_t>(w * h * (fourcc_ == V4L2_PIX_FMT_GREY ? 1 : 2)));
      queued_.clear();
      queued_.reserve(r->count);
      return 0;
    }
    case VIDIOC_QUERYBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= buffers_.size()) return errno = EINVAL, -1;
      b->length = uint32_t(buffers_[b->index].size());
      b->m.offset = uint32_t(off_t(b->index) * kOffsetStep);
      return 0;
    }
    case VIDIOC_QBUF: {
      auto* b = static_cast<v4l2_buffer*>(arg);
      if (b->index >= buffers_.size() || std::count(queued_.begin(), queued_.end(), b->index)) {
        return errno = EINVAL, -1;
      }
      queued_.push_back(b->index);
      return 0;
    }
    case VIDIOC_DQBUF: {
      if (const int e = fail_next_.exchange(0)) return errno = e, -1;
      if (!streaming_ || queued_.empty() || !due(monotonic_ns())) return errno = EAGAIN, -1;
      auto* b = static_cast<v4l2_buffer*>(arg);
      const size_t index = queued_.front();
      queued_.erase(queued_.begin());
      fill(index, next_frame_);
      b->index = uint32_t(index);
      b->bytesused = uint32_t(buffers_[index].size());
      b->flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_DONE;
      const int64_t t = frame_time(next_frame_);
      b->timestamp.tv_sec = t / 1'000'000'000;
      b->timestamp.tv_usec = (t % 1'000'000'000) / 1000;
      b->sequence = sequence_++;
      if (next_frame_ == skip_after_) sequence_ += skip_count_;  // the "driver" lost frames
      ++next_frame_;
      played_.fetch_add(1, std::memory_order_release);
      return 0;
    }
    case VIDIOC_STREAMON:
      streaming_ = true;
      return 0;
    case VIDIOC_STREAMOFF:
      streaming_ = false;
      queued_.clear();
      return 0;
    default:
      return errno = ENOTTY, -1;
  }
}

void* FakeV4l2Device::mmap(size_t length, int, int, int fd, off_t offset) {
  const size_t index = size_t(offset / kOffsetStep);
  if (fd != kFd || offset % kOffsetStep != 0 || index >= buffers_.size() ||
      length > buffers_[index].size()) {
    errno = EINVAL;
    return MAP_FAILED;
  }
  return buffers_[index].data();
}

int FakeV4l2Device::munmap(void*, size_t) {
  return 0;
}

int FakeV4l2Device::poll(pollfd* fds, nfds_t count, int timeout_ms) {
  if (count != 1 || fds[0].fd != kFd) return errno = EINVAL, -1;
  fds[0].revents = 0;
  if (unplugged_) {
    fds[0].revents = POLLERR;
    return 1;
  }
  const int64_t now = monotonic_ns();
  const int64_t deadline = timeout_ms < 0 ? INT64_MAX : now + int64_t(timeout_ms) * 1'000'000;
  if (!queued_.empty() && (loop_ || next_frame_ < seq_.frames.size())) {
    const int64_t at = pacing_ == Pacing::fastest ? now : frame_time(next_frame_);
    if (at <= deadline) {
      if (at > now) std::this_thread::sleep_for(std::chrono::nanoseconds(at - now));
      fds[0].revents = POLLIN;
      return 1;
    }
  }
  if (fail_next_) {
    fds[0].revents = POLLERR;
    return 1;
  }
  if (timeout_ms > 0)
    std::this_thread::sleep_for(
        std::chrono::nanoseconds(std::min(deadline, now + 50'000'000) - now));
  return 0;
}

}  // namespace vista::mocks

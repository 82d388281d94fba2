// V4L2 video capture: capability and format negotiation, memory-mapped streaming buffers, poll,
// driver timestamps on the monotonic clock, dropped frames from sequence numbers. Frames stay
// in their mapped buffers (never copied through queues) until released.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "drivers/v4l2/v4l2_system.h"

struct v4lconvert_data;

namespace vista::v4l2 {

struct CaptureSettings {
  int width = 0, height = 0;  // 0: the driver's current size
  // Pixel formats to ask for, best first (V4L2 fourccs); GREY and YUYV need no conversion.
  std::vector<uint32_t> formats;
  int buffers = 4;
};

struct CaptureFormat {
  uint32_t fourcc = 0;
  int width = 0, height = 0;
  int bytes_per_line = 0;
  size_t image_bytes = 0;
  uint32_t field = 0;  // V4L2_FIELD_*: with alternating fields two buffers share a sequence number
};
std::string fourcc_name(uint32_t fourcc);

enum class FrameStatus : uint8_t {
  ok,
  timeout,  // nothing within the timeout (EAGAIN)
  error,    // EIO and the like: logged by the caller, the stream goes on
  lost,     // ENODEV: the device went away; reopen when it returns
};
const char* frame_status_name(FrameStatus s);

struct CapturedFrame {
  FrameStatus status = FrameStatus::timeout;
  int buffer = -1;  // index to pass to release() and pixels()
  size_t bytes_used = 0;
  uint32_t sequence = 0;  // the driver's frame counter
  uint32_t dropped = 0;   // frames the driver skipped before this one (sequence gap)
  int64_t t_ns = 0;       // monotonic: the driver's timestamp when it is monotonic, else arrival
  bool driver_timestamp = false;
  int error = 0;  // errno for error and lost
};

class V4l2Capture {
 public:
  // Opens and negotiates; throws InputError naming the device path and what it lacks.
  V4l2Capture(V4l2System& system, const std::string& path, const CaptureSettings& settings);
  ~V4l2Capture();
  V4l2Capture(const V4l2Capture&) = delete;
  V4l2Capture& operator=(const V4l2Capture&) = delete;

  const std::string& path() const { return path_; }
  const std::string& card() const { return card_; }
  const CaptureFormat& format() const { return format_; }

  // Capture thread, after construction: no allocation, no locks; waits at most timeout_ms.
  CapturedFrame next(int timeout_ms);
  std::span<const uint8_t> pixels(const CapturedFrame& f) const;
  // Gives a buffer back to the driver; false if the driver refused it.
  bool release(const CapturedFrame& f);
  // An 8-bit grey image of the frame: GREY copied, YUYV's luma taken, other formats converted
  // by libv4lconvert (to YUV 4:2:0, whose first plane is the luma; its work buffers are made on
  // the first such frame). `out` must hold width * height bytes; false if it cannot convert.
  bool to_grey(const CapturedFrame& f, std::span<uint8_t> out);
  uint64_t frames() const { return frames_; }
  uint64_t dropped() const { return dropped_; }

 private:
  void stop() noexcept;

  V4l2System& sys_;
  std::string path_, card_;
  int fd_ = -1;
  CaptureFormat format_;
  struct Buffer {
    void* start = nullptr;
    size_t length = 0;
  };
  std::vector<Buffer> buffers_;
  ::v4lconvert_data* convert_ = nullptr;
  bool streaming_ = false, have_sequence_ = false;
  uint32_t last_sequence_ = 0;
  uint64_t frames_ = 0, dropped_ = 0;
};

}  // namespace vista::v4l2

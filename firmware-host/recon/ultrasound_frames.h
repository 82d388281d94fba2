// Where a live reconstruction's frames come from: a V4L2 grabber (poses from a tracker, looked
// up at the frame's time) or a PlusServer (each IMAGE carrying its own ImageToReference). A
// source holds each frame in place until it is released; next() and release() never allocate,
// lock or block.
#pragma once

#include <cstdint>
#include <glm/mat4x4.hpp>
#include <span>

#include "firmware-host/devices/video_reader.h"

namespace vista {

struct UltrasoundFrame {
  std::span<const uint8_t> pixels;  // height rows of bytes_per_line
  size_t bytes_per_line = 0;
  int width = 0, height = 0;
  bool grey8 = false;  // 8-bit grey, the only format pasted
  int64_t t_ns = 0;    // capture time, monotonic clock
  // Set when the source knows where the frame lies: pixel (x, y) in the reference frame,
  // the calibration and the pose at capture time included.
  bool has_pose = false;
  glm::dmat4 T_reference_pixel{1.0};
  uint32_t token = 0;  // the source's own handle
};

class UltrasoundFrameSource {
 public:
  virtual ~UltrasoundFrameSource() = default;
  virtual void start() = 0;
  virtual void stop() = 0;
  // Consumer (one thread).
  virtual bool next(UltrasoundFrame* f) = 0;
  virtual void release(const UltrasoundFrame& f) = 0;
  // Frames arrived, and those dropped because the consumer held too many.
  virtual uint64_t frames() const = 0;
  virtual uint64_t dropped() const = 0;
};

// A grabber's frames through its VideoReader (owned).
class VideoFrames final : public UltrasoundFrameSource {
 public:
  explicit VideoFrames(std::unique_ptr<devices::VideoReader> video) : video_(std::move(video)) {}
  void start() override { video_->start(); }
  void stop() override { video_->stop(); }
  bool next(UltrasoundFrame* f) override;
  void release(const UltrasoundFrame& f) override;
  uint64_t frames() const override { return video_->frames(); }
  uint64_t dropped() const override { return video_->dropped_here(); }
  devices::VideoReader& reader() { return *video_; }

 private:
  std::unique_ptr<devices::VideoReader> video_;
  static constexpr size_t kHeld = 32;  // by driver buffer index
  std::array<v4l2::CapturedFrame, kHeld> held_{};
};

}  // namespace vista

// The capture thread of a V4L2 device: frames stay in the driver's mapped buffers and only
// their descriptions (buffer index, time, sequence) cross to the consumer through a fixed ring;
// the consumer hands buffers back through a second ring. A lost device is reopened when it
// returns; when two frames already wait for a slow consumer, new ones are dropped and counted.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "core/rt/spsc_ring.h"
#include "drivers/v4l2/v4l2_capture.h"
#include "firmware-host/devices/hid_reader.h"

namespace vista::devices {

class VideoReader {
 public:
  // `max_waiting`: frames held for a slow consumer before new ones are dropped (a display
  // wants the newest, a reconstruction would rather catch up on a short burst).
  VideoReader(v4l2::V4l2System& system, std::string path, v4l2::CaptureSettings settings,
              bool quiet = false, size_t max_waiting = 2);
  ~VideoReader();
  void start();
  void stop();

  DeviceState state() const { return state_.load(std::memory_order_acquire); }
  // Consumer (one thread): the next frame, its pixels, then give it back. Allocation-free.
  bool next(v4l2::CapturedFrame* f);
  std::span<const uint8_t> pixels(const v4l2::CapturedFrame& f) const;
  void release(const v4l2::CapturedFrame& f);
  // The format of the opening the held frames come from: call it while holding a frame.
  v4l2::CaptureFormat format() const;

  uint64_t frames() const { return frames_.load(); }
  uint64_t dropped_by_driver() const { return driver_dropped_.load(); }
  uint64_t dropped_here() const { return dropped_here_.load(); }
  uint64_t errors() const { return errors_.load(); }
  uint64_t losses() const { return losses_.load(); }

 private:
  void run();
  void say(const std::string& m) const;

  v4l2::V4l2System& sys_;
  std::string path_;
  v4l2::CaptureSettings settings_;
  bool quiet_;
  std::unique_ptr<v4l2::V4l2Capture>
      capture_;  // written by the capture thread only when no frame is out
  std::atomic<v4l2::V4l2Capture*> live_{nullptr};
  rt::SpscRing<v4l2::CapturedFrame, 8> ready_, returned_;
  std::atomic<int> outstanding_{0};
  std::atomic<DeviceState> state_{DeviceState::absent};
  std::atomic<bool> stop_{false};
  size_t max_waiting_;
  std::atomic<uint64_t> frames_{0}, driver_dropped_{0}, dropped_here_{0}, errors_{0}, losses_{0};
  std::thread thread_;
};

}  // namespace vista::devices

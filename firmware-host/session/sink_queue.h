// Hands presented frames to the headless sinks on a thread of their own, so that encoding (a
// PNG takes longer than a frame) never holds up presentation.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "core/image.h"
#include "core/rt/spsc_ring.h"
#include "drivers/display/frame_sink.h"

namespace vista {

class SinkQueue {
 public:
  static constexpr size_t kBuffers = 8;  // frames waiting for the sinks, about 1 MB each

  // Starts the writing thread; the sinks are borrowed and written from it only.
  explicit SinkQueue(std::vector<FrameSink*> sinks);
  ~SinkQueue();
  SinkQueue(const SinkQueue&) = delete;
  SinkQueue& operator=(const SinkQueue&) = delete;

  // Display thread: copies the frame into a free buffer and returns at once. False, and the
  // frame counted as dropped for the sinks, when every buffer still waits to be written (or a
  // sink has failed). Allocates only while a buffer first meets a frame of this size.
  bool offer(const RgbImage& image, uint64_t index);
  // Writes every frame already offered, then ends the thread; idempotent.
  void finish();

  // A sink's first error: what() of its exception; the frames written before it stay.
  bool failed() const { return failed_.load(std::memory_order_acquire); }
  const std::string& failure() const { return failure_; }  // once failed()
  uint64_t written() const { return written_.load(std::memory_order_relaxed); }
  uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  void write_loop();

  std::vector<FrameSink*> sinks_;
  std::array<RgbImage, kBuffers> images_;
  std::array<uint64_t, kBuffers> indices_{};
  rt::SpscRing<uint8_t, kBuffers> free_, ready_;
  std::atomic<bool> running_{true}, failed_{false};
  std::atomic<uint64_t> written_{0}, dropped_{0};
  std::string failure_;
  std::thread thread_;
};

}  // namespace vista

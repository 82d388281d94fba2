// The sinks' writing thread and its hand-over buffers.
#include "firmware-host/session/sink_queue.h"

#include <chrono>
#include <exception>

namespace vista {

SinkQueue::SinkQueue(std::vector<FrameSink*> sinks) : sinks_(std::move(sinks)) {
  for (size_t k = 0; k < kBuffers; ++k) free_.push(uint8_t(k));
  thread_ = std::thread([this] { write_loop(); });
}

SinkQueue::~SinkQueue() {
  finish();
}

bool SinkQueue::offer(const RgbImage& image, uint64_t index) {
  uint8_t k;
  if (failed() || !free_.pop(&k)) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  RgbImage& copy = images_[k];
  copy.width = image.width;
  copy.height = image.height;
  copy.rgb.assign(image.rgb.begin(), image.rgb.end());  // keeps the buffer's capacity
  indices_[k] = index;
  ready_.push(k);  // cannot be full: it holds at most the buffers taken from free_
  return true;
}

void SinkQueue::finish() {
  running_.store(false, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
}

void SinkQueue::write_loop() {
  for (;;) {
    // Read before popping: a frame offered before finish() is then always seen.
    const bool running = running_.load(std::memory_order_acquire);
    uint8_t k;
    if (!ready_.pop(&k)) {
      if (!running) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    if (!failed()) {
      try {
        for (FrameSink* s : sinks_) s->present(images_[k], indices_[k]);
        written_.fetch_add(1, std::memory_order_relaxed);
      } catch (const std::exception& e) {
        failure_ = e.what();
        failed_.store(true, std::memory_order_release);
      }
    }
    free_.push(k);
  }
}

}  // namespace vista

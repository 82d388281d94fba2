// The V4L2 capture thread.
#include "firmware-host/devices/video_reader.h"

#include <algorithm>

#include <chrono>
#include <cstdio>
#include <cstring>

#include "core/error.h"

namespace vista::devices {

VideoReader::VideoReader(v4l2::V4l2System& system, std::string path, v4l2::CaptureSettings settings,
                         bool quiet, size_t max_waiting)
    : sys_(system),
      path_(std::move(path)),
      settings_(std::move(settings)),
      quiet_(quiet),
      max_waiting_(std::min<size_t>(max_waiting, 7)) {}

VideoReader::~VideoReader() {
  stop();
}

void VideoReader::start() {
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

void VideoReader::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void VideoReader::say(const std::string& m) const {
  if (!quiet_) std::fprintf(stderr, "%s: %s\n", path_.c_str(), m.c_str());
}

v4l2::CaptureFormat VideoReader::format() const {
  const v4l2::V4l2Capture* c = live_.load(std::memory_order_acquire);
  return c ? c->format() : v4l2::CaptureFormat{};
}

bool VideoReader::next(v4l2::CapturedFrame* f) {
  // Counted as held before it leaves the ring, so the capture thread never sees a frame that
  // is neither queued nor held while it decides whether it may unmap the buffers.
  outstanding_.fetch_add(1, std::memory_order_acq_rel);
  if (ready_.pop(f)) return true;
  outstanding_.fetch_sub(1, std::memory_order_acq_rel);
  return false;
}

std::span<const uint8_t> VideoReader::pixels(const v4l2::CapturedFrame& f) const {
  const v4l2::V4l2Capture* c = live_.load(std::memory_order_acquire);
  return c ? c->pixels(f) : std::span<const uint8_t>();
}

void VideoReader::release(const v4l2::CapturedFrame& f) {
  returned_.push(f);  // cannot be full: at most 8 frames are ever out
  outstanding_.fetch_sub(1, std::memory_order_acq_rel);
}

void VideoReader::run() {
  std::string last_failure;
  while (!stop_) {
    if (!capture_) {
      try {
        capture_ = std::make_unique<v4l2::V4l2Capture>(sys_, path_, settings_);
        live_.store(capture_.get(), std::memory_order_release);
        say(std::string(losses_ ? "back: " : "open: ") + capture_->card() + ", " +
            v4l2::fourcc_name(capture_->format().fourcc) + " " +
            std::to_string(capture_->format().width) + "x" +
            std::to_string(capture_->format().height));
        state_ = DeviceState::running;
        last_failure.clear();
      } catch (const InputError& e) {
        if (e.what() != last_failure)
          say(std::string("not available (") + e.what() + "); retrying");
        last_failure = e.what();
        for (int k = 0; k < 25 && !stop_; ++k)
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
    }
    v4l2::CapturedFrame back;
    while (returned_.pop(&back)) capture_->release(back);
    const v4l2::CapturedFrame f = capture_->next(20);
    switch (f.status) {
      case v4l2::FrameStatus::ok:
        frames_.fetch_add(1, std::memory_order_relaxed);
        driver_dropped_.fetch_add(f.dropped, std::memory_order_relaxed);
        // At most two frames wait for the consumer; beyond that it is behind, and the frame goes
        // straight back so the driver always has buffers to keep streaming into.
        if (ready_.size() >= max_waiting_ || !ready_.push(f)) {
          dropped_here_.fetch_add(1, std::memory_order_relaxed);
          capture_->release(f);
        }
        break;
      case v4l2::FrameStatus::timeout:
        break;
      case v4l2::FrameStatus::error:
        // EIO and the like: one bad frame, not a dead device.
        if (errors_.fetch_add(1) == 0)
          say(std::string("capture error: ") + std::strerror(f.error) + "; going on");
        break;
      case v4l2::FrameStatus::lost: {
        say("lost; the session goes on and it is picked up when it returns");
        losses_.fetch_add(1);
        state_ = DeviceState::lost;
        // The buffers the consumer still holds or has yet to take belong to this opening:
        // wait until it has handed them all back before unmapping.
        while (!stop_ && (outstanding_.load() > 0 || ready_.size() > 0)) {
          v4l2::CapturedFrame drop;
          while (returned_.pop(&drop)) {
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        v4l2::CapturedFrame drop;
        while (returned_.pop(&drop)) {
        }
        live_.store(nullptr, std::memory_order_release);
        capture_.reset();
        break;
      }
    }
  }
  live_.store(nullptr, std::memory_order_release);
}

}  // namespace vista::devices

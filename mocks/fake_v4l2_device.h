// A V4L2 capture device behind the system-call seam, playing the frames of a PLUS sequence
// with their recorded timing (or as fast as asked), offering GREY and YUYV, with injected
// faults: dropped frames, EIO on a dequeue, and unplugging (ENODEV).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/v4l2/v4l2_system.h"
#include "io/plus_sequence.h"
#include "mocks/hid_replay_transport.h"

namespace vista::mocks {

class FakeV4l2Device final : public v4l2::V4l2System {
 public:
  // Frame k is due at recorded_time_ns(sequence, k, start_ns) and stamped with that time.
  FakeV4l2Device(const PlusSequence& sequence, std::string path, Pacing pacing, int64_t start_ns);

  int open(const char* path, int flags) override;
  int close(int fd) override;
  int ioctl(int fd, unsigned long request, void* arg) override;
  void* mmap(size_t length, int prot, int flags, int fd, off_t offset) override;
  int munmap(void* address, size_t length) override;
  int poll(pollfd* fds, nfds_t count, int timeout_ms) override;

  // Faults, for tests.
  void skip_frames_after(uint32_t frame, uint32_t count) {
    skip_after_ = frame, skip_count_ = count;
  }
  void fail_next_dequeue(int error) { fail_next_ = error; }
  void unplug() { unplugged_ = true; }
  void replug() { unplugged_ = false; }            // opens work again (a new stream)
  void set_output_only() { output_only_ = true; }  // pretends to be an output device
  void set_loop(bool loop) { loop_ = loop; }

  int64_t frame_time(size_t k) const;
  // Any thread (a session polls it to know a recording has ended).
  size_t frames_played() const { return played_.load(std::memory_order_acquire); }

 private:
  static constexpr int kFd = 1000;
  bool due(int64_t now) const;
  void fill(size_t buffer, size_t frame);

  const PlusSequence& seq_;
  std::string path_;
  Pacing pacing_;
  int64_t start_ns_;
  bool open_ = false, streaming_ = false, output_only_ = false, loop_ = false;
  std::atomic<bool> unplugged_{false};  // set from a test's thread while a capture thread runs
  uint32_t fourcc_;
  std::vector<std::vector<uint8_t>> buffers_;
  std::vector<size_t> queued_;  // buffer indices in queue order (capacity reserved at REQBUFS)
  size_t next_frame_ = 0;
  std::atomic<size_t> played_{0};
  uint32_t sequence_ = 0;
  uint32_t skip_after_ = UINT32_MAX, skip_count_ = 0;
  std::atomic<int> fail_next_{0};
};

}  // namespace vista::mocks

// Latest-value handoff between one writer and one reader without locks: the writer fills a
// back slot and publishes it; the reader takes the newest published slot when it wants one.
#pragma once

#include <atomic>
#include <cstdint>

namespace vista::rt {

// Three slots; at any time the writer owns one (back), the reader one (front) and the third
// (middle) is the handoff. publish() swaps back and middle, acquire() swaps middle and front
// if the middle is newer. Each side touches only its own slot, so T needs no synchronisation.
template <typename T>
class TripleBuffer {
 public:
  // Writer side.
  T& back() { return slots_[back_]; }
  void publish() {
    back_ = middle_.exchange(uint8_t(back_ | kFresh), std::memory_order_acq_rel) & kIndex;
  }

  // Reader side: true when a newer slot was taken; front() is then the newest published.
  bool acquire() {
    if ((middle_.load(std::memory_order_acquire) & kFresh) == 0) return false;
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    return true;
  }
  T& front() { return slots_[front_]; }
  const T& front() const { return slots_[front_]; }

  // Slots for set-up before the threads start (for example to preallocate each).
  T& slot(int k) { return slots_[k]; }

 private:
  static constexpr uint8_t kIndex = 3, kFresh = 4;
  T slots_[3]{};
  uint8_t back_ = 0, front_ = 2;
  std::atomic<uint8_t> middle_{1};
  static_assert(std::atomic<uint8_t>::is_always_lock_free);
};

}  // namespace vista::rt

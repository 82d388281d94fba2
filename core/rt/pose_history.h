// A fixed-capacity history of timestamped poses from one writer (a device thread), read by any
// number of threads without locks: interpolated with SLERP at any timestamp, never across a
// long gap or an invalid sample.
#pragma once

#include <atomic>
#include <bit>
#include <cstdint>
#include <memory>

#include "core/pose.h"

namespace vista::rt {

using PoseSample = TimedPose;

enum class PoseLookup : uint8_t {
  ok,
  empty,         // nothing written yet
  before_start,  // older than the oldest sample still held
  after_end,     // newer than the newest sample by more than the extrapolation limit
  gap,           // the bracketing samples are further apart than the gap limit
  invalid,       // a bracketing sample is marked invalid
};
const char* pose_lookup_name(PoseLookup r);

class PoseHistory {
 public:
  struct Limits {
    int64_t max_gap_ns = 100'000'000;  // longest interval bridged by interpolation
    int64_t max_extrapolation_ns = 0;  // how far past the newest sample to predict
  };
  // Allocates all storage here; nothing allocates afterwards.
  explicit PoseHistory(size_t capacity = 1024) : PoseHistory(capacity, Limits{}) {}
  PoseHistory(size_t capacity, Limits limits);

  // Writer (one thread). Rejects, counts and returns false for a timestamp not after the
  // newest (backwards or duplicate) and for non-finite values.
  bool push(const PoseSample& s);
  uint64_t rejected() const { return rejected_.load(std::memory_order_relaxed); }

  // Readers (any threads).
  PoseLookup at(int64_t t_ns, Pose* out) const;
  bool latest(PoseSample* out) const;
  uint64_t size() const {
    return std::min<uint64_t>(count_.load(std::memory_order_acquire), capacity_);
  }
  const Limits& limits() const { return limits_; }

 private:
  static constexpr int kWords = 9;  // t, 3 position, 4 orientation, valid
  struct Slot {
    std::atomic<uint64_t> seq{0};
    std::atomic<uint64_t> w[kWords];
  };
  // Reads sample number n (0-based since the start); false if it has been overwritten.
  bool read(uint64_t n, PoseSample* s) const;

  size_t capacity_;
  Limits limits_;
  std::unique_ptr<Slot[]> slots_;
  std::atomic<uint64_t> count_{0};
  std::atomic<uint64_t> rejected_{0};
  int64_t last_t_ = 0;  // writer only
};

}  // namespace vista::rt

// Pose history: a sequence-locked ring whose fields are atomics, so readers never block the
// writer and ThreadSanitizer sees no data race.
#include "core/rt/pose_history.h"

#include <cmath>

namespace vista::rt {

const char* pose_lookup_name(PoseLookup r) {
  switch (r) {
    case PoseLookup::ok:
      return "ok";
    case PoseLookup::empty:
      return "no poses yet";
    case PoseLookup::before_start:
      return "older than the history";
    case PoseLookup::after_end:
      return "newer than the newest pose";
    case PoseLookup::gap:
      return "in a gap longer than the limit";
    case PoseLookup::invalid:
      return "next to an invalid pose";
  }
  return "?";
}

PoseHistory::PoseHistory(size_t capacity, Limits limits)
    : capacity_(capacity < 2 ? 2 : capacity), limits_(limits), slots_(new Slot[capacity_]) {
  for (size_t k = 0; k < capacity_; ++k) {
    for (auto& w : slots_[k].w) w.store(0, std::memory_order_relaxed);
  }
}

bool PoseHistory::push(const PoseSample& s) {
  const uint64_t n = count_.load(std::memory_order_relaxed);
  const Pose& p = s.pose;
  const double values[7] = {p.position.x,    p.position.y,    p.position.z,   p.orientation.w,
                            p.orientation.x, p.orientation.y, p.orientation.z};
  bool finite = true;
  for (double v : values) finite = finite && std::isfinite(v);
  if ((n > 0 && s.t_ns <= last_t_) || !finite) {
    rejected_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  // Sequence lock without fences (ThreadSanitizer does not model them): the odd sequence is
  // published by an acquire-release exchange, and each word by a release store, so a reader
  // whose acquire load sees a new word also sees the odd sequence on its re-check.
  Slot& slot = slots_[n % capacity_];
  slot.seq.exchange(2 * n + 1, std::memory_order_acq_rel);
  slot.w[0].store(uint64_t(s.t_ns), std::memory_order_release);
  for (int k = 0; k < 7; ++k)
    slot.w[1 + k].store(std::bit_cast<uint64_t>(values[k]), std::memory_order_release);
  slot.w[8].store(s.valid ? 1 : 0, std::memory_order_release);
  slot.seq.store(2 * n + 2, std::memory_order_release);
  last_t_ = s.t_ns;
  count_.store(n + 1, std::memory_order_release);
  return true;
}

bool PoseHistory::read(uint64_t n, PoseSample* s) const {
  const Slot& slot = slots_[n % capacity_];
  const uint64_t want = 2 * n + 2;
  if (slot.seq.load(std::memory_order_acquire) != want) return false;
  uint64_t w[kWords];
  for (int k = 0; k < kWords; ++k) w[k] = slot.w[k].load(std::memory_order_acquire);
  if (slot.seq.load(std::memory_order_relaxed) != want) return false;
  s->t_ns = int64_t(w[0]);
  double v[7];
  for (int k = 0; k < 7; ++k) v[k] = std::bit_cast<double>(w[1 + k]);
  s->pose.position = {v[0], v[1], v[2]};
  s->pose.orientation = glm::dquat(v[3], v[4], v[5], v[6]);
  s->valid = w[8] != 0;
  return true;
}

bool PoseHistory::latest(PoseSample* out) const {
  const uint64_t n = count_.load(std::memory_order_acquire);
  return n > 0 && read(n - 1, out);
}

PoseLookup PoseHistory::at(int64_t t_ns, Pose* out) const {
  // Retry if the writer laps the reader mid-search: it only happens if a reader stalls for a
  // whole history's worth of samples, and then the oldest samples are gone anyway.
  for (int attempt = 0; attempt < 4; ++attempt) {
    const uint64_t n = count_.load(std::memory_order_acquire);
    if (n == 0) return PoseLookup::empty;
    // Keep one slot of slack: the writer may be overwriting the oldest slot right now.
    const uint64_t first = n > capacity_ - 1 ? n - (capacity_ - 1) : 0;
    PoseSample newest, oldest;
    if (!read(n - 1, &newest) || !read(first, &oldest)) continue;
    if (t_ns < oldest.t_ns) return PoseLookup::before_start;
    if (t_ns >= newest.t_ns) {
      if (!newest.valid) return PoseLookup::invalid;
      if (t_ns == newest.t_ns) {
        *out = newest.pose;
        return PoseLookup::ok;
      }
      if (t_ns - newest.t_ns > limits_.max_extrapolation_ns || n - first < 2) {
        return PoseLookup::after_end;
      }
      PoseSample prev;
      if (!read(n - 2, &prev)) continue;
      if (!prev.valid) return PoseLookup::invalid;
      if (newest.t_ns - prev.t_ns > limits_.max_gap_ns) return PoseLookup::gap;
      // Constant-velocity prediction past the newest sample.
      *out = interpolate(prev.pose, newest.pose,
                         double(t_ns - prev.t_ns) / double(newest.t_ns - prev.t_ns));
      return PoseLookup::ok;
    }
    // Binary search for the last sample at or before t.
    uint64_t lo = first, hi = n - 1;  // t(lo) <= t < t(hi)
    bool torn = false;
    while (hi - lo > 1) {
      const uint64_t mid = lo + (hi - lo) / 2;
      PoseSample m;
      if (!read(mid, &m)) {
        torn = true;
        break;
      }
      (m.t_ns <= t_ns ? lo : hi) = mid;
    }
    PoseSample a, b;
    if (torn || !read(lo, &a) || !read(hi, &b)) continue;
    if (a.valid && a.t_ns == t_ns) {
      *out = a.pose;
      return PoseLookup::ok;
    }
    if (!a.valid || !b.valid) return PoseLookup::invalid;
    if (b.t_ns - a.t_ns > limits_.max_gap_ns) return PoseLookup::gap;
    *out = interpolate(a.pose, b.pose, double(t_ns - a.t_ns) / double(b.t_ns - a.t_ns));
    return PoseLookup::ok;
  }
  return PoseLookup::before_start;
}

}  // namespace vista::rt

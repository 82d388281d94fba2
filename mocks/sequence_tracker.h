// A tracker that plays the transforms of a PLUS sequence ("ProbeToTracker", ...) on the same
// clock as the fake V4L2 device playing its frames, so poses and frames line up as recorded.
#pragma once

#include <cstdint>
#include <string>

#include "core/pose.h"
#include "io/plus_sequence.h"

namespace vista::mocks {

// When frame k of a sequence is replayed: start_ns plus its offset from the first frame, in
// whole microseconds as V4L2 timestamps carry them, so frames and poses agree exactly.
int64_t recorded_time_ns(const PlusSequence& s, size_t k, int64_t start_ns);

class SequenceTracker {
 public:
  // Throws InputError if no frame carries the tool's transform.
  SequenceTracker(const PlusSequence& sequence, std::string tool, int64_t start_ns);
  // The next pose whose time is at or before now_ns (all of them when now_ns is INT64_MAX);
  // false when none is due. INVALID transforms come out as invalid samples.
  bool next(int64_t now_ns, TimedPose* out);
  size_t played() const { return next_; }

 private:
  const PlusSequence& seq_;
  std::string tool_;
  int64_t start_ns_;
  size_t next_ = 0;
};

}  // namespace vista::mocks

// Sequence transforms replayed as tracker samples.
#include "mocks/sequence_tracker.h"

#include <cmath>

#include "core/error.h"
#include "recon/calibration_chain.h"

namespace vista::mocks {

int64_t recorded_time_ns(const PlusSequence& s, size_t k, int64_t start_ns) {
  // The start too in whole microseconds: a V4L2 timeval cannot carry the nanoseconds, and a
  // frame stamped before its own pose would find no pose to interpolate.
  return start_ns / 1000 * 1000 +
         std::llround((s.frames[k].timestamp_s - s.frames[0].timestamp_s) * 1e6) * 1000;
}

SequenceTracker::SequenceTracker(const PlusSequence& sequence, std::string tool, int64_t start_ns)
    : seq_(sequence), tool_(std::move(tool)), start_ns_(start_ns) {
  for (const PlusFrame& f : seq_.frames) {
    if (f.transforms.count(tool_)) return;
  }
  throw InputError("sequence", "no frame has a " + tool_ + "Transform");
}

bool SequenceTracker::next(int64_t now_ns, TimedPose* out) {
  while (next_ < seq_.frames.size()) {
    const PlusFrame& f = seq_.frames[next_];
    const int64_t t = recorded_time_ns(seq_, next_, start_ns_);
    if (t > now_ns) return false;
    ++next_;
    const auto it = f.transforms.find(tool_);
    if (it == f.transforms.end()) continue;
    out->t_ns = t;
    // The nearest rotation (recorded matrices carry round-off); a matrix that is no rigid
    // transform at all is reported as a sample the tracker did not see.
    out->valid = it->second.valid && recon::rigid_pose_from_matrix(it->second.matrix, &out->pose);
    return true;
  }
  return false;
}

}  // namespace vista::mocks

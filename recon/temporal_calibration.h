// Temporal calibration: the lag between the tracker's and the video's clocks, from a recording
// of the probe moved up and down over a flat target (a water-bath floor). The reflector's
// depth in each frame and the probe's position along its main direction of motion are two
// views of one motion; the lag is the shift that best aligns them.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/pose.h"
#include "recon/frame_mask.h"

namespace vista::recon {

struct TimedValue {
  double t_s = 0, value = 0;
};

// The flat reflector's depth (rows) in a frame: each column's brightest row (of a 5-row
// running sum, against speckle), then the median over the columns that have a clear peak.
// Nothing when fewer than a quarter of the columns do.
std::optional<double> reflector_depth(const uint8_t* pixels, size_t row_stride,
                                      const FrameMask& mask);

// Positions projected on their principal axis (largest variance, by Eigen's symmetric
// eigensolver); invalid samples are left out.
std::vector<TimedValue> principal_motion(std::span<const TimedPose> poses);

inline constexpr double kMinCorrelation = 0.9;

struct LagEstimate {
  bool ok = false;
  std::string why;                // when not ok
  double lag_s = 0;               // tracker time minus video time for the same instant
  double correlation = 0;         // of the aligned, normalised signals (sign removed), 1 is perfect
  std::vector<TimedValue> curve;  // lag -> mean squared difference of the normalised signals
};

// Searches lags in [-max_lag_s, max_lag_s] by `step_s`, comparing the video signal with the
// tracker signal interpolated at each video time plus the lag; the best is refined by a
// parabola through its neighbours. Each signal is normalised (zero mean, unit deviation) over
// the overlap, and the tracker's sign is matched to the video's (up is deeper or shallower
// depending on how the probe is held). Not ok when the aligned signals correlate less than
// kMinCorrelation.
LagEstimate estimate_lag(std::span<const TimedValue> video, std::span<const TimedValue> tracker,
                         double max_lag_s = 0.5, double step_s = 0.001);

}  // namespace vista::recon

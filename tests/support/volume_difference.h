// How far a live reconstruction is from the offline one of the same sweep: over the voxels
// both hold, the worst and mean absolute difference, and the share of the offline volume's
// voxels that only one of them holds.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "render/volume.h"

namespace vista::test {

struct VolumeDifference {
  double worst = 0, mean = 0, one_only = 0;
  size_t held = 0;  // voxels the offline volume holds
};

inline VolumeDifference volume_difference(const RenderVolume& offline, const RenderVolume& live,
                                          const char* label) {
  VolumeDifference d;
  size_t both = 0, flips = 0;
  double sum = 0;
  const std::vector<float> va = offline.linear(), vb = live.linear();
  for (size_t i = 0; i < va.size() && i < vb.size(); ++i) {
    const float a = va[i], b = vb[i];
    d.held += a != 0.0f;
    if ((a == 0.0f) != (b == 0.0f)) {
      ++flips;
      continue;
    }
    ++both;
    sum += std::abs(double(a) - double(b));
    d.worst = std::max(d.worst, double(std::abs(a - b)));
  }
  d.mean = sum / double(std::max<size_t>(both, 1));
  d.one_only = double(flips) / double(std::max<size_t>(d.held, 1));
  std::printf(
      "  live vs offline (%s): worst %.4f, mean %.5f grey levels; held by one only: "
      "%zu of %zu voxels\n",
      label, d.worst, d.mean, flips, d.held);
  return d;
}

}  // namespace vista::test

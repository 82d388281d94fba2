// Piecewise-linear lookup in the HU to relative electron density table.
#include "sim/dose/electron_density.h"

#include <cmath>

namespace vista {

double electron_density(double hu) {
  if (!(hu == hu)) return 0.0;
  const auto& t = kHuToElectronDensity;
  if (hu <= t.front().first) return t.front().second;
  for (size_t k = 1; k < t.size(); ++k)
    if (hu <= t[k].first)
      return t[k - 1].second + (t[k].second - t[k - 1].second) * (hu - t[k - 1].first) /
                                   (t[k].first - t[k - 1].first);
  return t.back().second;
}

}  // namespace vista

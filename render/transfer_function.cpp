// Transfer-function validation and its lookup table.
#include "render/transfer_function.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace vista {

TransferFunction::TransferFunction(std::vector<TransferPoint> points, const std::string& where)
    : points_(std::move(points)) {
  if (points_.empty()) throw InputError(where, "a transfer function needs at least one point");
  for (size_t i = 0; i < points_.size(); ++i) {
    const auto& p = points_[i];
    if (!std::isfinite(p.value) || !(p.extinction_per_mm >= 0.0f) ||
        !std::isfinite(p.extinction_per_mm))
      throw InputError(where, "point " + std::to_string(i) +
                                  " needs a finite value and a finite extinction >= 0");
    if (i > 0 && !(p.value > points_[i - 1].value))
      throw InputError(where,
                       "point values must increase strictly (point " + std::to_string(i) + ")");
  }
  lo_ = points_.front().value;
  const float hi = points_.size() > 1 ? points_.back().value : lo_ + 1.0f;
  const float step = (hi - lo_) / float(kLutSize - 1);
  inv_step_ = 1.0f / step;
  lut_.resize(kLutSize);
  size_t seg = 0;
  for (int i = 0; i < kLutSize; ++i) {
    const float v = lo_ + step * float(i);
    while (seg + 1 < points_.size() && points_[seg + 1].value < v) ++seg;
    if (seg + 1 >= points_.size()) {
      lut_[i] = {points_.back().color, points_.back().extinction_per_mm};
      continue;
    }
    const auto& a = points_[seg];
    const auto& b = points_[seg + 1];
    const float f = std::clamp((v - a.value) / (b.value - a.value), 0.0f, 1.0f);
    lut_[i] = {a.color + (b.color - a.color) * f,
               a.extinction_per_mm + (b.extinction_per_mm - a.extinction_per_mm) * f};
  }
  find_transparent_runs();
}

bool TransferFunction::transparent_over(float lo, float hi) const {
  for (const auto& [a, b] : transparent_runs_)
    if (a <= lo && hi <= b) return true;
  return points_.empty();
}

void TransferFunction::find_transparent_runs() {
  // From the table lookup() reads, so a range called transparent here is transparent to every
  // lookup in it: between two entries lookup blends, and only two zero entries blend to zero.
  const float step = 1.0f / inv_step_;
  for (int i = 0; i < kLutSize;) {
    if (lut_[i].extinction > 0.0f) {
      ++i;
      continue;
    }
    int j = i;
    while (j + 1 < kLutSize && lut_[j + 1].extinction == 0.0f) ++j;
    const float a = i == 0 ? -INFINITY : lo_ + step * float(i);
    const float b = j == kLutSize - 1 ? INFINITY : lo_ + step * float(j);
    transparent_runs_.push_back({a, b});
    i = j + 1;
  }
}

}  // namespace vista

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
}

bool TransferFunction::transparent_over(float lo, float hi) const {
  if (points_.empty()) return true;
  // Piecewise linear: the maximum over [lo, hi] is at an end or at a point inside.
  glm::vec3 c;
  float e0, e1;
  lookup(lo, &c, &e0);
  lookup(hi, &c, &e1);
  if (e0 > 0.f || e1 > 0.f) return false;
  for (const auto& p : points_)
    if (p.value > lo && p.value < hi && p.extinction_per_mm > 0.f) return false;
  return true;
}

}  // namespace vista

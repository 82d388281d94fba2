// Piecewise-linear transfer function: scalar value -> colour and extinction per millimetre.
#pragma once

#include <glm/glm.hpp>
#include <string>
#include <utility>
#include <vector>

namespace vista {

struct TransferPoint {
  float value;
  glm::vec3 color;
  float extinction_per_mm;  // opacity of a step of length h is 1 - exp(-extinction * h)
};

class TransferFunction {
 public:
  TransferFunction() = default;
  // Points must be sorted by strictly increasing value (InputError otherwise, naming `where`).
  TransferFunction(std::vector<TransferPoint> points, const std::string& where);

  bool empty() const { return lut_.empty(); }
  // Lookup into a table built once, clamped at both ends.
  void lookup(float value, glm::vec3* color, float* extinction) const {
    float x = (value - lo_) * inv_step_;
    x = x < 0.f ? 0.f : (x > float(kLutSize - 1) ? float(kLutSize - 1) : x);
    const int i = int(x);
    const int j = i + 1 < kLutSize ? i + 1 : i;
    const float f = x - float(i);
    const Entry& a = lut_[i];
    const Entry& b = lut_[j];
    *color = a.color + (b.color - a.color) * f;
    *extinction = a.extinction + (b.extinction - a.extinction) * f;
  }
  // The table lookup reads, for code that does the same lookup in SIMD lanes: kLutSize entries
  // of four floats (red, green, blue, extinction), and the map from value to entry.
  struct LutView {
    const float* entries;
    float lo, inv_step;
    int size;
  };
  LutView lut() const {
    return {lut_.empty() ? nullptr : &lut_[0].color.x, lo_, inv_step_, int(lut_.size())};
  }
  // Is the transfer function transparent over the whole value range [lo, hi]?
  bool transparent_over(float lo, float hi) const;
  // The value ranges [a, b] it is transparent over: transparent_over(lo, hi) is whether one
  // holds [lo, hi] (or the function has no points, transparent everywhere).
  const std::vector<std::pair<float, float>>& transparent_runs() const { return transparent_runs_; }
  const std::vector<TransferPoint>& points() const { return points_; }

 private:
  static constexpr int kLutSize = 4096;
  struct Entry {
    glm::vec3 color;
    float extinction;
  };
  static_assert(sizeof(Entry) == 4 * sizeof(float), "LutView reads entries as four floats");
  std::vector<TransferPoint> points_;
  std::vector<Entry> lut_;
  float lo_ = 0, inv_step_ = 1;
  // Value ranges over which every lookup gives zero extinction, for brick and cell skipping.
  std::vector<std::pair<float, float>> transparent_runs_;
  void find_transparent_runs();
};

}  // namespace vista

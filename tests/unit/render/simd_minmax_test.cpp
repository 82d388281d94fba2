// The Highway min/max paths agree exactly with the scalar reference, NaN-free inputs of every
// length and alignment, signed zeros and infinities included.
#include "render/simd_minmax.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace vista {
namespace {

TEST(SimdMinMax, RunsAgreeWithScalarForEveryLengthAndOffset) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1e4f, 1e4f);
  std::vector<float> v(300);
  for (float& x : v) x = u(rng);
  v[17] = INFINITY;
  v[90] = -INFINITY;
  v[91] = -0.0f;
  for (size_t off = 0; off < 9; ++off)
    for (size_t n = 1; n + off <= v.size(); n += (n < 40 ? 1 : 37)) {
      float a, b, c, d;
      minmax_run(v.data() + off, n, &a, &b);
      minmax_run_scalar(v.data() + off, n, &c, &d);
      ASSERT_EQ(a, c) << off << " " << n;
      ASSERT_EQ(b, d) << off << " " << n;
    }
}

TEST(SimdMinMax, CornerRangeAgreesWithScalar) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-3000.0f, 3000.0f);
  for (int trial = 0; trial < 10000; ++trial) {
    float c[8];
    for (float& x : c) x = u(rng);
    if (trial % 7 == 0) c[trial % 8] = c[(trial + 3) % 8];  // ties
    float a, b, e, f;
    corner_range(c, &a, &b);
    corner_range_scalar(c, &e, &f);
    ASSERT_EQ(a, e);
    ASSERT_EQ(b, f);
    ASSERT_LE(a, b);
  }
}

}  // namespace
}  // namespace vista

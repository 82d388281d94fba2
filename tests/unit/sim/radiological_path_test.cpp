// Lockstep SIMD ray tracing of radiological path against a plain double-precision trace of
// the same rays, and against the exact path length through uniform water.
#include "sim/dose/radiological_path.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace vista {
namespace {

// The definition, one ray at a time in double precision.
std::vector<double> reference(const std::vector<float>& rho, const glm::ivec3& dims,
                              const glm::dvec3& o, const glm::dvec3& s, int samples, double step) {
  std::vector<double> out(static_cast<size_t>(samples));
  double sum = 0, prev = 0;
  const int64_t sy = dims.x, sz = int64_t(dims.x) * dims.y;
  for (int k = 0; k < samples; ++k) {
    const glm::dvec3 u = o + s * double(k);
    double r = 0;
    if (glm::all(glm::greaterThanEqual(u, glm::dvec3(0))) &&
        glm::all(glm::lessThanEqual(u, glm::dvec3(dims - 1)))) {
      const glm::ivec3 c = glm::min(glm::ivec3(u), dims - 2);
      const glm::dvec3 f = u - glm::dvec3(c);
      const float* q = rho.data() + c.x + sy * c.y + sz * c.z;
      auto lx = [&](int64_t off) { return q[off] + (q[off + 1] - q[off]) * f.x; };
      const double c0 = lx(0) + (lx(sy) - lx(0)) * f.y, c1 = lx(sz) + (lx(sz + sy) - lx(sz)) * f.y;
      r = c0 + (c1 - c0) * f.z;
    }
    if (k > 0) sum += 0.5 * (prev + r) * step;
    prev = r;
    out[size_t(k)] = sum;
  }
  return out;
}

TEST(RadiologicalPath, LanesAgreeWithThePlainTraceOnRandomRays) {
  const glm::ivec3 dims(23, 17, 11);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> density(0.0f, 2.0f);
  std::vector<float> rho(size_t(dims.x) * dims.y * dims.z);
  for (float& v : rho) v = density(rng);
  const size_t rays = 37;  // not a multiple of any vector width: the remainder path runs too
  std::vector<float> soa(6 * rays);
  std::uniform_real_distribution<float> start(-5.0f, 25.0f), dir(-0.7f, 0.7f);
  for (size_t r = 0; r < rays; ++r)
    for (int a = 0; a < 3; ++a) {
      soa[size_t(a) * rays + r] = start(rng) * float(dims[a]) / 23.0f;
      soa[size_t(3 + a) * rays + r] = dir(rng);
    }
  soa[3 * rays] = 0.0f;  // one ray parallel to a grid plane
  const RayBundle b{{soa.data(), soa.data() + rays, soa.data() + 2 * rays},
                    {soa.data() + 3 * rays, soa.data() + 4 * rays, soa.data() + 5 * rays},
                    rays};
  const int k0 = 0, k1 = 59;
  std::vector<float> sums(size_t(k1 - k0 + 1) * rays);
  trace_radiological_paths(rho.data(), dims, b, k0, k1, 2.0f, sums.data());
  for (size_t r = 0; r < rays; ++r) {
    const glm::dvec3 o(soa[r], soa[rays + r], soa[2 * rays + r]);
    const glm::dvec3 s(soa[3 * rays + r], soa[4 * rays + r], soa[5 * rays + r]);
    const std::vector<double> want = reference(rho, dims, o, s, k1 + 1, 2.0);
    for (int k = k0; k <= k1; ++k)
      ASSERT_NEAR(sums[size_t(k - k0) * rays + r], want[size_t(k)], 1e-4 * (1.0 + want[size_t(k)]))
          << "ray " << r << " sample " << k;
  }
}

TEST(RadiologicalPath, UniformWaterGivesThePathLengthInside) {
  // Density 1 in a 41-voxel cube (index 0..40); a ray along x from index -10 in half-voxel
  // steps of 1.5 mm: samples 20..100 are inside. The trapezoids straddling each face (one end
  // outside, read as 0) count half a step, so the path is 80 steps inside plus two halves.
  const glm::ivec3 dims(41);
  std::vector<float> rho(size_t(41 * 41 * 41), 1.0f);
  const float o[6] = {-10.0f, 20.0f, 20.0f, 0.5f, 0.0f, 0.0f};
  const RayBundle b{{o, o + 1, o + 2}, {o + 3, o + 4, o + 5}, 1};
  std::vector<float> sums(121);
  trace_radiological_paths(rho.data(), dims, b, 0, 120, 1.5f, sums.data());
  EXPECT_FLOAT_EQ(sums[19], 0.0f);
  EXPECT_FLOAT_EQ(sums[20], 0.75f);                 // the half step into the entry face
  EXPECT_NEAR(sums[60], 0.75f + 40 * 1.5f, 1e-4);   // 40 steps later
  EXPECT_NEAR(sums[100], 0.75f + 80 * 1.5f, 1e-4);  // on the exit face
  EXPECT_NEAR(sums[120], 81 * 1.5f, 1e-4);          // and the half step out; then constant
}

}  // namespace
}  // namespace vista

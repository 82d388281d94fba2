// The resampling filters reproduce constant and linear images exactly where they should, and
// interpolate where they are interpolating filters.
#include "render/resampling.h"

#include <gtest/gtest.h>

#include <functional>

#include "core/error.h"

namespace vista {
namespace {

constexpr ResamplingFilter kAll[] = {
    ResamplingFilter::box, ResamplingFilter::bilinear, ResamplingFilter::biquadratic,
    ResamplingFilter::piecewise_quadratic, ResamplingFilter::bicubic};

// A lattice for a w x h image with values f(x, y) at every point of `spacing`.
SampleLattice lattice_of(int w, int h, int spacing,
                         const std::function<double(double, double)>& f) {
  SampleLattice l;
  l.reset(w, h, spacing);
  for (int y = 0; y < l.points_y(); y += spacing)
    for (int x = 0; x < l.points_x(); x += spacing) {
      const float v = float(f(x, y));
      l.at(x, y).color = glm::vec3(v, 2.0f * v, -v);
      l.at(x, y).alpha = v;
      l.state(x, y) = PointState::sampled;
    }
  return l;
}

ColorImage resampled(const SampleLattice& l, int spacing, ResamplingFilter f) {
  ColorImage img;
  std::vector<glm::vec4> scratch;
  resample(l, spacing, f, img, scratch);
  return img;
}

TEST(Resampling, EveryFilterKeepsAConstantImage) {
  for (ResamplingFilter f : kAll)
    for (int spacing : {2, 4, 16}) {
      const SampleLattice l = lattice_of(70, 45, spacing, [](double, double) { return 0.375; });
      const ColorImage img = resampled(l, spacing, f);
      for (int y = 0; y < 45; ++y)
        for (int x = 0; x < 70; ++x) {
          ASSERT_NEAR(img.at(x, y).r, 0.375f, 1e-6f) << resampling_filter_name(f);
          ASSERT_NEAR(img.at(x, y).g, 0.75f, 1e-6f);
          ASSERT_NEAR(img.at(x, y).a, 0.375f, 1e-6f);
        }
    }
}

TEST(Resampling, AllButBoxReproduceALinearImageUpToTheBorder) {
  auto linear = [](double x, double y) { return 0.1 + 0.01 * x - 0.004 * y; };
  for (ResamplingFilter f : kAll)
    for (int spacing : {2, 4, 8}) {
      const SampleLattice l = lattice_of(61, 37, spacing, linear);
      const ColorImage img = resampled(l, spacing, f);
      double worst = 0.0;
      for (int y = 0; y < 37; ++y)
        for (int x = 0; x < 61; ++x)
          worst = std::max(worst, std::abs(double(img.at(x, y).r) - linear(x, y)));
      if (f == ResamplingFilter::box) {
        // Box holds the nearest sample: off by up to half a spacing's change.
        EXPECT_GT(worst, 0.0025 * spacing) << spacing;
        EXPECT_LE(worst, 0.007 * spacing + 1e-6) << spacing;
      } else {
        EXPECT_LT(worst, 1e-5) << resampling_filter_name(f) << " spacing " << spacing;
      }
    }
}

TEST(Resampling, BicubicReproducesAQuadraticAwayFromTheBorder) {
  auto quadratic = [](double x, double y) { return 1e-3 * (x - 20) * (x - 20) + 2e-3 * x * y; };
  const SampleLattice l = lattice_of(64, 64, 4, quadratic);
  const ColorImage img = resampled(l, 4, ResamplingFilter::bicubic);
  for (int y = 8; y < 56; ++y)
    for (int x = 8; x < 56; ++x)
      ASSERT_NEAR(img.at(x, y).r, quadratic(x, y), 2e-5) << x << "," << y;
}

TEST(Resampling, InterpolatingFiltersPassThroughTheSamples) {
  // A spike: interpolating filters keep every sample; the quadratic B-spline smooths it.
  auto spike = [](double x, double y) { return x == 16 && y == 8 ? 1.0 : 0.0; };
  const SampleLattice l = lattice_of(40, 24, 8, spike);
  for (ResamplingFilter f : kAll) {
    const ColorImage img = resampled(l, 8, f);
    const bool interpolating = f != ResamplingFilter::biquadratic;
    EXPECT_EQ(img.at(16, 8).r == 1.0f, interpolating) << resampling_filter_name(f);
    if (interpolating) {
      for (int y = 0; y < 24; y += 8)
        for (int x = 0; x < 40; x += 8) EXPECT_FLOAT_EQ(img.at(x, y).r, float(spike(x, y)));
    }
  }
  EXPECT_NEAR(resampled(l, 8, ResamplingFilter::biquadratic).at(16, 8).r, 0.75f * 0.75f, 1e-6);
}

TEST(Resampling, WeightsSumToOneAtEveryPhase) {
  for (ResamplingFilter f : kAll)
    for (int phase = 0; phase < 16; ++phase) {
      const double u = phase / 16.0;
      double sum = 0.0;
      for (int k = -1; k <= 2; ++k) sum += resampling_weight(f, u - k);
      EXPECT_NEAR(sum, 1.0, 1e-12) << resampling_filter_name(f) << " phase " << phase;
    }
}

TEST(Resampling, SpacingOneCopiesTheSamples) {
  const SampleLattice l = lattice_of(9, 7, 1, [](double x, double y) { return x * 10 + y; });
  const ColorImage img = resampled(l, 1, ResamplingFilter::bicubic);
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 9; ++x) EXPECT_EQ(img.at(x, y).r, float(x * 10 + y));
}

TEST(Resampling, FilterNames) {
  for (ResamplingFilter f : kAll) EXPECT_EQ(parse_resampling_filter(resampling_filter_name(f)), f);
  EXPECT_THROW(parse_resampling_filter("lanczos"), InputError);
}

}  // namespace
}  // namespace vista

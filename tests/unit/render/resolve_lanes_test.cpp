// The resolve in SIMD lanes gives, byte for byte, what the scalar formula gives: premultiplied
// colour over a background colour or an RGB image, clamped and rounded half up, for colours and
// opacities inside, on the edges of and outside [0, 1], at widths that are not whole vectors.
#include "render/resolve_lanes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "core/image.h"
#include "render/resolve.h"

namespace vista {
namespace {

uint8_t quantise_reference(float v) {
  return uint8_t(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
}

// Colours spread over [-0.2, 1.2] with the exact edges and the half-way points of the rounding
// mixed in: a wrong clamp, a rounding to nearest even or a fused multiply-add shows.
std::vector<glm::vec4> test_row(int width, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.2f, 1.2f);
  const float edges[] = {
      0.0f,         1.0f,  0.5f / 255.0f, 1.5f / 255.0f, 127.5f / 255.0f, -0.0f, 254.5f / 255.0f,
      1.0f + 1e-7f, -1e-7f};
  std::vector<glm::vec4> row(static_cast<size_t>(width));
  for (int x = 0; x < width; ++x)
    for (int c = 0; c < 4; ++c)
      row[size_t(x)][c] = (rng() % 4 == 0) ? edges[rng() % std::size(edges)] : u(rng);
  return row;
}

TEST(ResolveLanes, OverAColourEqualsTheScalarFormula) {
  const glm::vec3 background(0.02f, 0.5f, 0.06f);
  int resolved = 0;
  for (int width : {1, 7, 8, 15, 16, 17, 31, 33, 640, 641}) {
    const std::vector<glm::vec4> row = test_row(width, uint32_t(width));
    std::vector<uint8_t> out(size_t(width) * 3, 0xab);
    const int done = resolve_row_lanes(row.data(), width, background, out.data());
    ASSERT_GE(done, 0);
    ASSERT_LE(done, width);
    for (int x = 0; x < done; ++x) {
      const glm::vec4& p = row[size_t(x)];
      const glm::vec3 c = glm::vec3(p) + background * (1.0f - std::clamp(p.a, 0.0f, 1.0f));
      for (int i = 0; i < 3; ++i)
        ASSERT_EQ(out[size_t(x) * 3 + i], quantise_reference(c[i]))
            << "width " << width << ", pixel " << x << ", channel " << i;
    }
    for (size_t k = size_t(done) * 3; k < out.size(); ++k)
      ASSERT_EQ(out[k], 0xab) << "past the lanes";
    resolved += done;
  }
  EXPECT_GT(resolved, 1200);  // the lanes did the work, not the caller's tail
}

// Pixels chosen where a multiply and add fused into one rounding (std::fma) lands on the other
// side of a quantisation step than the scalar code's multiply, then add: a resolve that fuses
// them gets every one of these wrong.
TEST(ResolveLanes, RoundsAsTheScalarMultiplyThenAddWhereFusingWouldNot) {
  const glm::vec3 background(0.137f, 0.731f, 0.419f);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<glm::vec4> row;
  while (row.size() < 32) {
    glm::vec4 p;
    p.a = u(rng);
    for (int c = 0; c < 3; ++c) p[c] = p.a * u(rng);  // premultiplied
    const float keep = 1.0f - p.a;
    bool sensitive = false;
    for (int c = 0; c < 3; ++c)
      sensitive = sensitive || quantise_reference(p[c] + background[c] * keep) !=
                                   quantise_reference(std::fma(background[c], keep, p[c]));
    if (sensitive) row.push_back(p);
  }
  std::vector<uint8_t> out(row.size() * 3);
  ASSERT_EQ(resolve_row_lanes(row.data(), int(row.size()), background, out.data()), 32);
  for (size_t x = 0; x < row.size(); ++x) {
    const glm::vec4& p = row[x];
    const glm::vec3 c = glm::vec3(p) + background * (1.0f - std::clamp(p.a, 0.0f, 1.0f));
    for (int i = 0; i < 3; ++i)
      ASSERT_EQ(out[x * 3 + size_t(i)], quantise_reference(c[i]))
          << "pixel " << x << ", channel " << i;
  }
}

TEST(ResolveLanes, OverAnImageEqualsTheScalarFormula) {
  int resolved = 0;
  for (int width : {1, 9, 16, 24, 47, 640}) {
    const std::vector<glm::vec4> row = test_row(width, uint32_t(1000 + width));
    std::vector<uint8_t> background(size_t(width) * 3);
    for (size_t k = 0; k < background.size(); ++k) background[k] = uint8_t(k * 37 + 11);
    std::vector<uint8_t> out(size_t(width) * 3, 0xab);
    const int done = resolve_row_lanes(row.data(), width, background.data(), out.data());
    ASSERT_LE(done, width);
    for (int x = 0; x < done; ++x) {
      const glm::vec4& p = row[size_t(x)];
      const float keep = (1.0f - std::clamp(p.a, 0.0f, 1.0f)) / 255.0f;
      for (int i = 0; i < 3; ++i)
        ASSERT_EQ(out[size_t(x) * 3 + i],
                  quantise_reference(p[i] + float(background[size_t(x) * 3 + i]) * keep))
            << "width " << width << ", pixel " << x << ", channel " << i;
    }
    resolved += done;
  }
  EXPECT_GT(resolved, 600);
}

// The whole-image resolve (lanes and the scalar tail together) on a frame whose width is not a
// whole number of vectors.
TEST(ResolveLanes, WholeFramesResolveEveryPixel) {
  ColorImage frame;
  frame.resize(37, 5);
  for (int y = 0; y < 5; ++y) {
    const std::vector<glm::vec4> row = test_row(37, uint32_t(y));
    std::copy(row.begin(), row.end(), &frame.at(0, y));
  }
  const glm::vec3 background(0.3f, 0.2f, 0.1f);
  const RgbImage img = resolve(frame, background);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 37; ++x) {
      const glm::vec4& p = frame.at(x, y);
      const glm::vec3 c = glm::vec3(p) + background * (1.0f - std::clamp(p.a, 0.0f, 1.0f));
      for (int i = 0; i < 3; ++i)
        ASSERT_EQ(img.at(x, y)[i], quantise_reference(c[i])) << x << "," << y << "," << i;
    }
}

}  // namespace
}  // namespace vista

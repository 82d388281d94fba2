// The test-mode pictures show what the frame did: one white dot per ray, regions in their
// worker's colour, and load bars in proportion.
#include "render/test_modes.h"

#include <gtest/gtest.h>

#include "render/resolve.h"
#include "tests/support/test_volumes.h"

namespace vista {
namespace {

TEST(TestModes, SamplingPatternHasADotForEveryRayInTheImage) {
  test::IsoScene s(
      test::sampled_volume(test::cube_grid(24),
                           [](const glm::dvec3& p) { return glm::length(p - glm::dvec3(11.5)); }),
      {{8.0f, {1, 1, 1}, 1.0f}});
  const Camera cam =
      perspective_camera({11.5, 11.5, -40}, {11.5, 11.5, 11.5}, {0, 1, 0}, 40, 96, 64);
  FrameRenderer r(2, 32);
  Frame f;
  FrameSettings settings;
  settings.sampling.start_spacing = 16;
  r.render(s.scene, cam, settings, f);
  const RgbImage img = resolve(f.image, glm::vec3(0.0f));
  const RgbImage pattern = sampling_pattern(f, r.stats(), img);
  int dots = 0, sampled = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 96; ++x) {
      const uint8_t* p = pattern.at(x, y);
      const bool white = p[0] == 255 && p[1] == 255 && p[2] == 255;
      dots += white;
      sampled += f.lattice.state(x, y) == PointState::sampled;
      if (!white) {
        // The region's tint: its worker's colour dominates (red for worker 0, blue for 1).
        const int worker = r.stats().region_worker[size_t((y / 32) * r.stats().regions_x + x / 32)];
        EXPECT_GT(worker == 0 ? p[0] : p[2], worker == 0 ? p[2] : p[0]) << x << ", " << y;
      }
    }
  EXPECT_EQ(dots, sampled);
  EXPECT_GT(sampled, 24);
  EXPECT_LT(sampled, 96 * 64 / 2);
}

TEST(TestModes, LoadBarsInProportionToTheBusiestWorker) {
  FrameStats stats;
  stats.worker_seconds = {0.02, 0.01};
  RgbImage img(200, 200);
  draw_load_graph(img, stats);
  // Bar heights: count the worker-coloured pixels in the middle column of each bar.
  auto height = [&](int x, int channel) {
    int h = 0;
    for (int y = 0; y < 200; ++y) {
      const uint8_t* p = img.at(x, y);
      h += p[channel] > 150 && p[channel] > 2 * p[(channel + 1) % 3];
    }
    return h;
  };
  const int busiest = height(8 + 6, 0), half = height(8 + 18 + 6, 2);
  EXPECT_EQ(busiest, 200 / 4);
  EXPECT_NEAR(half, busiest / 2, 1);
}

}  // namespace
}  // namespace vista

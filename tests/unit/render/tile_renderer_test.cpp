// The image does not depend on the number of threads or the tile size.
#include "render/tile_renderer.h"

#include <gtest/gtest.h>

#include <cstring>

#include "tests/support/test_volumes.h"

namespace vista {
namespace {

TEST(TileRenderer, BitIdenticalForAnyThreadCountAndTileSize) {
  test::IsoScene s(test::sampled_volume(test::cube_grid(24),
                                        [](const glm::dvec3& p) {
                                          return glm::length(p - glm::dvec3(11.3, 12.1, 10.7)) +
                                                 0.3 * std::sin(p.x);
                                        }),
                   {{8.0f, {0.9f, 0.8f, 0.7f}, 0.4f}, {5.0f, {1.0f, 1.0f, 1.0f}, 1.0f}});
  s.scene.lighting.lights = {{glm::normalize(glm::dvec3(1, -1, 2)), 1.0}};
  s.scene.lighting.diffuse = 0.8;
  s.scene.lighting.specular = 0.4;
  const Camera cam = perspective_camera({12, 12, -40}, {12, 12, 12}, {0, 1, 0}, 40, 97, 61);
  Framebuffer reference;
  reference.resize(97, 61);
  TileRenderer(1, 97).render(s.scene, cam, reference);
  for (int threads : {2, 3, 5})
    for (int tile : {1, 16, 33}) {
      Framebuffer fb;
      fb.resize(97, 61);
      TileRenderer(threads, tile).render(s.scene, cam, fb);
      for (size_t i = 0; i < fb.pixels.size(); ++i) {
        const PixelResult &a = fb.pixels[i], &b = reference.pixels[i];
        ASSERT_EQ(std::memcmp(&a.color, &b.color, sizeof a.color), 0) << threads << " " << tile;
        ASSERT_EQ(a.alpha, b.alpha);
        ASSERT_EQ(std::memcmp(&a.depth, &b.depth, sizeof a.depth), 0);
      }
    }
}

TEST(TileRenderer, RendersManyFramesWithOnePool) {
  test::IsoScene s(
      test::sampled_volume(test::cube_grid(8), [](const glm::dvec3& p) { return p.x; }),
      {{3.5f, {1, 1, 1}, 1.0f}});
  TileRenderer r(3, 8);
  Framebuffer fb;
  fb.resize(20, 20);
  for (int f = 0; f < 50; ++f) {
    const Camera cam =
        perspective_camera({-20.0 + f * 0.1, 3.5, 3.5}, {3.5, 3.5, 3.5}, {0, 0, 1}, 30, 20, 20);
    r.render(s.scene, cam, fb);
    const Ray ray = cam.ray(10.5, 10.5);
    ASSERT_NEAR(fb.at(10, 10).depth, (3.5 - ray.origin.x) / ray.direction.x, 1e-4);
  }
}

}  // namespace
}  // namespace vista

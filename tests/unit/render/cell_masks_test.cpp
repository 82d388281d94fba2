// Per-cell isosurface masks change nothing but the time: their bits equal each cell's own
// corner test, and frames with and without them are identical on the multimodal demo.
#include "render/cell_masks.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "firmware-host/session/builtin_scenes.h"
#include "firmware-host/session/scene_loader.h"
#include "io/scene_file.h"
#include "tests/support/test_volumes.h"

namespace vista {
namespace {

TEST(CellMasks, BitsAreEachCellsOwnCornerTest) {
  // Dims that are not multiples of the brick size, integer values with plateaus at the isos.
  GridGeometry g;
  g.dims = {19, 10, 13};
  std::vector<float> v(size_t(g.voxel_count()));
  for (size_t i = 0; i < v.size(); ++i) v[i] = float((i * 7919u) % 7u);
  const RenderVolume vol(g, v);
  const std::vector<float> isos = {3.0f, 0.0f, 6.5f};
  const CellMasks m = CellMasks::build(vol, isos);
  int solve = 0, inside = 0;
  for (int k = 0; k + 1 < g.dims.z; ++k)
    for (int j = 0; j + 1 < g.dims.y; ++j)
      for (int i = 0; i + 1 < g.dims.x; ++i) {
        float c[8];
        vol.cell_corners(i, j, k, c);
        const float lo = *std::min_element(c, c + 8), hi = *std::max_element(c, c + 8);
        const size_t b = vol.bricks().index({i, j, k});
        const int bit = CellMasks::cell_bit({i, j, k});
        for (size_t s = 0; s < isos.size(); ++s) {
          const bool want_solve = lo < isos[s] && hi >= isos[s];
          const bool want_inside = lo >= isos[s];
          ASSERT_EQ(CellMasks::test(m.solve(b, s), bit), want_solve) << i << "," << j << "," << k;
          ASSERT_EQ(CellMasks::test(m.inside(b, s), bit), want_inside) << i << "," << j << "," << k;
          solve += want_solve;
          inside += want_inside;
        }
      }
  EXPECT_GT(solve, 100);
  EXPECT_GT(inside, 100);
}

TEST(CellMasks, StaleMasksAreNotUsed) {
  const GridGeometry g = test::cube_grid(10);
  test::IsoScene s(test::sampled_volume(g, [](const glm::dvec3& p) { return p.x; }),
                   {{4.5f, {1, 1, 1}, 1.0f}});
  EXPECT_TRUE(s.masks->matches(s.volume.get(), s.scene.anatomy_surfaces));
  s.scene.anatomy_surfaces[0].value = 5.5f;  // edited without a rebuild
  EXPECT_FALSE(s.masks->matches(s.volume.get(), s.scene.anatomy_surfaces));
  RayCaster caster;
  const Camera cam = perspective_camera({-20, 4.5, 4.5}, {4.5, 4.5, 4.5}, {0, 1, 0}, 30, 8, 8);
  caster.begin_frame(s.scene, cam);
  // The surface is where the new value says (x = 5.5, 25.5 mm from the eye), not the old one.
  EXPECT_NEAR(caster.cast(cam.ray(4.0, 4.0)).depth, 25.5f, 1e-3);
}

// The demo (two anatomy surfaces, labelled structures, dose surfaces, a cut plane) with and
// without the masks: every sample bit-identical, since the masks only answer what each cell's
// corners would.
TEST(CellMasks, FramesWithAndWithoutMasksAreIdentical) {
  SceneDescription d = parse_scene(builtin_scene("demo"), "demo.toml");
  LoadedScene scene = load_scene(d);
  ASSERT_NE(scene.render.anatomy_masks, nullptr);
  const auto cams = scene_cameras(scene, 160, 128);
  resolve_lights(scene, cams[0]);
  FrameRenderer r(2);
  r.set_counting(true);
  Frame with, without;
  r.render(scene.render, cams[0], FrameSettings::every_pixel(), with);
  const RayCounters masked = r.stats().counters;
  scene.render.anatomy_masks = nullptr;
  r.render(scene.render, cams[0], FrameSettings::every_pixel(), without);
  const RayCounters plain = r.stats().counters;
  int hits = 0;
  for (int i = 0; i < 160 * 128; ++i) {
    const PixelResult &a = with.lattice.at(i % 160, i / 160),
                      &b = without.lattice.at(i % 160, i / 160);
    for (int c = 0; c < 3; ++c) ASSERT_EQ(a.color[c], b.color[c]) << "pixel " << i;
    ASSERT_EQ(a.alpha, b.alpha) << "pixel " << i;
    ASSERT_EQ(a.surfaces, b.surfaces) << "pixel " << i;
    ASSERT_TRUE(a.depth == b.depth || (std::isinf(a.depth) && std::isinf(b.depth)))
        << "pixel " << i;
    hits += std::isfinite(a.depth);
  }
  EXPECT_GT(hits, 1000);
  // The same segments walked and cubics solved, far fewer cells read.
  EXPECT_EQ(masked.segments, plain.segments);
  EXPECT_EQ(masked.cubics_solved, plain.cubics_solved);
  EXPECT_LT(masked.cells_loaded * 2, plain.cells_loaded);
}

}  // namespace
}  // namespace vista

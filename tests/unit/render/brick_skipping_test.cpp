// Empty-space skipping over bricks changes nothing but the time: images with and without it
// agree in every mode, on the full multimodal demo scene.
#include <gtest/gtest.h>

#include <algorithm>

#include "core/error.h"
#include "firmware-host/session/builtin_scenes.h"
#include "firmware-host/session/scene_loader.h"
#include "io/scene_file.h"
#include "render/brick_grid.h"
#include "render/grid_walker.h"
#include "tests/support/test_volumes.h"

namespace vista {
namespace {

TEST(BrickGrid, RangesCoverEveryVoxelTheInterpolantUses) {
  const GridGeometry g = test::cube_grid(20);
  const RenderVolume v = test::sampled_volume(
      g, [](const glm::dvec3& p) { return std::sin(p.x * 0.7) + std::cos(p.y * 0.3) * p.z; });
  const BrickGrid& b = v.bricks();
  EXPECT_EQ(b.bricks, glm::ivec3(3));  // 19 cells per axis in bricks of 8
  for (int k = 0; k < 19; ++k)
    for (int j = 0; j < 19; ++j)
      for (int i = 0; i < 19; ++i) {
        float c[8];
        v.cell_corners(i, j, k, c);
        const size_t idx = b.index({i, j, k});
        for (float x : c) {
          ASSERT_GE(x, b.lo[idx]);
          ASSERT_LE(x, b.hi[idx]);
        }
      }
}

TEST(RenderVolume, BrickedCornersAreTheVoxels) {
  // Dims that are not multiples of the brick size: partial bricks at every far face.
  GridGeometry g;
  g.dims = {19, 10, 13};
  std::vector<float> v(size_t(g.voxel_count()));
  for (size_t i = 0; i < v.size(); ++i) v[i] = float((i * 7919u) % 4001u);
  const RenderVolume vol(g, v);
  for (int k = 0; k + 1 < g.dims.z; ++k)
    for (int j = 0; j + 1 < g.dims.y; ++j)
      for (int i = 0; i + 1 < g.dims.x; ++i) {
        float c[8];
        vol.cell_corners(i, j, k, c);
        for (int q = 0; q < 8; ++q) {
          const int64_t n = vol.offset(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1));
          ASSERT_EQ(c[q], v[size_t(n)]) << i << "," << j << "," << k << " corner " << q;
          ASSERT_EQ(c[q], vol.at(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1)));
        }
      }
  EXPECT_EQ(vol.linear(), v);
  EXPECT_FALSE(vol.holds_u16());
}

// A u8 or u16 grid is held at 16 bits a voxel: the same corners, ranges and samples as the
// float copy of the same values, to the bit, over the whole u16 range; writes are refused.
TEST(RenderVolume, SixteenBitGridsReadAsTheirFloatCopies) {
  GridGeometry g;
  g.dims = {19, 10, 13};
  g.spacing = {0.7, 1.1, 2.0};
  const size_t n = size_t(g.voxel_count());
  std::vector<float> as_float(n);
  std::vector<uint16_t> u16(n);
  std::vector<uint8_t> u8(n);
  for (size_t i = 0; i < n; ++i) {
    u16[i] = uint16_t(i == 7 ? 65535u : (i * 2654435761u) % 65536u);
    u8[i] = uint8_t(u16[i] >> 8);
    as_float[i] = float(u16[i]);
  }
  ScalarVolume s16{g, u16}, s8{g, u8};
  const RenderVolume a(s16), b(g, as_float), c(s8);
  EXPECT_TRUE(a.holds_u16());
  EXPECT_TRUE(c.holds_u16());
  EXPECT_FALSE(b.holds_u16());
  EXPECT_EQ(a.max_value(), 65535.0f);
  EXPECT_EQ(a.bricks().lo, b.bricks().lo);
  EXPECT_EQ(a.bricks().hi, b.bricks().hi);
  const BrickGrid oracle = BrickGrid::build(as_float.data(), g.dims);
  EXPECT_EQ(a.bricks().hi, oracle.hi);
  EXPECT_EQ(a.linear(), as_float);
  for (size_t i = 0; i < n; ++i) ASSERT_EQ(c.linear()[i], float(u8[i])) << i;
  for (int k = 0; k + 1 < g.dims.z; ++k)
    for (int j = 0; j + 1 < g.dims.y; ++j)
      for (int i = 0; i + 1 < g.dims.x; ++i) {
        float ca[8], cb[8];
        a.cell_corners(i, j, k, ca);
        b.cell_corners(i, j, k, cb);
        for (int q = 0; q < 8; ++q) ASSERT_EQ(ca[q], cb[q]) << i << "," << j << "," << k;
        // The largest corner, from the cell and from its brick's block, is the floats' largest.
        const uint16_t hi = a.cell_max_u16(i, j, k);
        EXPECT_EQ(float(hi), *std::max_element(cb, cb + 8));
        const glm::ivec3 cell(i, j, k), brick = cell / kBrickCells, in = cell % kBrickCells;
        EXPECT_EQ(RenderVolume::block_cell_max_u16(a.brick_block16(brick), in.x, in.y, in.z), hi);
      }
  float va = 0, vb = 0;
  const glm::dvec3 p(5.3, 4.1, 11.7);
  ASSERT_TRUE(a.sample(p, &va));
  ASSERT_TRUE(b.sample(p, &vb));
  EXPECT_EQ(va, vb);
  RenderVolume w(s16);
  const std::vector<float> slice(size_t(g.dims.x) * size_t(g.dims.y), 1.0f);
  EXPECT_THROW(w.write_slices(2, 1, slice.data()), InputError);
  const uint32_t brick = 0;
  EXPECT_THROW(w.write_bricks(std::span<const uint32_t>(&brick, 1), as_float.data()), InputError);
  EXPECT_EQ(w.linear(), as_float);  // nothing lost
}

TEST(BrickGrid, SliceUpdateMatchesAFullRebuild) {
  // A dose arriving slice by slice: after slices 9..12 change, rewriting only the planes and
  // bricks that read them gives exactly the volume a full rebuild gives, and brick ranges
  // equal to those taken straight from the x-fastest voxels.
  const glm::ivec3 dims(21, 17, 30);
  GridGeometry g;
  g.dims = dims;
  g.spacing = {1, 1, 1};
  std::vector<float> v(size_t(dims.x) * dims.y * dims.z);
  for (size_t i = 0; i < v.size(); ++i) v[i] = float((i * 2654435761u) % 1000u);
  RenderVolume live(g, v);
  for (int k = 9; k <= 12; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i)
        v[size_t(i + dims.x * (j + dims.y * k))] = k == 11 && i == 3 ? 5000.0f : -float(i + j);
  const BrickGrid stale = live.bricks();
  live.write_slices(9, 4, v.data() + size_t(9) * dims.x * dims.y);
  const BrickGrid fresh = BrickGrid::build(v.data(), dims);
  EXPECT_EQ(live.bricks().lo, fresh.lo);
  EXPECT_EQ(live.bricks().hi, fresh.hi);
  EXPECT_NE(stale.hi, fresh.hi);  // the change did reach the bricks
  EXPECT_EQ(live.linear(), v);
}

TEST(GridWalker, SkippingAlongABrickEdgeAlwaysMovesOn) {
  // Rays along edges shared by bricks: rounding puts them on either side, and re-entry after
  // a skip must never go back to a brick already left. The first ray is one that once traded
  // two edges forever (a pixel of a symmetric view).
  const Camera cam = perspective_camera({24, 24, -60}, {24, 24, 24}, {0, 1, 0}, 30, 128, 128);
  std::vector<Ray> rays = {cam.ray(120.5, 120.5)};
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0}) {
      const glm::dvec3 d = glm::normalize(glm::dvec3(sx, sy, 0.37));
      rays.push_back({glm::dvec3(16.0, 16.0, 3.3) - d * 100.0, d});
    }
  for (const Ray& r : rays) {
    GridWalker w;
    ASSERT_TRUE(w.start(r.origin, r.direction, glm::ivec3(49), 0.0, INFINITY));
    int steps = 0;
    double t = -1.0;
    while (!w.done && steps < 1000) {
      if (w.entered && !w.skipping) w.skip_brick();
      const double tb = w.next_boundary();
      ASSERT_GE(tb, t - 1e-9);
      t = tb;
      w.advance();
      ++steps;
    }
    EXPECT_LT(steps, 40);
  }
}

void compare_with_and_without_skipping(RenderMode mode) {
  SceneDescription d = parse_scene(builtin_scene("demo"), "demo.toml");
  d.mode = mode;
  LoadedScene scene = load_scene(d);
  // Without early termination every layer counts; with it, where a ray stops depends on how
  // its last step was split, which is not what this test is about.
  scene.render.opacity_cutoff = 1.0f;
  const auto cams = scene_cameras(scene, 120, 96);
  resolve_lights(scene, cams[0]);
  FrameRenderer r(2);
  Frame with, without;
  scene.render.empty_space_skipping = true;
  r.render(scene.render, cams[0], FrameSettings::every_pixel(), with);
  scene.render.empty_space_skipping = false;
  r.render(scene.render, cams[0], FrameSettings::every_pixel(), without);
  int hits = 0;
  for (int i = 0; i < 120 * 96; ++i) {
    const PixelResult &a = with.lattice.at(i % 120, i / 120),
                      &b = without.lattice.at(i % 120, i / 120);
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(a.color[c], b.color[c], 1e-4) << "pixel " << i;
    ASSERT_NEAR(a.alpha, b.alpha, 1e-4) << "pixel " << i;
    ASSERT_EQ(std::isfinite(a.depth), std::isfinite(b.depth)) << "pixel " << i;
    if (std::isfinite(a.depth)) {
      // DVR depth is the end of the piece where opacity passes one half: within one step.
      const double tol = mode == RenderMode::isosurface ? 1e-3 : scene.render.dvr_step_mm;
      ASSERT_NEAR(a.depth, b.depth, tol) << "pixel " << i;
      ++hits;
    }
    if (mode == RenderMode::mip) {
      ASSERT_EQ(a.mip_value, b.mip_value);
    }
  }
  if (mode != RenderMode::mip) {
    EXPECT_GT(hits, 500);
  }
}

TEST(BrickSkipping, IsosurfacesUnchanged) {
  compare_with_and_without_skipping(RenderMode::isosurface);
}
TEST(BrickSkipping, ShadedDvrUnchanged) {
  compare_with_and_without_skipping(RenderMode::dvr_shaded);
}
TEST(BrickSkipping, MipUnchanged) {
  compare_with_and_without_skipping(RenderMode::mip);
}

}  // namespace
}  // namespace vista

namespace vista {
namespace {

// Voxels, brick value ranges, min and max, and the bricked copy every cell's corners come from.
void expect_same_volume(const RenderVolume& v, const RenderVolume& reference) {
  const glm::ivec3 d = v.geometry().dims;
  ASSERT_EQ(d, reference.geometry().dims);
  EXPECT_EQ(v.linear(), reference.linear());
  for (int k = 0; k < d.z; ++k)
    for (int j = 0; j < d.y; ++j)
      for (int i = 0; i < d.x; ++i) ASSERT_EQ(v.at(i, j, k), reference.at(i, j, k));
  EXPECT_EQ(v.bricks().lo, reference.bricks().lo);
  EXPECT_EQ(v.bricks().hi, reference.bricks().hi);
  EXPECT_EQ(v.min_value(), reference.min_value());
  EXPECT_EQ(v.max_value(), reference.max_value());
  float a[8], b[8];
  for (int k = 0; k + 1 < d.z; ++k)
    for (int j = 0; j + 1 < d.y; ++j)
      for (int i = 0; i + 1 < d.x; ++i) {
        v.cell_corners(i, j, k, a);
        reference.cell_corners(i, j, k, b);
        for (int c = 0; c < 8; ++c) ASSERT_EQ(a[c], b[c]) << i << " " << j << " " << k;
      }
}

// A volume filled slab by slab (as the dose link does) is the same, brick for brick and cell
// for cell, as one built from the whole grid.
TEST(RenderVolumeSlices, WritingSlabsEqualsBuildingWhole) {
  GridGeometry g;
  g.dims = {13, 11, 21};  // partial bricks on every axis
  std::vector<float> whole(size_t(g.voxel_count()));
  for (size_t n = 0; n < whole.size(); ++n) whole[n] = float((n * 7919) % 1000) * 0.01f;
  const RenderVolume reference(g, whole);
  RenderVolume v(g, std::vector<float>(whole.size(), 0.0f));
  const size_t plane = 13 * 11;
  for (int k0 : {17, 0, 5, 9, 3, 12}) {  // out of order, overlapping, ending at the last slice
    const int n = std::min(4, 21 - k0);
    v.write_slices(k0, n, whole.data() + plane * size_t(k0));
  }
  v.write_slices(16, 1, whole.data() + plane * 16);
  expect_same_volume(v, reference);
}

// Writing the bricks around changed voxels leaves the volume exactly as a fresh build from the
// changed voxels: value ranges, the bricked copy every cell reads, min and max.
TEST(RenderVolumeBricks, WritingTheTouchedBricksEqualsARebuild) {
  GridGeometry g;
  g.dims = {21, 18, 25};  // partial bricks on every axis
  std::vector<float> v(size_t(g.voxel_count()));
  for (size_t i = 0; i < v.size(); ++i) v[i] = float(i % 17);
  RenderVolume live(g, v);
  // Change voxels on brick faces and corners, and one far inside; list every brick reading
  // a changed voxel.
  const glm::ivec3 changed[] = {{8, 8, 8}, {0, 0, 0}, {20, 17, 24}, {3, 16, 9}, {16, 5, 23}};
  std::vector<uint32_t> bricks;
  const BrickGrid& bg = live.bricks();
  for (const glm::ivec3& c : changed) {
    v[size_t(c.x + g.dims.x * (c.y + g.dims.y * c.z))] = 100.0f + float(c.x);
    for (int dz = -1; dz <= 0; ++dz)
      for (int dy = -1; dy <= 0; ++dy)
        for (int dx = -1; dx <= 0; ++dx) {
          const glm::ivec3 cell = c + glm::ivec3(dx, dy, dz);
          if (glm::any(glm::lessThan(cell, glm::ivec3(0))) ||
              glm::any(glm::greaterThanEqual(cell, g.dims - 1)))
            continue;
          bricks.push_back(uint32_t(bg.index(cell)));
        }
  }
  live.write_bricks(bricks, v.data());
  const RenderVolume fresh(g, v);
  EXPECT_EQ(live.max_value(), 120.0f);
  expect_same_volume(live, fresh);
}

}  // namespace
}  // namespace vista

// The per-tile entry bound: never beyond the first brick that matters (checked against a slab
// test of every such brick), nor, narrowed to the cells that matter, beyond the first such cell;
// per pixel, the cells that matter between its entry and exit; not trivially zero, off where it
// cannot be had, and images with it equal to images without it.
#include "render/entry_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "firmware-host/session/builtin_scenes.h"
#include "firmware-host/session/scene_loader.h"
#include "io/data_directory.h"
#include "io/scene_file.h"
#include "render/brick_grid.h"
#include "render/polygon.h"
#include "render/ray_caster.h"
#include "tests/support/test_volumes.h"

namespace vista {
namespace {

// A sphere of radius 9 off the lattice in a 45^3 grid sheared and spaced unevenly, so index and
// patient space differ: only bricks the surface crosses matter.
test::IsoScene sphere_scene() {
  GridGeometry g = test::cube_grid(45);
  g.spacing = {1.0, 1.3, 0.8};
  g.origin = {-10, 5, 2};
  const glm::dvec3 c = g.patient_from_index({17.3, 26.1, 22.7});
  return test::IsoScene(
      test::sampled_volume(g, [&](const glm::dvec3& p) { return glm::length(p - c); }),
      {{9.0f, {1, 1, 1}, 1.0f}});
}

bool matters(const RenderVolume& v, size_t b, float iso) {
  return side_without_solving(v.bricks().lo[b], v.bricks().hi[b], iso) == 0;
}

// The nearest t at which the ray enters a brick that matters (slab test in index space, where
// t stays the patient distance), or INFINITY.
double first_brick(const RenderVolume& v, const Ray& ray, float iso) {
  const glm::dmat4& T = v.T_index_patient();
  const glm::dvec3 o(T * glm::dvec4(ray.origin, 1.0)), d(glm::dmat3(T) * ray.direction);
  const glm::ivec3 n = v.bricks().bricks, cells = v.geometry().dims - 1;
  double best = INFINITY;
  size_t b = 0;
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 0; x < n.x; ++x, ++b) {
        if (!matters(v, b, iso)) continue;
        const glm::dvec3 lo(glm::ivec3(x, y, z) * kBrickCells),
            hi(glm::min(glm::ivec3(x + 1, y + 1, z + 1) * kBrickCells, cells));
        double t0 = 0.0, t1 = INFINITY;
        for (int a = 0; a < 3; ++a) {
          if (d[a] == 0.0) {
            if (o[a] < lo[a] || o[a] > hi[a]) t1 = -1.0;
            continue;
          }
          double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
        }
        if (t0 <= t1) best = std::min(best, t0);
      }
  return best;
}

TEST(EntryMap, NeverBeyondTheFirstBrickThatMattersAndNotTriviallyZero) {
  test::IsoScene s = sphere_scene();
  const RenderVolume& v = *s.volume;
  const glm::dvec3 centre = v.geometry().patient_from_index({22, 22, 22});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int hits = 0, tight = 0, missed_all = 0, infinite = 0;
  for (const glm::dvec3 dir : {glm::dvec3(1, 0, 0), glm::dvec3(0, -1, 0), glm::dvec3(0.3, 0.5, -1),
                               glm::dvec3(-1, -1, -1), glm::dvec3(1, 1e-12, 0)})
    for (double distance : {70.0, 200.0}) {
      const Camera cam = perspective_camera(
          centre + glm::normalize(dir) * distance, centre,
          std::abs(glm::normalize(dir).z) > 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1), 35, 64,
          48);
      EntryMap map;
      map.build(v, cam, [&](size_t b) { return matters(v, b, 9.0f); });
      ASSERT_TRUE(map.enabled());
      for (int k = 0; k < 4000; ++k) {
        const Ray ray = cam.ray(u(rng) * cam.width, u(rng) * cam.height);
        // The same ray without its pixel is projected back to its tile, or one next to it.
        Ray bare = ray;
        bare.pixel = glm::dvec2(NAN);
        ASSERT_LE(map.entry(bare), first_brick(v, bare, 9.0f)) << "ray " << k;
        const double truth = first_brick(v, ray, 9.0f), bound = map.entry(ray);
        if (std::isinf(truth)) {
          ++missed_all;
          infinite += std::isinf(bound);
          continue;
        }
        ++hits;
        ASSERT_LE(bound, truth) << "ray " << k << " from " << distance << " mm";
        // Within a tile's worth of bricks: the bound is of use, not 0.
        tight += bound >= truth - 40.0;
      }
    }
  EXPECT_GT(hits, 2000);
  EXPECT_EQ(tight, hits);
  EXPECT_GT(infinite, missed_all / 2) << "rays that meet no brick should mostly be told so";
}

// The box of a mask's set bits, against every bit tested one by one.
TEST(EntryMap, CellMaskBoxIsTheBoxOfTheSetBits) {
  std::mt19937 rng(3);
  uint64_t words[8] = {};
  BrickCellBox box;
  EXPECT_FALSE(cell_mask_box(words, &box));
  for (int trial = 0; trial < 2000; ++trial) {
    std::fill(words, words + 8, uint64_t(0));
    const int bits = 1 + int(rng() % (trial % 3 == 0 ? 3 : 40));
    glm::ivec3 lo(8), hi(-1);
    for (int k = 0; k < bits; ++k) {
      const glm::ivec3 c(int(rng() % 8), int(rng() % 8), int(rng() % 8));
      const int bit = CellMasks::cell_bit(c);
      words[bit >> 6] |= uint64_t(1) << (bit & 63);
      lo = glm::min(lo, c);
      hi = glm::max(hi, c);
    }
    ASSERT_TRUE(cell_mask_box(words, &box));
    ASSERT_EQ(box.lo, lo) << "trial " << trial;
    ASSERT_EQ(box.hi, hi) << "trial " << trial;
  }
}

// The sphere of sphere_scene on the same grid, its axes orthogonal or sheared.
test::IsoScene grid_sphere_scene(bool sheared) {
  GridGeometry g = test::cube_grid(45);
  g.spacing = {1.0, 1.3, 0.8};
  g.origin = {-10, 5, 2};
  if (sheared) g.direction[1] = glm::normalize(glm::dvec3(0.3, 1.0, 0.1));
  const glm::dvec3 c = g.patient_from_index({17.3, 26.1, 22.7});
  return test::IsoScene(
      test::sampled_volume(g, [&](const glm::dvec3& p) { return glm::length(p - c); }),
      {{9.0f, {1, 1, 1}, 1.0f}});
}

// The cells the surface may cross, as the masks say.
std::vector<glm::ivec3> cells_to_solve(const test::IsoScene& s) {
  const RenderVolume& v = *s.volume;
  std::vector<glm::ivec3> cells;
  const glm::ivec3 n = v.bricks().bricks;
  for (int z = 0; z < v.geometry().dims.z - 1; ++z)
    for (int y = 0; y < v.geometry().dims.y - 1; ++y)
      for (int x = 0; x < v.geometry().dims.x - 1; ++x) {
        const glm::ivec3 cell(x, y, z), b = cell / kBrickCells;
        const size_t brick = size_t(b.x) + size_t(n.x) * (size_t(b.y) + size_t(n.y) * b.z);
        if (CellMasks::test(s.masks->solve(brick, 0), CellMasks::cell_bit(cell)))
          cells.push_back(cell);
      }
  return cells;
}

// Where the ray enters the first of the cells and leaves the last (a slab test of every one,
// in index space, where t stays the patient distance), or INFINITY and -INFINITY.
void cells_span(const RenderVolume& v, const std::vector<glm::ivec3>& cells, const Ray& ray,
                double* first, double* last) {
  const glm::dmat4& T = v.T_index_patient();
  const glm::dvec3 o(T * glm::dvec4(ray.origin, 1.0)), d(glm::dmat3(T) * ray.direction);
  *first = INFINITY;
  *last = -INFINITY;
  for (const glm::ivec3& cell : cells) {
    double t0 = 0.0, t1 = INFINITY;
    for (int a = 0; a < 3; ++a) {
      if (d[a] == 0.0) {
        if (o[a] < cell[a] || o[a] > cell[a] + 1) t1 = -1.0;
        continue;
      }
      double ta = (cell[a] - o[a]) / d[a], tb = (cell[a] + 1 - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    if (t0 <= t1) *first = std::min(*first, t0), *last = std::max(*last, t1);
  }
}

// Narrowed to the cells the surface may cross, the bound is never beyond the first such cell
// a ray enters (a slab test of every one), on a grid with orthogonal axes (the box's nearest
// point) and on a sheared one (its bounding sphere), and it is tighter than the bricks' bound.
TEST(EntryMap, NeverBeyondTheFirstCellThatMatters) {
  for (const bool sheared : {false, true}) {
    SCOPED_TRACE(sheared ? "sheared grid" : "orthogonal grid");
    const test::IsoScene s = grid_sphere_scene(sheared);
    const RenderVolume& v = *s.volume;
    const CellMasks& masks = *s.masks;
    const std::vector<glm::ivec3> cells = cells_to_solve(s);
    ASSERT_GT(cells.size(), 500u);
    auto first_cell = [&](const Ray& ray) {
      double first, last;
      cells_span(v, cells, ray, &first, &last);
      return first;
    };
    const glm::dvec3 centre = v.geometry().patient_from_index({22, 22, 22});
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int hits = 0, tighter = 0;
    double sum_boxed = 0.0, sum_bricks = 0.0;
    for (const glm::dvec3 dir :
         {glm::dvec3(1, 0.1, 0.05), glm::dvec3(0.3, 0.5, -1), glm::dvec3(-1, -1, -1)}) {
      const Camera cam =
          perspective_camera(centre + glm::normalize(dir) * 90.0, centre, {0, 0, 1}, 14, 64, 48);
      EntryMap boxed, bricks;
      boxed.build(v, cam, [&](size_t b, BrickCellBox* box) {
        return cell_mask_box(masks.solve(b, 0), box);
      });
      bricks.build(v, cam, [&](size_t b) { return matters(v, b, 9.0f); });
      ASSERT_TRUE(boxed.enabled());
      for (int k = 0; k < 700; ++k) {
        const Ray ray = cam.ray(u(rng) * cam.width, u(rng) * cam.height);
        const double truth = first_cell(ray), bound = boxed.entry(ray);
        if (std::isinf(truth)) continue;
        ++hits;
        ASSERT_LE(bound, truth) << "ray " << k;
        sum_boxed += bound;
        sum_bricks += bricks.entry(ray);
        tighter += bound > bricks.entry(ray);
      }
    }
    EXPECT_GT(hits, 500);
    EXPECT_GT(sum_boxed, sum_bricks);
    EXPECT_GT(tighter, hits / 4);
  }
}

// Per pixel, each centre's ray is bounded by where it enters the first cell that matters and
// leaves the last (a slab test of every one in double), on orthogonal and sheared grids and an
// off-axis window; a ray told it meets nothing meets none; the bounds lie within a brick of the
// truth and much nearer it than the tiles', are the same built in one part or in several, and
// rays not through a centre keep the tile's bound.
TEST(EntryMap, PixelBoundsHoldTheCellsThatMatterBetweenThem) {
  for (const bool sheared : {false, true}) {
    SCOPED_TRACE(sheared ? "sheared grid" : "orthogonal grid");
    const test::IsoScene s = grid_sphere_scene(sheared);
    const RenderVolume& v = *s.volume;
    const CellMasks& masks = *s.masks;
    const std::vector<glm::ivec3> cells = cells_to_solve(s);
    ASSERT_GT(cells.size(), 500u);
    const glm::dvec3 centre = v.geometry().patient_from_index({22, 22, 22});
    int hits = 0, misses = 0, told_missed = 0;
    double near_gap = 0.0, far_gap = 0.0, tile_gap = 0.0;
    for (const glm::dvec3 dir :
         {glm::dvec3(1, 0.1, 0.05), glm::dvec3(0.3, 0.5, -1), glm::dvec3(-1, -1, -1)}) {
      Camera cam =
          perspective_camera(centre + glm::normalize(dir) * 90.0, centre, {0, 0, 1}, 16, 61, 47);
      // An off-axis window, as a stereo eye or a head-tracked display has.
      cam.left += 0.05 * (cam.right_edge - cam.left);
      auto matters = [&](size_t b, BrickCellBox* box) {
        return cell_mask_box(masks.solve(b, 0), box);
      };
      EntryMap one, three, tiles;
      one.build(v, cam, matters, true);
      three.build(v, cam, matters, true);
      tiles.build(v, cam, matters);
      ASSERT_TRUE(one.has_pixels());
      ASSERT_FALSE(tiles.has_pixels());
      one.build_pixels_part(0, 1);
      for (int p = 2; p >= 0; --p) three.build_pixels_part(p, 3);
      for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
          const Ray ray = cam.ray(x + 0.5, y + 0.5);
          double first, last;
          cells_span(v, cells, ray, &first, &last);
          const double entry = one.entry(ray), exit = one.exit(ray);
          ASSERT_EQ(entry, three.entry(ray));
          ASSERT_EQ(exit, three.exit(ray));
          ASSERT_EQ(entry, one.pixel_entry(x, y));
          ASSERT_GE(entry, tiles.entry(ray));
          if (std::isinf(first)) {
            ++misses;
            told_missed += std::isinf(entry);
            continue;
          }
          ++hits;
          ASSERT_FALSE(std::isinf(entry)) << x << "," << y;
          ASSERT_LE(entry, first) << x << "," << y;
          ASSERT_GE(exit, last) << x << "," << y;
          // The boxes of a brick's cells that matter, widened by a fiftieth of a cell: a ray
          // enters one within a brick of its first cell, and mostly at it.
          ASSERT_GE(entry, first - 15.0) << x << "," << y;
          ASSERT_LE(exit, last + 15.0) << x << "," << y;
          near_gap += first - entry;
          tile_gap += first - tiles.entry(ray);
          far_gap += exit - last;
        }
      // Rays not through a pixel centre take the tile's bound, and no exit.
      const Ray off = cam.ray(30.25, 20.5);
      EXPECT_EQ(one.entry(off), tiles.entry(off));
      EXPECT_EQ(one.exit(off), INFINITY);
    }
    EXPECT_GT(hits, 1500);
    EXPECT_GT(misses, 1500);
    // Most rays past the silhouette are known to miss (all but those through a box's corners).
    EXPECT_GT(told_missed, misses * 8 / 10);
    // About a millimetre and a half here, against 5-8 for the tiles' bound.
    EXPECT_LT(near_gap / hits, 3.0);
    EXPECT_LT(far_gap / hits, 3.0);
    EXPECT_LT(near_gap, tile_gap / 2);
  }
}

TEST(EntryMap, OffWhereNoBoundCanBeHad) {
  test::IsoScene s = sphere_scene();
  const RenderVolume& v = *s.volume;
  const glm::dvec3 centre = v.geometry().patient_from_index({22, 22, 22});
  auto all = [](size_t) { return true; };
  EntryMap map;
  // The eye inside the grid's box.
  map.build(v, perspective_camera(centre + glm::dvec3(3, 0, 0), centre, {0, 0, 1}, 40, 32, 32),
            all);
  EXPECT_FALSE(map.enabled());
  // Orthographic.
  map.build(v, orthographic_camera(centre + glm::dvec3(200, 0, 0), centre, {0, 0, 1}, 80, 32, 32),
            all);
  EXPECT_FALSE(map.enabled());
  // Outside the box, but bricks reach behind the eye (it sits beside the grid's face).
  const Camera beside =
      perspective_camera(v.geometry().patient_from_index({22, 22, -3}),
                         v.geometry().patient_from_index({22, 60, -3}), {1, 0, 0}, 40, 32, 32);
  map.build(v, beside, all);
  EXPECT_FALSE(map.enabled());
  EXPECT_EQ(map.entry(beside.ray(16, 16)), 0.0);
  // A ray from elsewhere than the eye it was built for.
  const Camera far =
      perspective_camera(centre + glm::dvec3(150, 0, 0), centre, {0, 0, 1}, 40, 32, 32);
  map.build(v, far, all);
  ASSERT_TRUE(map.enabled());
  Ray moved = far.ray(16, 16);
  EXPECT_GT(map.entry(moved), 100.0);
  moved.origin.x += 1e-9;
  EXPECT_EQ(map.entry(moved), 0.0);
}

// The bound moves where rays begin and nothing they show: bit-identical with and without it.
TEST(EntryMap, ImagesAreTheSameWithAndWithoutIt) {
  test::IsoScene s = sphere_scene();
  const glm::dvec3 centre = s.volume->geometry().patient_from_index({22, 22, 22});
  for (RenderMode mode : {RenderMode::isosurface, RenderMode::dvr_shaded}) {
    s.scene.mode = mode;
    // A shell about the sphere's surface; transparent inside and out.
    s.scene.transfer_function = TransferFunction(
        {{0, {1, 1, 1}, 0}, {7, {1, 1, 1}, 0}, {9, {1, 0.8f, 0.6f}, 0.4f}, {11, {1, 1, 1}, 0}},
        "test");
    s.scene.dvr_step_mm = 0.7f;
    s.rebuild_masks();
    for (const glm::dvec3 dir : {glm::dvec3(1, 0.2, 0), glm::dvec3(-0.4, 1, 0.7)}) {
      const Camera cam =
          perspective_camera(centre + glm::normalize(dir) * 80.0, centre, {0, 0, 1}, 40, 48, 40);
      RayCaster with, without;
      without.set_entry_map(false);
      with.begin_frame(s.scene, cam);
      without.begin_frame(s.scene, cam);
      ASSERT_TRUE(with.entry_map().enabled());
      ASSERT_FALSE(without.entry_map().enabled());
      int shown = 0;
      for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
          const Ray ray = cam.ray(x + 0.5, y + 0.5);
          const PixelResult a = with.cast(ray), b = without.cast(ray);
          shown += b.alpha > 0.0f;
          ASSERT_EQ(a.color, b.color) << x << "," << y;
          ASSERT_EQ(a.alpha, b.alpha) << x << "," << y;
          ASSERT_EQ(a.depth, b.depth) << x << "," << y;
          ASSERT_EQ(a.surfaces, b.surfaces) << x << "," << y;
        }
      EXPECT_GT(shown, 100);
    }
  }
}

// A row cast at once equals its rays cast one by one (every field, the knots a ray recorded),
// though the rays of tiles no brick that matters projects onto are never made; counted rays
// include them.
TEST(EntryMap, RowsCastLikeTheirRaysWithoutMakingThoseThatMeetNothing) {
  test::IsoScene s = sphere_scene();
  const glm::dvec3 centre = s.volume->geometry().patient_from_index({22, 22, 22});
  s.scene.transfer_function = TransferFunction(
      {{0, {1, 1, 1}, 0}, {7, {1, 1, 1}, 0}, {9, {1, 0.8f, 0.6f}, 0.4f}, {11, {1, 1, 1}, 0}},
      "test");
  s.scene.dvr_step_mm = 0.7f;
  for (RenderMode mode : {RenderMode::isosurface, RenderMode::dvr_shaded}) {
    s.scene.mode = mode;
    s.rebuild_masks();
    const Camera cam = perspective_camera(centre + glm::dvec3(50, 12, 6), centre, {0, 0, 1}, 40, 52,
                                          41);  // sizes that are not whole tiles
    RayCaster caster;
    caster.begin_frame(s.scene, cam);
    ASSERT_TRUE(caster.variant() == RayCaster::Variant::anatomy_iso ||
                caster.variant() == RayCaster::Variant::anatomy_dvr);
    int missed = 0, shown = 0;
    for (const int step : {1, 3}) {
      // One lattice row past the image's last column and row, as the lattice reaches.
      for (int y = 0; y <= cam.height; y += step) {
        const int n = cam.width / step + 1;
        std::vector<PixelResult> row(size_t(n) * 2);
        std::vector<VisibilityKnots> row_knots(size_t(n) * 2);
        RayCounters counted;
        caster.cast_row(0, y, step, n, row.data(), row_knots.data(), 2, counted);
        EXPECT_EQ(counted.rays, n);
        for (int k = 0; k < n; ++k) {
          const PixelResult& a = row[size_t(k) * 2];
          const VisibilityKnots& a_knots = row_knots[size_t(k) * 2];
          const RayResult b = caster.cast(cam.ray(k * step + 0.5, y + 0.5));
          const std::string at = std::to_string(k * step) + "," + std::to_string(y);
          ASSERT_EQ(a.color, b.color) << at;
          ASSERT_EQ(a.alpha, b.alpha) << at;
          ASSERT_EQ(a.depth, b.depth) << at;
          ASSERT_EQ(a.mip_value, b.mip_value) << at;
          ASSERT_EQ(a.surfaces, b.surfaces) << at;
          ASSERT_EQ(a.knot_count, b.knot_count) << at;
          // The row keeps them as a frame does: in the record where it holds them.
          for (int q = 0; q < a.knot_count; ++q) {
            const VisibilityKnot ka = knot_of(a, a_knots, q);
            ASSERT_EQ(ka.t, b.knots[q].t) << at;
            ASSERT_EQ(ka.alpha, b.knots[q].alpha) << at;
            ASSERT_EQ(ka.color, b.knots[q].color) << at;
          }
          shown += b.alpha > 0.0f;
          missed += caster.entry_map().pixel_entry(std::min(k * step, cam.width - 1),
                                                   std::min(y, cam.height - 1)) == INFINITY;
        }
      }
    }
    EXPECT_GT(shown, 200);
    EXPECT_GT(missed, 200);
  }
}

// The general walk with and without the bound: bit-identical, and fewer segments walked.
void expect_general_walk_unchanged(const RenderScene& scene, const Camera& cam) {
  RayCaster with, without;
  without.set_entry_map(false);
  with.set_specialised(false);
  without.set_specialised(false);
  with.begin_frame(scene, cam);
  without.begin_frame(scene, cam);
  ASSERT_EQ(with.variant(), RayCaster::Variant::general);
  ASSERT_TRUE(with.entry_map().enabled());
  RayCounters a_count, b_count;
  int shown = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Ray ray = cam.ray(x + 0.5, y + 0.5);
      const PixelResult a = with.cast(ray, a_count), b = without.cast(ray, b_count);
      shown += b.alpha > 0.0f;
      ASSERT_EQ(a.color, b.color) << x << "," << y;
      ASSERT_EQ(a.alpha, b.alpha) << x << "," << y;
      ASSERT_TRUE(a.depth == b.depth || (std::isinf(a.depth) && std::isinf(b.depth)))
          << x << "," << y;
      ASSERT_EQ(a.surfaces, b.surfaces) << x << "," << y;
      ASSERT_EQ(a.knot_count, b.knot_count) << x << "," << y;
    }
  EXPECT_GT(shown, 500);
  EXPECT_LT(a_count.segments, b_count.segments);
}

// The general walk of scenes with anatomy surfaces, structures, dose surfaces, a cut plane
// with cut-away and beams starts at the nearest of the anatomy's bound, the dose grid's and
// the first polygon; a translucent polygon in the empty space before a sphere must still be
// met.
TEST(EntryMap, TheGeneralWalkIsTheSameWithAndWithoutIt) {
  std::vector<std::string> scenes = {"demo"};
  if (find_data_directory(VISTA_SOURCE_DIR))
    scenes.push_back((std::filesystem::path(VISTA_SOURCE_DIR) / "scenes/cthead.toml").string());
  for (const std::string& name : scenes) {
    SCOPED_TRACE(name);
    LoadedScene scene = load_scene(load_scene_description(name));
    ASSERT_FALSE(scene.render.dose_surfaces.empty());
    ASSERT_FALSE(scene.render.polygons.empty());
    const Camera cam = scene_cameras(scene, 112, 90)[0];
    resolve_lights(scene, cam);
    expect_general_walk_unchanged(scene.render, cam);
  }
  test::IsoScene s = sphere_scene();
  const glm::dvec3 centre = s.volume->geometry().patient_from_index({17.3, 26.1, 22.7});
  const glm::dvec3 eye = centre + glm::dvec3(80, 0, 0);
  Polygon quad;
  for (const glm::dvec2 q :
       {glm::dvec2(-1, -1), glm::dvec2(1, -1), glm::dvec2(1, 1), glm::dvec2(-1, 1)})
    quad.vertices.push_back(centre + glm::dvec3(45, 12 * q.x, 12 * q.y));
  quad.opacity = 0.5f;
  quad.color = {0.2f, 0.4f, 1.0f};
  quad.finalize("test quad");
  s.scene.polygons.push_back(quad);
  expect_general_walk_unchanged(s.scene, perspective_camera(eye, centre, {0, 0, 1}, 40, 48, 40));
}

}  // namespace
}  // namespace vista

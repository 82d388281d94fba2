// The isosurface packets walked in SIMD lanes first change no pixel: frames cast with the lanes'
// walk equal, field for field and knot for knot, frames cast by the scalar walk alone, on the
// hard cases (plateaus at the isovalue, rays along cell faces and through edges, grazing rays,
// two crossings in one cell, NaN voxels, 16-bit and float voxels, sheared grids), while the
// scalar walk does measurably less.
#include "render/iso_skip_lanes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "render/box_walk.h"
#include "render/ray_caster.h"
#include "tests/support/test_volumes.h"

namespace vista {
namespace {

struct Frame {
  std::vector<PixelResult> pixels;
  std::vector<VisibilityKnots> knots;
  RayCounters counters;
  bool lanes = false;
};

Frame cast_frame(const RenderScene& scene, const Camera& cam, bool lanes) {
  RayCaster caster;
  caster.set_iso_skip(lanes);
  caster.begin_frame(scene, cam);
  Frame f;
  f.lanes = caster.skips_in_lanes();
  f.pixels.resize(size_t(cam.width) * size_t(cam.height));
  f.knots.resize(f.pixels.size());
  for (int y = 0; y < cam.height; ++y) {
    const size_t row = size_t(y) * size_t(cam.width);
    caster.cast_row(0, y, 1, cam.width, f.pixels.data() + row, f.knots.data() + row, 1, f.counters);
  }
  return f;
}

// Every pixel the same; returns how many show something.
int expect_same_frames(const RenderScene& scene, const Camera& cam, const std::string& what) {
  const Frame a = cast_frame(scene, cam, true), b = cast_frame(scene, cam, false);
  EXPECT_TRUE(a.lanes) << what;
  EXPECT_FALSE(b.lanes) << what;
  int shown = 0, failures = 0;
  for (size_t i = 0; i < a.pixels.size() && failures == 0; ++i) {
    const PixelResult &p = a.pixels[i], &q = b.pixels[i];
    const std::string at = what + " pixel " + std::to_string(i % size_t(cam.width)) + "," +
                           std::to_string(i / size_t(cam.width));
    const bool same = p.color == q.color && p.alpha == q.alpha && p.depth == q.depth &&
                      p.surfaces == q.surfaces && p.knot_count == q.knot_count;
    EXPECT_TRUE(same) << at << ": depth " << p.depth << " vs " << q.depth << ", alpha " << p.alpha
                      << " vs " << q.alpha;
    failures += !same;
    for (int k = 0; same && k < p.knot_count; ++k) {
      const VisibilityKnot u = knot_of(p, a.knots[i], k), v = knot_of(q, b.knots[i], k);
      const bool knot_same = u.t == v.t && u.alpha == v.alpha && u.color == v.color;
      EXPECT_TRUE(knot_same) << at << " knot " << k;
      failures += !knot_same;
    }
    shown += q.alpha > 0.0f;
  }
  // The lanes passed over what the scalar walk would have walked (where it walked at all).
  if (b.counters.segments > 0) {
    EXPECT_LT(a.counters.segments, b.counters.segments) << what;
  }
  EXPECT_LE(a.counters.cubics_solved, b.counters.cubics_solved) << what;
  EXPECT_EQ(a.counters.hits, b.counters.hits) << what;
  return shown;
}

Camera looking_at(const RenderVolume& v, const glm::dvec3& eye_index, const glm::dvec3& at_index,
                  double fov = 40, int w = 48, int h = 40) {
  const GridGeometry& g = v.geometry();
  glm::dvec3 up(0, 0, 1);
  const glm::dvec3 dir = glm::normalize(at_index - eye_index);
  if (std::abs(dir.z) > 0.9) up = {0, 1, 0};
  return perspective_camera(g.patient_from_index(eye_index), g.patient_from_index(at_index), up,
                            fov, w, h);
}

RenderVolume u16_volume(const GridGeometry& g, const std::function<double(const glm::dvec3&)>& f) {
  ScalarVolume s;
  s.geometry = g;
  std::vector<uint16_t> v(size_t(g.voxel_count()));
  size_t n = 0;
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i)
        v[n++] = uint16_t(std::clamp(std::lround(f(g.patient_from_index({i, j, k}))), 0L, 65535L));
  s.voxels = std::move(v);
  return RenderVolume(s);
}

TEST(IsoSkipLanes, SphereOnShearedUnevenGridFromSeveralSides) {
  GridGeometry g = test::cube_grid(45);
  g.spacing = {1.0, 1.3, 0.8};
  g.origin = {-10, 5, 2};
  g.direction[1] = glm::normalize(glm::dvec3(0.3, 1.0, 0.1));
  const glm::dvec3 c = g.patient_from_index({17.3, 26.1, 22.7});
  test::IsoScene s(test::sampled_volume(g, [&](const glm::dvec3& p) { return glm::length(p - c); }),
                   {{9.0f, {1, 0.9f, 0.8f}, 1.0f}});
  for (const glm::dvec3 eye : {glm::dvec3(90, 20, 30), glm::dvec3(-40, -35, 70),
                               glm::dvec3(22, 22, -60), glm::dvec3(17.3, 26.1, 90)}) {
    const int shown =
        expect_same_frames(s.scene, looking_at(*s.volume, eye, {17.3, 26.1, 22.7}), "sphere");
    EXPECT_GT(shown, 40);
  }
}

// A translucent surface: each ray goes on past its first crossing, and its knots are kept.
TEST(IsoSkipLanes, TranslucentSurfaceKeepsEveryCrossing) {
  const GridGeometry g = test::cube_grid(40);
  test::IsoScene s(test::sampled_volume(
                       g, [](const glm::dvec3& p) { return glm::length(p - glm::dvec3(19.4)); }),
                   {{11.0f, {0.8f, 0.9f, 1}, 0.4f}});
  EXPECT_GT(expect_same_frames(s.scene, looking_at(*s.volume, {80, 30, 25}, {19.4, 19.4, 19.4}),
                               "translucent"),
            100);
}

// A 0/1 box rendered at its label value: the surface is where the plateau begins, a side carried
// across a cell face, not a root; and at 0 on data >= 0, where no crossing exists.
TEST(IsoSkipLanes, PlateauAtTheIsovalue) {
  const GridGeometry g = test::cube_grid(33);
  for (const bool u16 : {false, true}) {
    auto box = [](const glm::dvec3& p) {
      return p.x >= 9 && p.x <= 23 && p.y >= 7 && p.y <= 20 && p.z >= 10 && p.z <= 25 ? 1.0 : 0.0;
    };
    RenderVolume v = u16 ? u16_volume(g, box) : test::sampled_volume(g, box);
    for (const float iso : {1.0f, 0.5f, 0.0f}) {
      test::IsoScene s(v, {{iso, {1, 1, 1}, 1.0f}});
      for (const glm::dvec3 eye : {glm::dvec3(70, 40, 35), glm::dvec3(16, 13.5, 80)}) {
        const int shown = expect_same_frames(s.scene, looking_at(*s.volume, eye, {16, 13.5, 17.5}),
                                             "plateau iso " + std::to_string(iso));
        if (iso != 0.0f) {
          EXPECT_GT(shown, 100);
        }
      }
    }
  }
}

// An eye on a lattice line looking along an axis: the middle rays run along cell faces and
// edges, and others pass through voxel corners.
TEST(IsoSkipLanes, RaysAlongFacesAndThroughEdges) {
  const GridGeometry g = test::cube_grid(32);
  auto f = [](const glm::dvec3& p) {
    return std::sin(p.x * 0.45) + std::cos(p.y * 0.37) + std::sin(p.z * 0.29 + 0.4);
  };
  test::IsoScene s(test::sampled_volume(g, f), {{0.6f, {1, 1, 1}, 1.0f}});
  // A 2 x 2 image whose pixel centres' rays from an eye on a lattice point pass through edges.
  expect_same_frames(s.scene, looking_at(*s.volume, {16, 16, -30}, {16, 16, 0}, 30, 40, 40),
                     "along z");
  expect_same_frames(s.scene, looking_at(*s.volume, {-25, 12, 12}, {0, 12, 12}, 30, 41, 41),
                     "along x");
  expect_same_frames(s.scene, looking_at(*s.volume, {-20, -20, -20}, {0, 0, 0}, 20, 40, 40),
                     "along the diagonal");
}

// Rays tangent to a small sphere, and a sphere of a cell and a half, which rays cross twice in
// one cell.
TEST(IsoSkipLanes, GrazingRaysAndTwoCrossingsInACell) {
  const GridGeometry g = test::cube_grid(24);
  const glm::dvec3 c(11.3, 12.6, 11.8);
  for (const float r : {1.4f, 6.0f}) {
    test::IsoScene s(
        test::sampled_volume(g, [&](const glm::dvec3& p) { return glm::length(p - c); }),
        {{r, {1, 1, 1}, 1.0f}});
    // Narrow views: most rays pass within a pixel of the silhouette.
    expect_same_frames(s.scene, looking_at(*s.volume, {40, 14, 13}, c, r < 2 ? 5 : 14, 48, 48),
                       "sphere " + std::to_string(r));
  }
}

// A 16-bit CT-like volume, at whole-number and fractional isovalues, and NaN and infinite
// voxels in a float one (a NaN cell is always solved; an infinite corner's margin clears no
// cell).
TEST(IsoSkipLanes, SixteenBitVoxelsAndNaN) {
  GridGeometry g = test::cube_grid(40);
  g.spacing = {0.9, 0.9, 2.0};
  const glm::dvec3 c = g.patient_from_index({19.5, 20.2, 18.7});
  auto ct = [&](const glm::dvec3& p) { return 1000.0 + 60.0 * (16.0 - glm::length(p - c)); };
  for (const float iso : {1200.0f, 1200.5f}) {
    test::IsoScene s(u16_volume(g, ct), {{iso, {1, 0.94f, 0.84f}, 1.0f}});
    EXPECT_GT(expect_same_frames(s.scene, looking_at(*s.volume, {70, 50, 30}, {19.5, 20.2, 18.7}),
                                 "u16 iso " + std::to_string(iso)),
              100);
  }
  std::vector<float> v(size_t(g.voxel_count()));
  size_t n = 0;
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i)
        v[n++] = (i + j + k) % 97 == 0 ? NAN : float(ct(g.patient_from_index({i, j, k})));
  test::IsoScene s(RenderVolume(g, v), {{1200.0f, {1, 1, 1}, 1.0f}});
  expect_same_frames(s.scene, looking_at(*s.volume, {70, 50, 30}, {19.5, 20.2, 18.7}), "NaN");
  for (size_t q = 0; q < v.size(); ++q)
    if (std::isnan(v[q])) v[q] = q % 2 ? INFINITY : -INFINITY;
  test::IsoScene inf(RenderVolume(g, v), {{1200.0f, {1, 1, 1}, 1.0f}});
  expect_same_frames(inf.scene, looking_at(*inf.volume, {70, 50, 30}, {19.5, 20.2, 18.7}),
                     "infinite");
}

// The lanes alone, against the scalar walk's cells (walk_boxes in double) on rays that pass
// within float rounding of cell edges, where the two can take different cells: the cells to
// solve are those with x odd and y even (a side cell of every edge the rays pass along), each a
// plateau at the isovalue, which no margin clears. No lane may claim a stretch past the first
// such cell the scalar walk enters (a stretch longer than 0).
TEST(IsoSkipLanes, NeverPastTheScalarWalksFirstCellNearEdges) {
  const glm::ivec3 cells(48, 48, 48), bricks = cells / kBrickCells;
  const size_t n_bricks = size_t(bricks.x) * bricks.y * bricks.z;
  std::vector<uint32_t> solve(n_bricks * 16, 0u);
  auto to_solve = [](const glm::ivec3& c) { return c.x % 2 == 1 && c.y % 2 == 0; };
  for (int z = 0; z < cells.z; ++z)
    for (int y = 0; y < cells.y; ++y)
      for (int x = 0; x < cells.x; ++x) {
        if (!to_solve({x, y, z})) continue;
        const size_t b =
            size_t(x / 8) + size_t(bricks.x) * (size_t(y / 8) + size_t(bricks.y) * (z / 8));
        const int bit = x % 8 + 8 * (y % 8) + 64 * (z % 8);
        solve[b * 16 + size_t(bit >> 5)] |= 1u << (bit & 31);
      }
  const std::vector<float> voxels(n_bricks * 729, 0.0f);
  IsoSkipGrid grid;
  grid.solve = solve.data();
  grid.voxels = voxels.data();
  grid.u16 = false;
  for (int a = 0; a < 3; ++a) grid.cells[a] = cells[a], grid.bricks[a] = bricks[a];
  grid.iso = 0.0f;

  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0), tiny(-2e-6, 2e-6);
  int checked = 0, stopped_late = 0;
  for (int round = 0; round < 400; ++round) {
    IsoSkipRays rays;
    glm::dvec3 q[kIsoSkipLanes], d[kIsoSkipLanes];
    for (int k = 0; k < kIsoSkipLanes; ++k) {
      // Through lattice edges along z: equal steps in x and y, nudged by about float's rounding.
      const double s = 0.3 + 0.4 * unit(rng);
      q[k] = glm::dvec3(0.5 + s, 0.5 + s + tiny(rng), 0.2 + 10 * unit(rng));
      d[k] = glm::normalize(glm::dvec3(1.0, 1.0 + tiny(rng), 0.2 * unit(rng)));
      // The lanes and the reference walk the same ray: the floats the lanes are given.
      rays.qx[k] = float(q[k].x), rays.qy[k] = float(q[k].y), rays.qz[k] = float(q[k].z);
      rays.dx[k] = float(d[k].x), rays.dy[k] = float(d[k].y), rays.dz[k] = float(d[k].z);
      q[k] = {rays.qx[k], rays.qy[k], rays.qz[k]};
      d[k] = {rays.dx[k], rays.dy[k], rays.dz[k]};
      rays.len[k] = 40.0f;
    }
    IsoSkipStops stops;
    iso_skip(grid, rays, &stops);
    for (int k = 0; k < kIsoSkipLanes; ++k) {
      double first_end = INFINITY;  // where the scalar walk leaves its first cell to solve
      walk_boxes(IndexRay(q[k], d[k]), 1, glm::ivec3(0), cells - 1, 0.0, double(rays.len[k]),
                 [&](const glm::ivec3& c, double t0, double t1) {
                   if (!(t1 > t0) || !to_solve(c)) return true;
                   first_end = t1;
                   return false;
                 });
      // Nothing is cleared here, so no side is ever carried: stops are `from` alone.
      ASSERT_EQ(stops.side[k], 0);
      ++checked;
      stopped_late += !(double(stops.from[k]) < first_end);
    }
  }
  EXPECT_EQ(checked, 400 * kIsoSkipLanes);
  EXPECT_EQ(stopped_late, 0);

  // Rays that never move in y, lying within a hair of the face between rows 1 and 2: the
  // scalar walk (given the ray in double) walks row 1, all cells to solve; the float the lanes
  // are given rounds onto the face and into row 2, where none are. No lane may claim past the
  // scalar walk's first cell.
  IsoSkipRays rays;
  glm::dvec3 q[kIsoSkipLanes], d[kIsoSkipLanes];
  for (int k = 0; k < kIsoSkipLanes; ++k) {
    q[k] = glm::dvec3(0.5 + 0.05 * k, 2.0 - 1e-9 * (k + 1), 3.4 + 0.1 * k);
    d[k] = glm::normalize(glm::dvec3(1.0, 0.0, 0.1 + 0.02 * k));
    rays.qx[k] = float(q[k].x), rays.qy[k] = float(q[k].y), rays.qz[k] = float(q[k].z);
    rays.dx[k] = float(d[k].x), rays.dy[k] = float(d[k].y), rays.dz[k] = float(d[k].z);
    ASSERT_EQ(rays.qy[k], 2.0f);
    ASSERT_EQ(rays.dy[k], 0.0f);
    rays.len[k] = 40.0f;
  }
  auto row_one = [](const glm::ivec3& c) { return c.y == 1; };
  std::fill(solve.begin(), solve.end(), 0u);
  for (int z = 0; z < cells.z; ++z)
    for (int x = 0; x < cells.x; ++x) {
      const size_t b =
          size_t(x / 8) + size_t(bricks.x) * (size_t(1 / 8) + size_t(bricks.y) * (z / 8));
      const int bit = x % 8 + 8 * 1 + 64 * (z % 8);
      solve[b * 16 + size_t(bit >> 5)] |= 1u << (bit & 31);
    }
  IsoSkipStops stops;
  iso_skip(grid, rays, &stops);
  for (int k = 0; k < kIsoSkipLanes; ++k) {
    double first_end = INFINITY;
    walk_boxes(IndexRay(q[k], d[k]), 1, glm::ivec3(0), cells - 1, 0.0, double(rays.len[k]),
               [&](const glm::ivec3& c, double t0, double t1) {
                 if (!(t1 > t0) || !row_one(c)) return true;
                 first_end = t1;
                 return false;
               });
    ASSERT_LT(first_end, INFINITY) << k;
    EXPECT_LT(double(stops.from[k]), first_end) << k;
  }
}

}  // namespace
}  // namespace vista

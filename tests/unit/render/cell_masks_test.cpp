// Per-cell isosurface and transfer-function masks change nothing but the time: their bits
// equal each cell's own corner test, and frames with and without them are identical on the
// multimodal demo; stale masks are not used.
#include "render/cell_masks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/rt/worker_pool.h"
#include "firmware-host/session/builtin_scenes.h"
#include "firmware-host/session/scene_loader.h"
#include "io/scene_file.h"
#include "tests/support/test_volumes.h"

namespace vista {
namespace {

// Calls f(brick, cell, lo, hi) for every cell of the volume with its corners' range.
template <class F>
void each_cell_range(const RenderVolume& vol, F&& f) {
  const glm::ivec3 dims = vol.geometry().dims;
  for (int k = 0; k + 1 < dims.z; ++k)
    for (int j = 0; j + 1 < dims.y; ++j)
      for (int i = 0; i + 1 < dims.x; ++i) {
        float c[8];
        vol.cell_corners(i, j, k, c);
        f(vol.bricks().index({i, j, k}), glm::ivec3(i, j, k), *std::min_element(c, c + 8),
          *std::max_element(c, c + 8));
      }
}

// The places of a partial brick past the volume's last cell hold no bits: words(b) is brick
// b's mask.
template <class Words>
void expect_no_bits_past_the_volume(const RenderVolume& vol, Words&& words) {
  const glm::ivec3 nb = vol.bricks().bricks, cells = vol.geometry().dims - 1;
  for (int bz = 0; bz < nb.z; ++bz)
    for (int by = 0; by < nb.y; ++by)
      for (int bx = 0; bx < nb.x; ++bx) {
        const glm::ivec3 first = glm::ivec3(bx, by, bz) * kBrickCells;
        const uint64_t* w = words(vol.bricks().index(first));
        for (int bit = 0; bit < 512; ++bit) {
          const glm::ivec3 cell = first + glm::ivec3(bit % 8, bit / 8 % 8, bit / 64);
          if (glm::all(glm::lessThan(cell, cells))) continue;
          ASSERT_FALSE(CellMasks::test(w, bit)) << "brick " << bx << "," << by << "," << bz;
        }
      }
}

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
  each_cell_range(vol, [&](size_t b, const glm::ivec3& cell, float lo, float hi) {
    const int bit = CellMasks::cell_bit(cell);
    for (size_t s = 0; s < isos.size(); ++s) {
      const bool want_solve = lo < isos[s] && hi >= isos[s];
      const bool want_inside = lo >= isos[s];
      ASSERT_EQ(CellMasks::test(m.solve(b, s), bit), want_solve)
          << cell.x << "," << cell.y << "," << cell.z;
      ASSERT_EQ(CellMasks::test(m.inside(b, s), bit), want_inside)
          << cell.x << "," << cell.y << "," << cell.z;
      solve += want_solve;
      inside += want_inside;
    }
  });
  EXPECT_GT(solve, 100);
  EXPECT_GT(inside, 100);
  for (size_t s = 0; s < isos.size(); ++s) {
    expect_no_bits_past_the_volume(vol, [&](size_t b) { return m.solve(b, s); });
    expect_no_bits_past_the_volume(vol, [&](size_t b) { return m.inside(b, s); });
  }
}

// A 16-bit volume's masks (its ranges read from the 16-bit block) equal those of its float
// copy, and NaN voxels are classified as the cells' ranges taken pairwise give them.
TEST(CellMasks, SixteenBitAndNaNVoxelsAreClassifiedAsEachCellWouldBe) {
  GridGeometry g;
  g.dims = {19, 10, 13};
  const size_t n = size_t(g.voxel_count());
  std::vector<uint16_t> u16(n);
  std::vector<float> as_float(n);
  for (size_t i = 0; i < n; ++i) as_float[i] = u16[i] = uint16_t((i * 7919u) % 7u);
  const RenderVolume a(ScalarVolume{g, u16}), b(g, as_float);
  ASSERT_TRUE(a.holds_u16());
  const std::vector<float> isos = {3.0f, 0.0f, 6.5f};
  const CellMasks ma = CellMasks::build(a, isos), mb = CellMasks::build(b, isos);
  const TransferFunction tf({{0, {1, 1, 1}, 0}, {2, {1, 1, 1}, 0}, {4, {1, 1, 1}, 1}}, "test");
  const TransferMasks ta = TransferMasks::build(a, tf), tb = TransferMasks::build(b, tf);
  const size_t bricks = a.bricks().lo.size();
  for (size_t k = 0; k < bricks; ++k) {
    for (size_t s = 0; s < isos.size(); ++s)
      for (int w = 0; w < 8; ++w) {
        ASSERT_EQ(ma.solve(k, s)[w], mb.solve(k, s)[w]) << "brick " << k;
        ASSERT_EQ(ma.inside(k, s)[w], mb.inside(k, s)[w]) << "brick " << k;
      }
    for (int w = 0; w < 8; ++w) ASSERT_EQ(ta.cells(k)[w], tb.cells(k)[w]) << "brick " << k;
  }
  // NaN voxels: each straddling brick's masks are its cells classified from their ranges taken
  // pairwise along x, then y, then z with std::min and std::max, as the scalar build took them.
  std::vector<float> with_nan = as_float;
  for (const glm::ivec3 v : {glm::ivec3(9, 4, 6), glm::ivec3(0, 0, 0), glm::ivec3(18, 9, 12),
                             glm::ivec3(7, 7, 7), glm::ivec3(8, 2, 11)})
    with_nan[size_t(b.offset(v.x, v.y, v.z))] = NAN;
  const RenderVolume c(g, with_nan);
  const CellMasks mc = CellMasks::build(c, {3.0f});
  int checked = 0;
  const glm::ivec3 nb = c.bricks().bricks;
  for (int bz = 0; bz < nb.z; ++bz)
    for (int by = 0; by < nb.y; ++by)
      for (int bx = 0; bx < nb.x; ++bx) {
        const glm::ivec3 first = glm::ivec3(bx, by, bz) * kBrickCells;
        const size_t k = c.bricks().index(first);
        if (side_without_solving(c.bricks().lo[k], c.bricks().hi[k], 3.0f) != 0) continue;
        float v[9][9][9], lx[9][9][8], hx[9][9][8], ly[9][8][8], hy[9][8][8];
        c.brick_block(bx, by, bz, &v[0][0][0]);
        for (int z = 0; z < 9; ++z)
          for (int y = 0; y < 9; ++y)
            for (int x = 0; x < 8; ++x) {
              lx[z][y][x] = std::min(v[z][y][x], v[z][y][x + 1]);
              hx[z][y][x] = std::max(v[z][y][x], v[z][y][x + 1]);
            }
        for (int z = 0; z < 9; ++z)
          for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) {
              ly[z][y][x] = std::min(lx[z][y][x], lx[z][y + 1][x]);
              hy[z][y][x] = std::max(hx[z][y][x], hx[z][y + 1][x]);
            }
        for (int z = 0; z < 8; ++z)
          for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) {
              const glm::ivec3 cell = first + glm::ivec3(x, y, z);
              if (!glm::all(glm::lessThan(cell, g.dims - 1))) continue;
              const float lo = std::min(ly[z][y][x], ly[z + 1][y][x]);
              const float hi = std::max(hy[z][y][x], hy[z + 1][y][x]);
              const int8_t side = side_without_solving(lo, hi, 3.0f);
              const int bit = CellMasks::cell_bit(cell);
              ASSERT_EQ(CellMasks::test(mc.solve(k, 0), bit), side == 0)
                  << cell.x << "," << cell.y << "," << cell.z;
              ASSERT_EQ(CellMasks::test(mc.inside(k, 0), bit), side > 0)
                  << cell.x << "," << cell.y << "," << cell.z;
              checked += std::isnan(lo) || std::isnan(hi);
            }
      }
  EXPECT_GT(checked, 0) << "no NaN range was classified";
}

// Every word two masks give for the same volume's bricks: solve, inside and the columns.
void expect_same_masks(const CellMasks& a, const CellMasks& b, size_t bricks, size_t surfaces,
                       const char* what) {
  for (size_t k = 0; k < bricks; ++k) {
    for (size_t s = 0; s < surfaces; ++s)
      for (int w = 0; w < 8; ++w) {
        ASSERT_EQ(a.solve(k, s)[w], b.solve(k, s)[w])
            << what << ": brick " << k << " surface " << s;
        ASSERT_EQ(a.inside(k, s)[w], b.inside(k, s)[w])
            << what << ": brick " << k << " surface " << s;
      }
    for (int axis = 0; axis < 3; ++axis)
      ASSERT_EQ(a.solve_columns(k, axis), b.solve_columns(k, axis)) << what << ": brick " << k;
  }
}

// A 16-bit volume is classified in whole numbers (v >= iso as v >= ceil(iso), a run's ends
// rounded inwards), its float copy from float ranges: the two agree at isovalues on, between,
// below and beyond the voxels' values, and at runs that hold no whole number or end past 65535.
TEST(CellMasks, SixteenBitMasksInWholeNumbersEqualTheFloatCopysAtAnyThreshold) {
  GridGeometry g;
  g.dims = {27, 18, 20};  // partial bricks on every axis
  const size_t n = size_t(g.voxel_count());
  std::vector<uint16_t> u16(n);
  std::vector<float> as_float(n);
  uint32_t x = 12345;
  for (size_t i = 0; i < n; ++i) {
    x = x * 1664525u + 1013904223u;
    // Plateaus at 1000, values either side of it, the two ends of the range, and noise.
    const uint32_t pick = (x >> 24) % 8;
    const uint16_t v = pick < 3    ? uint16_t(1000)
                       : pick < 5  ? uint16_t(995 + (x >> 8) % 11)
                       : pick == 5 ? uint16_t((x >> 12) % 2 ? 0 : 65535)
                                   : uint16_t(x >> 16);
    u16[i] = v;
    as_float[i] = float(v);
  }
  // A smooth region so that some bricks lie wholly on one side of 1000.
  for (int k = 0; k < 9; ++k)
    for (int j = 0; j < 9; ++j)
      for (int i = 0; i < 9; ++i) {
        const size_t at = size_t(i + g.dims.x * (j + g.dims.y * k));
        u16[at] = uint16_t(2000 + i);
        as_float[at] = float(u16[at]);
      }
  const RenderVolume a(ScalarVolume{g, u16}), b(g, as_float);
  ASSERT_TRUE(a.holds_u16());
  const size_t bricks = a.bricks().lo.size();
  const std::vector<float> isos = {1000.0f,  999.5f,   1000.0001f, 0.0f,      -3.0f,  65535.0f,
                                   65534.5f, 65535.5f, 70000.0f,   -INFINITY, 1e-30f, 0.5f};
  for (float iso : isos) {
    const CellMasks ma = CellMasks::build(a, {iso}), mb = CellMasks::build(b, {iso});
    expect_same_masks(ma, mb, bricks, 1, ("iso " + std::to_string(iso)).c_str());
  }
  const CellMasks many_a = CellMasks::build(a, isos), many_b = CellMasks::build(b, isos);
  expect_same_masks(many_a, many_b, bricks, isos.size(), "all isovalues at once");
  const std::vector<std::vector<TransferPoint>> tfs = {
      {{0, {1, 1, 1}, 0},
       {999.5f, {1, 1, 1}, 0},
       {1000.5f, {1, 1, 1}, 1},
       {1200, {1, 1, 1}, 0},
       {1300.2f, {1, 1, 1}, 0},
       {1301, {1, 1, 1}, 1}},
      {{-100, {1, 1, 1}, 1}, {1000, {1, 1, 1}, 0}, {1000.25f, {1, 1, 1}, 0}, {1001, {1, 1, 1}, 1}},
      {{60000, {1, 1, 1}, 1}, {65535, {1, 1, 1}, 0}, {70000, {1, 1, 1}, 0}},
      {{-5, {1, 1, 1}, 0}, {0.5f, {1, 1, 1}, 0}, {0.75f, {1, 1, 1}, 1}}};
  for (size_t t = 0; t < tfs.size(); ++t) {
    const TransferFunction tf(tfs[t], "test");
    const TransferMasks ta = TransferMasks::build(a, tf), tb = TransferMasks::build(b, tf);
    int shown = 0;
    for (size_t k = 0; k < bricks; ++k) {
      for (int w = 0; w < 8; ++w) {
        ASSERT_EQ(ta.cells(k)[w], tb.cells(k)[w]) << "transfer function " << t << ", brick " << k;
        shown += __builtin_popcountll(ta.cells(k)[w]);
      }
      ASSERT_EQ(ta.any(k), tb.any(k)) << "transfer function " << t << ", brick " << k;
    }
    EXPECT_GT(shown, 0) << "transfer function " << t;
  }
}

// An edit's rebuild in place, on a pool of any size, gives what a fresh build gives, whether it
// has more bricks to read than the masks held before or fewer.
TEST(CellMasks, RebuildsInPlaceEqualFreshBuildsOnAnyPool) {
  GridGeometry g;
  g.dims = {45, 37, 41};
  const glm::dvec3 c(20.3, 17.6, 19.2);
  std::vector<uint16_t> v;
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i)
        v.push_back(uint16_t(100.0 * glm::length(glm::dvec3(i, j, k) - c)));
  const RenderVolume vol(ScalarVolume{g, v});
  const size_t bricks = vol.bricks().lo.size();
  CellMasks masks;
  TransferMasks shown;
  int pool_size = 1;
  // A thin shell, a thick one (more bricks read), two surfaces, none, then a thin one again.
  for (const std::vector<float>& isos :
       std::vector<std::vector<float>>{{450.0f}, {450.0f, 1700.0f}, {1200.0f}, {}, {300.5f}}) {
    WorkerPool pool(pool_size);
    pool_size = pool_size % 3 + 1;
    masks.rebuild(vol, isos, &pool);
    ASSERT_TRUE(masks.matches(&vol, [&] {
      std::vector<IsoSurface> s;
      for (float iso : isos) s.push_back({iso, {1, 1, 1}, 1.0f});
      return s;
    }()));
    expect_same_masks(masks, CellMasks::build(vol, isos), bricks, isos.size(), "rebuilt");
    const float at = isos.empty() ? 800.0f : isos[0];
    const TransferFunction tf(
        {{0, {1, 1, 1}, 0}, {at - 50, {1, 1, 1}, 0}, {at, {1, 1, 1}, 1}, {at + 50, {1, 1, 1}, 0}},
        "test");
    shown.rebuild(vol, tf, &pool);
    const TransferMasks fresh = TransferMasks::build(vol, tf);
    for (size_t k = 0; k < bricks; ++k) {
      for (int w = 0; w < 8; ++w) ASSERT_EQ(shown.cells(k)[w], fresh.cells(k)[w]) << "brick " << k;
      ASSERT_EQ(shown.any(k), fresh.any(k)) << "brick " << k;
    }
  }
}

TEST(CellMasks, SolveColumnsAreTheProjectionsOfEverySurfacesSolveCells) {
  // Two spheres' shells on a grid that is not whole bricks: sparse cells to solve, so most
  // columns are clear and a wrong axis or bit order shows; whole and partial bricks far from
  // the shells lie wholly inside both.
  GridGeometry g;
  g.dims = {45, 37, 41};
  auto at = [](const glm::ivec3& c) {
    return std::to_string(c.x) + "," + std::to_string(c.y) + "," + std::to_string(c.z);
  };
  const glm::dvec3 c(13.3, 9.6, 12.2);
  std::vector<float> v;
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i) v.push_back(float(glm::length(glm::dvec3(i, j, k) - c)));
  const RenderVolume vol(g, v);
  const std::vector<float> isos = {4.5f, 9.0f};
  const CellMasks m = CellMasks::build(vol, isos);
  const glm::ivec3 nb = vol.bricks().bricks;
  std::vector<uint64_t> want(size_t(nb.x) * nb.y * nb.z * 3, 0);
  // Shown only around the inner shell: most bricks are transparent as a whole.
  const TransferFunction tf(
      {{0, {1, 1, 1}, 0}, {4.0f, {1, 1, 1}, 0}, {4.5f, {1, 1, 1}, 1}, {5.0f, {1, 1, 1}, 0}},
      "test");
  const TransferMasks shown = TransferMasks::build(vol, tf);
  each_cell_range(vol, [&](size_t b, const glm::ivec3& cell, float lo, float hi) {
    // Bricks wholly on one side are settled from their range: each cell's bits still equal
    // its own corner test.
    const int bit = CellMasks::cell_bit(cell);
    bool solve = false;
    for (size_t s = 0; s < isos.size(); ++s) {
      const bool want_solve = lo < isos[s] && hi >= isos[s];
      ASSERT_EQ(CellMasks::test(m.solve(b, s), bit), want_solve) << at(cell);
      ASSERT_EQ(CellMasks::test(m.inside(b, s), bit), lo >= isos[s]) << at(cell);
      solve = solve || want_solve;
    }
    ASSERT_EQ(CellMasks::test(shown.cells(b), bit), !tf.transparent_over(lo, hi)) << at(cell);
    if (!solve) return;
    const glm::ivec3 q = cell % kBrickCells;
    want[b * 3 + 0] |= uint64_t(1) << (q.y + 8 * q.z);
    want[b * 3 + 1] |= uint64_t(1) << (q.x + 8 * q.z);
    want[b * 3 + 2] |= uint64_t(1) << (q.x + 8 * q.y);
  });
  int set = 0, clear = 0;
  for (size_t b = 0; b < want.size() / 3; ++b)
    for (int axis = 0; axis < 3; ++axis) {
      ASSERT_EQ(m.solve_columns(b, axis), want[b * 3 + size_t(axis)])
          << "brick " << b << ", axis " << axis;
      const int bits = __builtin_popcountll(want[b * 3 + size_t(axis)]);
      set += bits;
      clear += 64 - bits;
    }
  EXPECT_GT(set, 200);
  EXPECT_GT(clear, 200);
}

TEST(TransferMasks, BitsAreEachCellsOwnTransparencyTest) {
  GridGeometry g;
  g.dims = {21, 11, 14};  // not whole bricks
  // Slow ramps that wrap, so cells have narrow ranges on either side of every run's ends.
  std::vector<float> v;
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i) v.push_back(float((i + 2 * j + 3 * k) % 25) * 10.0f);
  const RenderVolume vol(g, v);
  // Shown between 60 and 120 and above 200: ranges inside [0, 55] or [125, 195] are not.
  const TransferFunction tf({{0, {1, 1, 1}, 0},
                             {55, {1, 1, 1}, 0},
                             {90, {1, 1, 1}, 0.5f},
                             {125, {1, 1, 1}, 0},
                             {195, {1, 1, 1}, 0},
                             {230, {1, 1, 1}, 1}},
                            "test");
  const TransferMasks m = TransferMasks::build(vol, tf);
  int shown = 0, hidden = 0;
  std::vector<bool> any(size_t(vol.bricks().bricks.x) * vol.bricks().bricks.y *
                        vol.bricks().bricks.z);
  each_cell_range(vol, [&](size_t b, const glm::ivec3& cell, float lo, float hi) {
    const bool want = !((lo >= 0 && hi <= 55) || (lo >= 125 && hi <= 195));
    ASSERT_EQ(CellMasks::test(m.cells(b), CellMasks::cell_bit(cell)), want)
        << cell.x << "," << cell.y << "," << cell.z;
    if (want) any[b] = true;
    shown += want;
    hidden += !want;
  });
  for (size_t b = 0; b < any.size(); ++b) ASSERT_EQ(m.any(b), any[b]) << "brick " << b;
  expect_no_bits_past_the_volume(vol, [&](size_t b) { return m.cells(b); });
  EXPECT_GT(shown, 100);
  EXPECT_GT(hidden, 100);
}

// Each column's value is the largest corner of the brick's cells in it, found here cell by
// cell; a float volume is refused (the MIP walk compares them as whole numbers).
TEST(MipColumns, EachColumnIsItsCellsLargestCorner) {
  GridGeometry g;
  g.dims = {19, 10, 13};  // bricks cut short on every axis
  ScalarVolume sv;
  sv.geometry = g;
  std::vector<uint16_t> w(size_t(g.voxel_count()));
  for (size_t i = 0; i < w.size(); ++i) w[i] = uint16_t((i * 7919u) % 4099u);
  sv.voxels = w;
  const RenderVolume vol(sv);
  const MipColumns cols = MipColumns::build(vol);
  EXPECT_TRUE(cols.matches(&vol));
  const glm::ivec3 nb = vol.bricks().bricks;
  std::vector<int> want(size_t(nb.x) * nb.y * nb.z * 192, 0);
  each_cell_range(vol, [&](size_t b, const glm::ivec3& cell, float, float hi) {
    const glm::ivec3 c = cell % kBrickCells;
    const int at[3] = {c.y + 8 * c.z, c.x + 8 * c.z, c.x + 8 * c.y};
    for (int axis = 0; axis < 3; ++axis) {
      int& v = want[b * 192 + size_t(axis) * 64 + size_t(at[axis])];
      v = std::max(v, int(hi));
    }
  });
  int nonzero = 0;
  for (size_t b = 0; b < size_t(nb.x) * nb.y * nb.z; ++b)
    for (int axis = 0; axis < 3; ++axis)
      for (int i = 0; i < 64; ++i) {
        const int got = cols.along(b, axis)[i];
        ASSERT_EQ(got, want[b * 192 + size_t(axis) * 64 + size_t(i)])
            << "brick " << b << " axis " << axis << " column " << i;
        nonzero += got > 0;
      }
  EXPECT_GT(nonzero, 1000);
  const RenderVolume floats(g, std::vector<float>(size_t(g.voxel_count()), 1.0f));
  EXPECT_THROW(MipColumns::build(floats), InputError);
}

TEST(TransferMasks, StaleMasksAreNotUsed) {
  const GridGeometry g = test::cube_grid(10);
  test::IsoScene s(test::sampled_volume(g, [](const glm::dvec3& p) { return p.x; }), {});
  s.scene.mode = RenderMode::dvr;
  s.scene.opacity_cutoff = 1.0f;
  // Shown only at x >= 6: a ray along x meets 3 mm of it.
  s.scene.transfer_function =
      TransferFunction({{0, {1, 1, 1}, 0}, {5.5f, {1, 1, 1}, 0}, {6, {1, 1, 1}, 0.2f}}, "test");
  s.rebuild_masks();
  const Camera cam = perspective_camera({-20, 4.5, 4.5}, {4.5, 4.5, 4.5}, {0, 1, 0}, 30, 8, 8);
  RayCaster caster;
  caster.begin_frame(s.scene, cam);
  EXPECT_EQ(caster.variant(), RayCaster::Variant::anatomy_dvr);
  // Edited without a rebuild: now shown everywhere, which the old masks would hide.
  s.scene.transfer_function = TransferFunction({{0, {1, 1, 1}, 0.2f}, {9, {1, 1, 1}, 0.2f}}, "t");
  EXPECT_FALSE(s.transfer_masks->matches(s.volume.get(), s.scene.transfer_function));
  caster.begin_frame(s.scene, cam);
  EXPECT_EQ(caster.variant(), RayCaster::Variant::general);
  const Ray along{{-20, 4.5, 4.5}, {1, 0, 0}};
  EXPECT_NEAR(caster.cast(along).alpha, 1.0 - std::exp(-0.2 * 9.0), 1e-5);
  // Another volume with the same transfer function is not this one either.
  const RenderVolume other = test::sampled_volume(g, [](const glm::dvec3& p) { return p.x; });
  EXPECT_FALSE(s.transfer_masks->matches(&other, s.scene.transfer_function));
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
  r.set_specialised(false);  // the general walk, which reads the masks where they are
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
  // The same cubics solved, far fewer cells read, and no more segments walked (the rays' entry
  // bounds, narrowed to the cells a surface may cross, start some rays later).
  EXPECT_LE(masked.segments, plain.segments);
  EXPECT_EQ(masked.cubics_solved, plain.cubics_solved);
  EXPECT_LT(masked.cells_loaded * 2, plain.cells_loaded);
}

}  // namespace
}  // namespace vista

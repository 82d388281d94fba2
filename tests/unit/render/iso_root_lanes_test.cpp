// The stop cells' crossings solved in lanes equal ray_cubic_crossings' to the bit wherever the
// lanes say they solved one, on random cells and the hard ones (isovalues at corner values,
// grazing and tangent rays, two crossings, rays along axes and faces, a start on the surface,
// NaN and infinite corners), and the lanes solve most single crossings.
#include "render/iso_root_lanes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "render/cell_masks.h"
#include "render/simd_minmax.h"
#include "render/trilinear.h"

namespace vista {
namespace {

struct Cell {
  float c[8];
  glm::dvec3 p0, d;
  double len;
  int8_t side;
};

struct Tally {
  int single = 0;  // cells the scalar solver gives exactly one crossing
  int solved = 0;  // of those, the ones the lanes solved
};

// Solves 16 cells both ways and checks every lane the lanes claim.
void check_packet(const Cell* cells, int n, float iso, Tally* tally) {
  IsoRootCells in;
  for (int j = 0; j < kIsoSkipLanes; ++j) {
    in.len[j] = -1.0;
    if (j >= n) continue;
    const Cell& k = cells[j];
    for (int q = 0; q < 8; ++q) in.corner[q][j] = k.c[q];
    for (int a = 0; a < 3; ++a) {
      in.p0[a][j] = k.p0[a];
      in.d[a][j] = k.d[a];
    }
    in.len[j] = k.len;
    in.side[j] = k.side;
  }
  IsoRoots out;
  iso_first_roots(in, iso, &out);
  for (int j = 0; j < n; ++j) {
    const Cell& k = cells[j];
    float lo, hi;
    corner_range_scalar(k.c, &lo, &hi);
    int m = 0;
    double roots[kMaxCubicCrossings];
    int8_t side = k.side;
    RayCubic f;
    if (side_without_solving(lo, hi, iso) == 0) {
      f = trilinear_along_ray(k.c, k.p0, k.d);
      m = ray_cubic_crossings(f, iso, k.len, &side, roots,
                              crossing_tolerance(std::max(-lo, hi), iso));
    }
    if (m == 1) ++tally->single;
    if (out.solved[j] == 0.0) continue;
    ++tally->solved;
    ASSERT_EQ(m, 1) << "lane " << j << " claims a crossing the scalar solver does not give alone";
    EXPECT_EQ(std::memcmp(&roots[0], &out.s[j], sizeof(double)), 0)
        << "root " << out.s[j] << " against the scalar's " << roots[0] << " (lane " << j << ")";
    EXPECT_EQ(side, -k.side);
    EXPECT_EQ(out.rising[j] != 0.0, f.derivative(roots[0]) > 0.0);
  }
}

// Random cells of a kind: corners from `corner`, everything else uniform.
template <class Corner>
Tally random_cells(uint32_t seed, int packets, float iso, Corner&& corner) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0), sym(-1.0, 1.0);
  Tally tally;
  for (int p = 0; p < packets; ++p) {
    Cell cells[kIsoSkipLanes];
    for (Cell& k : cells) {
      for (float& v : k.c) v = corner(rng);
      k.p0 = {unit(rng), unit(rng), unit(rng)};
      k.d = glm::normalize(glm::dvec3(sym(rng), sym(rng), sym(rng)));
      // A ray along an axis or a face now and then.
      if (rng() % 8 == 0) k.d[int(rng() % 3)] = 0.0;
      if (rng() % 16 == 0) k.p0[int(rng() % 3)] = 0.0;
      k.len = unit(rng) * 1.7;
      // The side the walk carries in is mostly the one the cell starts on; now and then not
      // (a crossing at the entry face, within rounding).
      const bool up = rng() % 8 == 0 ? rng() % 2 == 0 : trilinear(k.c, k.p0) >= double(iso);
      k.side = up ? 1 : -1;
    }
    check_packet(cells, kIsoSkipLanes, iso, &tally);
  }
  return tally;
}

TEST(IsoRootLanes, SixteenBitCellsGiveTheScalarRootsToTheBit) {
  // CT-like whole numbers around a bone isovalue: most cells the scalar solves once are solved.
  const Tally t =
      random_cells(1, 4000, 1200.0f, [](std::mt19937& rng) { return float(800 + rng() % 800); });
  EXPECT_GT(t.single, 10000);
  EXPECT_GT(t.solved, t.single / 2);
}

TEST(IsoRootLanes, FloatCellsAtEveryScaleGiveTheScalarRoots) {
  for (const double scale : {1e-30, 1e-3, 1.0, 1e6, 1e30}) {
    const Tally t = random_cells(2, 1000, 0.0f, [&](std::mt19937& rng) {
      return float(scale * std::uniform_real_distribution<double>(-1.0, 1.0)(rng));
    });
    EXPECT_GT(t.solved, t.single / 2) << "scale " << scale;
  }
}

TEST(IsoRootLanes, IsovaluesAtCornerValuesGiveTheScalarRoots) {
  // Plateaus and corners at the isovalue: the side conventions decide, and must agree.
  const Tally t = random_cells(3, 2000, 1.0f, [](std::mt19937& rng) { return float(rng() % 3); });
  EXPECT_GT(t.single, 1000);
  EXPECT_GT(t.solved, 0);
}

TEST(IsoRootLanes, HardCellsAreSolvedAsTheScalarOrLeftToIt) {
  std::vector<Cell> cells;
  const float ramp[8] = {0, 1, 0, 1, 0, 1, 0, 1};  // f = x
  auto add = [&](const float(&c)[8], glm::dvec3 p0, glm::dvec3 d, double len, int8_t side) {
    Cell k;
    std::copy(c, c + 8, k.c);
    k.p0 = p0;
    k.d = d;
    k.len = len;
    k.side = side;
    cells.push_back(k);
  };
  // Along x through the plane x = 0.5, from either side; starting on it; ending on it.
  add(ramp, {0.0, 0.5, 0.5}, {1, 0, 0}, 1.0, -1);
  add(ramp, {1.0, 0.5, 0.5}, {-1, 0, 0}, 1.0, 1);
  add(ramp, {0.5, 0.5, 0.5}, {1, 0, 0}, 0.5, -1);
  add(ramp, {0.0, 0.5, 0.5}, {1, 0, 0}, 0.5, -1);
  // Grazing: nearly along the plane.
  add(ramp, {0.4999999, 0.0, 0.5}, glm::normalize(glm::dvec3(1e-9, 1, 0)), 1.0, -1);
  // Tangent to a saddle, and two crossings in one cell.
  const float saddle[8] = {1, 0, 0, 1, 1, 0, 0, 1};
  add(saddle, {0.0, 0.5, 0.5}, {1, 0, 0}, 1.0, 1);
  add(saddle, {0.0, 0.0, 0.5}, glm::normalize(glm::dvec3(1, 1, 0)), 1.414, 1);
  const float bump[8] = {0, 0, 0, 0, 0, 0, 0, 8};
  add(bump, {0.2, 0.9, 0.9}, {1, 0, 0}, 0.8, -1);
  // A side carried that the cell contradicts (a crossing at the entry face), and len 0.
  add(ramp, {0.7, 0.5, 0.5}, {1, 0, 0}, 0.3, -1);
  add(ramp, {0.2, 0.5, 0.5}, {1, 0, 0}, 0.0, -1);
  // NaN and infinite corners, a NaN direction.
  float nan_corner[8] = {0, 1, 0, 1, 0, 1, 0, 1};
  nan_corner[3] = NAN;
  add(nan_corner, {0.0, 0.5, 0.5}, {1, 0, 0}, 1.0, -1);
  float inf_corner[8] = {0, 1, 0, 1, 0, 1, 0, 1};
  inf_corner[5] = INFINITY;
  add(inf_corner, {0.0, 0.5, 0.5}, {1, 0, 0}, 1.0, -1);
  add(ramp, {0.0, 0.5, 0.5}, {NAN, 0, 0}, 1.0, -1);
  Tally t;
  for (size_t i = 0; i < cells.size(); i += kIsoSkipLanes)
    check_packet(cells.data() + i, int(std::min<size_t>(kIsoSkipLanes, cells.size() - i)), 0.5f,
                 &t);
  EXPECT_GT(t.solved, 2);  // the plain crossings at least
}

}  // namespace
}  // namespace vista

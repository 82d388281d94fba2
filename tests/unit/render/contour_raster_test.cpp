// Contour rasterisation: exact voxel counts for shapes with known answers, holes by the
// even-odd rule, slabs between contour planes, and contours that stray or degenerate.
#include "render/contour_raster.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vista {
namespace {

using Problem = ContourRasterReport::Problem;

LabelVolume grid(int nx, int ny, int nz) {
  LabelVolume l;
  l.geometry.dims = {nx, ny, nz};
  l.bits.assign(size_t(nx) * ny * nz, 0u);
  return l;
}

std::vector<glm::dvec3> rect(double x0, double y0, double x1, double y1, double z) {
  return {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
}

int count_slice(const LabelVolume& l, int k, int bit = 0) {
  int n = 0;
  const size_t plane = size_t(l.geometry.dims.x) * l.geometry.dims.y;
  for (size_t i = 0; i < plane; ++i) n += (l.bits[plane * size_t(k) + i] >> bit) & 1u;
  return n;
}

TEST(ContourRaster, SquareCoversExactlyTheVoxelCentresInside) {
  LabelVolume l = grid(12, 12, 3);
  const auto rep = rasterise_contours({rect(2.5, 2.5, 7.5, 7.5, 1.0)}, 0, l);
  EXPECT_EQ(count_slice(l, 1), 25);
  EXPECT_EQ(count_slice(l, 0) + count_slice(l, 2), 0);
  EXPECT_EQ(rep.voxels, 25u);
  EXPECT_EQ(rep.contours[0], Problem::none);
}

TEST(ContourRaster, HoleByTheEvenOddRuleWhateverTheWinding) {
  for (bool reverse : {false, true}) {
    LabelVolume l = grid(12, 12, 1);
    auto hole = rect(3.5, 3.5, 6.5, 6.5, 0.0);
    if (reverse) std::reverse(hole.begin(), hole.end());
    // And an island inside the hole.
    rasterise_contours({rect(0.5, 0.5, 9.5, 9.5, 0.0), hole, rect(4.5, 4.5, 5.5, 5.5, 0.0)}, 3, l);
    EXPECT_EQ(count_slice(l, 0, 3), 81 - 9 + 1);
  }
}

TEST(ContourRaster, VerticesOnScanLinesCountOnce) {
  // A diamond whose vertices lie on voxel rows: its area, 18, exactly.
  LabelVolume l = grid(11, 11, 1);
  rasterise_contours({{{5, 2, 0}, {8, 5, 0}, {5, 8, 0}, {2, 5, 0}}}, 0, l);
  EXPECT_EQ(count_slice(l, 0), 18);
}

TEST(ContourRaster, CircleAreaWithinTheBoundaryBand) {
  LabelVolume l = grid(64, 64, 1);
  std::vector<glm::dvec3> c;
  const double r = 20.0;
  for (int k = 0; k < 720; ++k) {
    const double a = 2 * M_PI * k / 720;
    c.push_back({31.7 + r * std::cos(a), 32.2 + r * std::sin(a), 0.0});
  }
  rasterise_contours({c}, 0, l);
  EXPECT_NEAR(count_slice(l, 0), M_PI * r * r, 2 * M_PI * r * 0.5);
}

TEST(ContourRaster, PlanesEveryThreeSlicesFillTheSlicesBetween) {
  LabelVolume l = grid(8, 8, 10);
  const auto rep = rasterise_contours(
      {rect(1.5, 1.5, 3.5, 3.5, 0), rect(1.5, 1.5, 5.5, 5.5, 3), rect(1.5, 1.5, 3.5, 3.5, 6)}, 0,
      l);
  // Plane 0 covers slices 0-1, plane 3 slices 2-4 (1.5 is the boundary: half-open), plane 6
  // slices 5-7 (its open side as thick as its other side); nothing beyond.
  const int want[10] = {4, 4, 16, 16, 16, 4, 4, 4, 0, 0};
  for (int k = 0; k < 10; ++k) EXPECT_EQ(count_slice(l, k), want[k]) << "slice " << k;
  EXPECT_EQ(rep.slices_filled, 8);
}

TEST(ContourRaster, ContourBetweenSlicesLandsOnTheNearest) {
  LabelVolume l = grid(8, 8, 5);
  rasterise_contours({rect(1.5, 1.5, 3.5, 3.5, 2.4)}, 0, l);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(count_slice(l, k), k == 2 ? 4 : 0) << k;
}

TEST(ContourRaster, PlacedThroughTheGridsOrientation) {
  // A grid rotated 90 degrees about z with 2 mm voxels: patient x runs along -j.
  LabelVolume l = grid(10, 10, 1);
  l.geometry.spacing = {2, 2, 2};
  l.geometry.direction = glm::dmat3(glm::dvec3(0, 1, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 0, 1));
  // Patient box x in [-7, -3], y in [3, 7]: index i = y / 2 in [1.5, 3.5], j = -x / 2 likewise.
  rasterise_contours({rect(-7, 3, -3, 7, 0)}, 0, l);
  EXPECT_EQ(count_slice(l, 0), 4);
  EXPECT_EQ(l.bits[2 + 10 * 2], 1u);
}

TEST(ContourRaster, StrayAndDegenerateContoursAreReported) {
  LabelVolume l = grid(8, 8, 4);
  const auto rep = rasterise_contours({rect(100, 100, 110, 110, 1),  // outside the grid
                                       rect(5.5, 5.5, 20, 20, 1),    // partly outside: clipped
                                       {{1, 1, 1}, {3, 3, 1}},       // two points: no area
                                       {{1, 1, 1}, {3, 1, 1}, {3, 3, NAN}},  // a NaN coordinate
                                       {{1, 1, 0}, {3, 1, 0}, {3, 3, 3}}},   // across slices
                                      0, l);
  EXPECT_EQ(rep.contours[0], Problem::outside_grid);
  EXPECT_EQ(rep.contours[1], Problem::partly_outside);
  EXPECT_EQ(rep.contours[2], Problem::degenerate);
  EXPECT_EQ(rep.contours[3], Problem::degenerate);
  EXPECT_EQ(rep.contours[4], Problem::not_on_slices);
  EXPECT_EQ(count_slice(l, 1), 4);  // voxels 6 and 7 in x and y
  // Huge coordinates do not overflow the scan-line arithmetic.
  LabelVolume m = grid(8, 8, 1);
  rasterise_contours({rect(-1e300, -1e300, 1e300, 1e300, 0)}, 0, m);
  EXPECT_EQ(count_slice(m, 0), 64);
}

TEST(ContourVolume, StackedSquaresWithAHoleAndTheirRasterisation) {
  // 10 x 10 mm squares with a 4 x 4 hole, every 2 mm from z = 0 to 10: six planes, each a 2 mm
  // slab, so (100 - 16) x 12 mm^3.
  std::vector<std::vector<glm::dvec3>> c;
  for (int z = 0; z <= 10; z += 2) {
    c.push_back(rect(0, 0, 10, 10, z));
    c.push_back(rect(3, 3, 7, 7, z));
  }
  EXPECT_NEAR(contour_volume_mm3(c, {0, 0, 1}, 2.0), 84.0 * 12.0, 1e-9);
  EXPECT_NEAR(contour_volume_mm3(c, {0, 0, -1}, 2.0), 84.0 * 12.0, 1e-9);  // either way up
  // On a 0.25 mm grid the rasterised voxels add up to the same volume.
  LabelVolume l = grid(48, 48, 56);
  l.geometry.spacing = {0.25, 0.25, 0.25};
  l.geometry.origin = {-0.5, -0.5, -1.0};
  const auto rep = rasterise_contours(c, 0, l);
  EXPECT_NEAR(double(rep.voxels) * 0.25 * 0.25 * 0.25, 84.0 * 12.0, 84.0 * 12.0 * 0.03);
  // One plane alone takes the thickness it is given.
  EXPECT_NEAR(contour_volume_mm3({rect(0, 0, 10, 10, 5)}, {0, 0, 1}, 3.0), 300.0, 1e-9);
}

}  // namespace
}  // namespace vista

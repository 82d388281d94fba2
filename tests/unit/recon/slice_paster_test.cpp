// Pasting frames into a grid: where pixels land, what each compounding keeps, the trilinear
// weights, masks, slabs, bricks, and weights that never saturate.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>
#include <numeric>

#include "core/error.h"
#include "firmware-host/recon/sequence_reconstruction.h"
#include "recon/frame_mask.h"
#include "recon/output_extent.h"
#include "recon/slice_paster.h"
#include "recon/voxel_nearest.h"

namespace vista::recon {
namespace {

GridGeometry grid(glm::ivec3 dims, double spacing = 1.0) {
  GridGeometry g;
  g.dims = dims;
  g.spacing = glm::dvec3(spacing);
  return g;
}

// A frame of w x h pixels whose pixel (x, y) lands at (x, y, z) * `px_mm` + offset.
glm::dmat4 plane(double px_mm, glm::dvec3 offset) {
  return glm::translate(glm::dmat4(1.0), offset) * glm::scale(glm::dmat4(1.0), glm::dvec3(px_mm));
}

float at(const ReconstructionVolume& v, int i, int j, int k, bool weight = false) {
  const glm::ivec3 d = v.grid().dims;
  const size_t o = size_t(i) + size_t(d.x) * (size_t(j) + size_t(d.y) * size_t(k));
  return weight ? v.weights()[o] : v.values()[o];
}

TEST(SlicePaster, NearestPutsEachPixelInItsVoxel) {
  ReconstructionVolume v(grid({8, 8, 8}), Interpolation::nearest, Compounding::mean);
  std::vector<uint8_t> px(4 * 4);
  std::iota(px.begin(), px.end(), uint8_t(10));
  const FrameMask mask(4, 4);
  // 1 mm pixels at z = 2.4 (rounds to slice 2), shifted by (1, 2).
  const PasteCounts n = v.paste(px.data(), 4, mask, plane(1.0, {1, 2, 2.4}));
  v.end_frame();
  EXPECT_EQ(n.inserted, 16u);
  EXPECT_EQ(n.outside, 0u);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      EXPECT_EQ(at(v, 1 + x, 2 + y, 2), float(10 + y * 4 + x));
      EXPECT_EQ(at(v, 1 + x, 2 + y, 2, true), 1.0f);
    }
  EXPECT_EQ(at(v, 0, 0, 2), 0.0f);
  EXPECT_EQ(at(v, 1, 2, 3, true), 0.0f);
}

TEST(SlicePaster, CompoundingMeanMaximumLatest) {
  const FrameMask mask(1, 1);
  const uint8_t values[3] = {40, 100, 10};
  for (Compounding c : {Compounding::mean, Compounding::maximum, Compounding::latest}) {
    ReconstructionVolume v(grid({4, 4, 4}), Interpolation::nearest, c);
    for (uint8_t x : values) {
      v.paste(&x, 1, mask, plane(1.0, {1, 1, 1}));
      v.end_frame();
    }
    const float expected = c == Compounding::mean      ? 50.0f
                           : c == Compounding::maximum ? 100.0f
                                                       : 10.0f;
    EXPECT_FLOAT_EQ(at(v, 1, 1, 1), expected) << compounding_name(c);
    EXPECT_EQ(at(v, 1, 1, 1, true), c == Compounding::latest ? 1.0f : 3.0f);
  }
}

TEST(SlicePaster, LatestAveragesThePixelsOfTheNewestFrameOnly) {
  // Two 0.25 mm pixels land in one voxel per frame: the newest frame's two are averaged.
  ReconstructionVolume v(grid({4, 4, 4}), Interpolation::nearest, Compounding::latest);
  const FrameMask mask(2, 1);
  const uint8_t a[2] = {200, 100}, b[2] = {30, 50};
  v.paste(a, 2, mask, plane(0.25, {1, 1, 1}));
  v.end_frame();
  v.paste(b, 2, mask, plane(0.25, {1, 1, 1}));
  v.end_frame();
  EXPECT_FLOAT_EQ(at(v, 1, 1, 1), 40.0f);
  EXPECT_FLOAT_EQ(at(v, 1, 1, 1, true), 2.0f);
}

TEST(SlicePaster, LinearSplitsAPixelOverItsEightVoxels) {
  ReconstructionVolume v(grid({4, 4, 4}), Interpolation::linear, Compounding::mean);
  const uint8_t x = 80;
  // One pixel at (1.25, 1.5, 1.75): weights are products of (0.75|0.25)(0.5|0.5)(0.25|0.75).
  v.paste(&x, 1, FrameMask(1, 1), plane(1.0, {1.25, 1.5, 1.75}));
  v.end_frame();
  double total = 0;
  for (int c = 0; c < 8; ++c) {
    const double w = ((c & 1) ? 0.25 : 0.75) * 0.5 * ((c & 4) ? 0.75 : 0.25);
    const float got = at(v, 1 + (c & 1), 1 + ((c >> 1) & 1), 1 + (c >> 2), true);
    EXPECT_NEAR(got, w, 1e-7);
    EXPECT_EQ(at(v, 1 + (c & 1), 1 + ((c >> 1) & 1), 1 + (c >> 2)), 80.0f);
    total += got;
  }
  EXPECT_NEAR(total, 1.0, 1e-6);
}

TEST(SlicePaster, PixelsOutsideTheGridAreCountedNotWritten) {
  ReconstructionVolume v(grid({4, 4, 4}), Interpolation::nearest, Compounding::mean);
  std::vector<uint8_t> px(10 * 2, 7);
  const PasteCounts n = v.paste(px.data(), 10, FrameMask(10, 2), plane(1.0, {0, 0, 0}));
  EXPECT_EQ(n.inserted, 8u);  // x 0..3 of both rows
  EXPECT_EQ(n.outside, 12u);
  float sum = 0;
  for (int64_t i = 0; i < v.grid().voxel_count(); ++i) sum += v.weights()[i];
  EXPECT_EQ(sum, 8.0f);
}

TEST(SlicePaster, NonFiniteTransformsWriteNothing) {
  ReconstructionVolume v(grid({4, 4, 4}), Interpolation::linear, Compounding::mean);
  glm::dmat4 m(1.0);
  m[3][0] = std::nan("");
  const uint8_t x = 9;
  const PasteCounts n = v.paste(&x, 1, FrameMask(1, 1), m);
  EXPECT_EQ(n.inserted, 0u);
  EXPECT_EQ(n.outside, 1u);
}

TEST(SlicePaster, ClipRectangleAndFanKeepOnlyTheirPixels) {
  const FrameMask clip(10, 10, {{2, 3}, {4, 5}});
  EXPECT_EQ(clip.inside_count(), 20u);
  EXPECT_TRUE(clip.inside(2, 3));
  EXPECT_TRUE(clip.inside(5, 7));
  EXPECT_FALSE(clip.inside(6, 7));
  EXPECT_FALSE(clip.inside(5, 8));
  EXPECT_EQ(clip.clip_min(), glm::ivec2(2, 3));
  EXPECT_EQ(clip.clip_max(), glm::ivec2(5, 7));
  EXPECT_THROW(FrameMask(10, 10, {{20, 0}, {5, 5}}), InputError);
  // A 90-degree fan (+-45) with its apex at (50, 0), radii 10 to 40 pixels.
  FanSector fan;
  fan.enabled = true;
  fan.angles_deg = {-45.0, 45.0};
  fan.origin_px = {50.0, 0.0};
  fan.radius_start_px = 10.0;
  fan.radius_stop_px = 40.0;
  const FrameMask m(100, 100, {}, fan);
  EXPECT_TRUE(m.inside(50, 20));
  EXPECT_FALSE(m.inside(50, 5));   // inside the start radius
  EXPECT_FALSE(m.inside(50, 45));  // beyond the stop radius
  EXPECT_TRUE(m.inside(64, 15));   // just inside the 45 degree line
  EXPECT_FALSE(m.inside(66, 15));  // just outside it
  EXPECT_FALSE(m.inside(36, 10));  // the other side: |dx| 14 > dy 10
  // The area is the annulus quarter: pi (40^2 - 10^2) / 4, within the pixel staircase.
  EXPECT_NEAR(double(m.inside_count()), M_PI * (1600 - 100) / 4, 40.0);
}

TEST(SlicePaster, BandsPastedByThreadsAddUpToOnePaste) {
  const GridGeometry g = grid({40, 40, 33}, 0.5);
  std::vector<uint8_t> px(128 * 128);
  for (size_t i = 0; i < px.size(); ++i) px[i] = uint8_t(i * 37 % 251);
  const FrameMask mask(128, 128);
  // An oblique frame.
  const glm::dmat4 T = glm::translate(glm::dmat4(1.0), {1, 1, 1}) *
                       glm::rotate(glm::dmat4(1.0), 0.7, glm::normalize(glm::dvec3(1, 1, 0))) *
                       glm::scale(glm::dmat4(1.0), glm::dvec3(0.15));
  for (Interpolation in : {Interpolation::nearest, Interpolation::linear})
    for (int threads : {2, 3}) {
      ReconstructionVolume one(g, in, Compounding::mean), bands(g, in, Compounding::mean);
      EXPECT_EQ(bands.rows_apart_for_threads(T), int(std::ceil(2 * std::sqrt(3.0) / 0.3)) + 1);
      const PasteCounts a = one.paste(px.data(), 128, mask, T);
      one.end_frame();
      const PasteCounts b = paste_frame(bands, px.data(), 128, mask, T, threads);
      EXPECT_EQ(a.inserted, b.inserted) << interpolation_name(in);
      EXPECT_EQ(a.outside, b.outside);
      EXPECT_GT(a.inserted, 5000u);
      // The same contributions, summed in another order where bands meet: equal to rounding.
      for (int64_t i = 0; i < g.voxel_count(); ++i) {
        ASSERT_NEAR(one.weights()[i], bands.weights()[i], 1e-5) << i;
        ASSERT_NEAR(one.values()[i], bands.values()[i], 1e-3) << i;
      }
      EXPECT_EQ(one.brick_stamps(), bands.brick_stamps());
    }
}

TEST(SlicePaster, OnlyTheBricksAFrameWroteAreStamped) {
  ReconstructionVolume v(grid({33, 33, 33}), Interpolation::nearest, Compounding::mean);
  EXPECT_EQ(v.bricks(), glm::ivec3(4));
  const uint8_t x = 1;
  v.paste(&x, 1, FrameMask(1, 1), plane(1.0, {20, 3, 9}));  // brick (2, 0, 1)
  v.end_frame();
  v.paste(&x, 1, FrameMask(1, 1), plane(1.0, {32, 32, 32}));  // the last voxel: brick (3, 3, 3)
  v.end_frame();
  const auto& s = v.brick_stamps();
  for (size_t b = 0; b < s.size(); ++b) {
    const uint64_t expected = b == 2 + 4 * (0 + 4 * 1) ? 1 : b == 63 ? 2 : 0;
    EXPECT_EQ(s[b], expected) << b;
  }
}

TEST(SlicePaster, WeightsKeepCountingWhereSixteenBitCountersSaturate) {
  // 70 000 contributions to one voxel (a probe held still for a minute): PLUS's 16-bit
  // accumulator stops at 65535; the mean here stays the true mean of the values pasted.
  ReconstructionVolume v(grid({2, 2, 2}), Interpolation::nearest, Compounding::mean);
  const FrameMask mask(1, 1);
  double sum = 0;
  for (int n = 0; n < 70000; ++n) {
    const uint8_t x = uint8_t(n % 2 ? 200 : 100);
    sum += x;
    v.paste(&x, 1, mask, plane(1.0, {0, 0, 0}));
  }
  EXPECT_EQ(at(v, 0, 0, 0, true), 70000.0f);
  EXPECT_NEAR(at(v, 0, 0, 0), sum / 70000.0, 0.01);
}

TEST(OutputExtent, BoxOfTheClipCornersRoundedUpToWholeVoxels) {
  const FrameMask mask(11, 21, {{1, 1}, {10, 20}});  // pixels 1..10 x 1..20
  const glm::dmat4 frames[2] = {plane(0.1, {0, 0, 0}), plane(0.1, {0, 0, 3.3})};
  const GridGeometry g = output_extent(frames, mask, glm::dvec3(0.5));
  EXPECT_NEAR(g.origin.x, 0.1, 1e-12);
  EXPECT_NEAR(g.origin.y, 0.1, 1e-12);
  EXPECT_NEAR(g.origin.z, 0.0, 1e-12);
  // Sizes 0.9, 1.9, 3.3 mm: ceil(size / 0.5) + 1 voxels.
  EXPECT_EQ(g.dims, glm::ivec3(3, 5, 8));
  EXPECT_THROW(output_extent({}, mask, glm::dvec3(0.5)), InputError);
  EXPECT_THROW(output_extent(frames, mask, glm::dvec3(1e-4)), InputError);  // too many voxels
}

TEST(VoxelNearest, VoxelsTakeTheBilinearValueOfTheNearestFrameWithinReach) {
  // Frame A at z = 2 and frame B at z = 5, 0.5 mm pixels of a ramp 10 + 4x + 2y (in pixels).
  std::vector<uint8_t> a(20 * 20), b(20 * 20, 200);
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) a[size_t(y * 20 + x)] = uint8_t(10 + 4 * x + 2 * y);
  const FrameImage frames[2] = {{a.data(), 20, plane(0.5, {0.0, 0.0, 2.0})},
                                {b.data(), 20, plane(0.5, {0.0, 0.0, 5.0})}};
  std::vector<float> v, w;
  const GridGeometry g = grid({8, 8, 8});
  voxel_nearest(g, frames, FrameMask(20, 20), 0.6, &v, &w);
  auto at = [&](const std::vector<float>& f, int i, int j, int k) {
    return f[size_t(i + 8 * (j + 8 * k))];
  };
  // Voxel (3, 4, 2) lies at pixel (6, 8) of A: 10 + 24 + 16.
  EXPECT_FLOAT_EQ(at(v, 3, 4, 2), 50.0f);
  EXPECT_EQ(at(w, 3, 4, 2), 1.0f);
  EXPECT_FLOAT_EQ(at(v, 3, 4, 5), 200.0f);  // B
  EXPECT_EQ(at(w, 3, 4, 3), 0.0f);          // 1 mm from A, 2 from B: beyond 0.6
  EXPECT_EQ(at(w, 7, 7, 2), 1.0f);          // pixel (14, 14), inside
  // Beyond the frame's last pixel centre (x > 19 * 0.5 mm): nothing to interpolate.
  const GridGeometry wide = grid({12, 4, 4});
  voxel_nearest(wide, frames, FrameMask(20, 20), 0.6, &v, &w);
  EXPECT_EQ(w[size_t(10 + 12 * (1 + 4 * 2))], 0.0f);
  EXPECT_EQ(w[size_t(9 + 12 * (1 + 4 * 2))], 1.0f);
}

}  // namespace
}  // namespace vista::recon

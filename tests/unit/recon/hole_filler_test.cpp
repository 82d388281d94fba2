// Hole filling: kernels on fields whose missing values are known (linear ramps), reach and
// ratio limits, and incremental filling frame by frame equal to one pass at the end.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "core/error.h"
#include "recon/hole_filler.h"

namespace vista::recon {
namespace {

GridGeometry grid(glm::ivec3 dims) {
  GridGeometry g;
  g.dims = dims;
  return g;
}

double ramp(int i, int j, int k) {
  return 10.0 + 2.0 * i + 3.0 * j + 5.0 * k;
}

// A nearest-pasted volume holding ramp() everywhere except where `hole` says.
template <class Hole>
ReconstructionVolume ramp_volume(glm::ivec3 dims, Hole hole) {
  ReconstructionVolume v(grid(dims), Interpolation::nearest, Compounding::mean);
  const FrameMask one(1, 1);
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) {
        if (hole(i, j, k)) continue;
        const uint8_t x = uint8_t(ramp(i, j, k));
        v.paste(&x, 1, one, glm::translate(glm::dmat4(1.0), glm::dvec3(i, j, k)));
      }
  v.end_frame();
  return v;
}

float value(const ReconstructionVolume& v, int i, int j, int k) {
  const glm::ivec3 d = v.grid().dims;
  return v.values()[size_t(i) + size_t(d.x) * (size_t(j) + size_t(d.y) * size_t(k))];
}

TEST(HoleFiller, SymmetricKernelsRecoverALinearFieldExactly) {
  // One missing voxel amid a ramp: every symmetric kernel's mean is the ramp's value there.
  for (HoleKernel kernel :
       {HoleKernel::nearest, HoleKernel::gaussian, HoleKernel::gaussian_accumulation,
        HoleKernel::inverse_distance, HoleKernel::stick}) {
    ReconstructionVolume v =
        ramp_volume({9, 9, 9}, [](int i, int j, int k) { return i == 4 && j == 4 && k == 4; });
    HoleFillingStep s;
    s.kernel = kernel;
    s.size = 5;
    HoleFiller f(v.grid(), {s});
    const HoleCounts c = f.fill_all(v);
    EXPECT_EQ(c.examined, 1u) << hole_kernel_name(kernel);
    EXPECT_EQ(c.filled, 1u);
    EXPECT_NEAR(value(v, 4, 4, 4), ramp(4, 4, 4), 1e-4) << hole_kernel_name(kernel);
  }
}

TEST(HoleFiller, SticksBridgeAGapLinearlyAndStopAtTheirLimit) {
  // A slab of missing voxels k = 3..6 (4 thick): sticks along z span 5 voxels.
  auto slab = [](int, int, int k) { return k >= 3 && k <= 6; };
  ReconstructionVolume v = ramp_volume({6, 6, 12}, slab);
  HoleFillingStep s;
  s.kernel = HoleKernel::stick;
  s.stick_length = 5;
  HoleFiller f(v.grid(), {s});
  const HoleCounts c = f.fill_all(v);
  EXPECT_EQ(c.examined, 6u * 6u * 4u);
  EXPECT_EQ(c.filled, c.examined);
  for (int k = 3; k <= 6; ++k) EXPECT_NEAR(value(v, 2, 3, k), ramp(2, 3, k), 1e-4) << k;
  // Too short a stick fills nothing; a 3x3x3 Gaussian reaches only the slab's outer layers.
  ReconstructionVolume w = ramp_volume({6, 6, 12}, slab);
  s.stick_length = 4;
  EXPECT_EQ(HoleFiller(w.grid(), {s}).fill_all(w).filled, 0u);
  HoleFillingStep g;
  g.kernel = HoleKernel::gaussian;
  g.size = 3;
  ReconstructionVolume u = ramp_volume({6, 6, 12}, slab);
  const HoleCounts gc = HoleFiller(u.grid(), {g}).fill_all(u);
  EXPECT_EQ(gc.filled, 2u * 4u * 4u);  // layers 3 and 6, away from the x and y faces
  EXPECT_EQ(value(u, 2, 2, 4), 0.0f);
}

TEST(HoleFiller, KernelsAreTriedInOrderAndTheRatioIsHonoured) {
  // Half the cube known: a ratio of 0.9 refuses, so the next step (stick) fills.
  auto holes = [](int i, int, int) { return i % 2 == 1; };
  ReconstructionVolume v = ramp_volume({9, 9, 9}, holes);
  HoleFillingStep strict;
  strict.kernel = HoleKernel::gaussian;
  strict.min_known_ratio = 0.9;
  HoleFiller only_strict(v.grid(), {strict});
  EXPECT_EQ(only_strict.fill_all(v).filled, 0u);
  HoleFillingStep stick;
  stick.kernel = HoleKernel::stick;
  stick.stick_length = 2;
  HoleFiller both(v.grid(), {strict, stick});
  const HoleCounts c = both.fill_all(v);
  EXPECT_EQ(c.filled, c.examined);
  EXPECT_NEAR(value(v, 3, 0, 8), ramp(3, 0, 8), 1e-4);
  EXPECT_THROW(HoleFiller(v.grid(), {HoleFillingStep{HoleKernel::gaussian, 4}}), InputError);
}

TEST(HoleFiller, FillingAsFramesArriveEqualsOnePassAtTheEnd) {
  // Oblique frames a few voxels apart: holes between them, filled after every frame.
  GridGeometry g = grid({40, 40, 40});
  std::vector<uint8_t> px(60 * 60);
  for (size_t i = 0; i < px.size(); ++i) px[i] = uint8_t(i * 13 % 200 + 20);
  const FrameMask mask(60, 60);
  HoleFillingStep gauss;
  gauss.kernel = HoleKernel::gaussian;
  gauss.size = 5;
  gauss.stdev = 1.5;
  HoleFillingStep stick;
  stick.kernel = HoleKernel::stick;
  stick.stick_length = 9;
  for (Interpolation in : {Interpolation::nearest, Interpolation::linear}) {
    ReconstructionVolume live(g, in, Compounding::mean), batch(g, in, Compounding::mean),
        pieces(g, in, Compounding::mean);
    HoleFiller live_fill(g, {gauss, stick}), batch_fill(g, {gauss, stick}),
        piece_fill(g, {gauss, stick});
    uint64_t refilled = 0;
    for (int f = 0; f < 8; ++f) {
      const glm::dmat4 T = glm::translate(glm::dmat4(1.0), {2.0, 2.0, 4.0 + 4.3 * f}) *
                           glm::rotate(glm::dmat4(1.0), 0.3, glm::dvec3(1, 0, 0)) *
                           glm::scale(glm::dmat4(1.0), glm::dvec3(0.6));
      const uint64_t since = live.generation();
      live.paste(px.data(), 60, mask, T);
      live.end_frame();
      live_fill.fill_changed(live, since);
      refilled += live_fill.refilled_bricks().size();
      batch.paste(px.data(), 60, mask, T);
      batch.end_frame();
      // A few bricks between frames, as the live stage does when frames come quickly.
      pieces.paste(px.data(), 60, mask, T);
      pieces.end_frame();
      piece_fill.queue_changed(pieces, since);
      piece_fill.fill_queued(pieces, 7);
    }
    EXPECT_GT(piece_fill.queued(), 0u);
    while (piece_fill.queued()) piece_fill.fill_queued(pieces, 7);
    const HoleCounts c = batch_fill.fill_all(batch);
    EXPECT_GT(c.filled, 1000u);
    EXPECT_LT(refilled, 8u * 125u);  // not every brick every frame
    for (int64_t i = 0; i < g.voxel_count(); ++i) {
      ASSERT_EQ(live.values()[i], batch.values()[i]) << interpolation_name(in) << " voxel " << i;
      ASSERT_EQ(pieces.values()[i], batch.values()[i]) << interpolation_name(in) << " voxel " << i;
    }
  }
}

}  // namespace
}  // namespace vista::recon

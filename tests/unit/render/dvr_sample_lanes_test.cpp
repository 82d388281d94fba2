// DVR samples taken in SIMD lanes against dvr_sample, the scalar walk's, bit for bit.
#include "render/dvr_sample_lanes.h"

#include <gtest/gtest.h>

#include <bit>
#include <random>

#include "render/ray_compositing.h"

namespace vista {
namespace {

uint32_t bits(float v) {
  return std::bit_cast<uint32_t>(v);
}

// A 16-bit CT-like volume (smooth, with values below, inside and above the transfer
// function's points) or its float twin with fractions and negative values.
RenderVolume test_volume(bool u16, std::mt19937& rng) {
  GridGeometry g;
  g.dims = {21, 18, 13};  // not whole bricks: clamped cells on the last bricks' faces
  g.spacing = {0.9, 1.1, 2.0};
  std::uniform_real_distribution<double> noise(-150.0, 150.0);
  ScalarVolume v;
  v.geometry = g;
  std::vector<float> f(size_t(g.voxel_count()));
  size_t n = 0;
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i)
        f[n++] = float(1200.0 + 1100.0 * std::sin(0.4 * i) * std::cos(0.3 * j + 0.5 * k) +
                       noise(rng) + (u16 ? 0.0 : -0.375));
  if (!u16) return RenderVolume(g, std::span<const float>(f));
  std::vector<uint16_t> w(f.size());
  for (size_t q = 0; q < f.size(); ++q) w[q] = uint16_t(std::clamp(f[q], 0.0f, 65535.0f));
  v.voxels = std::move(w);
  return RenderVolume(v);
}

TEST(DvrSampleLanes, GiveTheScalarSamplesToTheBit) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int compared = 0, lit = 0, clamped = 0;
  for (const bool u16 : {true, false}) {
    const RenderVolume grid = test_volume(u16, rng);
    ASSERT_EQ(grid.holds_u16(), u16);
    const NormalVolume normals = NormalVolume::compute(grid);
    RenderScene s;
    s.anatomy = &grid;
    s.anatomy_normals = &normals;
    s.transfer_function = TransferFunction({{300.0f, {0.95f, 0.78f, 0.66f}, 0.0f},
                                            {800.0f, {0.95f, 0.78f, 0.66f}, 0.36f},
                                            {1000.0f, {0.95f, 0.78f, 0.66f}, 0.0f},
                                            {1500.0f, {1.0f, 0.94f, 0.84f}, 0.6f},
                                            {2000.0f, {1.0f, 0.5f, 0.84f}, 1.9f}},
                                           "test");
    s.lighting.ambient = 0.1;
    s.lighting.diffuse = 0.7;
    s.lighting.specular = 0.2;
    s.lighting.shininess = 10.0;
    s.lighting.lights = {{glm::normalize(glm::dvec3(0.3, -0.5, 0.8)), 1.0}};
    ShadingTable table;
    table.rebuild(s.lighting, glm::normalize(glm::dvec3(-0.2, 0.6, 0.77)));
    const glm::ivec3 cells = grid.geometry().dims - 1, bricks = grid.bricks().bricks;
    for (const RenderMode mode : {RenderMode::dvr_shaded, RenderMode::dvr}) {
      s.mode = mode;
      const DvrSampleSource source{&grid, &s.transfer_function,
                                   mode == RenderMode::dvr_shaded ? &normals : nullptr, &table};
      for (int trial = 0; trial < 3000; ++trial) {
        glm::dvec3 dir(u(rng), u(rng), u(rng));
        if (trial % 5 == 0) dir[trial % 3] = 0.0;  // along a face
        if (glm::length(dir) == 0.0) dir.x = 1.0;
        dir = glm::normalize(dir) * (0.5 + std::abs(u(rng)));
        DvrStepRun run{};
        for (int a = 0; a < 3; ++a) {
          run.o[a] = 0.5 * cells[a] * (1.0 + u(rng)) - 12.0 * dir[a];
          run.d[a] = dir[a];
        }
        run.t_in = 2.0 * u(rng);
        run.h = trial % 7 == 0 ? 0.1 : 0.3 + std::abs(u(rng));
        run.t_out = 12.0 + 20.0 * std::abs(u(rng));
        const cast_detail::DvrSteps steps{run.t_in, run.t_out, run.h};
        // Up to a batch of steps, each in the cell under its middle clamped into some brick
        // (a step just outside its brick, as on a face, gets the clamped cell).
        const int n = 1 + trial % kDvrSampleBatch;
        DvrQueuedStep queue[kDvrSampleBatch];
        for (int j = 0; j < n; ++j) {
          const double k = std::floor(30.0 * std::abs(u(rng)));
          const glm::dvec3 o(run.o[0], run.o[1], run.o[2]);
          const glm::dvec3 p = o + dir * steps.mid(k);
          glm::ivec3 bb =
              glm::clamp(glm::ivec3(glm::floor(p)) / kBrickCells, glm::ivec3(0), bricks - 1);
          if (trial % 3 == 0) bb = glm::ivec3(trial % bricks.x, 0, bricks.z - 1);
          const glm::ivec3 lo = bb * kBrickCells, hi = glm::min(lo + (kBrickCells - 1), cells - 1);
          const glm::ivec3 cell = glm::clamp(glm::ivec3(glm::floor(p)), lo, hi);
          queue[j] = {k, {cell.x, cell.y, cell.z}};
        }
        DvrSampleBatch batch;
        sample_dvr_steps(source, run, queue, n, &batch);
        for (int j = 0; j < n; ++j) {
          const glm::ivec3 cell(queue[j].cell[0], queue[j].cell[1], queue[j].cell[2]);
          const glm::dvec3 o(run.o[0], run.o[1], run.o[2]);
          const glm::dvec3 p = o + dir * steps.mid(queue[j].k);
          float c[8];
          grid.cell_corners(cell.x, cell.y, cell.z, c);
          const glm::dvec3 local = p - glm::dvec3(cell);
          const cast_detail::DvrSample want =
              cast_detail::dvr_sample(s, table, c, cell, local, dir);
          ASSERT_EQ(bits(batch.extinction[j]), bits(want.extinction)) << "trial " << trial;
          ASSERT_EQ(bits(batch.r[j]), bits(want.color.r)) << "trial " << trial;
          ASSERT_EQ(bits(batch.g[j]), bits(want.color.g)) << "trial " << trial;
          ASSERT_EQ(bits(batch.b[j]), bits(want.color.b)) << "trial " << trial;
          ++compared;
          lit += mode == RenderMode::dvr_shaded && want.extinction > 0.0f;
          clamped += glm::any(glm::lessThan(local, glm::dvec3(0.0))) ||
                     glm::any(glm::greaterThan(local, glm::dvec3(1.0)));
        }
      }
    }
  }
  EXPECT_GT(compared, 50000);
  EXPECT_GT(lit, 10000);     // shading took part
  EXPECT_GT(clamped, 1000);  // and local coordinates outside the cell were clamped
}

}  // namespace
}  // namespace vista

// The SIMD scan of DVR steps against the scalar walk's own arithmetic, step by step.
#include "render/dvr_step_scan.h"

#include <gtest/gtest.h>

#include <random>

#include "render/cell_masks.h"
#include "render/ray_compositing.h"

namespace vista {
namespace {

// What the scalar brick walk does for each step: its middle, the cell under it clamped into
// the brick, and that cell's mask bit.
struct Expected {
  int steps = 0;
  std::vector<int> shown;
  std::vector<int> cells;  // their cell bits
};
Expected scalar_scan(const DvrStepRun& r, double k0, double t_end) {
  const cast_detail::DvrSteps steps{r.t_in, r.t_out, r.h};
  const glm::dvec3 o(r.o[0], r.o[1], r.o[2]), d(r.d[0], r.d[1], r.d[2]);
  const glm::ivec3 lo(r.lo[0], r.lo[1], r.lo[2]), hi(r.hi[0], r.hi[1], r.hi[2]);
  Expected e;
  for (int j = 0; j < kDvrStepScan; ++j) {
    const double mid = steps.mid(k0 + j);
    if (!(mid < t_end)) break;
    ++e.steps;
    const glm::ivec3 cell = glm::clamp(glm::ivec3(glm::floor(o + d * mid)), lo, hi);
    if (CellMasks::test(r.shown, CellMasks::cell_bit(cell))) {
      e.shown.push_back(j);
      e.cells.push_back(CellMasks::cell_bit(cell));
    }
  }
  return e;
}

// Random rays through random bricks with random masks, including axis-aligned and reversed
// directions, steps cut by t_out, runs longer than one scan and runs that end at once.
TEST(DvrStepScan, ListsTheStepsTheScalarWalkWouldSample) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> brick(0, 20);
  uint64_t words[8];
  int compared = 0, shown_total = 0, long_runs = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    for (uint64_t& w : words) w = (uint64_t(rng()) << 32) ^ rng();
    if (trial % 7 == 0) words[trial % 8] = 0;
    glm::dvec3 dir(u(rng), u(rng), u(rng));
    if (trial % 5 == 0) dir[trial % 3] = 0.0;  // along a face
    if (trial % 11 == 0) dir = glm::dvec3(0.0, 0.0, -1.0);
    if (glm::length(dir) == 0.0) dir.x = 1.0;
    dir = glm::normalize(dir) * (0.5 + std::abs(u(rng)));  // index units per mm
    DvrStepRun r{};
    const glm::ivec3 bb(brick(rng), brick(rng), brick(rng)), lo = bb * 8, hi = lo + 7;
    for (int a = 0; a < 3; ++a) {
      r.lo[a] = lo[a];
      r.hi[a] = hi[a];
      r.o[a] = lo[a] + 4.0 + 6.0 * u(rng) - dir[a] * 10.0;
      r.d[a] = dir[a];
    }
    r.shown = words;
    r.t_in = 2.0 * u(rng);
    r.h = trial % 13 == 0 ? 0.05 : 0.3 + std::abs(u(rng));
    r.t_out = 10.0 + 30.0 * std::abs(u(rng));
    const double k0 = std::floor(4.0 * std::abs(u(rng)));
    double t_end = trial % 17 == 0 ? r.t_in : 8.0 + 30.0 * std::abs(u(rng));
    // A stretch ending exactly at a step's middle: that step belongs to the next brick.
    if (trial % 3 == 0) t_end = cast_detail::DvrSteps{r.t_in, r.t_out, r.h}.mid(k0 + trial % 9);
    // Middles exactly on cell faces: an axis-aligned ray from a whole-number origin with whole
    // steps (the floor decides, and a face going down belongs to the lower cell's floor).
    if (trial % 19 == 0) {
      r.d[0] = trial % 2 ? 1.0 : -1.0;
      r.d[1] = r.d[2] = 0.0;
      r.o[0] = double(lo.x + 4) - r.d[0] * 4.0;
      r.h = 1.0;
      r.t_in = -0.5;
    }
    uint8_t offsets[kDvrStepScan];
    uint16_t cells[kDvrStepScan];
    int n_shown = -1;
    const int n = scan_dvr_steps(r, k0, t_end, offsets, cells, &n_shown);
    const Expected e = scalar_scan(r, k0, t_end);
    ASSERT_EQ(n, e.steps) << "trial " << trial;
    ASSERT_EQ(n_shown, int(e.shown.size())) << "trial " << trial;
    for (int j = 0; j < n_shown; ++j) {
      ASSERT_EQ(offsets[j], e.shown[size_t(j)]) << "trial " << trial;
      ASSERT_EQ(cells[j], e.cells[size_t(j)]) << "trial " << trial;
    }
    ++compared;
    shown_total += n_shown;
    long_runs += n == kDvrStepScan;
  }
  EXPECT_EQ(compared, 4000);
  EXPECT_GT(shown_total, 10000);
  EXPECT_GT(long_runs, 50);  // runs the caller must continue
}

}  // namespace
}  // namespace vista

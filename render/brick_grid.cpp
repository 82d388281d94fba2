// One pass per brick over the voxels it depends on.
#include "render/brick_grid.h"

#include <algorithm>

#include "render/simd_minmax.h"

namespace vista {
namespace {

glm::ivec3 brick_count(const glm::ivec3& dims) {
  return (dims - 1 + kBrickCells - 1) / kBrickCells;
}

template <class F>
void for_each_brick(const glm::ivec3& dims, F f) {
  const glm::ivec3 nb = brick_count(dims);
  for (int bz = 0; bz < nb.z; ++bz)
    for (int by = 0; by < nb.y; ++by)
      for (int bx = 0; bx < nb.x; ++bx) {
        const glm::ivec3 lo = glm::ivec3(bx, by, bz) * kBrickCells;
        const glm::ivec3 hi = glm::min(lo + kBrickCells, dims - 1);
        f(size_t(bx) + size_t(nb.x) * (size_t(by) + size_t(nb.y) * size_t(bz)), lo, hi);
      }
}

}  // namespace

namespace {
// Min and max over the voxels brick [lo, hi] (inclusive) depends on.
void brick_range(const float* v, const glm::ivec3& dims, const glm::ivec3& lo, const glm::ivec3& hi,
                 float* out_lo, float* out_hi) {
  const size_t sy = size_t(dims.x), sz = sy * size_t(dims.y);
  float mn = v[lo.x + lo.y * sy + lo.z * sz], mx = mn;
  for (int k = lo.z; k <= hi.z; ++k)
    for (int j = lo.y; j <= hi.y; ++j) {
      float rlo, rhi;
      minmax_run_scalar(v + lo.x + j * sy + k * sz, size_t(hi.x - lo.x + 1), &rlo, &rhi);
      mn = std::min(mn, rlo);
      mx = std::max(mx, rhi);
    }
  *out_lo = mn;
  *out_hi = mx;
}
}  // namespace

BrickGrid BrickGrid::build(const float* v, const glm::ivec3& dims) {
  BrickGrid g;
  g.bricks = brick_count(dims);
  const size_t n = size_t(g.bricks.x) * g.bricks.y * g.bricks.z;
  g.lo.assign(n, 0.0f);
  g.hi.assign(n, 0.0f);
  for_each_brick(dims, [&](size_t b, const glm::ivec3& lo, const glm::ivec3& hi) {
    brick_range(v, dims, lo, hi, &g.lo[b], &g.hi[b]);
  });
  return g;
}

LabelBricks LabelBricks::build(const uint32_t* bits, const glm::ivec3& dims) {
  LabelBricks g;
  g.bricks = brick_count(dims);
  const size_t n = size_t(g.bricks.x) * g.bricks.y * g.bricks.z;
  g.any.assign(n, 0u);
  g.all.assign(n, 0u);
  const size_t sy = size_t(dims.x), sz = sy * size_t(dims.y);
  for_each_brick(dims, [&](size_t b, const glm::ivec3& lo, const glm::ivec3& hi) {
    uint32_t any = 0, all = ~0u;
    for (int k = lo.z; k <= hi.z; ++k)
      for (int j = lo.y; j <= hi.y; ++j)
        for (int i = lo.x; i <= hi.x; ++i) {
          const uint32_t v = bits[i + j * sy + k * sz];
          any |= v;
          all &= v;
        }
    g.any[b] = any;
    g.all[b] = all;
  });
  return g;
}

}  // namespace vista

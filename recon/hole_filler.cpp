// Kernels as tap lists precomputed per step; the stick kernel walks the 13 axes of the
// 26-neighbourhood. Holes are voxels with zero weight; fills leave the weight at zero, so the
// next pixel to land there replaces the guess.
#include "recon/hole_filler.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "recon/changed_bricks.h"

namespace vista::recon {
namespace {
constexpr int kBrick = 8;
constexpr int kStickAxes[13][3] = {{1, 0, 0},  {0, 1, 0},  {0, 0, 1},  {1, 1, 0},  {1, -1, 0},
                                   {1, 0, 1},  {1, 0, -1}, {0, 1, 1},  {0, 1, -1}, {1, 1, 1},
                                   {1, 1, -1}, {1, -1, 1}, {1, -1, -1}};
}  // namespace

const char* hole_kernel_name(HoleKernel k) {
  switch (k) {
    case HoleKernel::nearest:
      return "nearest";
    case HoleKernel::gaussian:
      return "gaussian";
    case HoleKernel::gaussian_accumulation:
      return "gaussian_accumulation";
    case HoleKernel::inverse_distance:
      return "inverse_distance";
    case HoleKernel::stick:
      return "stick";
  }
  return "?";
}

HoleFiller::HoleFiller(const GridGeometry& grid, std::vector<HoleFillingStep> steps)
    : grid_(grid), steps_(std::move(steps)) {
  const int64_t sy = grid.dims.x, sz = int64_t(grid.dims.x) * grid.dims.y;
  for (const HoleFillingStep& s : steps_) {
    std::vector<Tap> taps;
    if (s.kernel == HoleKernel::stick) {
      if (s.stick_length < 1 || s.sticks < 1 || s.sticks > 13)
        throw InputError("hole filling", "a stick kernel needs a positive length and 1-13 sticks");
      reach_ = std::max(reach_, s.stick_length);
    } else {
      if (s.size < 1 || s.size % 2 == 0 || s.size > 15)
        throw InputError("hole filling", "kernel size must be odd, 1 to 15");
      if (!(s.stdev > 0)) throw InputError("hole filling", "stdev must be positive");
      const int h = s.size / 2;
      reach_ = std::max(reach_, h);
      for (int dk = -h; dk <= h; ++dk)
        for (int dj = -h; dj <= h; ++dj)
          for (int di = -h; di <= h; ++di) {
            const int r2 = di * di + dj * dj + dk * dk;
            if (r2 == 0) continue;
            float w = 1.0f;
            if (s.kernel == HoleKernel::gaussian || s.kernel == HoleKernel::gaussian_accumulation)
              w = float(std::exp(-r2 / (2.0 * s.stdev * s.stdev)));
            else if (s.kernel == HoleKernel::inverse_distance)
              w = float(1.0 / std::sqrt(double(r2)));
            taps.push_back({di + dj * sy + dk * sz, w, r2});
          }
      // Nearest scans outwards and stops at the first distance with a known voxel.
      if (s.kernel == HoleKernel::nearest)
        std::stable_sort(taps.begin(), taps.end(),
                         [](const Tap& a, const Tap& b) { return a.distance2 < b.distance2; });
    }
    taps_.push_back(std::move(taps));
  }
  bricks_ = (grid.dims - 1 + kBrick - 1) / kBrick;
  const size_t n = size_t(bricks_.x) * size_t(bricks_.y) * size_t(bricks_.z);
  mark_.assign(n, 0);
  queue_.assign(n, 0);
  refilled_.reserve(n);
}

bool HoleFiller::fill_voxel(const ReconstructionVolume& v, int i, int j, int k, float* out) const {
  const glm::ivec3 d = grid_.dims;
  const int64_t sy = d.x, sz = int64_t(d.x) * d.y, o = i + j * sy + k * sz;
  const float* values = v.values();
  const float* weights = v.weights();
  for (size_t s = 0; s < steps_.size(); ++s) {
    const HoleFillingStep& step = steps_[s];
    if (step.kernel == HoleKernel::stick) {
      float best_len[13], best_val[13];
      int found = 0;
      for (const auto& a : kStickAxes) {
        // The first known voxel each way along the axis, within the length limit.
        int reach[2] = {0, 0};
        float end[2] = {0, 0};
        for (int side = 0; side < 2; ++side) {
          const int sgn = side ? -1 : 1;
          for (int n = 1; n <= step.stick_length; ++n) {
            const int x = i + sgn * n * a[0], y = j + sgn * n * a[1], z = k + sgn * n * a[2];
            if (x < 0 || y < 0 || z < 0 || x >= d.x || y >= d.y || z >= d.z) break;
            const int64_t q = x + y * sy + z * sz;
            if (weights[q] > 0.0f) {
              reach[side] = n;
              end[side] = values[q];
              break;
            }
          }
        }
        if (!reach[0] || !reach[1] || reach[0] + reach[1] > step.stick_length) continue;
        // Linear between the ends, by distance along the stick.
        const float len = float(reach[0] + reach[1]);
        best_len[found] = len;
        best_val[found] = (end[0] * float(reach[1]) + end[1] * float(reach[0])) / len;
        ++found;
      }
      if (found == 0) continue;
      // The shortest `sticks` sticks, averaged.
      const int use = std::min(found, step.sticks);
      float sum = 0;
      for (int u = 0; u < use; ++u) {
        int m = u;
        for (int q = u + 1; q < found; ++q)
          if (best_len[q] < best_len[m]) m = q;
        std::swap(best_len[u], best_len[m]);
        std::swap(best_val[u], best_val[m]);
        sum += best_val[u];
      }
      *out = sum / float(use);
      return true;
    }
    const int h = step.size / 2;
    // Taps are only valid offsets away from the faces; near them fall back to the next step.
    if (i < h || j < h || k < h || i >= d.x - h || j >= d.y - h || k >= d.z - h) continue;
    const std::vector<Tap>& taps = taps_[s];
    double sum = 0, wsum = 0;
    size_t known = 0;
    int nearest_r2 = -1;
    for (const Tap& t : taps) {
      if (step.kernel == HoleKernel::nearest && nearest_r2 >= 0 && t.distance2 > nearest_r2) break;
      const float a = weights[o + t.offset];
      if (a <= 0.0f) continue;
      ++known;
      double w = t.weight;
      if (step.kernel == HoleKernel::gaussian_accumulation) w *= a;
      if (step.kernel == HoleKernel::nearest) nearest_r2 = t.distance2;
      sum += w * values[o + t.offset];
      wsum += w;
    }
    if (known == 0 || wsum <= 0) continue;
    if (step.kernel != HoleKernel::nearest &&
        double(known) < step.min_known_ratio * double(taps.size()))
      continue;
    *out = float(sum / wsum);
    return true;
  }
  return false;
}

HoleCounts HoleFiller::fill_brick(ReconstructionVolume& v, int bx, int by, int bz) {
  HoleCounts c;
  const glm::ivec3 d = grid_.dims;
  // The brick's own voxels [b*B, (b+1)*B), the last brick up to the far face.
  const glm::ivec3 lo = glm::ivec3(bx, by, bz) * kBrick;
  glm::ivec3 hi = lo + kBrick;
  if (bx == bricks_.x - 1) hi.x = d.x;
  if (by == bricks_.y - 1) hi.y = d.y;
  if (bz == bricks_.z - 1) hi.z = d.z;
  hi = glm::min(hi, d);
  float* values = v.values();
  const float* weights = v.weights();
  for (int k = lo.z; k < hi.z; ++k)
    for (int j = lo.y; j < hi.y; ++j)
      for (int i = lo.x; i < hi.x; ++i) {
        const int64_t o = i + int64_t(d.x) * (j + int64_t(d.y) * k);
        if (weights[o] > 0.0f) continue;
        ++c.examined;
        float f = 0.0f;
        const bool filled = fill_voxel(v, i, j, k, &f);
        c.filled += filled;
        values[o] = f;  // 0 again where nothing is in reach any more
        if (filled_out_) filled_out_[o] = filled;
      }
  return c;
}

HoleCounts HoleFiller::fill_all(ReconstructionVolume& v) {
  HoleCounts c;
  refilled_.clear();
  for (int bz = 0; bz < bricks_.z; ++bz)
    for (int by = 0; by < bricks_.y; ++by)
      for (int bx = 0; bx < bricks_.x; ++bx) {
        const HoleCounts b = fill_brick(v, bx, by, bz);
        c.examined += b.examined;
        c.filled += b.filled;
        refilled_.push_back(uint32_t(bx + bricks_.x * (by + bricks_.y * bz)));
      }
  return c;
}

void HoleFiller::queue_changed(const ReconstructionVolume& v, uint64_t since) {
  // A hole reads up to `reach` voxels away, and a trilinear splat writes one voxel past the
  // brick it stamps: bricks within reach + 1 voxels of a stamped one may fill differently.
  const int r = (reach_ + 1 + kBrick - 1) / kBrick;
  for_bricks_near_changed(v.brick_stamps(), bricks_, since, r, [this](size_t b) {
    if (mark_[b]) return;
    mark_[b] = 1;
    queue_[(queue_head_ + queue_count_++) % queue_.size()] = uint32_t(b);
  });
}

HoleCounts HoleFiller::fill_queued(ReconstructionVolume& v, size_t max_bricks) {
  HoleCounts c;
  refilled_.clear();
  const glm::ivec3 nb = bricks_;
  while (queue_count_ > 0 && refilled_.size() < max_bricks) {
    const uint32_t b = queue_[queue_head_];
    queue_head_ = (queue_head_ + 1) % queue_.size();
    --queue_count_;
    mark_[b] = 0;
    const HoleCounts h =
        fill_brick(v, int(b % uint32_t(nb.x)), int(b / uint32_t(nb.x) % uint32_t(nb.y)),
                   int(b / uint32_t(nb.x * nb.y)));
    c.examined += h.examined;
    c.filled += h.filled;
    refilled_.push_back(b);
  }
  return c;
}

HoleCounts HoleFiller::fill_changed(ReconstructionVolume& v, uint64_t since) {
  queue_changed(v, since);
  return fill_queued(v, queue_.size());
}

}  // namespace vista::recon

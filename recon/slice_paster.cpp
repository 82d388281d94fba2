// The paster's inner loops, specialised per interpolation and compounding so the per-pixel
// work is a multiply-add per axis, a bounds test and the voxel update.
#include "recon/slice_paster.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "core/error.h"

namespace vista::recon {

namespace {
constexpr int kBrick = 8;  // render/brick_grid.h's kBrickCells; recon does not depend on render

// Running mean: exact for any weight sum a float holds, no saturation, no overflow.
inline void accumulate_mean(float* v, float* a, float x, float w) {
  const float na = *a + w;
  *v += (x - *v) * (w / na);
  *a = na;
}
}  // namespace

const char* interpolation_name(Interpolation i) {
  return i == Interpolation::nearest ? "nearest" : "linear";
}
const char* compounding_name(Compounding c) {
  switch (c) {
    case Compounding::mean:
      return "mean";
    case Compounding::maximum:
      return "maximum";
    case Compounding::latest:
      return "latest";
  }
  return "?";
}

ReconstructionVolume::ReconstructionVolume(const GridGeometry& grid, Interpolation interpolation,
                                           Compounding compounding)
    : grid_(grid), interpolation_(interpolation), compounding_(compounding) {
  grid_.validate("reconstruction grid");
  if (grid_.direction != glm::dmat3(1.0))
    throw InputError("reconstruction grid", "axes must be the reference frame's");
  const size_t n = size_t(grid_.voxel_count());
  values_.assign(n, 0.0f);
  weights_.assign(n, 0.0f);
  if (compounding == Compounding::latest) voxel_frame_.assign(n, 0);
  bricks_ = (grid_.dims - 1 + kBrick - 1) / kBrick;
  brick_stamp_.assign(size_t(bricks_.x) * size_t(bricks_.y) * size_t(bricks_.z), 0);
}

PasteCounts ReconstructionVolume::paste(const uint8_t* pixels, size_t row_stride,
                                        const FrameMask& mask, const glm::dmat4& T_reference_image,
                                        int y_begin, int y_end) {
  const glm::dmat4 T = grid_.T_index_patient() * T_reference_image;
  y_begin = std::max(y_begin, 0);
  y_end = std::min(y_end, mask.height());
  if (y_begin >= y_end) return {};
  using I = Interpolation;
  using C = Compounding;
  const bool near = interpolation_ == I::nearest;
  switch (compounding_) {
    case C::mean:
      return near ? paste_rows<I::nearest, C::mean>(pixels, row_stride, mask, T, y_begin, y_end)
                  : paste_rows<I::linear, C::mean>(pixels, row_stride, mask, T, y_begin, y_end);
    case C::maximum:
      return near ? paste_rows<I::nearest, C::maximum>(pixels, row_stride, mask, T, y_begin, y_end)
                  : paste_rows<I::linear, C::maximum>(pixels, row_stride, mask, T, y_begin, y_end);
    case C::latest:
      return near ? paste_rows<I::nearest, C::latest>(pixels, row_stride, mask, T, y_begin, y_end)
                  : paste_rows<I::linear, C::latest>(pixels, row_stride, mask, T, y_begin, y_end);
  }
  return {};
}

int ReconstructionVolume::rows_apart_for_threads(const glm::dmat4& T_reference_image) const {
  const glm::dmat4 T = grid_.T_index_patient() * T_reference_image;
  const double step = glm::length(glm::dvec3(T[1]));  // index-space distance per row
  // Voxels written for one point span two per axis (trilinear); 2 sqrt(3) clears the cube.
  if (!(step > 1e-9)) return 1 << 30;
  return int(std::ceil(2.0 * std::sqrt(3.0) / step)) + 1;
}

template <Interpolation I, Compounding C>
PasteCounts ReconstructionVolume::paste_rows(const uint8_t* pixels, size_t row_stride,
                                             const FrameMask& mask, const glm::dmat4& T,
                                             int y_begin, int y_end) {
  PasteCounts counts;
  const glm::ivec3 d = grid_.dims;
  const int64_t sy = d.x, sz = int64_t(d.x) * d.y;
  const uint64_t stamp = generation_ + 1;
  const uint32_t frame = uint32_t(generation_ + 1);
  float* const values = values_.data();
  float* const weights = weights_.data();
  uint32_t* const voxel_frame = voxel_frame_.data();
  const glm::ivec3 nb = bricks_;
  const glm::dvec3 dx(T[0]);

  auto update = [&](int64_t o, float x, float w) {
    if constexpr (C == Compounding::mean) {
      accumulate_mean(values + o, weights + o, x, w);
    } else if constexpr (C == Compounding::maximum) {
      if (weights[o] == 0.0f || x > values[o]) values[o] = x;  // a hole-filled guess yields
      weights[o] += w;
    } else {
      // Latest: the newest frame replaces older ones; its own pixels are averaged.
      if (voxel_frame[o] != frame) voxel_frame[o] = frame, values[o] = 0.0f, weights[o] = 0.0f;
      accumulate_mean(values + o, weights + o, x, w);
    }
  };
  auto mark = [&](int i, int j, int k) {
    const size_t b = size_t(std::min(i / kBrick, nb.x - 1)) +
                     size_t(nb.x) * (size_t(std::min(j / kBrick, nb.y - 1)) +
                                     size_t(nb.y) * size_t(std::min(k / kBrick, nb.z - 1)));
    // Bands pasted by other threads may stamp the same brick (with the same value).
    std::atomic_ref<uint64_t>(brick_stamp_[b]).store(stamp, std::memory_order_relaxed);
  };

  for (int y = y_begin; y < y_end; ++y) {
    const int x0 = mask.first(y), x1 = mask.last(y);
    if (x0 > x1) continue;
    const uint8_t* in = mask.row(y);
    const uint8_t* px = pixels + size_t(y) * row_stride;
    const glm::dvec3 p0(T * glm::dvec4(0.0, double(y), 0.0, 1.0));
    for (int x = x0; x <= x1; ++x) {
      if (!in[x]) continue;
      const glm::dvec3 p = p0 + dx * double(x);
      const float value = float(px[x]);
      if constexpr (I == Interpolation::nearest) {
        // floor(p + 0.5) by truncation once p + 0.5 is known non-negative.
        if (!(p.x >= -0.5 && p.y >= -0.5 && p.z >= -0.5 && p.x < d.x - 0.5 && p.y < d.y - 0.5 &&
              p.z < d.z - 0.5)) {
          ++counts.outside;
          continue;
        }
        const int i = std::min(int(p.x + 0.5), d.x - 1), j = std::min(int(p.y + 0.5), d.y - 1),
                  k = std::min(int(p.z + 0.5), d.z - 1);
        update(i + j * sy + k * sz, value, 1.0f);
        mark(i, j, k);
      } else {
        if (!(p.x >= 0.0 && p.y >= 0.0 && p.z >= 0.0 && p.x <= d.x - 1.0 && p.y <= d.y - 1.0 &&
              p.z <= d.z - 1.0)) {
          ++counts.outside;
          continue;
        }
        const int i = std::min(int(p.x), d.x - 2), j = std::min(int(p.y), d.y - 2),
                  k = std::min(int(p.z), d.z - 2);
        const float fx = float(p.x - i), fy = float(p.y - j), fz = float(p.z - k);
        const int64_t o = i + j * sy + k * sz;
        for (int c = 0; c < 8; ++c) {
          const float w =
              ((c & 1) ? fx : 1.0f - fx) * ((c & 2) ? fy : 1.0f - fy) * ((c & 4) ? fz : 1.0f - fz);
          if (w <= 0.0f) continue;
          update(o + (c & 1) + ((c >> 1) & 1) * sy + (c >> 2) * sz, value, w);
        }
        mark(i, j, k);
      }
      ++counts.inserted;
    }
  }
  return counts;
}

}  // namespace vista::recon

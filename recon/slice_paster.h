// Pixel-based reconstruction: pastes tracked 2D frames into a 3D grid, nearest-voxel or
// trilinear distribution, mean, maximum or latest compounding, and records which bricks each
// frame wrote so only those are refreshed for the renderer.
#pragma once

#include <cstdint>
#include <glm/mat4x4.hpp>
#include <vector>

#include "core/grid_geometry.h"
#include "recon/frame_mask.h"

namespace vista::recon {

enum class Interpolation : uint8_t { nearest, linear };
enum class Compounding : uint8_t { mean, maximum, latest };
const char* interpolation_name(Interpolation i);
const char* compounding_name(Compounding c);

struct PasteCounts {
  uint64_t inserted = 0;  // pixels that landed in the grid
  uint64_t outside = 0;   // pixels inside the mask whose position fell outside the grid
};

// The accumulating grid. Voxels hold the compounded value (0 where nothing landed) and a
// float weight: weights grow by at most one per pixel, so they stay exact to 2^24
// contributions per voxel and the running mean never saturates (PLUS's 16-bit counters do at
// 255 after its multiplier).
class ReconstructionVolume {
 public:
  // Allocates everything here (values, weights, brick stamps; latest compounding also a frame
  // stamp per voxel). The grid's axes are the reference frame's (direction must be identity).
  ReconstructionVolume(const GridGeometry& grid, Interpolation interpolation,
                       Compounding compounding);

  // Pastes rows [y_begin, y_end) of one 8-bit MF-oriented frame (rows `row_stride` bytes
  // apart) through the mask. Threads may paste bands of one frame at once when no voxel is
  // within reach of two bands (see rows_apart_for_threads); brick stamps are atomic stores.
  // Allocates nothing.
  PasteCounts paste(const uint8_t* pixels, size_t row_stride, const FrameMask& mask,
                    const glm::dmat4& T_reference_image, int y_begin = 0, int y_end = 1 << 30);
  // How many rows apart two rows of a frame placed by T_reference_image must be for no voxel to
  // receive pixels from both: their index-space distance then exceeds the two voxels a
  // trilinear splat spans along each axis.
  int rows_apart_for_threads(const glm::dmat4& T_reference_image) const;
  // Ends a frame: the next paste stamps the bricks (and, for latest, the voxels) it writes with
  // a new generation. Call once per frame, after every slab's paste.
  void end_frame() { ++generation_; }

  const GridGeometry& grid() const { return grid_; }
  Interpolation interpolation() const { return interpolation_; }
  Compounding compounding() const { return compounding_; }
  const float* values() const { return values_.data(); }
  float* values() { return values_.data(); }
  const float* weights() const { return weights_.data(); }
  // Frames ended so far; the bricks a frame wrote carry its number + 1.
  uint64_t generation() const { return generation_; }
  glm::ivec3 bricks() const { return bricks_; }
  // Per brick (render BrickGrid layout: kBrickCells cells, x fastest), the generation + 1 of
  // the last frame that wrote one of the voxels it covers ([b*B, (b+1)*B) per axis), 0 never.
  const std::vector<uint64_t>& brick_stamps() const { return brick_stamp_; }

 private:
  template <Interpolation I, Compounding C>
  PasteCounts paste_rows(const uint8_t* pixels, size_t row_stride, const FrameMask& mask,
                         const glm::dmat4& T_index_image, int y_begin, int y_end);

  GridGeometry grid_;
  Interpolation interpolation_;
  Compounding compounding_;
  std::vector<float> values_, weights_;
  std::vector<uint32_t> voxel_frame_;  // latest compounding: which frame last reset the voxel
  glm::ivec3 bricks_{0};
  std::vector<uint64_t> brick_stamp_;
  uint64_t generation_ = 0;
};

}  // namespace vista::recon

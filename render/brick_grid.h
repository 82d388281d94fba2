// Per-brick value ranges and label masks ("threshold bits" per brick) for empty-space skipping.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

namespace vista {

// Bricks of kBrickCells^3 cells. Brick b covers cells [b*B, (b+1)*B) and so the voxels
// [b*B, (b+1)*B] (the far face is shared with the next brick), which is every voxel the
// trilinear interpolant inside the brick depends on.
inline constexpr int kBrickCells = 8;

struct BrickGrid {
  glm::ivec3 bricks{0};  // bricks per axis
  std::vector<float> lo, hi;

  // From x-fastest voxels of dims (cells = dims - 1 per axis). RenderVolume takes the same
  // ranges from its bricked copy.
  static BrickGrid build(const float* voxels, const glm::ivec3& dims);
  size_t index(const glm::ivec3& cell) const {
    return size_t(cell.x / kBrickCells) +
           size_t(bricks.x) *
               (size_t(cell.y / kBrickCells) + size_t(bricks.y) * size_t(cell.z / kBrickCells));
  }
};

// OR and AND of the structure bits over each brick's voxels: a structure's surface can lie in
// the brick only where its bit is in `any` but not in `all`.
struct LabelBricks {
  glm::ivec3 bricks{0};
  std::vector<uint32_t> any, all;
  static LabelBricks build(const uint32_t* bits, const glm::ivec3& dims);
};

// The index-space box of the brick holding `cell`: [lo, hi] in voxel coordinates.
inline void brick_bounds(const glm::ivec3& cell, const glm::ivec3& dims, glm::ivec3* lo,
                         glm::ivec3* hi) {
  for (int a = 0; a < 3; ++a) {
    (*lo)[a] = (cell[a] / kBrickCells) * kBrickCells;
    (*hi)[a] = std::min((*lo)[a] + kBrickCells, dims[a] - 1);
  }
}

}  // namespace vista

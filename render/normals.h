// Precomputed, quantised anatomy gradient directions (octahedral code, 16 bits per voxel).
#pragma once

#include <algorithm>
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "core/bulk_allocator.h"
#include "render/volume.h"

namespace vista {

// Code 0 is reserved for "no gradient" (flat regions); the direction it would name is one
// of the four octahedron corners that all stand for -z, so no direction is lost.
inline constexpr uint16_t kNoNormal = 0;
inline constexpr int kNormalCodeBits = 8;  // per octahedral axis
inline constexpr int kNormalTableSize = 1 << (2 * kNormalCodeBits);

// bits_per_axis below kNormalCodeBits quantises more coarsely (the accuracy knob the
// benchmarks measure); codes stay in the same table.
uint16_t encode_normal(const glm::dvec3& unit_direction, int bits_per_axis = kNormalCodeBits);
glm::dvec3 decode_normal(uint16_t code);

// Gradient directions of the anatomy at every voxel (central differences, one-sided at the
// faces), in patient space, pointing towards increasing value. Stored brick by brick with the
// one-voxel apron the anatomy's bricked voxels have (9^3 codes per 8^3-cell brick), so the
// eight codes a crossing's shading reads share one block, as the cell's corners do, instead
// of lying in four cache lines a slice apart.
class NormalVolume {
 public:
  // On `threads` threads (0: one per hardware thread); the codes do not depend on how many.
  static NormalVolume compute(const RenderVolume& volume, int bits_per_axis = kNormalCodeBits,
                              int threads = 0);
  uint16_t at(int i, int j, int k) const {
    // A voxel on a brick face is in two blocks; the lower brick's apron holds the last one.
    const int bi = std::min(i / kBrickCells, bricks_.x - 1),
              bj = std::min(j / kBrickCells, bricks_.y - 1),
              bk = std::min(k / kBrickCells, bricks_.z - 1);
    return codes_[block(bi, bj, bk) + size_t(i - bi * kBrickCells) +
                  size_t(j - bj * kBrickCells) * kApron +
                  size_t(k - bk * kBrickCells) * kApron * kApron];
  }
  // The codes of cell (i, j, k)'s corners, indexed as RenderVolume::cell_corners does.
  void cell_codes(const glm::ivec3& cell, uint16_t out[8]) const {
    const uint16_t* p = codes_.data() +
                        block(cell.x / kBrickCells, cell.y / kBrickCells, cell.z / kBrickCells) +
                        size_t(cell.x % kBrickCells) + size_t(cell.y % kBrickCells) * kApron +
                        size_t(cell.z % kBrickCells) * kApron * kApron;
    for (int c = 0; c < 8; ++c)
      out[c] = p[(c & 1) + ((c >> 1) & 1) * kApron + ((c >> 2) & 1) * kApron * kApron];
  }

 private:
  static constexpr int kApron = kBrickCells + 1;
  size_t block(int bi, int bj, int bk) const {
    return (size_t(bi) + size_t(bricks_.x) * (size_t(bj) + size_t(bricks_.y) * size_t(bk))) *
           size_t(kApron * kApron * kApron);
  }
  glm::ivec3 bricks_{0};
  std::vector<uint16_t, BulkAllocator<uint16_t>> codes_;  // filled whole by compute
};

}  // namespace vista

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
// faces), in patient space, pointing towards increasing value. Stored in blocks of 8^3 voxels,
// so the eight codes a crossing's shading reads lie in one block (seven cells in eight per
// axis) or a neighbour's, instead of in four cache lines a slice apart; without the apron the
// anatomy's voxels have, 2 bytes a voxel rather than 2.85 (the apron bought nothing here, as
// a corner's offset is a sum of one term per axis either way).
class NormalVolume {
 public:
  // On `threads` threads (0: one per hardware thread); the codes do not depend on how many.
  static NormalVolume compute(const RenderVolume& volume, int bits_per_axis = kNormalCodeBits,
                              int threads = 0);
  uint16_t at(int i, int j, int k) const { return codes_[along_x(i) + along_y(j) + along_z(k)]; }
  // The codes of cell (i, j, k)'s corners, indexed as RenderVolume::cell_corners does.
  void cell_codes(const glm::ivec3& cell, uint16_t out[8]) const {
    const size_t x[2] = {along_x(cell.x), along_x(cell.x + 1)};
    const size_t y[2] = {along_y(cell.y), along_y(cell.y + 1)};
    const size_t z[2] = {along_z(cell.z), along_z(cell.z + 1)};
    for (int c = 0; c < 8; ++c) out[c] = codes_[x[c & 1] + y[(c >> 1) & 1] + z[(c >> 2) & 1]];
  }

 private:
  static constexpr unsigned kSide = kBrickCells, kBlock = kSide * kSide * kSide;
  // A voxel's offset is the sum of one term per axis: its block's and its place in the block.
  size_t along_x(int i) const { return size_t(unsigned(i) / kSide) * kBlock + unsigned(i) % kSide; }
  size_t along_y(int j) const {
    return size_t(unsigned(j) / kSide) * stride_y_ + (unsigned(j) % kSide) * kSide;
  }
  size_t along_z(int k) const {
    return size_t(unsigned(k) / kSide) * stride_z_ + (unsigned(k) % kSide) * kSide * kSide;
  }
  size_t stride_y_ = 0, stride_z_ = 0;
  std::vector<uint16_t, BulkAllocator<uint16_t>> codes_;  // filled whole by compute
};

}  // namespace vista

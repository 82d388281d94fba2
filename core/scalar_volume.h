// Voxel volumes in patient space as loaded or simulated: typed scalar grids and label grids.
#pragma once

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "core/grid_geometry.h"

namespace vista {

enum class VoxelType { u8, u16, f32 };

// A scalar grid as it comes from a file or a simulation: x fastest, then y, then z.
struct ScalarVolume {
  GridGeometry geometry;
  std::variant<std::vector<uint8_t>, std::vector<uint16_t>, std::vector<float>> voxels;

  VoxelType type() const { return static_cast<VoxelType>(voxels.index()); }
  size_t size() const;
  float at(int64_t linear_index) const;
  // Throws InputError if the geometry is invalid, the voxel count does not match it, or a
  // float voxel is NaN or infinite (named by its index), so none reaches the renderer.
  void validate(const std::string& where) const;
};

// Structure membership: bit k of a voxel is set when the voxel lies inside structure k.
inline constexpr int kMaxStructures = 32;
struct LabelVolume {
  GridGeometry geometry;
  std::vector<uint32_t> bits;
  void validate(const std::string& where) const;
};

}  // namespace vista

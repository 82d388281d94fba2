// Voxel-based reconstruction for comparison with pixel pasting (VNN, voxel nearest neighbour):
// every voxel takes the bilinear value at its projection onto the nearest frame within a
// distance, so it has no holes to fill but costs a search over the frames per voxel.
#pragma once

#include <cstdint>
#include <glm/mat4x4.hpp>
#include <span>
#include <vector>

#include "core/grid_geometry.h"
#include "recon/frame_mask.h"

namespace vista::recon {

struct FrameImage {
  const uint8_t* pixels = nullptr;
  size_t row_stride = 0;
  glm::dmat4 T_reference_pixel{1.0};  // pixel (x, y, 0) in the reference frame
};

// values/weights get the grid's voxel count; weight 1 where a frame within max_distance_mm
// projected the voxel inside its mask, else 0 (value 0). Frames whose pixel axes are
// degenerate are ignored.
void voxel_nearest(const GridGeometry& grid, std::span<const FrameImage> frames,
                   const FrameMask& mask, double max_distance_mm, std::vector<float>* values,
                   std::vector<float>* weights);

}  // namespace vista::recon

// The output grid of a reconstruction as PLUS chooses it from a recorded sweep: the bounding
// box in the reference frame of every frame's clip rectangle corners.
#pragma once

#include <glm/mat4x4.hpp>
#include <span>

#include "core/grid_geometry.h"
#include "recon/frame_mask.h"

namespace vista::recon {

// Origin at the box's minimum corner, axes along the reference frame's, dims =
// ceil(size / spacing) + 1 per axis (PLUS's OutputExtent is that minus one), at least 2. Throws
// InputError when there is no frame, a transform is not finite, or the grid would exceed
// `max_voxels`.
GridGeometry output_extent(std::span<const glm::dmat4> T_reference_image, const FrameMask& mask,
                           const glm::dvec3& spacing, int64_t max_voxels = int64_t(1) << 30);

}  // namespace vista::recon

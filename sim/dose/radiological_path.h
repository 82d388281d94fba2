// Cumulative radiological path along bundles of straight rays through a density grid, the
// rays traced in lockstep with SIMD lanes (Highway, dispatched at run time): the depth
// tables' inner loop, written with vectors because it is most of a beam's computation.
#pragma once

#include <cstddef>
#include <glm/glm.hpp>

namespace vista {

// Rays in structure-of-arrays form, in the density grid's continuous index space.
struct RayBundle {
  const float* origin[3];  // position of sample 0
  const float* step[3];    // from one sample to the next
  size_t rays = 0;
};

// For k in [k0, k1], sums[(k - k0) * rays + r] = the trapezoid sum of density over samples
// 0..k of ray r times step_mm (nothing before sample 0). Density is read trilinearly and is 0
// outside the voxel-centre box [0, dims - 1]; dims >= 2 on every axis.
void trace_radiological_paths(const float* density, const glm::ivec3& dims, const RayBundle& bundle,
                              int k0, int k1, float step_mm, float* sums);

}  // namespace vista

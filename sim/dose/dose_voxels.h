// The dose engine's per-voxel model for a run of voxels along a line, in SIMD lanes (Highway,
// dispatched at run time): depth from the beam's-eye-view table, depth factors, the three
// blurred-aperture tables, inverse square and horn. Plain data in, one float per voxel out.
#pragma once

#include <cstddef>

namespace vista {

// A blurred aperture tabulated [iy][ix][level] over the isocentre plane (see dose_engine).
struct ApertureTableView {
  const float* v = nullptr;  // with one float of padding past the end
  int n = 0, levels = 1;
  float half = 0, inv_h = 1, q0 = 0, inv_dq = 1;
};

struct VoxelModel {
  // Cumulative radiological path [ray row b][sample k][ray a] along divergent rays.
  const float* cum = nullptr;
  int rays = 0, samples = 0;
  float half = 0, rays_per_mm = 1, t0 = 0, samples_per_mm = 1;
  // P(d), w S_near(d), (1 - w) S_far(d) per entry, `per_mm` entries per mm of depth.
  const float* factors = nullptr;
  int factor_entries = 0;
  float per_mm = 4;
  ApertureTableView primary, near, far;
  bool scatter = true, inverse_square = true;
  float sad = 1000, scale = 1, gy_per_mu = 1, horn_per_mm2 = 0;
  float electron_sigma = 0, electron_growth = 0, scatter_growth = 0, sigma_near = 0, sigma_far = 0;
};

// Voxel n of the run sits at source-relative beam coordinates (z0 + n dz, x0 + n dx,
// y0 + n dy): z along the axis, x and y along the field axes before the divergence divide.
// Writes the dose per unit `scale` of `count` voxels to out[0..count).
void dose_along_line(const VoxelModel& m, float z0, float x0, float y0, float dz, float dx,
                     float dy, int count, float* out);

}  // namespace vista

// Octahedral normal codes of a row of voxels from their central differences, in SIMD lanes.
#pragma once

#include <cstdint>

namespace vista {

// One row of eight voxels of a brick, as NormalVolume::compute codes them: for voxel x, the
// values either side along each axis (x_lo[x], x_hi[x] and so on), the reciprocal spacing of
// those two voxels in voxels per axis (per voxel along x, the row's along y and z), and the
// index-to-patient gradient matrix, row-major. Writes eight codes (full 8-bit octahedral
// resolution), and sets redo[x] where a voxel's code must come from the scalar path instead: a
// near tie between two levels, which the scalar path breaks as encode_normal does.
struct GradientRow {
  const float *x_lo, *x_hi, *y_lo, *y_hi, *z_lo, *z_hi;
  const double* inv_span_x;  // eight
  double inv_span_y, inv_span_z;
  const double* to_patient;  // 3 x 3, row-major
};
void encode_gradient_row(const GradientRow& row, uint16_t codes[8], bool redo[8]);

}  // namespace vista

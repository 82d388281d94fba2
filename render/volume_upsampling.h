// Finer copies of a loaded grid by trilinear interpolation: the benchmarks' larger volumes.
#pragma once

#include "render/volume.h"

namespace vista {

// The grid `factor` times finer along each axis over the same box: (dims - 1) * factor + 1
// voxels per axis, voxel i' at the source's index i' / factor, valued by the source's
// trilinear interpolant there (rounded to the nearest whole value for u8 and u16 grids, which
// stay u8 and u16). Factor 1 returns a copy; factors outside [1, 4] are an InputError.
ScalarVolume upsample_volume(const ScalarVolume& source, int factor, int threads = 0);

}  // namespace vista

// The per-pixel entry bounds' inner loops in SIMD lanes: each pixel's ray from the eye, and the
// stretch of it inside a box, for a run of pixels of one image row at once.
#pragma once

#include <cstddef>

namespace vista {

// A camera's rays by pixel as lines from the eye, eye + s u(x, y), in a grid's index space:
// u(x, y) = base + x per_x + y per_y (x, y the pixel coordinates, centres at + 0.5), with
// |u_patient(x, y)| = |pbase + x pper_x + y pper_y| its patient length, so that s |u_patient| is
// the patient distance along the ray.
struct PixelRays {
  float base[3], per_x[3], per_y[3];
  float pbase[3], pper_x[3], pper_y[3];
};

// For pixels x0 .. x0 + n - 1 of row y: 1 / u per axis (1e30 where |u| < 1e-30, so that no lane
// computes 0 x infinity) and |u_patient|. n is a multiple of 64; arrays hold n floats.
void pixel_ray_inverses(const PixelRays& rays, int x0, int y, int n, float* inv_x, float* inv_y,
                        float* inv_z, float* length);

// For pixels [x0, x1] of rows [y0, y1] (inv_*, near and far indexed x + stride y; entries to
// the next multiple of 64 past x1 readable and writable): lowers near to where the pixel's line
// enters the box [lo, hi] (relative to the eye, index space, in the line's parameter s) and
// raises far to where it leaves, where it meets the box at all. Lanes past x1 may be updated
// too, as they would be for their own pixel: the test is exact for any pixel, the bounds only
// skip work.
void pixel_box_spans(const float* inv_x, const float* inv_y, const float* inv_z, size_t stride,
                     const float* lo, const float* hi, int x0, int x1, int y0, int y1, float* near,
                     float* far);

}  // namespace vista

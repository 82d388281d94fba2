// A perspective camera's rays through a row's pixel centres, made in SIMD lanes operation for
// operation as Camera::ray, the walks' index-space transform and GridWalker's clip make them, so
// every value is the same double and the walks see the same rays.
#pragma once

#include <glm/glm.hpp>

#include "render/camera.h"

namespace vista {

// What the lanes need of the camera, the row and the grid.
struct RowRayFrame {
  double left = 0.0, window_width = 0.0;  // Camera::left, right_edge - left
  double width = 1.0;                     // the image's width in pixels
  double sy = 0.0;                        // the row's vertical window coordinate, as Camera::ray
  double focal = 1.0;
  double forward[3] = {0, 0, 0}, right[3] = {0, 0, 0}, up[3] = {0, 0, 0};
  double m[3][3] = {};            // dmat3(T_index_patient), m[column][row] as glm holds it
  double o[3] = {0, 0, 0};        // the eye in index space
  double hi_face[3] = {0, 0, 0};  // the grid's last index per axis (dims - 1)
};

// For row y of a perspective camera's image over a grid of `dims` with transform T (index from
// patient).
inline RowRayFrame row_ray_frame(const Camera& cam, const glm::dmat4& T, const glm::ivec3& dims,
                                 int y) {
  RowRayFrame f;
  f.left = cam.left;
  f.window_width = cam.right_edge - cam.left;
  f.width = double(cam.width);
  f.sy = cam.top - ((y + 0.5) / cam.height) * (cam.top - cam.bottom);  // as Camera::ray
  f.focal = cam.focal;
  const glm::dmat3 m(T);
  const glm::dvec3 o(T * glm::dvec4(cam.eye, 1.0));
  for (int a = 0; a < 3; ++a) {
    f.forward[a] = cam.forward[a];
    f.right[a] = cam.right[a];
    f.up[a] = cam.up[a];
    f.o[a] = o[a];
    f.hi_face[a] = dims[a] - 1;
    for (int r = 0; r < 3; ++r) f.m[a][r] = m[a][r];
  }
  return f;
}

constexpr int kRowRayLanes = 16;  // rays a call makes at most
struct RowRays {
  alignas(64) double dir[3][kRowRayLanes];    // patient space, unit (Camera::ray)
  alignas(64) double d[3][kRowRayLanes];      // index space per mm
  alignas(64) double inv_d[3][kRowRayLanes];  // 1 / d, 0 where d is 0 (IndexRay::set)
  alignas(64) double t_in[kRowRayLanes], t_out[kRowRayLanes];  // GridWalker::start over [0, inf)
  alignas(64) double clipped[kRowRayLanes];  // 1 where the clip leaves a stretch, else 0
};

// The rays through pixel centres px[k] (x + 0.5) of the row, k < n <= kRowRayLanes.
void row_rays(const RowRayFrame& frame, const double* px, int n, RowRays* out);

}  // namespace vista

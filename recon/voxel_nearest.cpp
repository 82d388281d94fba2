// Per frame: its unit normal and the map from reference points to pixel coordinates (the
// inverse of [x axis, y axis, normal]); per voxel: the nearest plane, then a bilinear lookup.
#include "recon/voxel_nearest.h"

#include <cmath>
#include <limits>

namespace vista::recon {

void voxel_nearest(const GridGeometry& grid, std::span<const FrameImage> frames,
                   const FrameMask& mask, double max_distance_mm, std::vector<float>* values,
                   std::vector<float>* weights) {
  struct Plane {
    glm::dvec3 n, o;
    glm::dmat3 to_pixel;  // reference offset from o -> (x, y, distance)
    const FrameImage* f;
  };
  std::vector<Plane> planes;
  for (const FrameImage& f : frames) {
    const glm::dvec3 ax(f.T_reference_pixel[0]), ay(f.T_reference_pixel[1]);
    const glm::dvec3 c = glm::cross(ax, ay);
    if (!(glm::length(c) > 1e-12)) continue;
    const glm::dvec3 n = glm::normalize(c);
    planes.push_back(
        {n, glm::dvec3(f.T_reference_pixel[3]), glm::inverse(glm::dmat3(ax, ay, n)), &f});
  }
  const size_t count = size_t(grid.voxel_count());
  values->assign(count, 0.0f);
  weights->assign(count, 0.0f);
  const glm::ivec3 d = grid.dims;
  const int w = mask.width(), h = mask.height();
  for (int k = 0; k < d.z; ++k)
    for (int j = 0; j < d.y; ++j)
      for (int i = 0; i < d.x; ++i) {
        const glm::dvec3 p = grid.patient_from_index({i, j, k});
        const Plane* best = nullptr;
        double best_d = max_distance_mm;
        for (const Plane& pl : planes) {
          const double dist = std::abs(glm::dot(p - pl.o, pl.n));
          if (dist <= best_d) best_d = dist, best = &pl;
        }
        if (!best) continue;
        const glm::dvec3 q = best->to_pixel * (p - best->o);
        const int x0 = int(std::floor(q.x)), y0 = int(std::floor(q.y));
        if (x0 < 0 || y0 < 0 || x0 + 1 >= w || y0 + 1 >= h) continue;
        if (!mask.inside(x0, y0) || !mask.inside(x0 + 1, y0) || !mask.inside(x0, y0 + 1) ||
            !mask.inside(x0 + 1, y0 + 1))
          continue;
        const double fx = q.x - x0, fy = q.y - y0;
        const uint8_t* r0 = best->f->pixels + size_t(y0) * best->f->row_stride;
        const uint8_t* r1 = r0 + best->f->row_stride;
        const double v = (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) +
                         fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
        const size_t o = size_t(i) + size_t(d.x) * (size_t(j) + size_t(d.y) * size_t(k));
        (*values)[o] = float(v);
        (*weights)[o] = 1.0f;
      }
}

}  // namespace vista::recon

// Ordered traversal of the boxes of one level of a grid's cell hierarchy (cells, bricks, blocks
// of bricks) that a ray crosses: nested, so a ray walks blocks, then the bricks of a block that
// matters, then the cells of a brick that matters, each level over only its parent's stretch.
#pragma once

#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>

namespace vista {

// A ray in a grid's index space, o + t d, with t the patient-space distance along it.
struct IndexRay {
  glm::dvec3 o{0.0}, d{0.0};
  glm::dvec3 inv_d{0.0};  // 1 / d, and 0 where d is 0
  glm::ivec3 step{0};

  IndexRay() = default;
  IndexRay(const glm::dvec3& origin, const glm::dvec3& dir) : o(origin), d(dir) {
    for (int a = 0; a < 3; ++a) {
      step[a] = d[a] > 0.0 ? 1 : (d[a] < 0.0 ? -1 : 0);
      inv_d[a] = step[a] != 0 ? 1.0 / d[a] : 0.0;
    }
  }
  glm::dvec3 at(double t) const { return o + d * t; }
};

// Visits in order the boxes of `size` cells (box c holds cells [c size, c size + size) per
// axis) that the ray crosses over [t0, t1], among boxes [lo, hi]: visit(box, t_enter, t_exit)
// returns false to stop the walk, and walk_boxes then returns false. The first box is the one
// holding the ray at t0, clamped into [lo, hi], so a nested walk never leaves its parent box
// however t0 rounds. Stretches can be empty (t_exit == t_enter) where rounding puts a face a
// hair before t0. Box faces are found from the origin, not accumulated, so long rays do not
// drift.
// The box of `size` cells, among [lo, hi], holding the ray at t (on a face and moving down:
// the lower one).
inline glm::ivec3 box_at(const IndexRay& r, double t, int size, const glm::ivec3& lo,
                         const glm::ivec3& hi) {
  const glm::dvec3 p = r.at(t);
  const double inv_size = 1.0 / size;  // sizes are powers of two: exact
  glm::ivec3 box;
  for (int a = 0; a < 3; ++a) {
    const double q = p[a] * inv_size, f = std::floor(q);
    int c = int(f);
    if (r.step[a] < 0 && q == f) c -= 1;
    box[a] = std::clamp(c, lo[a], hi[a]);
  }
  return box;
}

template <class Visit>
bool walk_boxes(const IndexRay& r, int size, const glm::ivec3& lo, const glm::ivec3& hi, double t0,
                double t1, Visit&& visit) {
  glm::ivec3 box = box_at(r, t0, size, lo, hi);
  glm::dvec3 t_next;
  for (int a = 0; a < 3; ++a)
    t_next[a] = r.step[a] > 0   ? (double(box[a] + 1) * size - r.o[a]) * r.inv_d[a]
                : r.step[a] < 0 ? (double(box[a]) * size - r.o[a]) * r.inv_d[a]
                                : INFINITY;
  double t = t0;
  for (;;) {
    const double t_exit =
        std::max(t, std::min(std::min(t_next.x, t_next.y), std::min(t_next.z, t1)));
    if (!visit(box, t, t_exit)) return false;
    if (t_exit >= t1) return true;
    for (int a = 0; a < 3; ++a) {
      if (t_next[a] > t_exit) continue;
      box[a] += r.step[a];
      if (box[a] < lo[a] || box[a] > hi[a]) return true;
      t_next[a] = (double(box[a] + (r.step[a] > 0 ? 1 : 0)) * size - r.o[a]) * r.inv_d[a];
    }
    t = t_exit;
  }
}

}  // namespace vista

// Ordered traversal of the boxes of one level of a grid's cell hierarchy (cells, bricks, blocks
// of bricks) that a ray crosses: nested, so a ray walks blocks, then the bricks of a block that
// matters, then the cells of a brick that matters, each level over only its parent's stretch.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>

namespace vista {

// A ray in a grid's index space, o + t d, with t the patient-space distance along it.
struct IndexRay {
  glm::dvec3 o{0.0}, d{0.0};
  glm::dvec3 inv_d{0.0};  // 1 / d, and 0 where d is 0
  glm::ivec3 step{0};

  IndexRay() = default;
  IndexRay(const glm::dvec3& origin, const glm::dvec3& dir) { set(origin, dir); }
  // In place: a ray built elsewhere and copied in whole is read back in pieces other than
  // those it was written in (a store-forwarding failure, 8 % of the isosurface walk's profile
  // samples, though removing it alone measured within noise: the division before it waits too).
  void set(const glm::dvec3& origin, const glm::dvec3& dir) {
    o = origin;
    d = dir;
    for (int a = 0; a < 3; ++a) {
      step[a] = d[a] > 0.0 ? 1 : (d[a] < 0.0 ? -1 : 0);
      inv_d[a] = step[a] != 0 ? 1.0 / d[a] : 0.0;
    }
  }
  glm::dvec3 at(double t) const { return o + d * t; }
};

// Where a ray that is in cell c at t_start leaves it by its far faces (no later than t_end, no
// earlier than t_start): the stretch a walk gives the cell it starts in.
inline double cell_exit(const IndexRay& r, const glm::ivec3& c, double t_start, double t_end) {
  double t_exit = t_end;
  for (int ax = 0; ax < 3; ++ax)
    if (r.step[ax] != 0)
      t_exit = std::min(t_exit, (double(c[ax] + (r.step[ax] > 0 ? 1 : 0)) - r.o[ax]) * r.inv_d[ax]);
  return std::max(t_start, t_exit);
}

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

// The columns of cells along the axis a ray travels most that it crosses in a brick of
// `size`-cell bricks over [t, t_end] (RayColumns::in): the floors of its other two coordinates
// at the stretch's ends, widened by far more than their rounding (which scales with o and d t,
// not with their result: an eye 1e12 mm away), so a cell walk_boxes enters on a rounded face
// time is never left out, and clamped to the brick's cells. Across axes in order (x: y, z;
// y: x, z; z: x, y); a column is u + size v.
struct BrickColumns {
  int first[2], last[2];
  // The columns as bits u + 8 v of an 8 x 8 projection (size 8).
  uint64_t bits() const {
    const uint64_t row = (uint64_t(2) << last[0]) - (uint64_t(1) << first[0]);
    const uint64_t rows =
        last[1] == 7 ? ~uint64_t(0) << (8 * first[1])
                     : (uint64_t(1) << (8 * (last[1] + 1))) - (uint64_t(1) << (8 * first[1]));
    return row * 0x0101010101010101u & rows;
  }
};
inline int main_axis(const glm::dvec3& d) {
  const glm::dvec3 ad = glm::abs(d);
  return ad.x >= ad.y && ad.x >= ad.z ? 0 : (ad.y >= ad.z ? 1 : 2);
}

// One ray's BrickColumns, brick after brick: what depends only on the ray is found once.
class RayColumns {
 public:
  // For stretches within t in [-t_reach, t_reach].
  RayColumns(const IndexRay& r, int size, const glm::ivec3& cells, double t_reach)
      : along_(main_axis(r.d)), size_(size) {
    for (int i = 0; i < 2; ++i) {
      const int axis = i == 0 ? (along_ == 0 ? 1 : 0) : (along_ == 2 ? 1 : 2);
      o_[i] = r.o[axis];
      d_[i] = r.d[axis];
      cells_[i] = cells[axis];
      axis_[i] = axis;
      margin_[i] = 1e-6 + 1e-9 * (std::abs(r.o[axis]) + std::abs(r.d[axis]) * t_reach);
    }
  }
  int along() const { return along_; }
  BrickColumns in(const glm::ivec3& brick, double t, double t_end) const {
    BrickColumns c;
    for (int i = 0; i < 2; ++i) {
      // o + d t rounds monotonically in t, so the ends are the extremes.
      const double p0 = o_[i] + d_[i] * t, p1 = o_[i] + d_[i] * t_end;
      const double lo = d_[i] >= 0.0 ? p0 : p1, hi = d_[i] >= 0.0 ? p1 : p0;
      const int base = brick[axis_[i]] * size_, top = std::min(size_, cells_[i] - base) - 1;
      c.first[i] = std::clamp(int(std::floor(lo - margin_[i])) - base, 0, top);
      c.last[i] = std::clamp(int(std::floor(hi + margin_[i])) - base, 0, top);
    }
    return c;
  }

 private:
  int along_, size_;
  double o_[2], d_[2], margin_[2];
  int cells_[2], axis_[2];
};

}  // namespace vista

// Cell-by-cell traversal of a ray through a voxel grid (3D DDA in index space).
#pragma once

#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>

namespace vista {

// Walks the cells of the box [0, dims-1]^3 that a ray crosses, in order. The ray is
// o + t d in index space, with t the patient-space distance along the ray, so all grids of
// a scene share one parameter and their cells interleave by t.
struct GridWalker {
  glm::dvec3 o{0.0}, d{0.0};
  glm::ivec3 dims{0};
  glm::ivec3 cell{0}, step{0};
  glm::dvec3 t_next{INFINITY};
  double t_in = INFINITY, t_out = -INFINITY;
  bool entered = false, done = true;

  // Clips the ray to the box and to [t_min, t_max]; false when nothing remains.
  bool start(const glm::dvec3& origin, const glm::dvec3& dir, const glm::ivec3& grid_dims,
             double t_min, double t_max) {
    o = origin;
    d = dir;
    dims = grid_dims;
    double lo = t_min, hi = t_max;
    for (int a = 0; a < 3; ++a) {
      const double hi_face = dims[a] - 1;
      if (d[a] == 0.0) {
        // A ray parallel to a face, even lying in it, is inside when its coordinate is.
        if (o[a] < 0.0 || o[a] > hi_face) return (done = true, false);
        continue;
      }
      double ta = (0.0 - o[a]) / d[a], tb = (hi_face - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      lo = std::max(lo, ta);
      hi = std::min(hi, tb);
    }
    // Non-finite bounds come only from a non-finite ray; such a ray sees nothing.
    if (!(lo < hi) || !std::isfinite(lo) || !std::isfinite(hi)) return (done = true, false);
    t_in = lo;
    t_out = hi;
    entered = false;
    done = false;
    return true;
  }

  // Places the walker in the cell containing the ray at t_in.
  void enter() {
    const glm::dvec3 p = o + d * t_in;
    for (int a = 0; a < 3; ++a) {
      double f = std::floor(p[a]);
      int c = int(f);
      // On a cell face and moving down: the ray is in the lower cell.
      if (d[a] < 0.0 && p[a] == f) c -= 1;
      c = std::clamp(c, 0, dims[a] - 2);
      cell[a] = c;
      if (d[a] > 0.0) {
        step[a] = 1;
        t_next[a] = (c + 1 - o[a]) / d[a];
      } else if (d[a] < 0.0) {
        step[a] = -1;
        t_next[a] = (c - o[a]) / d[a];
      } else {
        step[a] = 0;
        t_next[a] = INFINITY;
      }
    }
    entered = true;
  }

  // Where the ray leaves the current cell (or the clipped box).
  double cell_exit() const {
    return std::min(std::min(t_next.x, t_next.y), std::min(t_next.z, t_out));
  }

  // The next boundary this grid imposes on a traversal at parameter t.
  double next_boundary() const { return done ? INFINITY : (entered ? cell_exit() : t_in); }

  // Called when a traversal reaches t == next_boundary().
  void advance() {
    if (!entered) {
      enter();
      return;
    }
    const double t = cell_exit();
    if (t >= t_out) {
      done = true;
      return;
    }
    for (int a = 0; a < 3; ++a) {
      if (t_next[a] == t) {
        cell[a] += step[a];
        if (cell[a] < 0 || cell[a] > dims[a] - 2) {
          done = true;
          return;
        }
        // Recomputed from the origin rather than accumulated, so long rays do not drift.
        t_next[a] = (cell[a] + (step[a] > 0 ? 1 : 0) - o[a]) / d[a];
      }
    }
  }

  // Local coordinates, within the current cell, of the ray point at t.
  glm::dvec3 local(double t) const { return o + d * t - glm::dvec3(cell); }
};

}  // namespace vista

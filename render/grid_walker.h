// Cell-by-cell traversal of a ray through a voxel grid (3D DDA in index space).
#pragma once

#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>

#include "render/brick_grid.h"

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
  bool skipping = false;  // inside a brick being skipped, until skip_exit
  double skip_exit = 0.0;
  int skip_axis = -1, skip_cell = 0;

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
    skipping = false;
    return true;
  }

  // Places the walker in the cell containing the ray at t_in.
  void enter() {
    place(t_in, -1, 0);
    entered = true;
  }

  // Puts the walker in the cell holding the ray at t; `axis` (if >= 0) is forced to
  // `axis_cell`, so a re-entry after a skipped brick always lands beyond it.
  void place(double t, int axis, int axis_cell) {
    const glm::dvec3 p = o + d * t;
    for (int a = 0; a < 3; ++a) {
      double f = std::floor(p[a]);
      int c = int(f);
      // On a cell face and moving down: the ray is in the lower cell.
      if (d[a] < 0.0 && p[a] == f) c -= 1;
      if (a == axis) {
        c = axis_cell;
      } else if (axis >= 0) {
        // Re-entry: the ray only moves forward along each axis, so rounding at a brick edge
        // must not put it back into a cell it has left (two edges could trade it forever).
        if (d[a] > 0.0) c = std::max(c, cell[a]);
        if (d[a] < 0.0) c = std::min(c, cell[a]);
      }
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
  }

  // Jumps over the rest of the brick holding the current cell (its contents are known not
  // to matter); the walker resumes in the first cell beyond it.
  void skip_brick() {
    glm::ivec3 lo, hi;
    brick_bounds(cell, dims, &lo, &hi);
    skip_box(lo, hi);
  }

  // The same for any index box [lo, hi] holding the current cell (a block of bricks).
  void skip_box(const glm::ivec3& lo, const glm::ivec3& hi) {
    skip_exit = t_out;
    skip_axis = -1;
    for (int a = 0; a < 3; ++a) {
      if (step[a] == 0) continue;
      const double tf = ((step[a] > 0 ? hi[a] : lo[a]) - o[a]) / d[a];
      if (tf < skip_exit) {
        skip_exit = tf;
        skip_axis = a;
        skip_cell = step[a] > 0 ? hi[a] : lo[a] - 1;
      }
    }
    skipping = true;
  }

  // Where the ray leaves the current cell (or the clipped box).
  double cell_exit() const {
    return std::min(std::min(t_next.x, t_next.y), std::min(t_next.z, t_out));
  }

  // The next boundary this grid imposes on a traversal at parameter t.
  double next_boundary() const {
    return done ? INFINITY : (!entered ? t_in : (skipping ? skip_exit : cell_exit()));
  }

  // Called when a traversal reaches t == next_boundary().
  void advance() {
    if (!entered) {
      enter();
      return;
    }
    if (skipping) {
      skipping = false;
      if (skip_axis < 0 || skip_exit >= t_out || skip_cell < 0 || skip_cell > dims[skip_axis] - 2) {
        done = true;
        return;
      }
      place(skip_exit, skip_axis, skip_cell);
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

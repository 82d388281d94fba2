// Level-by-level partial (or full) subdivision over a window of the sample lattice.
#include "render/adaptive_sampling.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace vista {
namespace {

bool is_power_of_two(int v) {
  return v > 0 && (v & (v - 1)) == 0;
}

PixelResult mean2(const PixelResult& a, const PixelResult& b) {
  PixelResult r = a;  // depth, surfaces and visibility from the first: the two agree
  r.color = 0.5f * (a.color + b.color);
  r.alpha = 0.5f * (a.alpha + b.alpha);
  return r;
}

PixelResult mean4(const PixelResult& a, const PixelResult& b, const PixelResult& c,
                  const PixelResult& d) {
  PixelResult r = a;
  r.color = 0.25f * ((a.color + b.color) + (c.color + d.color));
  r.alpha = 0.25f * ((a.alpha + b.alpha) + (c.alpha + d.alpha));
  return r;
}

// A square differs when any pair of its corners, diagonals included, differs.
bool square_uniform(LatticeWindow& w, int xa, int ya, int s, float threshold) {
  const PixelResult& a = w.at(xa, ya);
  const PixelResult& b = w.at(xa + s, ya);
  const PixelResult& c = w.at(xa, ya + s);
  const PixelResult& d = w.at(xa + s, ya + s);
  return samples_agree(a, b, threshold) && samples_agree(a, c, threshold) &&
         samples_agree(a, d, threshold) && samples_agree(b, c, threshold) &&
         samples_agree(b, d, threshold) && samples_agree(c, d, threshold);
}

// Whether the square with lower corner (xa, ya) lies in the window and differs.
bool square_differs(LatticeWindow& w, int xa, int ya, int s, float threshold) {
  if (xa < w.x0 || ya < w.y0 || xa + s > w.x1 || ya + s > w.y1) return false;
  return !square_uniform(w, xa, ya, s, threshold);
}

// Casts the point's ray into the window at (x, y).
void put_sample(LatticeWindow& w, int x, int y, const SampleSource& source) {
  store_ray(source.sample(x, y), &w.at(x, y), &w.knots(x, y));
}

// Casts the point's ray when it is needed, else fills it from its neighbours, its knots from
// `first` (x, y), whose depth and surfaces the fill keeps (only then is the fill computed:
// most points of a refined frame are sampled or filled, not both).
template <class Fill>
int64_t place(LatticeWindow& w, int x, int y, bool sample, const Fill& fill, glm::ivec2 first,
              const SampleSource& source) {
  if (sample) {
    put_sample(w, x, y, source);
    w.state(x, y) = PointState::sampled;
    return 1;
  }
  PixelResult& p = w.at(x, y);
  p = fill();
  if (p.knot_count > 0) {
    // The fill's colour is not the first's, so a knot the first's record held is kept apart.
    const PixelResult& a = w.at(first.x, first.y);
    const VisibilityKnots& from = w.knots(first.x, first.y);
    VisibilityKnots& to = w.knots(x, y);
    for (int k = 0; k < p.knot_count; ++k) to.knots[k] = knot_of(a, from, k);
    p.knots_apart = true;
  }
  w.state(x, y) = PointState::filled;
  return 0;
}

}  // namespace

void validate_adaptive_settings(const AdaptiveSettings& s) {
  if (!is_power_of_two(s.start_spacing) || !is_power_of_two(s.final_spacing))
    throw InputError("adaptive sampling", "start and final spacing must be powers of two (got " +
                                              std::to_string(s.start_spacing) + " and " +
                                              std::to_string(s.final_spacing) + ")");
  if (s.start_spacing > kMaxStartSpacing)
    throw InputError("adaptive sampling", "start spacing " + std::to_string(s.start_spacing) +
                                              " exceeds " + std::to_string(kMaxStartSpacing));
  if (s.final_spacing > s.start_spacing)
    throw InputError("adaptive sampling", "final spacing " + std::to_string(s.final_spacing) +
                                              " is coarser than the start spacing " +
                                              std::to_string(s.start_spacing));
  if (!(s.threshold >= 0.0f))
    throw InputError("adaptive sampling", "the refinement threshold must be >= 0");
}

bool samples_agree(const PixelResult& a, const PixelResult& b, float threshold) {
  if (a.surfaces != b.surfaces) return false;
  const glm::vec3 d = glm::abs(a.color - b.color);
  return std::max(std::max(d.x, d.y), std::max(d.z, std::abs(a.alpha - b.alpha))) <= threshold;
}

int64_t sample_start_rows(LatticeWindow& w, int start, int row_lo, int row_hi,
                          const SampleSource& source) {
  int64_t rays = 0;
  const int n = (w.x1 - w.x0) / start + 1;
  // A row's points lie `start` apart in the lattice and in the far row's buffer alike; of the
  // far column, only its point on the window's last column is kept apart.
  const bool far_column = w.far_x == w.x1 && (w.x1 - w.x0) % start == 0;
  const bool rows_whole = w.far_x == INT_MAX || far_column;
  for (int r = row_lo; r < row_hi; ++r) {
    const int y = w.y0 + r * start;
    if (rows_whole) {
      const int along = far_column ? n - 1 : n;
      const bool far = y == w.far_y;
      PixelResult* row = far ? w.far_row : &w.lattice->at(w.x0, y);
      VisibilityKnots* knots = far ? w.far_row_knots : &w.lattice->knots(w.x0, y);
      source.sample_row(w.x0, y, start, along, row, knots, start);
      if (far_column) put_sample(w, w.x1, y, source);
    } else {
      for (int x = w.x0; x <= w.x1; x += start) put_sample(w, x, y, source);
    }
    for (int x = w.x0; x <= w.x1; x += start) w.state(x, y) = PointState::sampled;
    rays += n;
  }
  return rays;
}

int64_t refine_rows(LatticeWindow& w, int s, int row_lo, int row_hi, const SampleSource& source,
                    const AdaptiveSettings& settings) {
  const int h = s / 2;
  const float thr = settings.threshold;
  const bool full = settings.subdivision == Subdivision::full;
  int64_t rays = 0;
  for (int r = row_lo; r < row_hi; ++r) {
    const int y = w.y0 + r * h;
    if ((r & 1) == 0) {
      // A row of the coarser lattice: midpoints of horizontal edges.
      for (int x = w.x0 + h; x < w.x1; x += s) {
        const PixelResult &a = w.at(x - h, y), &b = w.at(x + h, y);
        const bool differ =
            full ? square_differs(w, x - h, y - s, s, thr) || square_differs(w, x - h, y, s, thr)
                 : !samples_agree(a, b, thr);
        rays += place(
            w, x, y, differ, [&] { return mean2(a, b); }, {x - h, y}, source);
      }
    } else {
      for (int x = w.x0; x <= w.x1; x += h) {
        if (((x - w.x0) / h & 1) == 0) {
          // Midpoint of a vertical edge.
          const PixelResult &a = w.at(x, y - h), &b = w.at(x, y + h);
          const bool differ =
              full ? square_differs(w, x - s, y - h, s, thr) || square_differs(w, x, y - h, s, thr)
                   : !samples_agree(a, b, thr);
          rays += place(
              w, x, y, differ, [&] { return mean2(a, b); }, {x, y - h}, source);
        } else {
          // Centre of a square: sampled if any pair of its corners differs.
          const bool differ = !square_uniform(w, x - h, y - h, s, thr);
          auto centre = [&] {
            return mean4(w.at(x - h, y - h), w.at(x + h, y - h), w.at(x - h, y + h),
                         w.at(x + h, y + h));
          };
          rays += place(w, x, y, differ, centre, {x - h, y - h}, source);
        }
      }
    }
  }
  return rays;
}

int64_t sample_window(LatticeWindow& w, const SampleSource& source,
                      const AdaptiveSettings& settings, int resume_spacing) {
  int64_t rays = 0;
  if (resume_spacing <= 0) {
    rays = sample_start_rows(w, settings.start_spacing, 0, lattice_rows(w, settings.start_spacing),
                             source);
    resume_spacing = settings.start_spacing;
  }
  for (int s = resume_spacing; s > settings.final_spacing; s /= 2)
    rays += refine_rows(w, s, 0, lattice_rows(w, s / 2), source, settings);
  return rays;
}

}  // namespace vista

// Adaptive sampling by partial subdivision (VISTAnet section 4.4, Fig. 13): rays are cast on a
// coarse lattice and added only where neighbouring samples differ.
#pragma once

#include <climits>
#include <cstdint>

#include "render/pixel_result.h"
#include "render/sample_lattice.h"

namespace vista {

enum class Subdivision : uint8_t {
  partial,  // a new sample between each differing pair, the centre if any pair differs
  full,     // all five new samples of a square whose corners differ (the conventional scheme)
};

inline constexpr int kMaxStartSpacing = 64;

struct AdaptiveSettings {
  int start_spacing = 16;  // pixels between the first rays; a power of two
  int final_spacing = 1;   // refine down to this spacing; a power of two <= start_spacing
  // Largest difference of premultiplied red, green, blue or alpha between two samples that
  // still counts as the same; samples that met different surfaces always differ.
  float threshold = 1.0f / 32.0f;
  Subdivision subdivision = Subdivision::partial;
};

// Throws InputError when the spacings are not powers of two in order.
void validate_adaptive_settings(const AdaptiveSettings& settings);

bool samples_agree(const PixelResult& a, const PixelResult& b, float threshold);

// Where samples come from: a ray through the centre of pixel (x, y), which may lie past the
// image's edge on the lattice's outer row and column.
class SampleSource {
 public:
  virtual RayResult sample(int x, int y) const = 0;
  // Points x0, x0 + step, ... (n of them) of row y into out[0], out[stride], ... and their
  // knots into knots[0], knots[stride], ...: what sample() of each returns; a source may share
  // work along the row.
  virtual void sample_row(int x0, int y, int step, int n, PixelResult* out, VisibilityKnots* knots,
                          int stride) const {
    for (int k = 0; k < n; ++k) {
      const size_t i = size_t(k) * size_t(stride);
      store_ray(sample(x0 + k * step, y), out + i, knots ? knots + i : nullptr);
    }
  }

 protected:
  ~SampleSource() = default;
};

// A rectangle of lattice positions [x0, x1] x [y0, y1], corners at multiples of the start
// spacing. Points on the far column and row may belong to a neighbouring window: they are
// then kept in the caller's edge buffers (replicated rays), so windows never write each
// other's points and the result does not depend on which window ran first.
struct LatticeWindow {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  SampleLattice* lattice = nullptr;
  int far_x = INT_MAX, far_y = INT_MAX;  // lines of points held in the edge buffers
  PixelResult* far_column = nullptr;     // indexed by y - y0
  VisibilityKnots* far_column_knots = nullptr;
  PointState* far_column_state = nullptr;
  PixelResult* far_row = nullptr;  // indexed by x - x0
  VisibilityKnots* far_row_knots = nullptr;
  PointState* far_row_state = nullptr;

  PixelResult& at(int x, int y) {
    if (x == far_x) return far_column[y - y0];
    if (y == far_y) return far_row[x - x0];
    return lattice->at(x, y);
  }
  VisibilityKnots& knots(int x, int y) {
    if (x == far_x) return far_column_knots[y - y0];
    if (y == far_y) return far_row_knots[x - x0];
    return lattice->knots(x, y);
  }
  PointState& state(int x, int y) {
    if (x == far_x) return far_column_state[y - y0];
    if (y == far_y) return far_row_state[x - x0];
    return lattice->state(x, y);
  }
};

// The window over all of a lattice, with no neighbours.
inline LatticeWindow whole_lattice(SampleLattice& lattice) {
  LatticeWindow w;
  w.lattice = &lattice;
  w.x1 = lattice.points_x() - 1;
  w.y1 = lattice.points_y() - 1;
  return w;
}

// Rows of lattice points a pass works on at spacing s: y0, y0 + s, ... y1.
inline int lattice_rows(const LatticeWindow& w, int s) {
  return (w.y1 - w.y0) / s + 1;
}

// Casts the rays of the start lattice (spacing `start`) in rows [row_lo, row_hi) of the
// window. Returns the number of rays cast.
int64_t sample_start_rows(LatticeWindow& w, int start, int row_lo, int row_hi,
                          const SampleSource& source);

// Refines squares of side s to s / 2 in rows [row_lo, row_hi) of the finer lattice: every new
// point is either sampled or filled by interpolation from the square it lies in. Reads only
// points at spacing s, so rows may be refined in any order or in parallel. Returns rays cast.
int64_t refine_rows(LatticeWindow& w, int s, int row_lo, int row_hi, const SampleSource& source,
                    const AdaptiveSettings& settings);

// The whole window, start spacing to final spacing, in one thread. Returns rays cast. With
// resume_spacing > 0 the window already holds a frame refined to that spacing (same view):
// only the levels below it are added.
int64_t sample_window(LatticeWindow& w, const SampleSource& source,
                      const AdaptiveSettings& settings, int resume_spacing = 0);

}  // namespace vista

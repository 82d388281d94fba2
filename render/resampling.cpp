// Separable resampling filters over the lattice at the frame's final spacing.
#include "render/resampling.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "core/rt/worker_pool.h"
#include "render/adaptive_sampling.h"

namespace vista {
namespace {

constexpr const char* kNames[] = {"box", "bilinear", "biquadratic", "piecewise_quadratic",
                                  "bicubic"};

glm::vec4 rgba(const PixelResult& p) {
  return glm::vec4(p.color, p.alpha);
}

// Tap weights for each output phase 0..spacing-1: taps at sample offsets -1, 0, 1, 2.
struct Taps {
  float w[4];
};

Taps taps_for(ResamplingFilter f, int phase, int spacing) {
  const double frac = double(phase) / spacing;
  Taps t;
  for (int k = 0; k < 4; ++k) t.w[k] = float(resampling_weight(f, frac - (k - 1)));
  return t;
}

// Sample i of a line of n values, extended linearly past either end.
template <class Get>
glm::vec4 extended(const Get& get, int i, int n) {
  if (i < 0) return get(0) + float(i) * (get(1) - get(0));
  if (i >= n) return get(n - 1) + float(i - n + 1) * (get(n - 1) - get(n - 2));
  return get(i);
}

}  // namespace

ResamplingFilter parse_resampling_filter(std::string_view name) {
  for (int i = 0; i < 5; ++i)
    if (name == kNames[i]) return ResamplingFilter(i);
  throw InputError("resampling filter", "unknown filter '" + std::string(name) +
                                            "' (choose box, bilinear, biquadratic, "
                                            "piecewise_quadratic or bicubic)");
}

const char* resampling_filter_name(ResamplingFilter f) {
  return kNames[int(f)];
}

double resampling_weight(ResamplingFilter f, double d) {
  const double a = std::abs(d);
  switch (f) {
    case ResamplingFilter::box:
      return (d > -0.5 && d <= 0.5) ? 1.0 : 0.0;  // half way between two samples: the lower
    case ResamplingFilter::bilinear:
      return a < 1.0 ? 1.0 - a : 0.0;
    case ResamplingFilter::biquadratic:
      if (a < 0.5) return 0.75 - a * a;
      if (a < 1.5) return 0.5 * (a - 1.5) * (a - 1.5);
      return 0.0;
    case ResamplingFilter::piecewise_quadratic:
      if (a <= 0.5) return 1.0 - 2.0 * a * a;
      if (a < 1.5) return a * a - 2.5 * a + 1.5;
      return 0.0;
    case ResamplingFilter::bicubic:
    default:
      if (a < 1.0) return (1.5 * a - 2.5) * a * a + 1.0;
      if (a < 2.0) return ((-0.5 * a + 2.5) * a - 4.0) * a + 2.0;
      return 0.0;
  }
}

void resample(const SampleLattice& lattice, int spacing, ResamplingFilter filter, ColorImage& image,
              std::vector<glm::vec4>& scratch) {
  image.resize(lattice.image_width(), lattice.image_height());
  const size_t rows = size_t((lattice.points_y() - 1) / spacing + 1);
  if (scratch.size() < size_t(image.width) * rows) scratch.resize(size_t(image.width) * rows);
  for (int pass = 0; pass < 2; ++pass)
    resample_part(lattice, spacing, filter, image, scratch, pass, 0, 1);
}

void copy_sample_rows(const SampleLattice& lattice, ColorImage& image, int y0, int y1) {
  const int W = lattice.image_width();
  y1 = std::min(y1, lattice.image_height());
  for (int y = std::max(0, y0); y < y1; ++y)
    for (int x = 0; x < W; ++x) image.at(x, y) = rgba(lattice.at(x, y));
}

void resample_part(const SampleLattice& lattice, int spacing, ResamplingFilter filter,
                   ColorImage& image, std::vector<glm::vec4>& scratch, int pass, int part,
                   int parts) {
  const int W = lattice.image_width(), H = lattice.image_height();
  auto slice = [&](int n, int* lo, int* hi) {
    const Slice s = slice_of(n, part, parts);
    *lo = s.begin;
    *hi = s.end;
  };
  int lo, hi;
  if (spacing == 1) {
    if (pass == 1) return;
    slice(H, &lo, &hi);
    copy_sample_rows(lattice, image, lo, hi);
    return;
  }
  const int nx = (lattice.points_x() - 1) / spacing + 1;
  const int ny = (lattice.points_y() - 1) / spacing + 1;
  Taps phases[kMaxStartSpacing];
  for (int p = 0; p < spacing; ++p) phases[p] = taps_for(filter, p, spacing);

  if (pass == 0) {
    // Horizontal: each lattice row to W output columns.
    slice(ny, &lo, &hi);
    // A row's samples are read a run at a time (extended past either end as the taps reach),
    // then each output column is its phase's weighted sum: no division or lattice read per
    // column.
    constexpr int kRun = 128;
    glm::vec4 run[kRun + 3];
    const int intervals = (W - 1) / spacing + 1;  // lattice intervals an output column starts in
    for (int j = lo; j < hi; ++j) {
      const int ly = j * spacing;
      auto get = [&](int i) { return rgba(lattice.at(i * spacing, ly)); };
      glm::vec4* out = scratch.data() + size_t(j) * W;
      for (int c0 = 0; c0 < intervals; c0 += kRun) {
        const int c1 = std::min(c0 + kRun, intervals);
        for (int i = c0 - 1; i <= c1 + 1; ++i) run[i - c0 + 1] = extended(get, i, nx);
        for (int i0 = c0; i0 < c1; ++i0) {
          const glm::vec4* v4 = run + (i0 - c0);  // samples i0 - 1 .. i0 + 2
          const int x0 = i0 * spacing, n = std::min(spacing, W - x0);
          for (int p = 0; p < n; ++p) {
            const Taps& t = phases[p];
            glm::vec4 v(0.0f);
            for (int k = 0; k < 4; ++k)
              if (t.w[k] != 0.0f) v += t.w[k] * v4[k];
            out[x0 + p] = v;
          }
        }
      }
    }
    return;
  }
  // Vertical.
  slice(H, &lo, &hi);
  for (int y = lo; y < hi; ++y) {
    const int j0 = y / spacing;
    const Taps& t = phases[y % spacing];
    if (j0 >= 1 && j0 + 2 < ny) {
      // All four rows inside the lattice: a plain weighted sum of rows, which vectorises.
      const glm::vec4* r[4];
      for (int k = 0; k < 4; ++k) r[k] = scratch.data() + size_t(j0 + k - 1) * W;
      glm::vec4* out = &image.at(0, y);
      for (int x = 0; x < W; ++x)
        out[x] = t.w[0] * r[0][x] + t.w[1] * r[1][x] + t.w[2] * r[2][x] + t.w[3] * r[3][x];
      continue;
    }
    for (int x = 0; x < W; ++x) {
      auto get = [&](int j) { return scratch[size_t(j) * W + x]; };
      glm::vec4 v(0.0f);
      for (int k = 0; k < 4; ++k)
        if (t.w[k] != 0.0f) v += t.w[k] * extended(get, j0 + k - 1, ny);
      image.at(x, y) = v;
    }
  }
}

}  // namespace vista

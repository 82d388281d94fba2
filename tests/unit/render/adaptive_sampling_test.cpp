// Partial subdivision casts fewer rays than full subdivision and misses no edge a coarse
// square's corners can see; the paper's Fig. 13 counts (51 against 31) on a reconstruction.
#include "render/adaptive_sampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "core/error.h"

namespace vista {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A binary picture sampled on demand; counts the rays it is asked for.
class Picture final : public SampleSource {
 public:
  explicit Picture(std::function<bool(int, int)> inside) : inside_(std::move(inside)) {}
  RayResult sample(int x, int y) const override {
    ++rays;
    RayResult r;
    r.color = glm::vec3(inside_(x, y) ? 1.0f : 0.0f);
    r.alpha = 1.0f;
    return r;
  }
  bool inside(int x, int y) const { return inside_(x, y); }
  mutable int rays = 0;

 private:
  std::function<bool(int, int)> inside_;
};

struct Sampled {
  SampleLattice lattice;
  int64_t rays = 0;
};

// One window over the whole lattice of an n x n square picture.
Sampled sample(const Picture& picture, int n, int start, Subdivision subdivision,
               int final_spacing = 1) {
  Sampled run;
  run.lattice.reset(n + 1, n + 1, start);
  LatticeWindow w = whole_lattice(run.lattice);
  AdaptiveSettings s;
  s.start_spacing = start;
  s.final_spacing = final_spacing;
  s.subdivision = subdivision;
  s.threshold = 0.25f;
  run.rays = sample_window(w, picture, s);
  return run;
}

// One start square of 8 pixels (a 9 x 9 lattice) sampled from `source` in one window: the
// rays cast.
int64_t sample_square_of_8(SampleLattice& lattice, const SampleSource& source, float threshold) {
  lattice.reset(9, 9, 8);
  LatticeWindow w = whole_lattice(lattice);
  AdaptiveSettings s;
  s.start_spacing = 8;
  s.threshold = threshold;
  return sample_window(w, source, s);
}

// Half-plane n . (x, y) > offset, n at `degrees` from the x axis.
std::function<bool(int, int)> half_plane(double degrees, double offset) {
  const double c = std::cos(degrees * kPi / 180.0), s = std::sin(degrees * kPi / 180.0);
  return [=](int x, int y) { return c * x + s * y > offset; };
}

TEST(AdaptiveSampling, OneDifferingCornerByHand) {
  // A 2 x 2 square whose corner (0, 0) alone differs. Full subdivision adds all five points;
  // partial adds the midpoints of the two edges at that corner and the centre.
  const Picture p([](int x, int y) { return x == 0 && y == 0; });
  EXPECT_EQ(sample(p, 2, 2, Subdivision::full).rays, 4 + 5);
  EXPECT_EQ(sample(p, 2, 2, Subdivision::partial).rays, 4 + 3);
  const Sampled partial = sample(p, 2, 2, Subdivision::partial);
  EXPECT_EQ(partial.lattice.state(2, 1), PointState::filled);  // its ends agree
  EXPECT_EQ(partial.lattice.state(1, 2), PointState::filled);
  EXPECT_EQ(partial.lattice.state(1, 0), PointState::sampled);
  EXPECT_EQ(partial.lattice.state(1, 1), PointState::sampled);
}

TEST(AdaptiveSampling, PaperFigure13Counts) {
  // The figure itself is lost; this is a reconstruction with the counts the caption gives:
  // one 8 x 8 square refined from its corners to single pixels, over an edge that crosses it
  // with a bend and a notch cut into one corner (the intersection of two half-planes).
  const auto a = half_plane(105, 2.5), b = half_plane(330, -3.5);
  const Picture p([&](int x, int y) { return a(x, y) && b(x, y); });
  const Sampled full = sample(p, 8, 8, Subdivision::full);
  const Sampled partial = sample(p, 8, 8, Subdivision::partial);
  EXPECT_EQ(full.rays, 51);
  EXPECT_EQ(partial.rays, 31);
  // Full subdivision finds every lattice point's true value. Partial subdivision pays for its
  // twenty rays saved where the object touches the square's left edge between two outside
  // corners (0, 0) and (0, 8): an edge whose ends agree is never looked into.
  int partial_misses = 0;
  for (int y = 0; y <= 8; ++y)
    for (int x = 0; x <= 8; ++x) {
      const float truth = p.inside(x, y) ? 1.0f : 0.0f;
      EXPECT_EQ(full.lattice.at(x, y).color.r, truth) << x << ", " << y;
      if (partial.lattice.at(x, y).color.r != truth) {
        ++partial_misses;
        EXPECT_EQ(x, 0) << "partial subdivision missed " << x << ", " << y;
      }
    }
  EXPECT_GT(partial_misses, 0);
}

TEST(AdaptiveSampling, UniformPictureCastsOnlyTheStartLattice) {
  const Picture p([](int, int) { return true; });
  const Sampled run = sample(p, 64, 16, Subdivision::partial);
  EXPECT_EQ(run.rays, 5 * 5);
  for (int y = 0; y <= 64; ++y)
    for (int x = 0; x <= 64; ++x) {
      ASSERT_NE(run.lattice.state(x, y), PointState::empty);
      ASSERT_EQ(run.lattice.at(x, y).color.r, 1.0f);
    }
}

TEST(AdaptiveSampling, StraightEdgesReproducedExactlyWithFewerRays) {
  // A straight edge crossing a square always separates two of its corners along some edge,
  // so partial subdivision finds it down to single pixels: the result equals sampling every
  // pixel, while full subdivision casts at least as many rays.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(0.0, 360.0), offset(-20.0, 60.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Picture p(half_plane(angle(rng), offset(rng)));
    const Sampled partial = sample(p, 48, 16, Subdivision::partial);
    const Sampled full = sample(p, 48, 16, Subdivision::full);
    EXPECT_LE(partial.rays, full.rays);
    EXPECT_LE(partial.rays, 49 * 49);
    for (int y = 0; y <= 48; ++y)
      for (int x = 0; x <= 48; ++x)
        ASSERT_EQ(partial.lattice.at(x, y).color.r, p.inside(x, y) ? 1.0f : 0.0f)
            << "trial " << trial << " at " << x << ", " << y;
  }
}

TEST(AdaptiveSampling, SurfaceSequencesRefineWhereColoursAgree) {
  // Same colour, different surfaces met: still refined (the paper's isosurface-sequence test).
  class Surfaces final : public SampleSource {
   public:
    RayResult sample(int x, int) const override {
      RayResult r;
      r.color = glm::vec3(0.5f);
      r.surfaces = x < 5 ? 1u : 2u;
      return r;
    }
  } source;
  SampleLattice lattice;
  EXPECT_GT(sample_square_of_8(lattice, source, 1.0f), 4);  // colours alone would never refine
  for (int y = 0; y <= 8; ++y)
    for (int x = 0; x <= 8; ++x) EXPECT_EQ(lattice.at(x, y).surfaces, x < 5 ? 1u : 2u);
}

TEST(AdaptiveSampling, RowsInAnyOrderGiveTheSameLattice) {
  const Picture p([](int x, int y) { return (x - 20) * (x - 20) + (y - 23) * (y - 23) < 150; });
  auto run = [&](bool reverse) {
    SampleLattice lattice;
    lattice.reset(49, 49, 16);
    LatticeWindow w = whole_lattice(lattice);
    AdaptiveSettings s;
    s.start_spacing = 16;
    sample_start_rows(w, 16, 0, lattice_rows(w, 16), p);
    for (int sp = 16; sp > 1; sp /= 2) {
      const int rows = lattice_rows(w, sp / 2);
      for (int k = 0; k < rows; ++k) {
        const int r = reverse ? rows - 1 - k : k;
        refine_rows(w, sp, r, r + 1, p, s);
      }
    }
    return lattice;
  };
  const SampleLattice a = run(false), b = run(true);
  for (int y = 0; y <= 48; ++y)
    for (int x = 0; x <= 48; ++x) {
      ASSERT_EQ(a.state(x, y), b.state(x, y));
      ASSERT_EQ(a.at(x, y).color.r, b.at(x, y).color.r);
    }
}

TEST(AdaptiveSampling, FinalSpacingStopsRefinement) {
  const Picture p(half_plane(30, 10));
  const Sampled run = sample(p, 32, 16, Subdivision::partial, 4);
  for (int y = 0; y <= 32; ++y)
    for (int x = 0; x <= 32; ++x)
      EXPECT_EQ(run.lattice.state(x, y) != PointState::empty, x % 4 == 0 && y % 4 == 0);
}

// A frame keeps a ray's one knot in its record when the record is that knot (one opaque
// surface), its knots apart otherwise; a point filled from a neighbour gets the neighbour's
// knots, not knots made from the fill's mean colour.
TEST(AdaptiveSampling, KnotsKeptInTheRecordOrApartAndFilledFromTheFirst) {
  class Knotted final : public SampleSource {
   public:
    RayResult sample(int x, int y) const override {
      RayResult r;
      const bool opaque = x < 4;  // left: one opaque knot; right: two translucent ones
      r.color = opaque ? glm::vec3(1.0f, 0.0f, 0.0f) : glm::vec3(0.1f, 0.2f, 0.3f);
      r.alpha = opaque ? 1.0f : 0.6f;
      r.depth = opaque ? 5.0f : 7.0f;
      r.surfaces = opaque ? 1u : 2u;
      r.knot_count = opaque ? 1 : 2;
      r.knots[0] = opaque ? VisibilityKnot{5.0f, 1.0f, r.color}
                          : VisibilityKnot{6.0f, 0.3f, glm::vec3(0.05f, 0.1f, 0.15f)};
      r.knots[1] = {7.0f, 0.6f, r.color};
      // The opaque half's colour differs a little from pixel to pixel (less than the
      // threshold), so its fills are means unlike either neighbour.
      if (opaque) r.color.g = r.knots[0].color.g = 0.02f * float(x + y);
      return r;
    }
  } source;
  SampleLattice lattice;
  sample_square_of_8(lattice, source, 0.25f);
  for (int y = 0; y <= 8; ++y)
    for (int x = 0; x <= 8; ++x) {
      const PixelResult& p = lattice.at(x, y);
      const RayResult ray = source.sample(x, y);
      ASSERT_EQ(p.knot_count, ray.knot_count) << x << "," << y;
      if (lattice.state(x, y) == PointState::sampled) {
        // The record holds an opaque ray's knot; a translucent ray's are apart.
        EXPECT_EQ(p.knots_apart, x >= 4) << x << "," << y;
        for (int k = 0; k < p.knot_count; ++k) {
          const VisibilityKnot got = knot_of(p, lattice.knots(x, y), k);
          EXPECT_EQ(got.t, ray.knots[k].t);
          EXPECT_EQ(got.alpha, ray.knots[k].alpha);
          EXPECT_EQ(got.color, ray.knots[k].color);
        }
      }
    }
  // A filled point between two opaque samples of different colours: the knot is its first
  // neighbour's, whatever its own (mean) colour.
  bool checked = false;
  for (int y = 0; y <= 8; ++y)
    for (int x = 1; x < 4; ++x) {
      if (lattice.state(x, y) != PointState::filled) continue;
      const PixelResult& p = lattice.at(x, y);
      ASSERT_EQ(p.knot_count, 1);
      const VisibilityKnot got = knot_of(p, lattice.knots(x, y), 0);
      EXPECT_EQ(got.t, 5.0f);
      EXPECT_NE(got.color, p.color) << "a fill's knot is its neighbour's, not its mean";
      checked = true;
    }
  EXPECT_TRUE(checked);
}

TEST(AdaptiveSampling, SettingsValidated) {
  AdaptiveSettings s;
  EXPECT_NO_THROW(validate_adaptive_settings(s));
  s.start_spacing = 3;
  EXPECT_THROW(validate_adaptive_settings(s), InputError);
  s.start_spacing = 128;
  EXPECT_THROW(validate_adaptive_settings(s), InputError);
  s.start_spacing = 4;
  s.final_spacing = 8;
  EXPECT_THROW(validate_adaptive_settings(s), InputError);
  s.final_spacing = 1;
  s.threshold = NAN;
  EXPECT_THROW(validate_adaptive_settings(s), InputError);
}

}  // namespace
}  // namespace vista

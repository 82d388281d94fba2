// Tests of the cell cubic: it equals trilinear interpolation along the ray, and its roots and
// maximum agree with dense brute-force sampling.
#include "render/trilinear.h"

#include <gtest/gtest.h>

#include <random>

namespace vista {
namespace {

TEST(Trilinear, CornersAndCentre) {
  const float c[8] = {0, 1, 2, 3, 4, 5, 6, 7};
  for (int q = 0; q < 8; ++q)
    EXPECT_DOUBLE_EQ(trilinear(c, glm::dvec3(q & 1, (q >> 1) & 1, (q >> 2) & 1)), c[q]);
  EXPECT_DOUBLE_EQ(trilinear(c, glm::dvec3(0.5)), 3.5);
}

TEST(Trilinear, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> val(-10, 10);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  for (int it = 0; it < 200; ++it) {
    float c[8];
    for (float& x : c) x = val(rng);
    const glm::dvec3 p(u(rng), u(rng), u(rng));
    const glm::dvec3 g = trilinear_gradient(c, p);
    for (int a = 0; a < 3; ++a) {
      glm::dvec3 h(0.0);
      h[a] = 1e-6;
      EXPECT_NEAR(g[a], (trilinear(c, p + h) - trilinear(c, p - h)) / 2e-6, 1e-5);
    }
  }
}

TEST(RayCubic, EqualsTrilinearAlongTheRay) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> val(0, 1000);
  std::uniform_real_distribution<double> u(0, 1), d(-1, 1);
  for (int it = 0; it < 500; ++it) {
    float c[8];
    for (float& x : c) x = val(rng);
    const glm::dvec3 p0(u(rng), u(rng), u(rng)), dir(d(rng), d(rng), d(rng));
    const RayCubic f = trilinear_along_ray(c, p0, dir);
    for (double s : {0.0, 0.1, 0.37, 0.8}) EXPECT_NEAR(f(s), trilinear(c, p0 + dir * s), 1e-9);
  }
}

TEST(RayCubic, FindsThreeRootsOfOneCubicInOrder) {
  // f(s) = (s - 0.2)(s - 0.5)(s - 0.8) + 7, iso 7.
  RayCubic f;
  f.a3 = 1.0;
  f.a2 = -1.5;
  f.a1 = 0.2 * 0.5 + 0.2 * 0.8 + 0.5 * 0.8;
  f.a0 = -0.08 + 7.0;
  double r[kMaxCubicCrossings];
  int8_t side = 0;
  ASSERT_EQ(ray_cubic_crossings(f, 7.0, 1.0, &side, r), 3);
  EXPECT_EQ(side, 1);
  EXPECT_NEAR(r[0], 0.2, 1e-12);
  EXPECT_NEAR(r[1], 0.5, 1e-12);
  EXPECT_NEAR(r[2], 0.8, 1e-12);
}

TEST(RayCubic, RootsAgreeWithDenseSignChanges) {
  // Where dense sampling sees an isolated sign change, the solver finds a root within the
  // sampling interval; and it never reports more roots than there are.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> val(0, 100);
  std::uniform_real_distribution<double> u(0, 1), d(-1.5, 1.5);
  int compared = 0;
  for (int it = 0; it < 3000; ++it) {
    float c[8];
    for (float& x : c) x = val(rng);
    const RayCubic f = trilinear_along_ray(c, {u(rng), u(rng), u(rng)}, {d(rng), d(rng), d(rng)});
    const double iso = 50.0, L = 1.0;
    double r[kMaxCubicCrossings];
    int8_t side = 0;
    const int n = ray_cubic_crossings(f, iso, L, &side, r);
    const int N = 20000;
    std::vector<double> changes;
    double prev = f(0.0) - iso;
    for (int i = 1; i <= N; ++i) {
      const double s = L * i / N, g = f(s) - iso;
      if ((prev < 0) != (g < 0)) changes.push_back(s);
      prev = g;
    }
    if (int(changes.size()) != n) continue;  // tangencies closer than the sampling: skip
    ++compared;
    for (int k = 0; k < n; ++k) EXPECT_NEAR(r[k], changes[k], L / N + 1e-12);
    for (int k = 0; k < n; ++k) EXPECT_NEAR(f(r[k]), iso, 1e-9);
  }
  EXPECT_GT(compared, 2900);
}

TEST(RayCubic, MaxIsExact) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> val(0, 100);
  std::uniform_real_distribution<double> u(0, 1), d(-1.5, 1.5);
  for (int it = 0; it < 500; ++it) {
    float c[8];
    for (float& x : c) x = val(rng);
    const RayCubic f = trilinear_along_ray(c, {u(rng), u(rng), u(rng)}, {d(rng), d(rng), d(rng)});
    double brute = -1e30;
    for (int i = 0; i <= 100000; ++i) brute = std::max(brute, f(i / 100000.0));
    const double m = ray_cubic_max(f, 1.0);
    EXPECT_GE(m, brute - 1e-9);
    EXPECT_LE(m, brute + 1e-6);
  }
}

// Critical points a hair inside or outside the segment's ends, single or nearly double: the
// quick test for cubics without one must never drop one that lies inside. The maximum is
// known exactly: the largest of the ends and the critical points inside.
TEST(RayCubic, CriticalPointsNearTheEndsAreNotLost) {
  int inside = 0;
  for (double vertex :
       {-1e-6, -1e-9, 1e-9, 1e-6, 0.5, 1.0 - 1e-6, 1.0 - 1e-9, 1.0 + 1e-9, 1.0 + 1e-6})
    for (double half_gap : {0.0, 1e-9, 1e-7, 1e-4, 0.3})
      for (double a3 : {1.0, -1.0, 1e-6}) {
        // f'(s) = 3 a3 (s - r1) (s - r2), f(0) = 0.25
        const double r1 = vertex - half_gap, r2 = vertex + half_gap;
        RayCubic f;
        f.a3 = a3;
        f.a2 = -1.5 * a3 * (r1 + r2);
        f.a1 = 3.0 * a3 * r1 * r2;
        f.a0 = 0.25;
        double want = std::max(f(0.0), f(1.0));
        for (double r : {r1, r2})
          if (r > 0.0 && r < 1.0) {
            want = std::max(want, f(r));
            ++inside;
          }
        const double m = ray_cubic_max(f, 1.0);
        EXPECT_NEAR(m, want, 1e-12 * (1.0 + std::abs(want)))
            << "vertex " << vertex << ", gap " << half_gap << ", a3 " << a3;
        // A surface just below a maximum inside is crossed twice near it (once if the maximum
        // is too close to an end for the second), never missed.
        if (a3 > 0.0 && half_gap >= 1e-4 && r1 > 0.0 && r1 < 0.5) {
          const double iso = f(r1) - 1e-12;
          int8_t side = 0;
          double roots[kMaxCubicCrossings];
          EXPECT_GE(ray_cubic_crossings(f, iso, 1.0, &side, roots, 0.0), 1)
              << "vertex " << vertex << ", gap " << half_gap;
        }
      }
  EXPECT_GT(inside, 20);
}

// The Bernstein bound never passes over a cubic that reaches the floor (dense samples and
// ray_cubic_max both stay below it), and it spares most cubics that do stay below.
TEST(RayCubic, StaysBelowOnlyWhereTheMaximumDoes) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> val(0, 3000);
  std::uniform_real_distribution<double> u(0, 1), d(-1.5, 1.5), len(0.0, 1.8);
  int below = 0, spared = 0;
  for (int it = 0; it < 4000; ++it) {
    float c[8];
    for (float& x : c) x = val(rng);
    const RayCubic f = trilinear_along_ray(c, {u(rng), u(rng), u(rng)}, {d(rng), d(rng), d(rng)});
    const double s_end = it % 10 == 0 ? 1e-12 : len(rng);
    const double m = ray_cubic_max(f, s_end);
    double brute = -1e30;
    for (int i = 0; i <= 2000; ++i) brute = std::max(brute, f(s_end * i / 2000.0));
    // Floors around the maximum, down to a hair above it and exactly at it.
    for (const double floor : {m - 50.0, m - 1e-3, m, m + 1e-6, m + 1e-3, m + 5.0, m + 200.0}) {
      if (ray_cubic_stays_below(f, s_end, floor)) {
        ASSERT_LT(m, floor) << "it " << it;
        ASSERT_LT(brute, floor) << "it " << it;
        ++spared;
      }
      below += m < floor;
    }
  }
  EXPECT_GT(spared, below / 3);  // the test passes over a good share of what it could
}

TEST(RayCubic, DegenerateCubicsAreStable) {
  double r[kMaxCubicCrossings];
  int8_t side = 0;
  RayCubic zero;  // f == iso everywhere: a surface lying along the ray is not a crossing
  EXPECT_EQ(ray_cubic_crossings(zero, 0.0, 1.0, &side, r), 0);
  RayCubic flat;
  flat.a0 = 5.0;
  side = 0;
  EXPECT_EQ(ray_cubic_crossings(flat, 4.0, 1.0, &side, r), 0);
  RayCubic tiny;  // a3 at the edge of underflow must not produce NaN roots
  tiny.a3 = 1e-300;
  tiny.a1 = 1.0;
  tiny.a0 = -0.25;
  side = 0;
  ASSERT_EQ(ray_cubic_crossings(tiny, 0.0, 1.0, &side, r), 1);
  EXPECT_NEAR(r[0], 0.25, 1e-12);
}

TEST(RayCubic, RootsOnSegmentEndsAreReportedOnce) {
  double r[kMaxCubicCrossings];
  RayCubic lin;  // f(s) = s
  lin.a1 = 1.0;
  int8_t side = 0;
  EXPECT_EQ(ray_cubic_crossings(lin, 0.0, 0.0, &side, r), 0);  // zero length
  side = 0;  // the ray starts exactly on the surface
  ASSERT_EQ(ray_cubic_crossings(lin, 0.0, 1.0, &side, r), 1);
  EXPECT_EQ(r[0], 0.0);
  side = 1;  // the previous segment already ended on the surface (f >= iso counts as inside)
  EXPECT_EQ(ray_cubic_crossings(lin, 0.0, 1.0, &side, r), 0);
  side = -1;  // root exactly at the end of this segment
  ASSERT_EQ(ray_cubic_crossings(lin, 1.0, 1.0, &side, r), 1);
  EXPECT_EQ(r[0], 1.0);
  EXPECT_EQ(side, 1);
  // ...and the next segment, starting on the root, does not report it again.
  RayCubic next;
  next.a0 = 1.0;
  next.a1 = 1.0;
  EXPECT_EQ(ray_cubic_crossings(next, 1.0, 1.0, &side, r), 0);
}

// A cell the surface does not cross (f on one side of the iso everywhere, by far more than
// rounding, as most cells of a surface's masks are) keeps the side it is on; where the side
// carried in is the other one, the crossing at the face they share is still reported.
TEST(RayCubic, CellsClearOfTheSurfaceKeepOrReportTheCarriedSide) {
  double r[kMaxCubicCrossings];
  RayCubic above, below, dipping;  // 5 + s; -5 + s; s^2 - s + 0.26 (> 0, dips to 0.01)
  above.a0 = 5.0;
  above.a1 = 1.0;
  below.a0 = -5.0;
  below.a1 = 1.0;
  dipping.a0 = 0.26;
  dipping.a1 = -1.0;
  dipping.a2 = 1.0;
  for (const int carried : {0, 1}) {
    int8_t side = int8_t(carried);
    EXPECT_EQ(ray_cubic_crossings(above, 0.0, 1.0, &side, r), 0);
    EXPECT_EQ(side, 1);
    side = int8_t(carried);
    EXPECT_EQ(ray_cubic_crossings(dipping, 0.0, 1.0, &side, r), 0);
    EXPECT_EQ(side, 1);
  }
  int8_t side = -1;
  ASSERT_EQ(ray_cubic_crossings(above, 0.0, 1.0, &side, r), 1);
  EXPECT_EQ(r[0], 0.0);
  EXPECT_EQ(side, 1);
  side = 1;
  ASSERT_EQ(ray_cubic_crossings(below, 0.0, 1.0, &side, r), 1);
  EXPECT_EQ(r[0], 0.0);
  EXPECT_EQ(side, -1);
  side = 0;
  EXPECT_EQ(ray_cubic_crossings(below, 0.0, 1.0, &side, r), 0);
  EXPECT_EQ(side, -1);
  // Its Bernstein coefficients straddle the iso though it stays above: solved, not passed. An
  // iso of 0.02, above its lowest value, it crosses twice.
  side = 1;
  EXPECT_EQ(ray_cubic_crossings(dipping, 0.02, 1.0, &side, r), 2);
}

TEST(RayCubic, CrossingHiddenByRoundingAtACellFaceIsFound) {
  // Cell A's cubic ends a hair below the iso; cell B's starts a hair above it. Comparing
  // samples inside each cell would see no sign change anywhere.
  RayCubic a, b;
  a.a0 = -1.0;
  a.a1 = 1.0 - 1e-15;  // ends at -1e-15
  b.a0 = 1e-15;
  b.a1 = 1.0;
  int8_t side = 0;
  double r[kMaxCubicCrossings];
  EXPECT_EQ(ray_cubic_crossings(a, 0.0, 1.0, &side, r), 0);
  EXPECT_EQ(side, -1);
  ASSERT_EQ(ray_cubic_crossings(b, 0.0, 1.0, &side, r), 1);
  EXPECT_EQ(r[0], 0.0);
}

}  // namespace
}  // namespace vista

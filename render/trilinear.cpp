// Cubic restriction of the trilinear interpolant to a ray, and robust root isolation on it.
#include "render/trilinear.h"

#include <algorithm>
#include <cmath>

namespace vista {

RayCubic trilinear_along_ray(const float cf[8], const glm::dvec3& p0, const glm::dvec3& d) {
  double c[8];
  for (int i = 0; i < 8; ++i) c[i] = cf[i];
  // f = k0 + k1 u + k2 v + k3 w + k4 uv + k5 uw + k6 vw + k7 uvw with u = p0.x + s d.x, ...
  const double k0 = c[0], k1 = c[1] - c[0], k2 = c[2] - c[0], k3 = c[4] - c[0];
  const double k4 = c[3] - c[2] - c[1] + c[0], k5 = c[5] - c[4] - c[1] + c[0];
  const double k6 = c[6] - c[4] - c[2] + c[0];
  const double k7 = c[7] - c[6] - c[5] - c[3] + c[4] + c[2] + c[1] - c[0];
  const double ua = p0.x, ub = d.x, va = p0.y, vb = d.y, wa = p0.z, wb = d.z;
  RayCubic f;
  f.a0 = k0 + k1 * ua + k2 * va + k3 * wa + k4 * ua * va + k5 * ua * wa + k6 * va * wa +
         k7 * ua * va * wa;
  f.a1 = k1 * ub + k2 * vb + k3 * wb + k4 * (ua * vb + ub * va) + k5 * (ua * wb + ub * wa) +
         k6 * (va * wb + vb * wa) + k7 * (ub * va * wa + ua * vb * wa + ua * va * wb);
  f.a2 = k4 * ub * vb + k5 * ub * wb + k6 * vb * wb +
         k7 * (ua * vb * wb + ub * va * wb + ub * vb * wa);
  f.a3 = k7 * ub * vb * wb;
  return f;
}

namespace {

// Critical points of f in (0, s_end), sorted; returns the count (0..2).
int critical_points(const RayCubic& f, double s_end, double out[2]) {
  const double a = 3.0 * f.a3, b = 2.0 * f.a2, c = f.a1;
  // Most cells: f' keeps one sign over [0, s_end] (its values at both ends of one sign and far
  // from zero, its vertex -b / 2a outside), so it has no root there, found without the square
  // root and divisions. The margin is far beyond the rounding of the roots below, which near a
  // double root grows to the square root of the precision, so where it holds they too would
  // all fall outside.
  const double d0 = c, d1 = (a * s_end + b) * s_end + c;
  const double margin = 1e-8 * ((std::abs(a) * s_end + std::abs(b)) * s_end + std::abs(c));
  if (std::min(std::abs(d0), std::abs(d1)) > margin && (d0 > 0.0) == (d1 > 0.0)) {
    const double two_a_vertex = -b;  // 2a times the vertex
    const bool vertex_out =
        a == 0.0 || (a > 0.0 ? two_a_vertex <= 0.0 || two_a_vertex >= 2.0 * a * s_end
                             : two_a_vertex >= 0.0 || two_a_vertex <= 2.0 * a * s_end);
    if (vertex_out) return 0;
  }
  double r[2];
  int n = 0;
  if (a == 0.0) {
    if (b != 0.0) r[n++] = -c / b;
  } else {
    const double disc = b * b - 4.0 * a * c;
    if (disc >= 0.0) {
      // The stable form avoids cancellation when b*b >> 4ac.
      const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
      if (q != 0.0) {
        r[n++] = q / a;
        r[n++] = c / q;
      } else {
        r[n++] = 0.0;  // b == 0 and disc == 0: a double critical point at 0
      }
    }
  }
  int m = 0;
  for (int i = 0; i < n; ++i)
    if (r[i] > 0.0 && r[i] < s_end && std::isfinite(r[i])) out[m++] = r[i];
  if (m == 2 && out[0] > out[1]) std::swap(out[0], out[1]);
  return m;
}

// The range of f's Bernstein coefficients on [0, s_end], within which f stays there, and a
// margin far beyond the rounding of evaluating f (1e-9 of its terms).
struct BernsteinRange {
  double lo, hi, margin;
};
BernsteinRange bernstein_range(const RayCubic& f, double s_end) {
  // f(s_end x) = a0 + c1 x + c2 x^2 + c3 x^3 on x in [0, 1].
  const double c1 = f.a1 * s_end, c2 = f.a2 * s_end * s_end, c3 = f.a3 * s_end * s_end * s_end;
  // A third by multiplication: two divisions were an eighth of the solver's time, and the
  // rounding this moves is ten million times inside the margin.
  constexpr double kThird = 1.0 / 3.0;
  const double b1 = f.a0 + c1 * kThird, b2 = f.a0 + (2.0 * c1 + c2) * kThird,
               b3 = f.a0 + c1 + c2 + c3;
  return {std::min(std::min(f.a0, b1), std::min(b2, b3)),
          std::max(std::max(f.a0, b1), std::max(b2, b3)),
          1e-9 * (std::abs(f.a0) + std::abs(c1) + std::abs(c2) + std::abs(c3) + 1.0)};
}

int8_t side_of(double g) {
  return g >= 0.0 ? 1 : -1;
}

// f - iso is monotonic on [a, b] and changes side (fa, fb its values at the ends):
// safeguarded Newton with bisection, from where the chord crosses, which in a cell is mostly
// within a thousandth of the root, so Newton takes three steps instead of six from the middle.
double refine_root(const RayCubic& f, double iso, double a, double b, double fa, double fb) {
  double lo = a, hi = b;
  const bool rising = fa < 0.0;
  const double chord = a + (b - a) * (fa / (fa - fb));
  double s = chord > lo && chord < hi ? chord : 0.5 * (lo + hi);
  for (int it = 0; it < 60; ++it) {
    const double g = f(s) - iso;
    if (g == 0.0) return s;
    if ((g < 0.0) == rising)
      lo = s;
    else
      hi = s;
    const double dg = f.derivative(s);
    double next = (dg != 0.0) ? s - g / dg : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - s) <= 1e-12 * (1.0 + std::abs(s)) || hi - lo <= 1e-13 * (1.0 + hi))
      return next;
    s = next;
  }
  return s;
}

}  // namespace

int ray_cubic_crossings(const RayCubic& f, double iso, double s_end, int8_t* side,
                        double roots[kMaxCubicCrossings], double tolerance) {
  if (!(s_end >= 0.0)) return 0;
  // Most cells a surface may cross hold no crossing of this ray: f stays on one side of iso by
  // far more than the rounding of the values below, so they would all lie on that side. Where
  // the side carried agrees (or none is), no root is found and that side is kept, as below,
  // without critical points; where it disagrees, below reports the crossing at the start.
  const BernsteinRange range = bernstein_range(f, s_end);
  const int8_t clear = range.lo - range.margin > iso ? 1 : (range.hi + range.margin < iso ? -1 : 0);
  if (clear != 0 && (*side == 0 || *side == clear)) {
    *side = clear;
    return 0;
  }
  double knots[4];
  int nk = 0;
  knots[nk++] = 0.0;
  double crit[2];
  const int nc = critical_points(f, s_end, crit);
  for (int i = 0; i < nc; ++i) knots[nk++] = crit[i];
  knots[nk++] = s_end;

  int count = 0;
  double ga = f(0.0) - iso;
  int8_t prev = side_of(ga);
  int first = 0;
  if (*side == 0) {
    const double g1 = f(knots[1]) - iso;
    if (ga == 0.0 && g1 != 0.0) {
      // The ray starts on the surface and leaves it. f - iso is monotonic up to the next
      // knot, so the side just after the start is the side there.
      roots[count++] = 0.0;
      ga = g1;
      prev = side_of(ga);
      first = 1;
    }
  } else if (std::abs(ga) <= tolerance) {
    // On the boundary within rounding: keep the carried side, and a value of that side so
    // that a root just after the start is still bracketed correctly.
    prev = *side;
    ga = prev > 0 ? 0.0 : -tolerance - 1e-300;
  } else if (prev != *side) {
    roots[count++] = 0.0;  // crossed exactly at the face shared with the previous cell
  }
  for (int i = first; i + 1 < nk && count < kMaxCubicCrossings; ++i) {
    const double gb = f(knots[i + 1]) - iso;
    const int8_t sb = side_of(gb);
    if (sb != prev)
      roots[count++] =
          gb == 0.0 ? knots[i + 1] : refine_root(f, iso, knots[i], knots[i + 1], ga, gb);
    prev = sb;
    ga = gb;
  }
  *side = prev;
  return count;
}

double ray_cubic_max(const RayCubic& f, double s_end, double* at) {
  double m = f(0.0), s_m = 0.0;
  auto consider = [&](double s) {
    const double v = f(s);
    if (v > m) m = v, s_m = s;
  };
  consider(s_end);
  double crit[2];
  const int nc = critical_points(f, s_end, crit);
  for (int i = 0; i < nc; ++i) consider(crit[i]);
  if (at) *at = s_m;
  return m;
}

bool ray_cubic_stays_below(const RayCubic& f, double s_end, double floor) {
  const BernsteinRange range = bernstein_range(f, s_end);
  return range.hi + range.margin <= floor;
}

}  // namespace vista

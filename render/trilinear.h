// The trilinear interpolant of one cell: value, gradient, and its cubic restriction to a ray.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>

namespace vista {

// Corners are indexed by bits: bit 0 = +i, bit 1 = +j, bit 2 = +k. Local coordinates in [0,1].
// Arithmetic is in double: corner differences in float would lose low bits of large values.
inline double trilinear(const float cf[8], const glm::dvec3& u) {
  double c[8];
  for (int i = 0; i < 8; ++i) c[i] = cf[i];
  const double x0 = c[0] + (c[1] - c[0]) * u.x, x1 = c[2] + (c[3] - c[2]) * u.x;
  const double x2 = c[4] + (c[5] - c[4]) * u.x, x3 = c[6] + (c[7] - c[6]) * u.x;
  const double y0 = x0 + (x1 - x0) * u.y, y1 = x2 + (x3 - x2) * u.y;
  return y0 + (y1 - y0) * u.z;
}

// Gradient with respect to the local (index-space) coordinates.
inline glm::dvec3 trilinear_gradient(const float cf[8], const glm::dvec3& u) {
  double c[8];
  for (int i = 0; i < 8; ++i) c[i] = cf[i];
  const double k1 = c[1] - c[0], k2 = c[2] - c[0], k3 = c[4] - c[0];
  const double k4 = c[3] - c[2] - c[1] + c[0], k5 = c[5] - c[4] - c[1] + c[0];
  const double k6 = c[6] - c[4] - c[2] + c[0];
  const double k7 = c[7] - c[6] - c[5] - c[3] + c[4] + c[2] + c[1] - c[0];
  return {k1 + k4 * u.y + k5 * u.z + k7 * u.y * u.z, k2 + k4 * u.x + k6 * u.z + k7 * u.x * u.z,
          k3 + k5 * u.x + k6 * u.y + k7 * u.x * u.y};
}

// f(s) = a3 s^3 + a2 s^2 + a1 s + a0: the interpolant along p(s) = p0 + s * d inside a cell.
struct RayCubic {
  double a3 = 0, a2 = 0, a1 = 0, a0 = 0;
  double operator()(double s) const { return ((a3 * s + a2) * s + a1) * s + a0; }
  double derivative(double s) const { return (3.0 * a3 * s + 2.0 * a2) * s + a1; }
};

RayCubic trilinear_along_ray(const float c[8], const glm::dvec3& p0, const glm::dvec3& d);

// Roots of f(s) - iso on [0, s_end], in increasing s, found by splitting at the critical
// points into monotonic pieces and bracketing each sign change (never by comparing two
// samples). `side` carries the side of the surface (+1: f >= iso, -1: f < iso) from the end
// of the previous segment of the same ray, so a crossing that falls exactly on a cell face
// is found once even when the two cells' cubics round to opposite sides of it; 0 means the
// ray starts here, and a ray starting exactly on the surface reports a root at 0. On return
// `side` holds the side at s_end. Where |f(0) - iso| <= tolerance (rounding of the cubic's
// coefficients, which the caller scales to its values), the carried side is trusted over
// f(0): a root that fell on the boundary is then not reported again by this segment.
// Returns the count (at most kMaxCubicCrossings).
inline constexpr int kMaxCubicCrossings = 4;
int ray_cubic_crossings(const RayCubic& f, double iso, double s_end, int8_t* side,
                        double roots[kMaxCubicCrossings], double tolerance = 0.0);
// A tolerance for ray_cubic_crossings on a cell whose corner values reach `magnitude`.
inline double crossing_tolerance(double magnitude, double iso) {
  return 1e-10 * (magnitude + (iso < 0 ? -iso : iso));
}

// The exact maximum of f on [0, s_end] (endpoints and interior critical points); `at`, if
// given, receives an s where it is reached.
double ray_cubic_max(const RayCubic& f, double s_end, double* at = nullptr);
// Whether f stays below `floor` on [0, s_end] by far more than the rounding of evaluating it
// (1e-9 of its terms), found without solving for critical points: on an interval a cubic lies
// within the range of its Bernstein coefficients. Where it holds, ray_cubic_max would not
// reach the floor either, so a MIP walk can pass the cell over and keep its maximum to the bit.
bool ray_cubic_stays_below(const RayCubic& f, double s_end, double floor);

}  // namespace vista

// Highway with runtime dispatch: a row's camera rays, index-space directions and clips, a vector
// of pixels at a time, each operation the scalar code's (no fused multiply-adds).
#include "render/row_ray_lanes.h"

#include <cmath>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/row_ray_lanes.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace vista {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void RowRaysLanes(const RowRayFrame& f, const double* px, int n, RowRays* out) {
  const hn::ScalableTag<double> dd;
  const int N = int(hn::Lanes(dd));
  const auto zero = hn::Zero(dd), one = hn::Set(dd, 1.0), inf = hn::Set(dd, INFINITY);
  for (int i = 0; i < n; i += N) {
    // Lanes past n make rays of their own pixels; only the first n are read.
    alignas(64) double x[kRowRayLanes];
    for (int k = 0; k < N; ++k) x[k] = i + k < n ? px[i + k] : px[0];
    const auto p = hn::Load(dd, x);
    // Camera::ray: sx = left + (px / width) * (right_edge - left); v = forward focal + right sx +
    // up sy, left to right; normalize(v) = v * (1 / sqrt(dot(v, v))), dot = x x + y y + z z.
    const auto sx = hn::Add(hn::Set(dd, f.left),
                            hn::Mul(hn::Div(p, hn::Set(dd, f.width)), hn::Set(dd, f.window_width)));
    hn::Vec<decltype(dd)> v[3];
    for (int a = 0; a < 3; ++a)
      v[a] = hn::Add(
          hn::Add(hn::Set(dd, f.forward[a] * f.focal), hn::Mul(hn::Set(dd, f.right[a]), sx)),
          hn::Set(dd, f.up[a] * f.sy));
    const auto len2 =
        hn::Add(hn::Add(hn::Mul(v[0], v[0]), hn::Mul(v[1], v[1])), hn::Mul(v[2], v[2]));
    const auto inv_len = hn::Div(one, hn::Sqrt(len2));
    hn::Vec<decltype(dd)> dir[3];
    for (int a = 0; a < 3; ++a) {
      dir[a] = hn::Mul(v[a], inv_len);
      hn::Store(dir[a], dd, out->dir[a] + i);
    }
    // dmat3(T) * dir: row a is m[0][a] x + m[1][a] y + m[2][a] z, left to right.
    auto lo = zero, hi = inf;
    auto ok = hn::Eq(zero, zero);
    for (int a = 0; a < 3; ++a) {
      const auto d = hn::Add(
          hn::Add(hn::Mul(hn::Set(dd, f.m[0][a]), dir[0]), hn::Mul(hn::Set(dd, f.m[1][a]), dir[1])),
          hn::Mul(hn::Set(dd, f.m[2][a]), dir[2]));
      hn::Store(d, dd, out->d[a] + i);
      const auto moving = hn::Ne(d, zero);
      hn::Store(hn::IfThenElseZero(moving, hn::Div(one, d)), dd, out->inv_d[a] + i);
      // GridWalker::start: a ray parallel to the faces is inside where its coordinate is; else
      // ta = (0 - o) / d, tb = (hi - o) / d, swapped into order, then lo = std::max(lo, ta) and
      // hi = std::min(hi, tb) as the standard library takes them (ties keep the first).
      const bool inside = f.o[a] >= 0.0 && f.o[a] <= f.hi_face[a];
      if (!inside) ok = hn::And(ok, moving);
      const auto ta = hn::Div(hn::Set(dd, 0.0 - f.o[a]), d);
      const auto tb = hn::Div(hn::Set(dd, f.hi_face[a] - f.o[a]), d);
      const auto swap = hn::Gt(ta, tb);
      const auto t1 = hn::IfThenElse(swap, tb, ta), t2 = hn::IfThenElse(swap, ta, tb);
      lo = hn::IfThenElse(hn::And(moving, hn::Lt(lo, t1)), t1, lo);
      hi = hn::IfThenElse(hn::And(moving, hn::Lt(t2, hi)), t2, hi);
    }
    ok = hn::And(
        ok, hn::And(hn::Lt(lo, hi), hn::And(hn::Lt(hn::Abs(lo), inf), hn::Lt(hn::Abs(hi), inf))));
    hn::Store(lo, dd, out->t_in + i);
    hn::Store(hi, dd, out->t_out + i);
    hn::Store(hn::IfThenElseZero(ok, one), dd, out->clipped + i);
  }
}

// NOLINTNEXTLINE(google-readability-namespace-comments)
}  // namespace HWY_NAMESPACE
}  // namespace vista
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vista {
HWY_EXPORT(RowRaysLanes);

void row_rays(const RowRayFrame& frame, const double* px, int n, RowRays* out) {
  HWY_DYNAMIC_DISPATCH(RowRaysLanes)(frame, px, n, out);
}
}  // namespace vista
#endif

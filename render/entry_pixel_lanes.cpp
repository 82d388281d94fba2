// Highway with runtime dispatch: pixels' rays and their slab tests against a box, a vector of
// pixels at a time.
#include "render/entry_pixel_lanes.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/entry_pixel_lanes.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace vista {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void PixelRayInverses(const PixelRays& rays, int x0, int y, int n, float* inv_x, float* inv_y,
                      float* inv_z, float* length) {
  const hn::ScalableTag<float> d;
  const size_t N = hn::Lanes(d);
  const auto fy = hn::Set(d, float(y) + 0.5f);
  float* inv[3] = {inv_x, inv_y, inv_z};
  hn::Vec<decltype(d)> row[3], prow[3], per_x[3], pper_x[3];
  for (int a = 0; a < 3; ++a) {
    row[a] = hn::MulAdd(hn::Set(d, rays.per_y[a]), fy, hn::Set(d, rays.base[a]));
    prow[a] = hn::MulAdd(hn::Set(d, rays.pper_y[a]), fy, hn::Set(d, rays.pbase[a]));
    per_x[a] = hn::Set(d, rays.per_x[a]);
    pper_x[a] = hn::Set(d, rays.pper_x[a]);
  }
  const auto zero = hn::Zero(d), huge = hn::Set(d, 1e30f), one = hn::Set(d, 1.0f);
  // Below this |u| is taken as 0: its inverse could overflow, and 0 x infinity is NaN.
  const auto tiny = hn::Set(d, 1e-30f);
  for (size_t i = 0; i < size_t(n); i += N) {
    const auto fx = hn::Iota(d, float(x0 + int(i)) + 0.5f);
    auto len2 = zero;
    for (int a = 0; a < 3; ++a) {
      const auto u = hn::MulAdd(per_x[a], fx, row[a]);
      hn::StoreU(hn::IfThenElse(hn::Lt(hn::Abs(u), tiny), huge, hn::Div(one, u)), d, inv[a] + i);
      const auto p = hn::MulAdd(pper_x[a], fx, prow[a]);
      len2 = hn::MulAdd(p, p, len2);
    }
    hn::StoreU(hn::Sqrt(len2), d, length + i);
  }
}

void PixelBoxSpans(const float* inv_x, const float* inv_y, const float* inv_z, size_t stride,
                   const float* lo, const float* hi, int x0, int x1, int y0, int y1, float* near,
                   float* far) {
  const hn::ScalableTag<float> d;
  const int N = int(hn::Lanes(d));
  const float* inv[3] = {inv_x, inv_y, inv_z};
  hn::Vec<decltype(d)> vlo[3], vhi[3];
  for (int a = 0; a < 3; ++a) vlo[a] = hn::Set(d, lo[a]), vhi[a] = hn::Set(d, hi[a]);
  for (int y = y0; y <= y1; ++y) {
    const size_t row = size_t(y) * stride;
    for (int x = x0 / N * N; x <= x1; x += N) {
      const size_t i = row + size_t(x);
      auto enter = hn::Set(d, -1e38f), leave = hn::Set(d, 1e38f);
      for (int a = 0; a < 3; ++a) {
        const auto v = hn::LoadU(d, inv[a] + i);
        const auto ta = hn::Mul(vlo[a], v), tb = hn::Mul(vhi[a], v);
        enter = hn::Max(enter, hn::Min(ta, tb));
        leave = hn::Min(leave, hn::Max(ta, tb));
      }
      const auto meets = hn::Le(enter, leave);
      const auto n = hn::LoadU(d, near + i), f = hn::LoadU(d, far + i);
      hn::StoreU(hn::IfThenElse(meets, hn::Min(n, enter), n), d, near + i);
      hn::StoreU(hn::IfThenElse(meets, hn::Max(f, leave), f), d, far + i);
    }
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace vista
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vista {

HWY_EXPORT(PixelRayInverses);
HWY_EXPORT(PixelBoxSpans);

void pixel_ray_inverses(const PixelRays& rays, int x0, int y, int n, float* inv_x, float* inv_y,
                        float* inv_z, float* length) {
  HWY_DYNAMIC_DISPATCH(PixelRayInverses)(rays, x0, y, n, inv_x, inv_y, inv_z, length);
}

void pixel_box_spans(const float* inv_x, const float* inv_y, const float* inv_z, size_t stride,
                     const float* lo, const float* hi, int x0, int x1, int y0, int y1, float* near,
                     float* far) {
  HWY_DYNAMIC_DISPATCH(PixelBoxSpans)
  (inv_x, inv_y, inv_z, stride, lo, hi, x0, x1, y0, y1, near, far);
}

}  // namespace vista
#endif
